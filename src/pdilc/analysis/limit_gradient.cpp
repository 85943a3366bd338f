#include "pdilc/analysis/limit_gradient.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "pdilc/analysis/fixed_point_solve.hpp"
#include "pdilc/analysis/lifted_operator.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"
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

namespace {

// A functional J of the limit's trial, per axis: dJ/dy, dJ/dl (the learned signal in time, as
// the trial applied it) and its explicit partials in the PID coefficients (ce, cs, cp). An empty
// gy means the axis does not enter J.
struct TrialFunctional {
  std::vector<double> gy[2], gl[2];
  double dc[2][3] = {{0, 0, 0}, {0, 0, 0}};
  // Given multipliers (skip the adjoint solve): the left singular vector of a 2-norm.
  std::vector<double> lambda[2];
};

// The limit of one step, solved, with what its sensitivities need.
struct SolvedLimit {
  std::unique_ptr<LiftedIteration> it[2];
  LinearMap G[2];
  std::vector<double> v[2];  // the pre-filter fixed points
  TrialTrace trial;          // the trial applying the limit
};

// The PID's error in the trial (serial: the PID sees r + l).
std::vector<double> pid_error(const AxisTrace& at, Architecture arch) {
  std::vector<double> e = at.e;
  if (arch == Architecture::serial && !at.l.empty())
    for (std::size_t k = 0; k < e.size(); ++k) e[k] += at.l[k];
  return e;
}

// dJ/dtheta for the functional f (one adjoint solve per axis that enters it); accumulates the
// solves' statistics into out, false when a solve stopped short.
bool differentiate(const LearningStep& step, SolvedLimit& L, const TrialFunctional& f,
                   const LimitGradientOptions& o, LimitGradient& out, LimitPartials& d) {
  const LearningSetup& s = step.setup();
  const std::size_t N = step.runner().size();
  const double ts = s.ts_s;
  bool ok = true;
  d = LimitPartials{};
  for (int a = 0; a < 2; ++a) {
    if (f.gy[a].empty()) continue;
    LiftedIteration& it = *L.it[a];
    const LiftedIteration::Part& part = it.parts().front();
    const std::size_t T = it.table_size(), m = static_cast<std::size_t>(it.lead());
    const AxisTrace& at = a == 0 ? L.trial.x : L.trial.y;
    const std::vector<double>& gy = f.gy[a];
    const std::vector<double>& gl = f.gl[a];
    // The adjoint: (I - G)^T lambda = E^T Q^T Phi^T (P^T gy + gl).
    std::vector<double> tmp(N), wt(T), mu(it.dim()), lambda = f.lambda[a];
    if (lambda.empty()) {
      it.closed_loop_transpose(gy.data(), tmp.data());
      if (!gl.empty())
        for (std::size_t k = 0; k < N; ++k) tmp[k] += gl[k];
      it.to_time_transpose(tmp.data(), wt.data());
      it.filter_transpose(wt.data(), mu.data());
      const FixedPointSolve sol =
          solve_fixed_point(L.G[a], true, mu, lambda, o.tolerance, o.max_applications);
      out.applications += sol.applications;
      out.residual = std::max(out.residual, sol.residual);
      ok = sol.converged && ok;
    }
    // psi = gy - Psi^T A^T lambda: the sensitivity of J to the trial's output at a fixed table.
    const std::size_t rows = part.available;
    std::vector<double> egl(std::max(rows, N), 0.0), psi(N);
    for (std::size_t i = 0; i < part.updated; ++i) {
      const LearningCoefficients& c = part.coeff(i);
      egl[i + m] += c.a * lambda[i];
      egl[i + m - 1] += c.b * lambda[i];
    }
    it.to_grid_transpose(egl.data(), tmp.data());
    for (std::size_t k = 0; k < N; ++k) psi[k] = gy[k] - tmp[k];

    // Feedback: dy/dce = P e_pid, dy/dcs = P S, dy/dcp = P e_pid(k - 1), P from feedforward.
    const LoopModel feedforward(step.runner().axis(a).linear_loop(), Architecture::parallel, N);
    std::vector<double> phi(N);
    feedforward.apply_transpose(psi.data(), phi.data());
    const std::vector<double> e = pid_error(at, s.architecture);
    double dce = f.dc[a][0], dcs = f.dc[a][1], dcp = f.dc[a][2], sum = 0.0, prev = 0.0;
    for (std::size_t k = 0; k < N; ++k) {
      sum += e[k];
      dce += phi[k] * e[k], dcs += phi[k] * sum, dcp += phi[k] * prev;
      prev = e[k];
    }
    d.feedback[a] = {dce, ts * dcs, (dce - dcp) / ts};

    // Learning gains: dF(i)/da_i = e_g(i + m), dF(i)/db_i = e_g(i + m - 1).
    std::vector<double> eg(std::max(rows, N));
    it.to_grid(at.e.data(), eg.data());
    double da[2] = {0, 0}, db[2] = {0, 0};  // [0] the inner entries (h = step), [1] the rests
    for (std::size_t i = 0; i < part.updated; ++i) {
      const int k = i >= part.inner_begin && i < part.inner_end ? 0 : 1;
      da[k] += lambda[i] * eg[i + m];
      db[k] += lambda[i] * eg[i + m - 1];
    }
    const double h[2] = {s.step, ts};
    d.learning[a] = {da[0] + da[1], 0.5 * (h[0] * (da[0] + db[0]) + h[1] * (da[1] + db[1])),
                     (da[0] - db[0]) / h[0] + (da[1] - db[1]) / h[1]};

    // Q: a change dw of the table moves F by R dw - A Psi P Phi dw, the output by P Phi dw and
    // the learned signal by Phi dw: dJ = lambda . R dw + chi . dw, chi = Phi^T (P^T psi + gl).
    std::vector<double> chi(T);
    it.closed_loop_transpose(psi.data(), tmp.data());
    if (!gl.empty())
      for (std::size_t k = 0; k < N; ++k) tmp[k] += gl[k];
    it.to_time_transpose(tmp.data(), chi.data());
    const auto q_term = [&](const std::vector<double>& dw) {
      double r = dot(chi, dw);
      for (std::size_t i = 0; i < part.updated; ++i) r += lambda[i] * dw[i];
      return r;
    };
    if (s.q.spec().kind != QFilterSpec::Kind::lowpass) {
      // Q = f I (identity: f = 1, the derivative from below): dQ/df E v = E v.
      std::vector<double> dw;
      table_of(it, QFilter(), L.v[a], dw);
      if (part.pinned) dw.front() = dw.back() = 0.0;
      d.forgetting += q_term(dw);
    } else {
      // Q = f Q1 (Q1 the low-pass of unit DC gain): dQ/df E v = Q1 E v.
      QFilterSpec unit = s.q.spec();
      unit.forgetting = 1.0;
      std::vector<double> dw;
      table_of(it, QFilter(unit, s.q.sample_rate_hz(), it.table_size()), L.v[a], dw);
      d.forgetting += q_term(dw);
      d.cutoff_hz += q_term(cutoff_derivative(it, s.q, L.v[a], o.cutoff_relative_step));
    }
  }
  return ok;
}

// J = sign(u(k*)) u(k*) of axis a at its peak sample k*, u = ce e + cs S + cp e(k-1) (+ l in
// the parallel architecture), e the PID's error r_pid - y (r_pid = r, serial r + l).
TrialFunctional peak_input(const LearningStep& step, const SolvedLimit& L, int a,
                           std::size_t& sample) {
  const AxisTrace& at = a == 0 ? L.trial.x : L.trial.y;
  const std::size_t N = at.u.size();
  std::size_t k = 0;
  for (std::size_t j = 1; j < N; ++j)
    if (std::abs(at.u[j]) > std::abs(at.u[k])) k = j;
  sample = k;
  const double sg = at.u[k] < 0.0 ? -1.0 : 1.0;
  const PidCoefficients& c = step.runner().axis(a).linear_loop().coeffs;
  const bool serial = step.setup().architecture == Architecture::serial;
  TrialFunctional f;
  std::vector<double> de(N, 0.0);  // du(k*)/de(j)
  for (std::size_t j = 0; j <= k; ++j) de[j] = sg * c.cs;
  de[k] += sg * c.ce;
  if (k > 0) de[k - 1] += sg * c.cp;
  f.gy[a].resize(N);
  for (std::size_t j = 0; j < N; ++j) f.gy[a][j] = -de[j];
  if (serial) {
    f.gl[a] = de;
  } else {
    f.gl[a].assign(N, 0.0);
    f.gl[a][k] = sg;
  }
  const std::vector<double> e = pid_error(at, step.setup().architecture);
  double sum = 0.0;
  for (std::size_t j = 0; j <= k; ++j) sum += e[j];
  f.dc[a][0] = sg * e[k], f.dc[a][1] = sg * sum, f.dc[a][2] = k > 0 ? sg * e[k - 1] : 0.0;
  return f;
}

}  // namespace

