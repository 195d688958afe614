// The container files (label docker), checked without a Docker engine (the `containers` test,
// scripts/containers, builds the image and runs the deployment): docker/compose.yaml and
// docker/k8s/*.yaml parse (PyYAML, tests/cluster/docker_files.py) and are consistent (peers name
// a headless service of exactly the coordinator, volumes and networks declared, no top-level key
// docker-compose 1.29 refuses, selectors match); every dptune command and flag they run exists
// (`dptune <sub> --help`); every /etc/dptune path they use is COPYed from an existing repository
// path; the Dockerfile's COPY sources exist and its build context leaves build trees out; its
// runtime apt packages exist in Debian (`apt-cache policy`, skipped when the apt lists are empty)
// and provide every library dptune links.

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <set>

#include "tests/cluster/cluster_support.hpp"
#include "tests/support/skip.hpp"

namespace dptune::testing {
namespace {

namespace fs = std::filesystem;

std::string Capture(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  ::pclose(pipe);
  return out;
}

const std::string kRoot = DPTUNE_SOURCE_DIR;

class DockerFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string command =
        "/usr/bin/python3 " + kRoot + "/tests/cluster/docker_files.py " + kRoot + " 2>&1";
    FILE* pipe = ::popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string text;
    char buffer[4096];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) text.append(buffer, n);
    const int status = ::pclose(pipe);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 3) {
      DPTUNE_SKIP_FOR_MISSING_TOOL("PyYAML is missing for /usr/bin/python3 (Debian: python3-yaml; "
                                   "scripts/bootstrap installs it)");
    }
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << text;
    files_ = nlohmann::json::parse(text, nullptr, false);
    ASSERT_FALSE(files_.is_discarded()) << text;
  }

  /// `dptune [sub] --help`, cached.
  const std::string& Help(const std::string& sub) {
    auto it = help_.find(sub);
    if (it == help_.end()) {
      const CliResult r = RunDptune(sub.empty() ? "--help" : sub + " --help");
      EXPECT_EQ(r.exit_code, 0) << "dptune " << sub << " --help: " << r.err;
      it = help_.emplace(sub, r.out).first;
    }
    return it->second;
  }

  nlohmann::json files_;
  std::map<std::string, std::string> help_;
};

TEST_F(DockerFilesTest, YamlParsesAndIsConsistent) {
  EXPECT_TRUE(files_["errors"].empty()) << files_["errors"].dump(1);
  std::set<std::string> where;
  for (const auto& c : files_["commands"]) where.insert(c["where"].get<std::string>());
  for (const char* w : {"compose.yaml service coordinator", "compose.yaml service worker",
                        "k8s/coordinator-job.yaml container coordinator",
                        "k8s/worker-deployment.yaml container worker"}) {
    EXPECT_TRUE(where.count(w)) << w << " runs no dptune command";
  }
}

// Issue 13, item 17: images by version, a coordinator that resumes when its pod or container is
// restarted (its results on a PersistentVolumeClaim in k8s; the checks of the claim, the
// emptyDir and the namespace are in docker_files.py's errors above).
TEST_F(DockerFilesTest, ImagesAreVersionedAndRestartedCoordinatorsResume) {
  const std::string version = RunDptune("--version").out;
  ASSERT_EQ(version.rfind("dptune ", 0), 0u) << version;
  const std::string tag = "dptune:" + version.substr(7, version.find_first_of(" \n", 7) - 7);
  ASSERT_GE(files_["images"].size(), 3u) << files_["images"].dump(1);
  for (const auto& i : files_["images"]) EXPECT_EQ(i["image"], tag) << i["where"];
  int coordinators = 0;
  for (const auto& c : files_["commands"]) {
    const auto argv = c["argv"].get<std::vector<std::string>>();
    if (argv.empty() || argv[0] != "coordinator") continue;
    ++coordinators;
    EXPECT_NE(std::find(argv.begin(), argv.end(), "--resume-existing"), argv.end()) << c["where"];
  }
  EXPECT_EQ(coordinators, 2) << "compose and k8s";
}

TEST_F(DockerFilesTest, EveryCommandAndFlagTheFilesRunExists) {
  int checked = 0;
  for (const auto& c : files_["commands"]) {
    const auto argv = c["argv"].get<std::vector<std::string>>();
    const std::string where = c["where"];
    if (argv.empty()) continue;
    std::string sub;
    size_t first_flag = 0;
    if (argv[0][0] != '-') {
      sub = argv[0];
      first_flag = 1;
      // The subcommand must be listed in the top-level help.
      EXPECT_NE(Help("").find(sub), std::string::npos) << where << ": no subcommand " << sub;
    }
    const std::string& help = Help(sub);
    for (size_t i = first_flag; i < argv.size(); ++i) {
      if (argv[i].size() < 2 || argv[i][0] != '-') continue;
      const std::string flag = argv[i].substr(0, argv[i].find('='));
      // As a whole word in the help text ("-c," / "--min-workers ").
      bool found = false;
      for (size_t at = help.find(flag); at != std::string::npos; at = help.find(flag, at + 1)) {
        const char before = at == 0 ? ' ' : help[at - 1];
        const char after = at + flag.size() < help.size() ? help[at + flag.size()] : ' ';
        if ((before == ' ' || before == ',') && !std::isalnum(static_cast<unsigned char>(after)) &&
            after != '-') {
          found = true;
          break;
        }
      }
      EXPECT_TRUE(found) << where << ": `dptune " << sub << "` has no option " << flag;
      ++checked;
    }
  }
  EXPECT_GE(checked, 8);
}

