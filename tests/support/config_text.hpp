#pragma once
/// Configs written as text in a test: the episode they define, or why they do not load.

#include <string>

#include "config/config.hpp"
#include "config/config_proto.hpp"
#include "tests/support/must.hpp"

namespace dptune::testing {

/// The episode spec of `text`; a test failure naming the problem, and an abort, if it does not
/// load (a test cannot go on without it).
inline sim::EpisodeSpec SpecFromText(const std::string& text, const std::string& source) {
  return Must(ToEpisodeSpec(Must(ParseConfigText(text, source)), source));
}

/// "ok", or the message of the first problem parsing `text` or making its episode spec.
inline std::string SpecProblem(const std::string& text, const std::string& source) {
  auto config = ParseConfigText(text, source);
  if (!config.ok()) return config.status().message();
  auto spec = ToEpisodeSpec(*config, source);
  return spec.ok() ? std::string("ok") : spec.status().message();
}

}  // namespace dptune::testing