LimitGradient limit_gradient(LearningStep& step, const LimitGradientOptions& o) {
  std::string why;
  require(limit_gradient_applies(step, &why), "limit gradient: ", why);
  const LearningSetup& s = step.setup();
  const TrialRunner& runner = step.runner();
  const std::size_t N = runner.size();
  LimitGradient out;
  bool ok = true;

  // The limit: v = (I - G)^{-1} c per axis, c from the feedback-only error.
  SolvedLimit L;
  TrialTrace t0;
  step.run_trial(nullptr, t0, ContourMode::none);
  out.learned = step.zero_tables();
  for (int a = 0; a < 2; ++a) {
    L.it[a] = std::make_unique<LiftedIteration>(runner.axis(a).linear_loop(), s, a, N);
    L.G[a] = as_linear_map(*L.it[a]);
    std::vector<double> c(L.it[a]->dim());
    L.it[a]->constant_term((a == 0 ? t0.x : t0.y).e.data(), c.data());
    const FixedPointSolve sol =
        solve_fixed_point(L.G[a], false, c, L.v[a], o.tolerance, o.max_applications);
    out.applications += sol.applications;
    out.residual = std::max(out.residual, sol.residual);
    ok = sol.converged && ok;
    L.it[a]->extend_and_filter(L.v[a].data(), out.learned[a].data());
  }
  TrialTrace& t = L.trial;
  step.run_trial(&out.learned, t, ContourMode::per_sample);
  out.rms_x = t.rms_x, out.rms_y = t.rms_y, out.rms_contour = t.rms_contour;
  out.objective = t.rms_contour + o.weight_axes * (t.rms_x + t.rms_y);
  for (int a = 0; a < 2; ++a)
    for (double u : (a == 0 ? t.x.u : t.y.u)) out.u_peak[a] = std::max(out.u_peak[a], std::abs(u));

  TrialFunctional f;
  output_gradient(runner, t, o, f.gy);
  ok = differentiate(step, L, f, o, out, out.gradient) && ok;
  if (o.u_peak)
    for (int a = 0; a < 2; ++a) {
      const TrialFunctional fu = peak_input(step, L, a, out.u_peak_sample[a]);
      ok = differentiate(step, L, fu, o, out, out.u_peak_gradient[a]) && ok;
    }
  out.trial = std::move(L.trial);
  out.solved = ok;
  if (!ok)
    out.message = "a linear solve of the limit's sensitivity stopped at relative residual " +
                  format_number("%.3g", out.residual) + " after " +
                  std::to_string(out.applications) + " applications";
  return out;
}

