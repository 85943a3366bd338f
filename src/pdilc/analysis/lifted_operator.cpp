#include "pdilc/analysis/lifted_operator.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>

#include "pdilc/base/error.hpp"

namespace pdilc {

LiftedIteration::LiftedIteration(const AxisLoop& loop, const LearningSetup& setup, int axis,
                                 std::size_t samples)
    : loop_(loop),
      model_(loop, setup.architecture, std::max<std::size_t>(samples, 2)),
      arch_(setup.architecture) {
  require(setup.controller != ControllerKind::fb,
          "convergence analysis: controller fb has no learning iteration: expected tdilc or pdilc");
  require(axis == 0 || axis == 1, "convergence analysis: axis ", axis, ": expected 0 (x) or 1 (y)");
  require(setup.lead >= 1, "convergence analysis: lead ", setup.lead, ": expected >= 1");
  coeffs_ = setup.coeffs[axis];
  q_ = setup.q;
  m_ = static_cast<std::size_t>(setup.lead);
  pdilc_ = setup.controller == ControllerKind::pdilc;
  if (!pdilc_) {
    require(samples > m_ + 1, "convergence analysis: samples = ", samples,
            ": expected more than lead + 1 = ", m_ + 1);
    N_ = M_ = samples;
    if (setup.model_law[axis]) {
      law_ = setup.model_law[axis];
      require(m_ == 1, "convergence analysis: lead ", m_, ": a model-based law has lead 1");
      require(law_->model().samples() == samples, "convergence analysis: samples = ", samples,
              ": the model-based law was built for ", law_->model().samples(),
              " samples (resolve_model_laws)");
    }
  } else {
    const std::size_t n = setup.master_ref_positions.size();
    require(samples == n, "convergence analysis: samples = ", samples,
            ": the PDILC setup was resolved for a trajectory of ", n,
            " samples (its grid, lookup and crossings depend on it): expected samples = ", n);
    require(setup.grid.nodes == setup.grid_points &&
                setup.master_ref_crossings.w.size() == setup.grid.nodes,
            "convergence analysis: inconsistent PDILC setup (grid of ", setup.grid.nodes,
            " nodes, ", setup.master_ref_crossings.w.size(), " crossings)");
    N_ = n;
    M_ = setup.grid.nodes;
    require(M_ > m_ + 1, "convergence analysis: the PDILC grid has ", M_,
            " nodes: expected more than lead + 1 = ", m_ + 1);
    cell_.resize(N_);
    for (std::size_t k = 0; k < N_; ++k)
      cell_[k] = static_cast<std::uint32_t>(setup.grid.cell(setup.master_ref_positions[k]));
    crossings_ = setup.master_ref_crossings;
  }
  l_.resize(N_), y_.resize(N_);
  w_.resize(M_), eg_.resize(M_);
}

void LiftedIteration::extend_and_filter(const double* v, double* w) const {
  const std::size_t d = dim();
  std::copy(v, v + d, w);
  std::fill(w + d, w + M_, v[d - 1]);  // E: the last m samples hold the last updated value
  if (!q_.is_identity()) q_.apply(w, M_, w);
  if (pdilc_) w[0] = w[M_ - 1] = 0.0;  // position_learning_update pins the end nodes
}

void LiftedIteration::to_time(const double* w, double* l) const {
  if (!pdilc_) return void(std::copy(w, w + N_, l));
  for (std::size_t k = 0; k < N_; ++k) l[k] = w[cell_[k]];
}

void LiftedIteration::to_time_transpose(const double* l, double* w) const {
  if (!pdilc_) return void(std::copy(l, l + N_, w));
  std::fill(w, w + M_, 0.0);
  for (std::size_t k = 0; k < N_; ++k) w[cell_[k]] += l[k];
}

void LiftedIteration::to_grid(const double* e, double* eg) const {
  if (!pdilc_) return void(std::copy(e, e + N_, eg));
  sample_at_crossings(crossings_, e, eg);
}

void LiftedIteration::to_grid_transpose(const double* eg, double* e) const {
  if (!pdilc_) return void(std::copy(eg, eg + N_, e));
  std::fill(e, e + N_, 0.0);
  for (std::size_t i = 0; i < M_; ++i) {
    const double w = crossings_.w[i];
    e[crossings_.k_lo[i]] += (1.0 - w) * eg[i];
    e[crossings_.k_hi[i]] += w * eg[i];
  }
}

void LiftedIteration::closed_loop(const double* l, double* y) { model_.apply(l, y); }

void LiftedIteration::closed_loop_transpose(const double* y, double* l) {
  model_.apply_transpose(y, l);
}

void LiftedIteration::filter_transpose(double* w, double* v) const {
  const std::size_t d = dim();
  if (pdilc_) w[0] = w[M_ - 1] = 0.0;  // the pinned end nodes (P0^T = P0)
  if (!q_.is_identity()) q_.apply_transpose(w, M_, w);
  std::copy(w, w + (d - 1), v);
  double tail = 0.0;  // E^T folds the held samples into the last element
  for (std::size_t i = d - 1; i < M_; ++i) tail += w[i];
  v[d - 1] = tail;
}

void LiftedIteration::apply(const double* v, double* out) {
  const std::size_t d = dim(), m = m_;
  extend_and_filter(v, w_.data());
  const double* l = w_.data();
  if (pdilc_) {
    to_time(w_.data(), l_.data());
    l = l_.data();
  }
  closed_loop(l, y_.data());
  if (law_) {  // (G v)(i) = w(i) - (L P w)(i)
    law_->increment(y_.data(), eg_.data());
    for (std::size_t i = 0; i < d; ++i) out[i] = w_[i] - eg_[i];
    return;
  }
  const double* yg = y_.data();  // e_g = -Psi y
  if (pdilc_) {
    to_grid(y_.data(), eg_.data());
    yg = eg_.data();
  }
  const double a = coeffs_.a, b = coeffs_.b;
  for (std::size_t i = 0; i < d; ++i) out[i] = w_[i] - a * yg[i + m] - b * yg[i + m - 1];
}

void LiftedIteration::apply_transpose(const double* u, double* out) {
  // G = (R - A Psi P_N Phi) Q E, so G^T = E^T Q^T (R^T u - Phi^T P_N^T Psi^T A^T u); with a
  // model-based law G = R (I - L P_N) Q E and G^T = E^T Q^T (R^T u - P_N^T L^T R^T u).
  const std::size_t d = dim(), m = m_;
  if (law_) {
    std::copy(u, u + d, eg_.begin());
    std::fill(eg_.begin() + d, eg_.end(), 0.0);
    law_->increment_transpose(eg_.data(), y_.data());
    closed_loop_transpose(y_.data(), l_.data());
    for (std::size_t i = 0; i < M_; ++i) w_[i] = eg_[i] - l_[i];
    return filter_transpose(w_.data(), out);
  }
  const double a = coeffs_.a, b = coeffs_.b;
  std::fill(eg_.begin(), eg_.end(), 0.0);
  for (std::size_t i = 0; i < d; ++i) {
    eg_[i + m] += a * u[i];
    eg_[i + m - 1] += b * u[i];
  }
  if (pdilc_) {
    to_grid_transpose(eg_.data(), y_.data());
    closed_loop_transpose(y_.data(), l_.data());
    to_time_transpose(l_.data(), w_.data());
  } else {
    closed_loop_transpose(eg_.data(), w_.data());
  }
  for (std::size_t i = 0; i < M_; ++i) w_[i] = (i < d ? u[i] : 0.0) - w_[i];
  filter_transpose(w_.data(), out);
}

void LiftedIteration::constant_term(const double* e0, double* c) {
  if (law_) {  // c = R L e0
    law_->increment(e0, eg_.data());
    return void(std::copy(eg_.begin(), eg_.begin() + dim(), c));
  }
  const double* eg = e0;
  if (pdilc_) {
    to_grid(e0, eg_.data());
    eg = eg_.data();
  }
  const double a = coeffs_.a, b = coeffs_.b;
  for (std::size_t i = 0; i < dim(); ++i) c[i] = a * eg[i + m_] + b * eg[i + m_ - 1];
}

std::vector<double> LiftedIteration::lead_diagonal() {
  const std::size_t d = dim(), m = m_;
  // Impulse response h(0..N-1) of P_N (one simulation).
  std::vector<double> h(N_, 0.0);
  std::fill(l_.begin(), l_.end(), 0.0);
  l_[0] = 1.0;
  closed_loop(l_.data(), h.data());
  std::vector<double> diag(d, 0.0);
  if (!pdilc_) {
    std::fill(diag.begin(), diag.end(), h[m]);
    return diag;
  }
  // d(i) = sum over the samples k' of cell i of Psi row (i+m) applied to h(. - k'): each sample
  // belongs to one cell, so this is O(N) in total.
  const auto hh = [&](std::uint32_t k, std::size_t kp) { return k > kp ? h[k - kp] : 0.0; };
  for (std::size_t kp = 0; kp < N_; ++kp) {
    const std::size_t i = cell_[kp];
    if (i >= d) continue;
    const std::size_t r = i + m;
    const double w = crossings_.w[r];
    diag[i] += (1.0 - w) * hh(crossings_.k_lo[r], kp) + w * hh(crossings_.k_hi[r], kp);
  }
  return diag;
}

}  // namespace pdilc
