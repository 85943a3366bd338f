#include "pdilc/analysis/lifted_operator.hpp"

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
  m_ = static_cast<std::size_t>(setup.lead);
  pdilc_ = setup.controller == ControllerKind::pdilc;
  Part p;
  if (!pdilc_) {
    require(samples > m_ + 1, "convergence analysis: samples = ", samples,
            ": expected more than lead + 1 = ", m_ + 1);
    N_ = M_ = T_ = samples;
    if (setup.model_law[axis]) {
      law_ = setup.model_law[axis];
      require(m_ == 1, "convergence analysis: lead ", m_, ": a model-based law has lead 1");
      require(law_->model().samples() == samples, "convergence analysis: samples = ", samples,
              ": the model-based law was built for ", law_->model().samples(),
              " samples (resolve_model_laws)");
    }
    p.entries = p.available = N_;
    p.rows.k_lo.resize(N_), p.rows.k_hi.resize(N_), p.rows.w.assign(N_, 0.0);
    entry_.resize(N_);
    weight_.assign(N_, 0.0);
    for (std::size_t k = 0; k < N_; ++k) {
      p.rows.k_lo[k] = p.rows.k_hi[k] = entry_[k] = static_cast<std::uint32_t>(k);
    }
    p.coeffs = p.outer = setup.coeffs[axis];
    p.inner_begin = 0, p.inner_end = N_;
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
    T_ = setup.table_size();
    require(M_ > m_ + 1, "convergence analysis: the PDILC grid has ", M_,
            " nodes: expected more than lead + 1 = ", m_ + 1);
    pinned_ = setup.ends == PdilcEnds::pinned;
    const std::size_t before = setup.rest_before, after = setup.rest_after;
    p.position = true, p.pinned = pinned_;
    p.entries = p.available = T_;
    // The rows in table order: the rest before the move its samples, the nodes the passages of
    // the master reference, the rest after it its samples (learning_step.cpp builds the same
    // sequence from a trial).
    const Crossings& c = setup.master_ref_crossings;
    p.rows.k_lo.resize(T_), p.rows.k_hi.resize(T_), p.rows.w.assign(T_, 0.0);
    for (std::size_t i = 0; i < before; ++i)
      p.rows.k_lo[i] = p.rows.k_hi[i] = static_cast<std::uint32_t>(std::min(i, N_ - 1));
    for (std::size_t i = 0; i < M_; ++i) {
      p.rows.k_lo[before + i] = c.k_lo[i], p.rows.k_hi[before + i] = c.k_hi[i];
      p.rows.w[before + i] = c.w[i];
    }
    for (std::size_t j = 0; j < after; ++j)
      p.rows.k_lo[before + M_ + j] = p.rows.k_hi[before + M_ + j] =
          static_cast<std::uint32_t>(std::min(setup.k_arrive + j, N_ - 1));
    p.coeffs = setup.coeffs[axis];
    p.outer = setup.time_coeffs[axis];
    p.inner_begin = before, p.inner_end = before + M_;
    const PositionTable view = setup.table_view(nullptr);
    entry_.resize(N_);
    weight_.assign(N_, 0.0);
    for (std::size_t k = 0; k < N_; ++k) {
      const double x = setup.master_ref_positions[k];
      const std::size_t t = view.entry(k, x);
      entry_[k] = static_cast<std::uint32_t>(t);
      if (t >= before && t < before + M_) weight_[k] = setup.grid.weight(t - before, x);
    }
  }
  p.q = setup.q;
  parts_.push_back(p);
  for (Part& p : parts_) {
    require(p.available > m_, "convergence analysis: a part of ", p.entries,
            " entries has no error at lead ", m_);
    p.updated = std::min(p.entries, p.available - m_);
    p.v = dim_, p.eg = G_;
    dim_ += p.updated, G_ += p.available;
  }
  l_.resize(N_), y_.resize(N_);
  w_.resize(T_), eg_.resize(std::max(G_, N_));
}

