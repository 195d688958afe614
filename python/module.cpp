// dptune's Python extension (_dptune; the package dptune wraps it: python/dptune/__init__.py).
// The same libraries as the dptune command, so that a config, a simulation and a score are what
// the command gives, bit for bit, and errors carry the command's messages.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/files.hpp"
#include "common/logging.hpp"
#include "common/run_id.hpp"
#include "config/run_setup.hpp"
#include "coordinator/gain_sets.hpp"
#include "coordinator/local_evaluator.hpp"
#include "coordinator/progress.hpp"
#include "coordinator/scoring.hpp"
#include "coordinator/tuning_run.hpp"
#include "report/run_report.hpp"
#include "worker/episode_summary.hpp"

namespace py = pybind11;

namespace dptune::python {
namespace {

/// Bad input (the command's exit code 2) is a ValueError; anything else a RuntimeError.
[[noreturn]] void Raise(const Status& status) {
  if (status.code() == StatusCode::kInvalidArgument) throw py::value_error(status.message());
  throw std::runtime_error(status.message());
}

template <typename T>
T Take(Expected<T> e) {
  if (!e.ok()) Raise(e.status());
  return std::move(*e);
}

py::object ToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

/// threads= of evaluate() and run(): 1..1024, default one per core (as the command's --threads).
int ThreadCount(std::optional<int> threads) {
  const unsigned cores = std::thread::hardware_concurrency();
  const int n = threads.value_or(cores == 0 ? 1 : static_cast<int>(cores));
  if (n < 1 || n > 1024) {
    throw py::value_error("threads = " + std::to_string(n) + ": must be in 1..1024");
  }
  return n;
}

/// A loaded config: what simulate needs (scoring) always; what evaluate and run need (the search
/// space and the optimiser: RunSetup) when the config has a search block (it is then validated
/// on load), else the reason evaluate and run will give.
struct Config {
  std::string source;
  Scoring scoring;
  std::optional<RunSetup> setup;
  Status setup_error;
  // The episode threads of evaluate(), kept between calls (an optimiser calls it per generation).
  std::mutex mutex;
  std::unique_ptr<LocalEvaluator> evaluator;
  int evaluator_threads = 0;

