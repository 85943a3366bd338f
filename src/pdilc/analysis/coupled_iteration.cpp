#include "pdilc/analysis/coupled_iteration.hpp"

#include <algorithm>

#include "pdilc/base/error.hpp"

namespace pdilc {
namespace {

std::size_t checked_samples(const LearningSetup& s, const ContourReference& ref) {
  require(s.controller == ControllerKind::ccilc, "coupled analysis: controller ",
          to_string(s.controller), ": expected ccilc");
  require(ref.size() == s.grid_points, "coupled analysis: the contour reference has ", ref.size(),
          " samples, the setup ", s.grid_points);
  return ref.size();
}

}  // namespace

CoupledIteration::CoupledIteration(const AxisLoop& x, const AxisLoop& y, const LearningSetup& s,
                                   const ContourReference& ref)
    : it_{LiftedIteration(x, s, 0, checked_samples(s, ref)), LiftedIteration(y, s, 1, ref.size())},
      ac_(s.contour_coeffs),
      linearised_(s.coupling == ContourEstimator::koren_circular),
      N_(ref.size()),
      d_(it_[0].dim()),
      m_(static_cast<std::size_t>(s.lead)) {
  for (auto& g : g_) g.resize(N_);
  ref.coupling_gains(s.coupling, nullptr, nullptr, g_[0].data(), g_[1].data());
  for (int a = 0; a < 2; ++a) w_[a].resize(N_), y_[a].resize(N_), c_[a].resize(N_);
  eps_.resize(N_);
}

void CoupledIteration::stencil(const double* const e[2], const double* const w[2], double* out) {
  // (C1)-(C2): eps and each axis' share, then (C3) per axis.
  for (std::size_t k = 0; k < N_; ++k) eps_[k] = g_[0][k] * e[0][k] + g_[1][k] * e[1][k];
  for (int a = 0; a < 2; ++a) {
    const LearningCoefficients& c = it_[a].coefficients();
    double* o = out + a * d_;
    const double* ea = e[a];
    std::vector<double>& ca = c_[a];
    for (std::size_t k = 0; k < N_; ++k) ca[k] = g_[a][k] * eps_[k];
    for (std::size_t i = 0; i < d_; ++i)
      o[i] = w[a][i] + c.a * ea[i + m_] + c.b * ea[i + m_ - 1] + ac_.a * ca[i + m_] +
             ac_.b * ca[i + m_ - 1];
  }
}

void CoupledIteration::apply(const double* v, double* out) {
  for (int a = 0; a < 2; ++a) {
    it_[a].extend_and_filter(v + a * d_, w_[a].data());
    it_[a].closed_loop(w_[a].data(), y_[a].data());
    for (double& yk : y_[a]) yk = -yk;  // e_a = -P_a w_a
  }
  const double* e[2] = {y_[0].data(), y_[1].data()};
  const double* w[2] = {w_[0].data(), w_[1].data()};
  stencil(e, w, out);
}

void CoupledIteration::apply_transpose(const double* u, double* out) {
  // The adjoint of apply, step by step backwards: the stencils' transposes give e-bar (in y_)
  // and c-bar (in c_); c = G_a eps and eps = sum_b G_b e_b fold c-bar into e-bar; then
  // w-bar = R^T u - P^T e-bar (e = -P w) and v-bar = E^T Q^T w-bar.
  for (int a = 0; a < 2; ++a) {
    const LearningCoefficients& c = it_[a].coefficients();
    const double* ua = u + a * d_;
    std::fill(y_[a].begin(), y_[a].end(), 0.0);
    std::fill(c_[a].begin(), c_[a].end(), 0.0);
    for (std::size_t i = 0; i < d_; ++i) {
      y_[a][i + m_] += c.a * ua[i];
      y_[a][i + m_ - 1] += c.b * ua[i];
      c_[a][i + m_] += ac_.a * ua[i];
      c_[a][i + m_ - 1] += ac_.b * ua[i];
    }
  }
  for (std::size_t k = 0; k < N_; ++k) eps_[k] = g_[0][k] * c_[0][k] + g_[1][k] * c_[1][k];
  for (int a = 0; a < 2; ++a) {
    for (std::size_t k = 0; k < N_; ++k) y_[a][k] += g_[a][k] * eps_[k];
    it_[a].closed_loop_transpose(y_[a].data(), c_[a].data());  // P^T e-bar, into c_
    const double* ua = u + a * d_;
    for (std::size_t i = 0; i < N_; ++i) w_[a][i] = (i < d_ ? ua[i] : 0.0) - c_[a][i];
    it_[a].filter_transpose(w_[a].data(), out + a * d_);
  }
}

void CoupledIteration::constant_term(const double* e0x, const double* e0y, double* c) {
  // The part of (C3) that does not depend on v: the stencils on e0, without R w.
  for (int a = 0; a < 2; ++a) std::fill(w_[a].begin(), w_[a].end(), 0.0);
  const double* e[2] = {e0x, e0y};
  const double* w[2] = {w_[0].data(), w_[1].data()};
  stencil(e, w, c);
}

LinearMap CoupledIteration::as_map() {
  LinearMap G;
  G.dim = dim();
  G.apply = [this](const double* v, double* out) { apply(v, out); };
  G.apply_transpose = [this](const double* v, double* out) { apply_transpose(v, out); };
  return G;
}

}  // namespace pdilc
