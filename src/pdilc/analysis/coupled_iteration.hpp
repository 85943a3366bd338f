#pragma once
// The lifted iteration of cross-coupled ILC (pdilc/learning/cross_coupled.hpp, eqs. (C1)-(C4)):
// the two axes learn jointly, so the iteration acts on v = [v_x; v_y] (2 (N - m) values):
//   w_a = Q E v_a,  y_a = P_a w_a,  e_a = -y_a (the part that depends on v),
//   eps = G_x e_x + G_y e_y,  c_a = G_a eps          (G_a = diag(g_a(k)): the coupling gains)
//   (G v)_a(i) = w_a(i) + a_a e_a(i+m) + b_a e_a(i+m-1) + a_c c_a(i+m) + b_c c_a(i+m-1)
// with the coupling gains at e = 0 (the reference alone): exact for the linear and vector gains
// (eqs. (11), (14)), which depend on the reference only, and the linearisation at e = 0 of the
// circular gains (eq. (12)), whose e kappa / 2 terms make eps quadratic in the errors.
// Each axis' part is a LiftedIteration (its building blocks); applied matrix-free in O(N).
#include <vector>

#include "pdilc/analysis/krylov.hpp"
#include "pdilc/analysis/lifted_operator.hpp"
#include "pdilc/geometry/contour_error.hpp"

namespace pdilc {

class CoupledIteration {
 public:
  // setup: a CCILC setup; reference: the trajectory's contour (its size is N). Throws
  // pdilc::Error for another controller or a size mismatch.
  CoupledIteration(const AxisLoop& x, const AxisLoop& y, const LearningSetup& setup,
                   const ContourReference& reference);

  std::size_t dim() const { return 2 * d_; }
  std::size_t samples() const { return N_; }
  int lead() const { return static_cast<int>(m_); }
  void apply(const double* v, double* out);                             // out = G v
  void apply_transpose(const double* u, double* out);                   // out = G^T u
  void constant_term(const double* e0x, const double* e0y, double* c);  // from e0 (N each)
  LinearMap as_map();
  // The coupling gains g_a(k) at e = 0, and whether they are a linearisation (circular).
  const std::vector<double>& gain(int axis) const { return g_[axis]; }
  bool linearised() const { return linearised_; }
  const LiftedIteration& axis(int a) const { return it_[a]; }
  const LearningCoefficients& contour_coefficients() const { return ac_; }

 private:
  // out_a = R w_a + A_a e_a + A_c c_a from e_a (N each), for both axes.
  void stencil(const double* const e[2], const double* const w[2], double* out);

  LiftedIteration it_[2];
  std::vector<double> g_[2];
  LearningCoefficients ac_;
  bool linearised_ = false;
  std::size_t N_ = 0, d_ = 0, m_ = 1;
  std::vector<double> w_[2], y_[2], c_[2], eps_;
};

}  // namespace pdilc
