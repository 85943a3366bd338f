#pragma once
// Adjoint (gradient) ILC on one axis' loop model: L = gamma P_N^T, the steepest-descent step on
// ||e||^2 / 2 in the learned signal. P_N^T e is time-reversed filtering of the error through the
// loop (P_N^T = J P_N J). The error contracts monotonically, e_{j+1} = (I - gamma P P^T) e_j,
// for 0 < gamma < 2 / ||P_N||_2^2 (every eigenvalue 1 - gamma sigma_i^2 then lies in (-1, 1]).
#include "pdilc/learning/model_law.hpp"

namespace pdilc {

class AdjointLaw : public ModelLaw {
 public:
  // norm: ||P_N||_2 of `model` (lifted_loop_norm). Throws pdilc::Error naming `axis` and the
  // bound unless 0 < step < 2 / norm^2.
  AdjointLaw(const LoopModel& model, double step, double norm, const std::string& axis);

  void increment(const double* e, double* delta) const override;          // gamma P^T e
  void increment_transpose(const double* y, double* out) const override;  // gamma P y
  std::string describe() const override;
  std::complex<double> symbol(std::complex<double> H) const override {
    return gamma_ * std::conj(H);
  }
  double step() const { return gamma_; }
  double loop_norm() const { return norm_; }
  double step_bound() const { return 2.0 / (norm_ * norm_); }  // 2 / ||P||^2

 private:
  double gamma_, norm_;
};

}  // namespace pdilc
