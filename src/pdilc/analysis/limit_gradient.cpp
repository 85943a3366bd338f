#include "pdilc/analysis/limit_gradient.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "pdilc/analysis/fixed_point_solve.hpp"
#include "pdilc/analysis/lifted_operator.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/learning/loop_model.hpp"

namespace pdilc {
namespace {

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  return std::inner_product(a.begin(), a.end(), b.begin(), 0.0);
}

// g = dJ/dy per axis for J = contour RMS + weight (rms_x + rms_y) of trial `t`.
void output_gradient(const TrialRunner& runner, const TrialTrace& t, const LimitGradientOptions& o,
                     std::vector<double> g[2]) {
  const std::size_t n = runner.size();
  const double h = o.contour_step_um;
  std::vector<double> p(n), cp(n), cm(n);
  for (int a = 0; a < 2; ++a) {
    const AxisTrace& at = a == 0 ? t.x : t.y;
    const AxisTrace& other = a == 0 ? t.y : t.x;
    g[a].assign(n, 0.0);
    // Each sample's signed distance depends on its own point only: one pass per direction.
    for (std::size_t k = 0; k < n; ++k) p[k] = at.y[k] + h;
    a == 0 ? runner.contour().exact(p.data(), other.y.data(), cp.data())
           : runner.contour().exact(other.y.data(), p.data(), cp.data());
    for (std::size_t k = 0; k < n; ++k) p[k] = at.y[k] - h;
    a == 0 ? runner.contour().exact(p.data(), other.y.data(), cm.data())
           : runner.contour().exact(other.y.data(), p.data(), cm.data());
    if (t.rms_contour > 0.0)
      for (std::size_t k = 0; k < n; ++k)
        g[a][k] =
            t.contour[k] / (static_cast<double>(n) * t.rms_contour) * (cp[k] - cm[k]) / (2.0 * h);
    const double r = at.error_rms;
    if (o.weight_axes > 0.0 && r > 0.0)  // rms of e = r - y
      for (std::size_t k = 0; k < n; ++k)
        g[a][k] -= o.weight_axes * at.e[k] / (static_cast<double>(n) * r);
  }
}

// E v with the pinned ends, then filtered by q: the table the pre-filter vector v gives.
void table_of(const LiftedIteration& it, const QFilter& q, const std::vector<double>& v,
              std::vector<double>& w) {
  const LiftedIteration::Part& p = it.parts().front();
  w.assign(it.table_size(), v[p.updated - 1]);
  std::copy(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(p.updated), w.begin());
  q.apply(w.data(), w.size(), w.data());
  if (p.pinned) w.front() = w.back() = 0.0;
}

// d(Q E v)/dfc by a Richardson-extrapolated central difference of the designed filter.
std::vector<double> cutoff_derivative(const LiftedIteration& it, const QFilter& q,
                                      const std::vector<double>& v, double rel) {
  const QFilterSpec s = q.spec();
  const std::size_t T = it.table_size();
  const auto central = [&](double d) {
    QFilterSpec lo = s, hi = s;
    lo.cutoff_hz -= d, hi.cutoff_hz += d;
    std::vector<double> wl, wh;
    table_of(it, QFilter(lo, q.sample_rate_hz(), T), v, wl);
    table_of(it, QFilter(hi, q.sample_rate_hz(), T), v, wh);
    for (std::size_t i = 0; i < T; ++i) wh[i] = (wh[i] - wl[i]) / (2.0 * d);
    return wh;
  };
  const double d = rel * s.cutoff_hz;
  std::vector<double> D1 = central(d);
  const std::vector<double> D2 = central(0.5 * d);
  for (std::size_t i = 0; i < T; ++i) D1[i] = (4.0 * D2[i] - D1[i]) / 3.0;
  return D1;
}

}  // namespace