void LiftedIteration::extend_and_filter(const double* v, double* w) const {
  for (const Part& p : parts_) {
    double* wp = w + p.table;
    std::copy(v + p.v, v + p.v + p.updated, wp);
    // E: the entries without an error at the lead hold the last updated value.
    std::fill(wp + p.updated, wp + p.entries, v[p.v + p.updated - 1]);
    if (!p.q.is_identity()) p.q.apply(wp, p.entries, wp);
    if (p.pinned) wp[0] = wp[p.entries - 1] = 0.0;  // the pinned end nodes
  }
}

void LiftedIteration::to_time(const double* w, double* l) const {
  for (std::size_t k = 0; k < N_; ++k) {
    const double a = weight_[k];
    l[k] = a == 0.0 ? w[entry_[k]] : (1.0 - a) * w[entry_[k]] + a * w[entry_[k] + 1];
  }
}

void LiftedIteration::to_time_transpose(const double* l, double* w) const {
  std::fill(w, w + T_, 0.0);
  for (std::size_t k = 0; k < N_; ++k) {
    const double a = weight_[k];
    w[entry_[k]] += (1.0 - a) * l[k];
    if (a != 0.0) w[entry_[k] + 1] += a * l[k];
  }
}

void LiftedIteration::to_grid(const double* e, double* eg) const {
  for (const Part& p : parts_) sample_at_crossings(p.rows, e, eg + p.eg);
}

void LiftedIteration::to_grid_transpose(const double* eg, double* e) const {
  std::fill(e, e + N_, 0.0);
  for (const Part& p : parts_) {
    for (std::size_t i = 0; i < p.available; ++i) {
      const double w = p.rows.w[i];
      e[p.rows.k_lo[i]] += (1.0 - w) * eg[p.eg + i];
      if (w != 0.0) e[p.rows.k_hi[i]] += w * eg[p.eg + i];
    }
  }
}

void LiftedIteration::closed_loop(const double* l, double* y) { model_.apply(l, y); }

void LiftedIteration::closed_loop_transpose(const double* y, double* l) {
  model_.apply_transpose(y, l);
}

void LiftedIteration::filter_transpose(double* w, double* v) const {
  for (const Part& p : parts_) {
    double* wp = w + p.table;
    if (p.pinned) wp[0] = wp[p.entries - 1] = 0.0;  // P0^T = P0
    if (!p.q.is_identity()) p.q.apply_transpose(wp, p.entries, wp);
    std::copy(wp, wp + (p.updated - 1), v + p.v);
    double tail = 0.0;  // E^T folds the held entries into the last updated one
    for (std::size_t i = p.updated - 1; i < p.entries; ++i) tail += wp[i];
    v[p.v + p.updated - 1] = tail;
  }
}

void LiftedIteration::apply(const double* v, double* out) {
  extend_and_filter(v, w_.data());
  to_time(w_.data(), l_.data());
  closed_loop(l_.data(), y_.data());
  if (law_) {  // (G v)(i) = w(i) - (L P w)(i)
    law_->increment(y_.data(), eg_.data());
    for (std::size_t i = 0; i < dim_; ++i) out[i] = w_[i] - eg_[i];
    return;
  }
  to_grid(y_.data(), eg_.data());  // e_g = -Psi y
  const std::size_t m = m_;
  for (const Part& p : parts_) {
    const double* yg = eg_.data() + p.eg;
    for (std::size_t i = 0; i < p.updated; ++i) {
      const LearningCoefficients& c = p.coeff(i);
      out[p.v + i] = w_[p.table + i] - c.a * yg[i + m] - c.b * yg[i + m - 1];
    }
  }
}

