#pragma once
// The lifted closed loop of one axis from the learned signal to the output, P_N (eq. (21)):
// N samples from zero initial state, lower-triangular Toeplitz with h(0) = 0 (the loop samples
// y(k) before u(k) acts). Parallel architecture: y for r = 0, u_ff = l; serial: y for r = l.
// It is the model the model-based learning laws (norm-optimal, adjoint) use and the P_N of the
// convergence analysis: one implementation, applied matrix-free by simulating the loop.
#include <cstddef>
#include <vector>

#include "pdilc/sim/closed_loop.hpp"

namespace pdilc {

class LoopModel {
 public:
  // Throws pdilc::Error unless samples >= 2.
  LoopModel(const AxisLoop& loop, Architecture architecture, std::size_t samples);

  std::size_t samples() const { return n_; }
  const AxisLoop& loop() const { return loop_; }
  Architecture architecture() const { return arch_; }
  // xi(k+1) = A xi(k) + B l(k), y(k) = C xi(k): the same map as a state space.
  const LearnedSignalLoop& state_space() const { return ss_; }

  // y = P_N l (one simulation; thread-safe, scratch is thread-local). y must not alias l.
  void apply(const double* l, double* y) const;
  // l = P_N^T y = J P_N J y (J: time reversal): the adjoint, time-reversed filtering through the
  // loop. l must not alias y.
  void apply_transpose(const double* y, double* l) const;

 private:
  AxisLoop loop_;
  Architecture arch_;
  std::size_t n_;
  LearnedSignalLoop ss_;
};

// The same loop: plant matrices, feedback gains and delay equal (a model-based law analysed on
// the loop it was built for).
bool same_loop(const AxisLoop& a, const AxisLoop& b);

// ||P_N||_2 [µm per input unit; serial: µm per µm] by Lanczos on P^T P, with the Ritz residual
// added (an upper bound of the top eigenvalue, to relative accuracy ~1e-9), so that a step
// checked against 2/norm^2 is safe.
struct LoopNorm {
  double norm = 0.0;      // sqrt(theta + residual)
  double rayleigh = 0.0;  // sqrt(theta): a lower bound
  int applications = 0;   // of P^T P
  bool converged = false;
};
LoopNorm lifted_loop_norm(const LoopModel& model);

}  // namespace pdilc
