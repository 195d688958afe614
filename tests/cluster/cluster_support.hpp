#pragma once
// Helpers of the cluster tests (security, network namespaces, docker files) on top of
// tests/support/process.hpp: the slow paper config, the in-process reference run, a PKI.

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/cli_runner.hpp"
#include "tests/support/process.hpp"

namespace dptune::testing {

/// The paper's config with `iterations` iterations, no stall stop, no cache and no pruning (every
/// iteration simulates the whole swarm to the end); `extra_optimizer` is added inside
/// optimizer { }.
inline std::string WriteSlowConfig(const std::string& path, int iterations,
                                   const std::string& extra_optimizer = "") {
  std::string text = Slurp(std::string(DPTUNE_SOURCE_DIR) + "/configs/paper.textproto");
  auto replace = [&](const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  };
  replace("max_iterations: 500", "max_iterations: " + std::to_string(iterations));
  replace("max_stall_iterations: 20", "max_stall_iterations: 100000");
  replace("  seed: 1\n", "  seed: 1\n  cache: false\n  prune: false\n" + extra_optimizer);
  std::ofstream(path) << text;
  return path;
}

/// `dptune run --in-process` with the same config and seed: the reference.
inline std::string InProcessTwin(const std::string& out, const std::string& config,
                                 const std::string& seed = "") {
  std::string args = "run --in-process --threads 2 -q -o " + out;
  if (!config.empty()) args += " -c " + config;
  if (!seed.empty()) args += " --seed " + seed;
  const CliResult r = RunDptune(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

/// Makes a PKI with scripts/make-pki; "" on failure.
inline std::string MakePki(const std::string& dir, int workers, int clients) {
  const std::string command = std::string(DPTUNE_SOURCE_DIR) + "/scripts/make-pki " + dir +
                              " --workers " + std::to_string(workers) + " --clients " +
                              std::to_string(clients) + " >/dev/null 2>&1";
  return Shell(command) == 0 ? dir : std::string();
}

}  // namespace dptune::testing