  const RunSetup& Setup() const {
    if (!setup) Raise(setup_error);
    return *setup;
  }
};

std::shared_ptr<Config> MakeConfig(Scoring scoring, std::string source) {
  auto c = std::make_shared<Config>();
  auto setup = ParseRunSetup(scoring.config_text, source);
  if (setup.ok()) {
    c->setup = std::move(*setup);
  } else if (!Take(SummariseConfig(scoring.config_text, source)).search.empty()) {
    Raise(setup.status());  // a search block that is wrong is wrong now
  } else {
    c->setup_error = setup.status();  // simulate only (as configs/paper-original.textproto)
  }
  c->scoring = std::move(scoring);
  c->source = std::move(source);
  return c;
}

std::shared_ptr<Config> LoadConfig(std::optional<std::string> path, std::optional<std::string> text) {
  if (path && text) throw py::value_error("load_config: give a path or text, not both");
  if (text) return MakeConfig(Take(ParseScoring(*text, "<text>")), "<text>");
  std::string source;
  Scoring scoring = Take(LoadScoring(path.value_or(""), &source));
  return MakeConfig(std::move(scoring), std::move(source));
}

double AsDouble(py::handle value, const std::string& what) {
  const double v = PyFloat_AsDouble(value.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    throw py::value_error(what + ": " + py::repr(value).cast<std::string>() + " is not a number");
  }
  return v;
}

/// "kq1=10,kq2=..." of a {name: value} dict, each value exact, for ApplyGainAssignments (the
/// parser and the messages of simulate --gains).
std::string Assignments(const py::dict& gains) {
  std::string text;
  for (auto [key, value] : gains) {
    const std::string name = py::str(key).cast<std::string>();
    text += (text.empty() ? "" : ",") + name + "=" + ExactNumber(AsDouble(value, name));
  }
  return text;
}

py::object Simulate(const Config& config, std::optional<py::dict> gains,
                    std::optional<std::string> case_name, std::optional<std::string> controller) {
  Scoring scoring = config.scoring;
  if (Status s = SelectCase(case_name.value_or(""), config.source, scoring); !s.ok()) Raise(s);
  sim::ControllerParams params = scoring.scenarios.front().episode.controller;
  if (controller) {
    if (*controller == "original") {
      params.kind = sim::ControllerKind::kOriginal;
    } else if (*controller == "modified") {
      params.kind = sim::ControllerKind::kModified;
    } else {
      throw py::value_error("controller: " + *controller + ": must be modified or original");
    }
  }
  if (gains && !gains->empty()) {
    if (Status s = ApplyGainAssignments(Assignments(*gains), params.gains); !s.ok()) Raise(s);
  }
  if (Status s = ValidateGains(params, "gains"); !s.ok()) Raise(s);
  for (ScenarioSpec& scenario : scoring.scenarios) scenario.episode.controller = params;
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    if (scoring.scenarios.size() > 1) {
      j = GainSetScoreToJson(ScoreGainSet(scoring), scoring);
    } else {
      j = SummaryToJson(SimulateWithMetrics(scoring.scenarios.front().episode));
    }
  }
  return ToPython(j);
}

/// One gain set of evaluate(): a dict naming the free gains, or a sequence of their values in
/// search order (a list, a tuple, a NumPy row), as JSON for GainSetFromJson.
nlohmann::json GainSetJson(py::handle item, const std::string& what) {
  if (py::isinstance<py::dict>(item)) {
    nlohmann::json j = nlohmann::json::object();
    for (auto [key, value] : py::reinterpret_borrow<py::dict>(item)) {
      const std::string name = py::str(key).cast<std::string>();
      j[name] = AsDouble(value, what + ": " + name);
    }
    return j;
  }
  if (py::isinstance<py::sequence>(item) && !py::isinstance<py::str>(item)) {
    nlohmann::json j = nlohmann::json::array();
    const auto sequence = py::reinterpret_borrow<py::sequence>(item);
    for (size_t i = 0; i < sequence.size(); ++i) {
      j.push_back(AsDouble(sequence[i], what + ": [" + std::to_string(i) + "]"));
    }
    return j;
  }
  throw py::value_error(what + ": a dict of gains or a sequence of their values, not " +
                        py::repr(item).cast<std::string>());
}

py::object Evaluate(Config& config, py::iterable gain_sets, std::optional<int> threads,
                    bool details, std::optional<py::iterable> bounds_given) {
  const RunSetup& setup = config.Setup();
  const int n = ThreadCount(threads);
  std::vector<std::vector<double>> candidates;
  size_t index = 0;
  for (py::handle item : gain_sets) {
    const std::string what = "gain set " + std::to_string(index++);
    auto values = GainSetFromJson(setup, GainSetJson(item, what));
    if (values.ok()) {
      if (Status s = CheckGainSet(setup, *values); !s.ok()) values = s;
    }
    if (!values.ok()) throw py::value_error(what + ": " + values.status().message());
    candidates.push_back(std::move(*values));
  }
  // bounds: one per gain set (None or inf: none), as `dptune evaluate`'s "bound".
  std::vector<double> bounds;
  if (bounds_given) {
    for (py::handle b : *bounds_given) {
      const std::string what = "bounds[" + std::to_string(bounds.size()) + "]";
      const double bound = b.is_none() ? std::numeric_limits<double>::infinity() : AsDouble(b, what);
      if (Status s = CheckCostBound(setup, bound); !s.ok()) {
        throw py::value_error(what + ": " + s.message());
      }
      bounds.push_back(bound);
    }
    if (bounds.size() != candidates.size()) {
      throw py::value_error("bounds: " + std::to_string(bounds.size()) + " for " +
                            std::to_string(candidates.size()) + " gain sets (one each, None: none)");
    }
    if (std::all_of(bounds.begin(), bounds.end(), [](double b) { return std::isinf(b); })) {
      bounds.clear();
    }
  }
  std::vector<ScoredCandidate> scored;
  {
    py::gil_scoped_release release;
    std::lock_guard lock(config.mutex);
    if (!config.evaluator || config.evaluator_threads != n) {
      config.evaluator.reset();
      config.evaluator = std::make_unique<LocalEvaluator>(setup.ScenarioEpisodes(), setup.names, n);
      config.evaluator_threads = n;
    }
    auto result = ScoreCandidates(setup, *config.evaluator, candidates, bounds);
    if (!result.ok()) {
      py::gil_scoped_acquire acquire;
      Raise(result.status());
    }
    scored = std::move(*result);
  }
  py::list out;
  for (const ScoredCandidate& s : scored) {
    if (details) {
      out.append(ToPython(ScoreToJson(setup, s)));
    } else {
      out.append(py::float_(s.objectives.front()));
    }
  }
  return out;
}

/// Ctrl-C during run(): Python's handler only marks the signal; this observer, called after every
/// iteration, asks the run to stop (it then checkpoints and writes its partial results, as
/// `dptune run` does on SIGINT), and run() raises KeyboardInterrupt after.
class InterruptObserver final : public RunObserver {
 public:
  explicit InterruptObserver(RunObserver* next) : next_(next) {}
  void OnIteration(const IterationReport& report) override {
    if (next_ != nullptr) next_->OnIteration(report);
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) {
      PyErr_Clear();
      stop_ = true;
    }
  }
  const std::atomic<bool>& stop() const { return stop_; }

