// Hostile and mistaken input, as issue 12 tried it: every case is a real `dptune` process that must
// end with exit 2 and a message naming what is wrong, never a signal, a hang or a changed value.
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/cli_runner.hpp"

namespace dptune::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct BadInput {
  const char* name;
  const char* config;  ///< written to DIR/c.textproto when not null; "%C" in args names it
  std::string args;    ///< "%D" is the test's directory
  const char* message;  ///< "%D" as in args
};

std::string Expand(std::string text, const std::string& dir) {
  for (std::size_t at; (at = text.find("%C")) != std::string::npos;) {
    text.replace(at, 2, dir + "/c.textproto");
  }
  for (std::size_t at; (at = text.find("%D")) != std::string::npos;) text.replace(at, 2, dir);
  return text;
}

// Quick to refuse: none of these simulates more than a few short episodes.
const std::vector<BadInput> kCases = {
    // Open enums and bytes (class 6), anywhere in the config.
    {"controller kind 77", "controller { kind: 77 }", "simulate -c %C",
     "controller.kind = 77: not a value of ControllerKind"},
    {"integrator kind 77", "integrator { kind: 77 }", "run --in-process -c %C",
     "integrator.kind = 77: not a value of IntegratorKind"},
    {"aggregation 77", "cost { aggregation: 77 }", "run --in-process -c %C",
     "cost.aggregation = 77"},
    {"variant 77", "optimizer { variant: 77 }", "run --in-process -c %C", "optimizer.variant = 77"},
    {"initial_velocity 77", "optimizer { initial_velocity: 77 }", "run --in-process -c %C",
     "optimizer.initial_velocity = 77"},
    {"bounds 77", "optimizer { bounds: 77 }", "run --in-process -c %C", "optimizer.bounds = 77"},
    {"name not UTF-8", "name: \"ship\\xff\"", "run --in-process -c %C",
     "name: not valid UTF-8 text"},
    {"c1 -1e300", "optimizer { c1: -1e300 }", "run --in-process -c %C",
     "optimizer.c1 = -1e+300: must be in [0, 10]"},
    {"MATLAB with a ring", "optimizer { variant: MATLAB topology: RING }", "run --in-process -c %C",
     "optimizer.topology = RING: the MATLAB variant"},
    // Sizes (class 4).
    {"swarm of 1e9", "optimizer { swarm_size: 1000000000 }", "run --in-process -c %C",
     "optimizer.swarm_size = 1000000000: must be in [2, 65536]"},
    {"islands 0", "optimizer { islands: 0 }", "run --in-process -c %C",
     "optimizer.islands = 0: must be in [1, 4096]"},
    {"RK4 dt 1e-300", "integrator { kind: RK4 dt: 1e-300 }", "simulate -c %C",
     "RK4 steps: more than integrator.max_steps = 1000000"},
    {"config is a directory", nullptr, "run --in-process -c %D", "is a directory"},
    {"config is /dev/zero", nullptr, "simulate -c /dev/zero", "/dev/zero: not a regular file"},
    // Values the command line used to change (class 6).
    {"seed -1", nullptr, "run --in-process --seed -1 -o %D/out",
     "--seed: '-1': must be a whole number"},
    {"seed 2^64", nullptr, "run --in-process --seed 18446744073709551616 -o %D/out",
     "must be a whole number from 0 to 18446744073709551615"},
    {"gains twice", nullptr, "simulate --gains kq1=1,kq1=2", "--gains: kq1 is given twice"},
    {"gains in hex", nullptr, "simulate --gains kq1=0x10", "not a finite decimal number"},
    // Names and paths (class 5).
    {"run id climbs out", nullptr, "run --in-process --run-id ../../evil",
     "may contain only letters, digits"},
    {"run id of 70", nullptr,
     "run --in-process --run-id aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa",
     "must have 1 to 63 characters (it has 70)"},
    {"run id ..", nullptr, "best --dir %D --run-id ..", "may not be '.' or '..'"},
    {"worker run id", nullptr, "worker --run-id a/b", "--run-id 'a/b': may contain only"},
    {"private in process", nullptr, "run --in-process --private",
     "--in-process excludes --private"},
    {"max_steps 1e12", "integrator { max_steps: 1000000000000 }", "simulate -c %C",
     "integrator.max_steps = 1000000000000: must be in 1 .. 100000000"},
    // Simulates one iteration (4 episodes of 50 steps), then stops: nothing can be learnt.
    {"every episode hits max_steps", "integrator { max_steps: 50 } optimizer { swarm_size: 4 }",
     "run --in-process -q -c %C -o %D/results",
     "no candidate of iteration 1 has a finite cost (of 4 candidates: 4 too_many_steps), so the "
     "swarm has nothing to compare and cannot learn: raise integrator.max_steps (now 50)"},
    // Flags of the other mode, refused rather than ignored (issue 13, item 15).
    {"threads without in-process", nullptr, "run --threads 2 -o %D/out",
     "--threads requires --in-process"},
    {"workers with in-process", nullptr, "run --in-process -w 2 -o %D/out",
     "--in-process excludes --workers"},
    {"security with in-process", nullptr, "run --in-process --security %D -o %D/out", "--security"},
    {"mistyped command", nullptr, "simulat -c x", "unknown command 'simulat'; did you mean 'simulate'?"},
    {"unknown command", nullptr, "--log-level warn xyzzy",
     "unknown command 'xyzzy' (commands: simulate, run, report"},
    {"task timeout nan", nullptr, "coordinator --task-timeout nan -o %D/out",
     "--task-timeout: not a number of seconds: nan"},
    {"task timeout 1e9", nullptr, "coordinator --task-timeout 1e9 -o %D/out",
     "1e9 s is outside [0, 86400] s"},
    {"status timeout inf", nullptr, "status --timeout inf", "not a number of seconds: inf"},
    {"report into a missing directory", nullptr, "report %D -o %D/missing/r.html",
     "-o " "%D/missing/r.html: directory %D/missing does not exist"},
};

class BadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputTest, ExitsTwoNamingTheProblem) {
  const BadInput& c = GetParam();
  const std::string dir = FreshDir("bad-input");
  // Each config is otherwise valid (one free gain), so the refusal is the case's own.
  if (c.config != nullptr) {
    std::ofstream(dir + "/c.textproto") << "search { name: \"kq1\" lower: 0.1 upper: 10 }\n"
                                        << c.config << "\n";
  }
  const CliResult r = RunDptune(Expand(c.args, dir));
  EXPECT_EQ(r.exit_code, 2) << c.name << "\n" << r.err;
  EXPECT_THAT(r.err, HasSubstr(Expand(c.message, dir))) << c.name;
  EXPECT_FALSE(fs::exists(dir + "/out")) << "a refused run writes nothing";
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInputTest, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<BadInput>& param) {
                           std::string name;
                           for (const char* p = param.param.name; *p != '\0'; ++p) {
                             name += std::isalnum(static_cast<unsigned char>(*p)) ? *p : '_';
                           }
                           return name;
                         });

// The command of a two-iteration run of 4 particles on one gain into DIR/out (its config in
// DIR/c.textproto, written here).
std::string TinyTuning(const std::string& dir) {
  std::ofstream(dir + "/c.textproto") << "search { name: \"kq1\" lower: 0.1 upper: 10 }\n"
                                      << "optimizer { max_iterations: 2 swarm_size: 4 }\n";
  return "run --in-process -q -c " + dir + "/c.textproto -o " + dir + "/out";
}
int RunTinyTuning(const std::string& dir) { return RunDptune(TinyTuning(dir)).exit_code; }

// A results directory is reused only by --resume, and a resumed run keeps its id.
TEST(ResultsDirectoryTest, AnotherRunNeedsForceAndResumeKeepsTheId) {
  const std::string dir = FreshDir("bad-input-dir");
  const std::string run = TinyTuning(dir);
  ASSERT_EQ(RunDptune(run + " --run-id first").exit_code, 0);
  const CliResult again = RunDptune(run);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.err, HasSubstr("holds the results of a run (checkpoint.textproto); continue "
                                   "it with --resume"));
  const CliResult other = RunDptune("run --in-process -q --resume " + dir + "/out --run-id second");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_THAT(other.err, HasSubstr("is of run first (a resumed run keeps its id"));
  EXPECT_EQ(RunDptune(run + " --force --run-id third").exit_code, 0);
  fs::remove_all(dir);
}

