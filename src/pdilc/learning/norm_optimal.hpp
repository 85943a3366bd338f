#pragma once
// Norm-optimal ILC (Amann, Owens, Rogers 1996) on one axis' loop model
//   xi(k+1) = A xi(k) + B delta(k),  z(k) = C xi(k),  xi(0) = 0,  k = 0 .. N-1
// (z = P_N delta, the change of the output a change delta of the learned signal causes):
//   delta = argmin_delta  sum_k (r(k) - z(k))^2 + w sum_k (delta(k) - s(k))^2
//         = (P^T P + w I)^{-1} (P^T r + w s)
// solved as a finite-horizon LQ tracking problem, never with N x N matrices:
//   Riccati (backward, once per model):  K(N) = 0,
//       beta(k) = w + B^T K(k+1) B,   F(k) = B^T K(k+1) A / beta(k),
//       K(k)    = C^T C + A^T K(k+1) A - beta(k) F(k)^T F(k)
//   anticausal pass (backward, per trial): g(N) = 0,
//       f(k) = (w s(k) + B^T g(k+1)) / beta(k),
//       g(k) = C^T r(k) + A^T g(k+1) - F(k)^T (w s(k) + B^T g(k+1))
//   causal pass (forward, per trial):  delta(k) = f(k) - F(k) xi(k),  xi(k+1) = A xi(k) + B
//   delta(k)
// (the cost-to-go from sample k is xi^T K(k) xi - 2 g(k)^T xi + const). O(N n^2) per solve,
// n = dim xi; O(N n) memory for the gains.
// The law: L e = solve(r = e, s = 0), so l_{j+1} - l_j minimises ||e_{j+1}||^2 + w ||l_{j+1} -
// l_j||^2 on the model (e_{j+1} = e_j - P delta); its transpose L^T y = P (P^T P + w I)^{-1} y = P
// solve(r = 0, s = y / w). The increment is computed between trials from the model (the
// "feedforward" form): the learned signal stays a table indexed by time, applied like TDILC's and
// exported the same way. The causal pass could instead feed back the measured state during the
// trial (Amann et al.'s implementation); with an exact model both give the same signal.
#include <vector>

#include "pdilc/learning/model_law.hpp"

namespace pdilc {

class NormOptimalLaw : public ModelLaw {
 public:
  // Throws pdilc::Error unless weight > 0 and finite.
  NormOptimalLaw(const LoopModel& model, double weight);

  // delta = (P^T P + w I)^{-1} (P^T r + w s); r or s may be null (zero).
  void solve(const double* r, const double* s, double* delta) const;

  void increment(const double* e, double* delta) const override;
  void increment_transpose(const double* y, double* out) const override;
  std::string describe() const override;
  std::complex<double> symbol(std::complex<double> H) const override {
    return std::conj(H) / (std::norm(H) + w_);
  }
  double weight() const { return w_; }

 private:
  double w_;
  int nx_;
  std::size_t n_;
  std::vector<double> A_, B_, C_;  // A row-major (nx x nx)
  std::vector<double> F_;          // F(k), row k: nx entries
  std::vector<double> beta_;       // beta(k)
};

}  // namespace pdilc
