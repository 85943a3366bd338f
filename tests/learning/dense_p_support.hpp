#pragma once
// The dense lifted plant P_N of one axis' loop, from its simulated impulse response: the
// independent reference the model-based laws and their analyses are tested against.
#include <Eigen/Dense>
#include <cstddef>
#include <vector>

#include "pdilc/sim/architecture.hpp"
#include "pdilc/sim/closed_loop.hpp"

namespace pdilc::test {

// Impulse response of the closed loop from learned signal to output, by simulation: h(0..n-1),
// h(0) = 0 (the loop samples y(k) before u(k) acts).
inline std::vector<double> impulse_response(const AxisLoop& loop, Architecture arch,
                                            std::size_t n) {
  std::vector<double> d(n, 0.0), zero(n, 0.0), h(n), u(n);
  d[0] = 1.0;
  if (arch == Architecture::parallel)
    simulate_exact(loop, zero.data(), d.data(), n, h.data(), u.data());
  else
    simulate_exact(loop, d.data(), nullptr, n, h.data(), u.data());
  return h;
}

// Dense P_N from the simulated impulse response (the lower-triangular Toeplitz matrix of eq. (21),
// h(0) = 0 on the diagonal).
inline Eigen::MatrixXd dense_p(const AxisLoop& loop, Architecture arch, std::size_t n) {
  const std::vector<double> h = impulse_response(loop, arch, n);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t j = 0; j <= k; ++j) P(k, j) = h[k - j];
  return P;
}

}  // namespace pdilc::test
