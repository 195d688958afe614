#pragma once
// Classic optimiser test functions (minimum 0), shared by the swarm and islands tests.
#include <cstddef>
#include <vector>

namespace dptune::pso {

/// Minimum 0 at (1, ..., 1).
inline double Rosenbrock(const std::vector<double>& x) {
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    s += 100.0 * a * a + b * b;
  }
  return s;
}

}  // namespace dptune::pso