bool limit_gradient_applies(const LearningStep& step, std::string* why) {
  const auto no = [&](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  const LearningSetup& s = step.setup();
  if (s.controller == ControllerKind::pdilc) {
    if (s.index != PdilcIndex::commanded)
      return no("PDILC with --index measured: the slave's lookup makes the map nonlinear");
  } else if (s.controller != ControllerKind::tdilc) {
    return no("only TDILC and PDILC have the exact limit gradient");
  } else if (!dynamic_cast<const PdTypeLaw*>(&step.law()) || s.model_law[0] || s.model_law[1]) {
    return no("the limit gradient is of the PD-type law of eq. (20)");
  }
  for (int a = 0; a < 2; ++a) {
    if (step.runner().axis(a).integrator() != Integrator::exact)
      return no("the limit gradient needs the exact (ZOH) integrator");
    if (step.runner().axis(a).axis().measurement.active())
      return no("the limit is of the noise-free iteration: the stage has a measurement model");
  }
  return true;
}

LimitGradient limit_gradient(LearningStep& step, const LimitGradientOptions& o) {
  std::string why;
  require(limit_gradient_applies(step, &why), "limit gradient: ", why);
  const LearningSetup& s = step.setup();
  const TrialRunner& runner = step.runner();
  const std::size_t N = runner.size();
  LimitGradient out;
  const auto solved = [&](const FixedPointSolve& f) {
    out.applications += f.applications;
    out.residual = std::max(out.residual, f.residual);
    return f.converged;
  };
  bool ok = true;

  // The limit: v = (I - G)^{-1} c per axis, c from the feedback-only error.
  TrialTrace t0;
  step.run_trial(nullptr, t0, ContourMode::none);
  std::unique_ptr<LiftedIteration> it[2];
  LinearMap G[2];
  std::vector<double> v[2];
  out.learned = step.zero_tables();
  for (int a = 0; a < 2; ++a) {
    it[a] = std::make_unique<LiftedIteration>(runner.axis(a).linear_loop(), s, a, N);
    G[a] = as_linear_map(*it[a]);
    std::vector<double> c(it[a]->dim());
    it[a]->constant_term((a == 0 ? t0.x : t0.y).e.data(), c.data());
    ok = solved(solve_fixed_point(G[a], false, c, v[a], o.tolerance, o.max_applications)) && ok;
    it[a]->extend_and_filter(v[a].data(), out.learned[a].data());
  }
  TrialTrace t;
  step.run_trial(&out.learned, t, ContourMode::per_sample);
  out.rms_x = t.rms_x, out.rms_y = t.rms_y, out.rms_contour = t.rms_contour;
  out.objective = t.rms_contour + o.weight_axes * (t.rms_x + t.rms_y);
  for (int a = 0; a < 2; ++a)
    for (double u : (a == 0 ? t.x.u : t.y.u)) out.u_peak[a] = std::max(out.u_peak[a], std::abs(u));

  std::vector<double> g[2];
  output_gradient(runner, t, o, g);
  LimitPartials& d = out.gradient;
  const double ts = s.ts_s;
  for (int a = 0; a < 2; ++a) {
    LiftedIteration& L = *it[a];
    const LiftedIteration::Part& part = L.parts().front();
    const std::size_t T = L.table_size(), m = static_cast<std::size_t>(L.lead());
    const AxisTrace& at = a == 0 ? t.x : t.y;
    // The adjoint: (I - G)^T lambda = E^T Q^T Phi^T P^T g.
    std::vector<double> tmp(N), wt(T), mu(L.dim()), lambda;
    L.closed_loop_transpose(g[a].data(), tmp.data());
    L.to_time_transpose(tmp.data(), wt.data());
    L.filter_transpose(wt.data(), mu.data());
    ok = solved(solve_fixed_point(G[a], true, mu, lambda, o.tolerance, o.max_applications)) && ok;
    // psi = g - Psi^T A^T lambda: the sensitivity of J to the trial's output at a fixed table.
    const std::size_t rows = part.available;
    std::vector<double> egl(std::max(rows, N), 0.0), psi(N);
    for (std::size_t i = 0; i < part.updated; ++i) {
      const LearningCoefficients& c = part.coeff(i);
      egl[i + m] += c.a * lambda[i];
      egl[i + m - 1] += c.b * lambda[i];
    }
    L.to_grid_transpose(egl.data(), tmp.data());
    for (std::size_t k = 0; k < N; ++k) psi[k] = g[a][k] - tmp[k];

    // Feedback: dy/dce = P e_pid, dy/dcs = P S, dy/dcp = P e_pid(k - 1), P from feedforward.
    const LoopModel feedforward(runner.axis(a).linear_loop(), Architecture::parallel, N);
    std::vector<double> phi(N);
    feedforward.apply_transpose(psi.data(), phi.data());
    double dce = 0.0, dcs = 0.0, dcp = 0.0, sum = 0.0, prev = 0.0;
    for (std::size_t k = 0; k < N; ++k) {
      const double e =
          at.e[k] + (s.architecture == Architecture::serial && !at.l.empty() ? at.l[k] : 0.0);
      sum += e;
      dce += phi[k] * e, dcs += phi[k] * sum, dcp += phi[k] * prev;
      prev = e;
    }
    d.feedback[a] = {dce, ts * dcs, (dce - dcp) / ts};

    // Learning gains: dF(i)/da_i = e_g(i + m), dF(i)/db_i = e_g(i + m - 1).
    std::vector<double> eg(std::max(rows, N));
    L.to_grid(at.e.data(), eg.data());
    double da[2] = {0, 0}, db[2] = {0, 0};  // [0] the inner entries (h = step), [1] the rests
    for (std::size_t i = 0; i < part.updated; ++i) {
      const int k = i >= part.inner_begin && i < part.inner_end ? 0 : 1;
      da[k] += lambda[i] * eg[i + m];
      db[k] += lambda[i] * eg[i + m - 1];
    }
    const double h[2] = {s.step, ts};
    d.learning[a] = {da[0] + da[1], 0.5 * (h[0] * (da[0] + db[0]) + h[1] * (da[1] + db[1])),
                     (da[0] - db[0]) / h[0] + (da[1] - db[1]) / h[1]};

    // Q: a change dw of the table moves F by R dw - A Psi P Phi dw and the output by P Phi dw:
    // dJ = lambda . R dw + chi . dw, chi = Phi^T P^T psi.
    std::vector<double> chi(T);
    L.closed_loop_transpose(psi.data(), tmp.data());
    L.to_time_transpose(tmp.data(), chi.data());
    const auto q_term = [&](const std::vector<double>& dw) {
      double r = dot(chi, dw);
      for (std::size_t i = 0; i < part.updated; ++i) r += lambda[i] * dw[i];
      return r;
    };
    const QFilterSpec& qs = s.q.spec();
    if (qs.kind != QFilterSpec::Kind::lowpass) {
      // Q = f I (identity: f = 1, the derivative from below): dQ/df E v = E v.
      std::vector<double> dw;
      table_of(L, QFilter(), v[a], dw);
      if (part.pinned) dw.front() = dw.back() = 0.0;
      d.forgetting += q_term(dw);
    } else {
      d.cutoff_hz += q_term(cutoff_derivative(L, s.q, v[a], o.cutoff_relative_step));
    }
  }
  out.solved = ok;
  if (!ok)
    out.message = "a linear solve of the limit's sensitivity stopped at relative residual " +
                  std::to_string(out.residual);
  return out;
}

}  // namespace pdilc