 private:
  RunObserver* next_;
  std::atomic<bool> stop_{false};
};

/// The spdlog level for a call, restored after it (quiet runs show warnings and errors only).
class LogLevelScope {
 public:
  explicit LogLevelScope(bool quiet) : saved_(spdlog::get_level()) {
    if (quiet && saved_ < spdlog::level::warn) spdlog::set_level(spdlog::level::warn);
  }
  ~LogLevelScope() { spdlog::set_level(saved_); }

 private:
  spdlog::level::level_enum saved_;
};

py::object Run(const Config& config, std::optional<uint64_t> seed, std::optional<int> threads,
               std::optional<std::string> output_dir, std::optional<std::string> run_id,
               std::optional<std::string> resume, bool force, bool quiet) {
  config.Setup();  // a config without a search block or with a bad optimiser says so here
  const RunSetup setup = Take(ParseRunSetup(config.scoring.config_text, config.source, seed));
  const int n = ThreadCount(threads);
  TuningRunOptions options;
  if (run_id) {
    if (Status s = CheckRunId(*run_id); !s.ok()) Raise(s);
  }
  if (resume) {
    if (output_dir && *output_dir != *resume) {
      throw py::value_error("resume=" + *resume + " and output_dir=" + *output_dir +
                            ": a resumed run writes into the directory it resumes");
    }
    options.resume = true;
    options.output_dir = *resume;
    options.run_id = run_id.value_or("");
  } else {
    options.run_id = run_id ? *run_id : NewRunId();
    options.output_dir = output_dir ? *output_dir
                                    : (std::filesystem::path("results") / options.run_id).string();
    if (const char* file = RunResultsFileIn(options.output_dir); file != nullptr && !force) {
      throw py::value_error("output_dir " + options.output_dir + ": holds the results of a run (" +
                            file + "); continue it with resume=\"" + options.output_dir +
                            "\", or overwrite it with force=True");
    }
  }
  // The command's progress: in a notebook or a pipe (stderr not a terminal) a plain line for the
  // first iteration, then one every 5 s with the ETA; on a terminal one live line.
  TerminalProgressOptions progress_options;
  progress_options.quiet = quiet;
  progress_options.workers = n;
  TerminalProgress progress(progress_options);
  InterruptObserver observer(&progress);
  options.stop_requested = &observer.stop();
  std::optional<Expected<TuningResult>> run;
  Status report_status;
  {
    LogLevelScope level(quiet);
    py::gil_scoped_release release;
    LocalEvaluator evaluator(setup.ScenarioEpisodes(), setup.names, n);
    run = RunTuning(setup, evaluator, options, &observer);
    progress.Finish();
    if (run->ok()) report_status = report::WriteReport(options.output_dir);
  }
  const TuningResult result = Take(std::move(*run));
  if (!report_status.ok()) {
    spdlog::warn("run {}: report.html not written: {}", result.run_id, report_status.message());
  }
  const std::string best_path = (std::filesystem::path(options.output_dir) / "best.json").string();
  auto text = ReadFile(best_path);
  if (!text.ok()) Raise(text.status());
  if (result.stop_detail == "interrupted") {
    PyErr_SetString(PyExc_KeyboardInterrupt,
                    ("run " + result.run_id + " interrupted after iteration " +
                     std::to_string(result.iterations) + "; results and checkpoint in " +
                     options.output_dir + " (continue with resume=\"" + options.output_dir +
                     "\")").c_str());
    throw py::error_already_set();
  }
  py::dict best = ToPython(nlohmann::json::parse(*text)).cast<py::dict>();
  best["output_dir"] = options.output_dir;
  return best;
}