Norm2Gradient norm2_gradient(LearningStep& step, int axis, const std::vector<double>& right,
                             const LimitGradientOptions& o) {
  std::string why;
  require(limit_gradient_applies(step, &why), "2-norm gradient: ", why);
  require(axis == 0 || axis == 1, "2-norm gradient: axis ", axis, ": expected 0 (x) or 1 (y)");
  const std::size_t N = step.runner().size();
  SolvedLimit L;
  L.it[axis] = std::make_unique<LiftedIteration>(step.runner().axis(axis).linear_loop(),
                                                 step.setup(), axis, N);
  LiftedIteration& it = *L.it[axis];
  L.G[axis] = as_linear_map(it);
  require(right.size() == it.dim(), "2-norm gradient: the singular vector has ", right.size(),
          " entries: expected ", it.dim());
  // v normalised, G v = sigma u.
  double nv = 0.0;
  for (double x : right) nv += x * x;
  nv = std::sqrt(nv);
  require(nv > 0.0, "2-norm gradient: the singular vector is zero");
  L.v[axis] = right;
  for (double& x : L.v[axis]) x /= nv;
  TrialFunctional f;
  f.lambda[axis].resize(it.dim());
  it.apply(L.v[axis].data(), f.lambda[axis].data());
  Norm2Gradient out;
  for (double x : f.lambda[axis]) out.sigma += x * x;
  out.sigma = std::sqrt(out.sigma);
  require(out.sigma > 0.0, "2-norm gradient: G v = 0");
  for (double& x : f.lambda[axis]) x /= out.sigma;
  // The response of G's trial: zero reference, the learned signal Phi Q E v, e = -y.
  AxisTrace& at = axis == 0 ? L.trial.x : L.trial.y;
  std::vector<double> w(it.table_size());
  it.extend_and_filter(L.v[axis].data(), w.data());
  at.l.resize(N), at.y.resize(N), at.e.resize(N);
  it.to_time(w.data(), at.l.data());
  it.closed_loop(at.l.data(), at.y.data());
  for (std::size_t k = 0; k < N; ++k) at.e[k] = -at.y[k];
  f.gy[axis].assign(N, 0.0);
  LimitGradient scratch;
  differentiate(step, L, f, o, scratch, out.gradient);
  return out;
}

}  // namespace pdilc
