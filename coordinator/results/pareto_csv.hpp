#pragma once
// pareto.csv, a multi-objective run's final front (README, "Use"): "index,<gain names>,<objective
// names>", one row per member sorted by the first objective, numbers written exactly. Written by
// the run loop, read back by `dptune best --dir DIR --weights ...`.

#include <string>
#include <vector>

#include "common/status.hpp"

namespace dptune::results {

struct ParetoMember {
  std::vector<double> gains;       ///< in the header's gain order
  std::vector<double> objectives;  ///< in the header's objective order
};

struct ParetoFront {
  std::vector<std::string> gain_names;
  std::vector<std::string> objective_names;
  std::vector<ParetoMember> members;  ///< in the file's order
};

/// The file's text (header and rows, each line ending in a newline).
std::string ParetoCsvText(const ParetoFront& front);

/// Reads the file at `path`, whose last `objectives.size()` header columns must be `objectives`
/// (best.json's list, in order). InvalidArgument naming the file, the line and what is wrong.
Expected<ParetoFront> ReadParetoCsv(const std::string& path,
                                    const std::vector<std::string>& objectives);

}  // namespace dptune::results