std::vector<std::pair<double, double>> Bounds(const Config& c) {
  std::vector<std::pair<double, double>> out;
  if (c.setup) {
    for (const SearchParameter& p : c.setup->search) out.emplace_back(p.lower, p.upper);
  }
  return out;
}

}  // namespace
}  // namespace dptune::python

PYBIND11_MODULE(_dptune, m) {
  using namespace dptune::python;
  namespace dp = dptune;
  m.doc() = "dptune's compiled core: the simulator, the scoring and the tuning run (use the "
            "dptune package, not this module)";
  m.attr("__version__") = DPTUNE_VERSION;
  py::class_<Config, std::shared_ptr<Config>>(m, "Config",
                                              "A validated run configuration (dptune.load_config)")
      .def_property_readonly("source", [](const Config& c) { return c.source; },
                             "The file it came from (or configs/paper.textproto, <text>)")
      .def_property_readonly("gain_names", [](const Config& c) {
            return c.setup ? c.setup->names : std::vector<std::string>{};
          }, "The free gains of the search space, in search order ([] without a search block)")
      .def_property_readonly("bounds", &Bounds, "(lower, upper) of each free gain, in search order")
      .def_property_readonly("cases", [](const Config& c) {
            std::vector<std::string> names;
            for (const dp::ScenarioSpec& s : c.scoring.scenarios) names.push_back(s.name);
            return names;
          }, "The names of the scenarios a gain set is scored in")
      .def_property_readonly("objectives", [](const Config& c) {
            std::vector<std::string> names;
            for (dp::Objective o : c.scoring.objectives) names.emplace_back(dp::ToString(o));
            return names;
          }, "The cost's objectives (one, or several for a multi-objective run)")
      .def_property_readonly("text", [](const Config& c) { return c.scoring.config_text; },
          "The config in protobuf text format")
      .def("__repr__", [](const Config& c) {
        std::string names;
        if (c.setup) {
          for (const std::string& n : c.setup->names) names += (names.empty() ? "" : ", ") + n;
        }
        return "<dptune.Config " + c.source + ": gains [" + names + "], " +
               std::to_string(c.scoring.scenarios.size()) + " case(s)>";
      });
  m.def("load_config", &LoadConfig, py::arg("path") = py::none(), py::arg("text") = py::none(),
        "Loads and validates a config file (protobuf text format), or config text; without "
        "either, the paper's (configs/paper.textproto)");
  m.def("simulate", &Simulate, py::arg("config"), py::arg("gains") = py::none(),
        py::arg("case") = py::none(), py::arg("controller") = py::none(),
        "One gain set simulated: the dict `dptune simulate --json` prints");
  m.def("evaluate", &Evaluate, py::arg("config"), py::arg("gain_sets"),
        py::arg("threads") = py::none(), py::arg("details") = false,
        py::arg("bounds") = py::none(),
        "Scores gain sets as `dptune run` scores a candidate, in parallel: a list of costs");
  m.def("run", &Run, py::arg("config"), py::arg("seed") = py::none(),
        py::arg("threads") = py::none(), py::arg("output_dir") = py::none(),
        py::arg("run_id") = py::none(), py::arg("resume") = py::none(),
        py::arg("force") = false, py::arg("quiet") = true,
        "A tuning run in this process, as `dptune run --in-process`: returns best.json's fields");
}