// A resume whose evaluations.csv was cut is refused with exit 2, naming the file (issue 12, class
// 3; the cases are in tests/coordinator/resume_files_test.cpp).
TEST(ResultsDirectoryTest, ResumeOfACutCsvExitsTwo) {
  const std::string dir = FreshDir("bad-input-cut");
  ASSERT_EQ(RunTinyTuning(dir), 0);
  fs::resize_file(dir + "/out/evaluations.csv", 100);
  const CliResult r = RunDptune("run --in-process -q --resume " + dir + "/out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(dir + "/out/evaluations.csv: has 100 bytes, fewer than"));
  EXPECT_EQ(fs::file_size(dir + "/out/evaluations.csv"), 100u);
  fs::remove_all(dir);
}

// `report DIR -o EXISTINGDIR` puts report.html into that directory, as cp would (issue 12,
// class 7: it said "rename failed").
TEST(ReportOutputTest, AnExistingDirectoryReceivesReportHtml) {
  const std::string dir = FreshDir("bad-input-report");
  ASSERT_EQ(RunTinyTuning(dir), 0);
  fs::create_directories(dir + "/reports");
  const CliResult r = RunDptune("report " + dir + "/out -o " + dir + "/reports");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote " + dir + "/reports/report.html"));
  EXPECT_GT(fs::file_size(dir + "/reports/report.html"), 1000u);
  fs::remove_all(dir);
}

// Two writers, one directory (issue 12, class 1): while a run writes DIR a second --resume of it
// is refused naming the owner; after the owner is killed with SIGKILL its lock is stale, and the
// resume takes it over and finishes the run.
TEST(ResultsDirectoryTest, ASecondWriterIsRefusedAKilledOnesLockIsTakenOver) {
  const std::string dir = FreshDir("bad-input-lock");
  std::ofstream(dir + "/c.textproto")
      << "search { name: \"kq1\" lower: 0.1 upper: 10 }\n"
      << "optimizer { max_iterations: 100000 max_stall_iterations: 100000 swarm_size: 4 "
         "cache: false prune: false }\n";
  const CliResult started = RunDptune("run --in-process -q --threads 1 -c " + dir +
                                      "/c.textproto -o " + dir + "/out > /dev/null 2>&1 & echo $!");
  ASSERT_EQ(started.exit_code, 0);
  const pid_t owner = static_cast<pid_t>(std::stol(started.out));
  for (int i = 0; i < 600 && !fs::exists(dir + "/out/checkpoint.textproto"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(fs::exists(dir + "/out/run.lock"));
  ASSERT_TRUE(fs::exists(dir + "/out/checkpoint.textproto"));
  const CliResult second = RunDptune("run --in-process -q --resume " + dir + "/out");
  EXPECT_EQ(second.exit_code, 2);
  EXPECT_THAT(second.err, HasSubstr("results directory in use by process " +
                                    std::to_string(owner)));
  ASSERT_EQ(::kill(owner, SIGKILL), 0);
  for (int i = 0; i < 200 && ::kill(owner, 0) == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // the shell's child: reaped by init
  }
  ASSERT_TRUE(fs::exists(dir + "/out/run.lock"));  // left behind by the killed run
  // The resumed run would go on for 100000 iterations: SIGINT it once it has taken the lock.
  const CliResult resumed = RunDptune("run --in-process -q --resume " + dir +
                                      "/out & p=$!; sleep 1; kill -INT $p; wait $p");
  EXPECT_EQ(resumed.exit_code, 128 + SIGINT) << resumed.err;
  EXPECT_THAT(resumed.err, Not(HasSubstr("in use")));
  EXPECT_FALSE(fs::exists(dir + "/out/run.lock"));  // released on exit
  fs::remove_all(dir);
}

// -q hides progress, never warnings (issue 12, class 7): a report that cannot be written (a
// directory stands where report.html goes) is a warning, and -q shows it.
TEST(QuietTest, QuietStillShowsWarnings) {
  const std::string dir = FreshDir("bad-input-quiet");
  fs::create_directories(dir + "/out/report.html/x");
  const CliResult r = RunDptune(TinyTuning(dir));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_THAT(r.err, HasSubstr("report.html not written"));
  fs::remove_all(dir);
}

// Gains that change nothing are said to (issue 13, item 14): --gains kq1 with the original
// controller, which has no K_q. The episode still runs (exit 0).
TEST(WarningsTest, GainsTheControllerIgnoresAreNamed) {
  const CliResult r = RunDptune("simulate --controller original --gains kq1=5,kp1=2");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--gains kq1: the original controller has no K_q, so these gains "
                               "change nothing"));
  const CliResult modified = RunDptune("simulate --gains kq1=5");
  EXPECT_EQ(modified.exit_code, 0) << modified.err;
  EXPECT_THAT(modified.err, Not(HasSubstr("change nothing")));
}

// `dptune --version` names the build: version, the commit it was built from (this checkout's),
// and the library versions (issue 13, item 15).
TEST(CommandLineTest, VersionNamesTheCommitAndTheLibraries) {
  const CliResult r = RunDptune("--version");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* part : {"dptune ", " (git ", "Cyclone DDS ", "protobuf ", "Eigen "}) {
    EXPECT_THAT(r.out, HasSubstr(part)) << r.out;
  }
  // A build from a git checkout names its commit (scripts/bootstrap installs git); one from a
  // tarball says "unknown".
  if (!fs::exists(std::string(DPTUNE_SOURCE_DIR) + "/.git")) {
    EXPECT_THAT(r.out, HasSubstr("(git unknown)"));
    return;
  }
  const std::string dir = FreshDir("version");
  const std::string command = std::string("git -C ") + DPTUNE_SOURCE_DIR +
                              " rev-parse --short=12 HEAD > " + dir + "/head";
  ASSERT_EQ(std::system(command.c_str()), 0) << "a git checkout, but git does not run";
  std::string head;
  std::getline(std::ifstream(dir + "/head"), head);
  EXPECT_THAT(r.out, HasSubstr("(git " + head)) << "built from another commit than this checkout";
  fs::remove_all(dir);
}

