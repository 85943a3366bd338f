#include "pdilc/trial.hpp"

#include <cmath>

namespace pdilc {

double rms(const double* v, std::size_t n) {
  if (n == 0) return 0.0;
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += v[i] * v[i];
  return std::sqrt(s / static_cast<double>(n));
}

double rms(const std::vector<double>& v) { return rms(v.data(), v.size()); }

double AxisTrace::rms_e() const { return pdilc::rms(e); }

ContourReference make_contour_reference(const Trajectory& t) {
  if (t.shape) return ContourReference(t.shape, t.x, t.y);
  return ContourReference(t.x, t.y);
}

TrialRunner::TrialRunner(const Stage& stage, const Trajectory& trajectory, Integrator integrator,
                         const CvodeOptions& cvode)
    : TrialRunner(AxisSimulator(stage.x, stage.ts_s, integrator, "x", cvode),
                  AxisSimulator(stage.y, stage.ts_s, integrator, "y", cvode), trajectory) {}

TrialRunner::TrialRunner(const AxisSimulator& x, const AxisSimulator& y,
                         const Trajectory& trajectory)
    : x_(x),
      y_(y),
      trajectory_(std::make_shared<const Trajectory>(trajectory)),
      contour_(std::make_shared<const ContourReference>(make_contour_reference(trajectory))) {
  require(std::abs(trajectory.ts_s - x.ts_s()) <= 1e-12 * x.ts_s(), "trajectory ", trajectory.name,
          ": sampled at ", trajectory.ts_s, " s but the stage's ts_s = ", x.ts_s(), " s");
}

TrialRunner TrialRunner::with_feedback(const PidGains& x, const PidGains& y) const {
  TrialRunner r = *this;
  r.x_ = x_.with_feedback(x);
  r.y_ = y_.with_feedback(y);
  return r;
}

namespace {

// What the loop of one axis reads: the PID's reference (r, or r + l in the serial
// architecture) and the feedforward (l in the parallel architecture).
AxisRun prepare(const std::vector<double>& ref, const double* l, Architecture arch,
                AxisTrace& out) {
  const std::size_t n = ref.size();
  if (out.r.size() != n) out.r = ref;  // the reference never changes for a runner
  out.y.resize(n), out.e.resize(n), out.u.resize(n);
  if (l)
    out.l.assign(l, l + n);
  else
    out.l.clear();
  if (l && arch == Architecture::serial) {
    // The PID sees r + l; the error is still measured against r.
    out.scratch.resize(n);
    for (std::size_t k = 0; k < n; ++k) out.scratch[k] = ref[k] + l[k];
    return {out.scratch.data(), nullptr, out.y.data(), out.u.data()};
  }
  return {ref.data(), l, out.y.data(), out.u.data()};
}

// e = r - y, and the check that the run stayed finite; the RMS of e.
double errors(const std::vector<double>& ref, AxisTrace& out, const AxisSimulator& sim,
              const Trajectory& tr) {
  const std::size_t n = ref.size();
  double ss = 0.0, guard = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double e = ref[k] - out.y[k];
    out.e[k] = e;
    ss += e * e;
    guard += out.u[k] * 0.0;  // NaN or inf anywhere in u makes this NaN
  }
  if (!std::isfinite(ss) || !std::isfinite(guard)) {
    std::size_t k = 0;
    while (k < n && std::isfinite(out.y[k]) && std::isfinite(out.u[k])) ++k;
    fail(sim.name(), ": the simulation produced a non-finite value at sample ", k,
         " (t = ", tr.t[std::min(k, n - 1)], " s): the loop or the learned signal has diverged");
  }
  return n ? std::sqrt(ss / static_cast<double>(n)) : 0.0;
}

}  // namespace

void TrialRunner::run_axis(int axis, const double* l, Architecture arch, AxisTrace& out) const {
  const std::vector<double>& ref = axis == 0 ? trajectory_->x : trajectory_->y;
  const AxisRun io = prepare(ref, l, arch, out);
  const AxisSimulator& sim = this->axis(axis);
  sim.run(io.r, io.uff, ref.size(), io.y, io.u);
  out.error_rms = errors(ref, out, sim, *trajectory_);
}

void TrialRunner::run(const double* lx, const double* ly, Architecture arch, TrialTrace& out,
                      ContourMode contour) const {
  if (x_.integrator() == Integrator::exact && y_.integrator() == Integrator::exact) {
    // Both axes in one pass (their loops are independent).
    const AxisRun a = prepare(trajectory_->x, lx, arch, out.x);
    const AxisRun b = prepare(trajectory_->y, ly, arch, out.y);
    simulate_exact_pair(x_.linear_loop(), a, y_.linear_loop(), b, size());
    out.x.error_rms = errors(trajectory_->x, out.x, x_, *trajectory_);
    out.y.error_rms = errors(trajectory_->y, out.y, y_, *trajectory_);
  } else {
    run_axis(0, lx, arch, out.x);
    run_axis(1, ly, arch, out.y);
  }
  finish(out, contour);
}

void TrialRunner::finish(TrialTrace& out, ContourMode mode) const {
  out.rms_x = out.x.error_rms;
  out.rms_y = out.y.error_rms;
  out.contour.clear();
  out.rms_contour = 0.0;
  if (mode == ContourMode::rms) {
    out.rms_contour = contour_->exact_rms(out.x.y.data(), out.y.y.data());
  } else if (mode == ContourMode::per_sample) {
    out.contour.resize(size());
    contour_->exact(out.x.y.data(), out.y.y.data(), out.contour.data());
    out.rms_contour = rms(out.contour);
  }
}

}  // namespace pdilc
