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

double AxisTrace::rms_e() const { return rms(e); }

ContourReference make_contour_reference(const Trajectory& t) {
  if (t.shape) return ContourReference(t.shape, t.x, t.y);
  return ContourReference(t.x, t.y);
}

TrialRunner::TrialRunner(const Stage& stage, const Trajectory& trajectory, Integrator integrator,
                         const CvodeOptions& cvode)
    : TrialRunner(AxisSimulator(stage.x, stage.ts_s, integrator, "x", cvode),
                  AxisSimulator(stage.y, stage.ts_s, integrator, "y", cvode), trajectory) {}

TrialRunner::TrialRunner(const AxisSimulator& x, const AxisSimulator& y, const Trajectory& trajectory)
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

void TrialRunner::run_axis(int axis, const double* l, Architecture arch, AxisTrace& out) const {
  const std::size_t n = size();
  const std::vector<double>& ref = axis == 0 ? trajectory_->x : trajectory_->y;
  out.r = ref;
  out.y.resize(n), out.e.resize(n), out.u.resize(n);
  if (l) out.l.assign(l, l + n);
  else out.l.clear();
  const AxisSimulator& sim = this->axis(axis);
  if (l && arch == Architecture::serial) {
    // The PID sees r + l; the error is still measured against r.
    out.scratch.resize(n);
    for (std::size_t k = 0; k < n; ++k) out.scratch[k] = ref[k] + l[k];
    sim.run(out.scratch.data(), nullptr, n, out.y.data(), out.u.data());
  } else {
    sim.run(ref.data(), l, n, out.y.data(), out.u.data());
  }
  for (std::size_t k = 0; k < n; ++k) {
    out.e[k] = ref[k] - out.y[k];
    if (!std::isfinite(out.y[k]) || !std::isfinite(out.u[k]))
      fail(sim.name(), ": the simulation produced a non-finite value at sample ", k, " (t = ",
           trajectory_->t[k], " s): the loop or the learned signal has diverged");
  }
}

void TrialRunner::run(const double* lx, const double* ly, Architecture arch, TrialTrace& out,
                      bool contour) const {
  run_axis(0, lx, arch, out.x);
  run_axis(1, ly, arch, out.y);
  finish(out, contour);
}

void TrialRunner::finish(TrialTrace& out, bool contour) const {
  out.rms_x = rms(out.x.e);
  out.rms_y = rms(out.y.e);
  if (contour) {
    out.contour.resize(size());
    contour_->exact(out.x.y.data(), out.y.y.data(), out.contour.data());
    out.rms_contour = rms(out.contour);
  } else {
    out.contour.clear();
    out.rms_contour = 0.0;
  }
}

}  // namespace pdilc