// `scripts/bootstrap --help` prints its usage, not its code (issue 13, item 15).
TEST(CommandLineTest, BootstrapHelpIsItsUsage) {
  const std::string dir = FreshDir("bootstrap-help");
  const std::string command = std::string(DPTUNE_SOURCE_DIR) + "/scripts/bootstrap --help > " +
                              dir + "/out";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream in(dir + "/out");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.rfind("Installs what dptune needs", 0), 0u) << text;
  EXPECT_THAT(text, HasSubstr("scripts/bootstrap --test"));
  EXPECT_THAT(text, HasSubstr("scripts/bootstrap --build-only"));
  EXPECT_THAT(text, Not(HasSubstr("set -euo"))) << text;
  EXPECT_THAT(text, Not(HasSubstr("#"))) << text;
  const std::string bootstrap = std::string(DPTUNE_SOURCE_DIR) + "/scripts/bootstrap";
  const int both = std::system((bootstrap + " --test --build-only 2> " + dir + "/err").c_str());
  EXPECT_TRUE(WIFEXITED(both) && WEXITSTATUS(both) == 2) << "--test --build-only: " << both;
  // scripts/containers answers --help and refuses an unknown argument before it needs root.
  const std::string containers = std::string(DPTUNE_SOURCE_DIR) + "/scripts/containers";
  ASSERT_EQ(std::system((containers + " --help > " + dir + "/out").c_str()), 0);
  std::ifstream help(dir + "/out");
  const std::string usage((std::istreambuf_iterator<char>(help)), std::istreambuf_iterator<char>());
  EXPECT_EQ(usage.rfind("Builds the dptune container image", 0), 0u) << usage;
  EXPECT_THAT(usage, HasSubstr("scripts/containers --build-only"));
  const int bad = std::system((containers + " --bogus 2> " + dir + "/err").c_str());
  EXPECT_TRUE(WIFEXITED(bad) && WEXITSTATUS(bad) == 2) << "--bogus: " << bad;
  fs::remove_all(dir);
}

// A results directory whose best.json is damaged: `best --dir` and `simulate --best` refuse it
// (exit 2) naming the file and the field, not a generic "not a best.json".
TEST(BadBestFileTest, BestAndSimulateNameTheFileAndTheField) {
  const std::string dir = FreshDir("bad-best");
  std::ofstream(dir + "/c.textproto") << "search { name: \"kq1\" lower: 0.1 upper: 10 }\n";
  std::ofstream(dir + "/best.json")
      << R"({"run_id": "r1", "cost": 3.5, "gains": {"kq1": "ten"}, "iterations": 2,
             "evaluations": 8})";
  for (const std::string& args :
       {"best --dir " + dir, "simulate -c " + dir + "/c.textproto --best " + dir}) {
    const CliResult r = RunDptune(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(dir + "/best.json: gains.kq1: not a number")) << args;
  }
  std::ofstream(dir + "/best.json") << R"({"run_id": "r1", "cost": 3.5, "gains": {"kq1": 2},
                                         "evaluations": 8})";
  const CliResult no_iterations = RunDptune("best --dir " + dir);
  EXPECT_EQ(no_iterations.exit_code, 2);
  EXPECT_THAT(no_iterations.err, HasSubstr(dir + "/best.json: iterations: missing"));
  fs::remove(dir + "/best.json");
  const CliResult missing = RunDptune("best --dir " + dir);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr(dir + "/best.json: cannot read (is " + dir +
                                     " a results directory?)"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dptune::testing