TEST_F(DockerFilesTest, ImagePathsAndCopySourcesExistInTheRepository) {
  for (const auto& p : files_["image_paths"]) {
    const std::string repo = p["repo_path"];
    EXPECT_FALSE(repo.empty()) << p["where"] << ": " << p["path"] << " is not COPYed into the image";
    if (!repo.empty()) {
      EXPECT_TRUE(fs::exists(kRoot + "/" + repo)) << p["where"] << ": " << p["path"] << " -> " << repo;
    }
  }
  for (const auto& c : files_["copies"]) {
    const std::string source = c["source"];
    EXPECT_TRUE(fs::exists(kRoot + "/" + source)) << c["where"] << ": " << source;
  }
  // The build stage runs bootstrap's build-only mode into a directory outside the copied source;
  // the context leaves out local build trees, for the classic builder too (a .dockerignore next
  // to the Dockerfile is read by BuildKit only).
  const std::string dockerfile = Slurp(kRoot + "/docker/Dockerfile");
  EXPECT_NE(dockerfile.find("BUILD_DIR=/build scripts/bootstrap --build-only"), std::string::npos);
  EXPECT_NE(Slurp(kRoot + "/scripts/bootstrap").find("--build-only)"), std::string::npos);
  EXPECT_FALSE(fs::exists(kRoot + "/docker/Dockerfile.dockerignore"))
      << "BuildKit would read it instead of the root .dockerignore";
  const std::string ignore = Slurp(kRoot + "/.dockerignore");
  EXPECT_NE(ignore.find("\nbuild*\n"), std::string::npos) << "build trees would enter the context";
  EXPECT_NE(dockerfile.find("USER dptune"), std::string::npos) << "runs as root";
  EXPECT_NE(dockerfile.find("ENTRYPOINT [\"dptune\"]"), std::string::npos);
}

TEST_F(DockerFilesTest, RuntimePackagesExistAndProvideTheLinkedLibraries) {
  const auto packages = files_["runtime_packages"].get<std::vector<std::string>>();
  ASSERT_FALSE(packages.empty());
  bool lists = false;
  if (fs::exists("/var/lib/apt/lists")) {
    for (const auto& e : fs::directory_iterator("/var/lib/apt/lists")) {
      lists = lists || e.path().filename().string().find("_Packages") != std::string::npos;
    }
  }
  if (!lists) {
    DPTUNE_SKIP_FOR_MISSING_TOOL("apt lists are empty (apt-get update): cannot look packages up");
  }
  for (const auto& p : packages) {
    const std::string policy = Capture("apt-cache policy " + p + " 2>/dev/null");
    EXPECT_NE(policy.find("Candidate:"), std::string::npos) << p << " is not a Debian package";
    EXPECT_EQ(policy.find("Candidate: (none)"), std::string::npos) << p << " has no candidate";
  }
  // Every library dptune needs directly comes from a listed package or the slim base image.
  const std::set<std::string> base = {"libc6", "libstdc++6", "libgcc-s1", "zlib1g"};
  const std::set<std::string> listed(packages.begin(), packages.end());
  std::stringstream needed(
      Capture("readelf -d " + std::string(DPTUNE_BIN) +
              " 2>/dev/null | sed -n 's/.*Shared library: \\[\\(.*\\)\\]/\\1/p'"));
  int libs = 0;
  for (std::string lib; std::getline(needed, lib);) {
    ++libs;
    // A sanitizer build (scripts/sanitize) links the sanitizer runtimes; images never ship those.
    if (lib.rfind("libasan", 0) == 0 || lib.rfind("libubsan", 0) == 0 ||
        lib.rfind("libtsan", 0) == 0) {
      continue;
    }
    std::string owner;
    for (const char* dir : {"/usr/lib/x86_64-linux-gnu/", "/usr/lib/aarch64-linux-gnu/", "/usr/lib/"}) {
      owner = Capture("dpkg -S " + std::string(dir) + lib + " 2>/dev/null | cut -d: -f1");
      if (!owner.empty()) break;
    }
    while (!owner.empty() && std::isspace(static_cast<unsigned char>(owner.back()))) owner.pop_back();
    if (owner.empty()) continue;  // not from a package (a local build): nothing to check
    EXPECT_TRUE(listed.count(owner) || base.count(owner))
        << lib << " comes from " << owner << ", which the runtime stage does not install";
  }
  EXPECT_GT(libs, 3) << "readelf found no NEEDED entries";
}

}  // namespace
}  // namespace dptune::testing