void LiftedIteration::apply_transpose(const double* u, double* out) {
  // G = (R - A Psi P_N Phi) P0 Q E (P0: the pinned nodes), so
  // G^T = E^T Q^T P0 (R^T u - Phi^T P_N^T Psi^T A^T u); with a model-based law
  // G = R (I - L P_N) Q E and G^T = E^T Q^T (R^T u - P_N^T L^T R^T u).
  const std::size_t m = m_;
  if (law_) {
    const std::size_t d = dim_;
    std::copy(u, u + d, eg_.begin());
    std::fill(eg_.begin() + d, eg_.end(), 0.0);
    law_->increment_transpose(eg_.data(), y_.data());
    closed_loop_transpose(y_.data(), l_.data());
    for (std::size_t i = 0; i < T_; ++i) w_[i] = eg_[i] - l_[i];
    return filter_transpose(w_.data(), out);
  }
  std::fill(eg_.begin(), eg_.end(), 0.0);
  for (const Part& p : parts_) {
    double* g = eg_.data() + p.eg;
    for (std::size_t i = 0; i < p.updated; ++i) {
      const LearningCoefficients& c = p.coeff(i);
      g[i + m] += c.a * u[p.v + i];
      g[i + m - 1] += c.b * u[p.v + i];
    }
  }
  to_grid_transpose(eg_.data(), y_.data());
  closed_loop_transpose(y_.data(), l_.data());
  to_time_transpose(l_.data(), w_.data());
  for (const Part& p : parts_) {
    double* wp = w_.data() + p.table;
    for (std::size_t i = 0; i < p.entries; ++i) wp[i] = (i < p.updated ? u[p.v + i] : 0.0) - wp[i];
  }
  filter_transpose(w_.data(), out);
}

void LiftedIteration::constant_term(const double* e0, double* c) {
  if (law_) {  // c = R L e0
    law_->increment(e0, eg_.data());
    return void(std::copy(eg_.begin(), eg_.begin() + dim(), c));
  }
  to_grid(e0, eg_.data());
  for (const Part& p : parts_) {
    const double* g = eg_.data() + p.eg;
    for (std::size_t i = 0; i < p.updated; ++i) {
      const LearningCoefficients& k = p.coeff(i);
      c[p.v + i] = k.a * g[i + m_] + k.b * g[i + m_ - 1];
    }
  }
}

std::vector<double> LiftedIteration::subdiagonal(std::size_t shift) {
  // Impulse response h(0..N-1) of P_N (one simulation).
  std::vector<double> h(N_, 0.0);
  std::fill(l_.begin(), l_.end(), 0.0);
  l_[0] = 1.0;
  closed_loop(l_.data(), h.data());
  const auto hh = [&](std::size_t k, std::size_t kp) { return k > kp ? h[k - kp] : 0.0; };
  // The v entry of each table entry (or none: a held entry).
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::vector<std::size_t> v_of(T_, kNone);
  std::vector<const Part*> part_of(T_, nullptr);
  for (const Part& p : parts_)
    for (std::size_t i = 0; i < p.entries; ++i) {
      part_of[p.table + i] = &p;
      if (i < p.updated) v_of[p.table + i] = p.v + i;
    }
  // d(i) = sum over the samples k' of entry i of the error row applied to h(. - k'): each sample
  // belongs to one entry, so this is O(N) in total.
  std::vector<double> d(dim_, 0.0);
  // Sample k' reads entry t (weight 1 - a) and, on the sample grid between nodes, t + 1
  // (weight a).
  const auto add = [&](std::size_t t, std::size_t kp, double weight) {
    const std::size_t vi = v_of[t];
    if (vi == kNone || weight == 0.0) return;
    const Part& p = *part_of[t];
    const std::size_t r = (t - p.table) + m_ - shift;  // row within the part's error grid
    const double w = p.rows.w[r];
    d[vi] += weight * ((1.0 - w) * hh(p.rows.k_lo[r], kp) + w * hh(p.rows.k_hi[r], kp));
  };
  for (std::size_t kp = 0; kp < N_; ++kp) {
    add(entry_[kp], kp, 1.0 - weight_[kp]);
    if (weight_[kp] != 0.0) add(entry_[kp] + 1, kp, weight_[kp]);
  }
  return d;
}

std::vector<double> LiftedIteration::lead_diagonal() { return subdiagonal(0); }

std::vector<double> LiftedIteration::triangular_diagonal() {
  const std::vector<double> d0 = subdiagonal(0), d1 = subdiagonal(1);
  std::vector<double> g(dim_, 0.0);
  for (const Part& p : parts_) {
    const double q = p.q.scalar();
    for (std::size_t i = 0; i < p.updated; ++i) {
      const LearningCoefficients& c = p.coeff(i);
      g[p.v + i] = q * (1.0 - c.a * d0[p.v + i] - c.b * d1[p.v + i]);
    }
    if (p.pinned) g[p.v] = 0.0;  // the pinned first node: column 0 of G is zero
  }
  return g;
}

}  // namespace pdilc
