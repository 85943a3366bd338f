#include "pdilc/learning/trial.hpp"

#include <cmath>
#include <random>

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
AxisRun prepare(const std::vector<double>& ref, const double* l, Architecture arch, AxisTrace& out,
                const Measurement& m, int axis, int trial) {
  const std::size_t n = ref.size();
  Sensor sensor;
  if (m.active()) {
    // Non-repeating: the noise of each trial and axis comes from its own seed sequence.
    out.ym.resize(n), out.em.resize(n);
    sensor.ym = out.ym.data();
    sensor.quantum = m.quantization_um;
    if (m.noise_um > 0.0) {
      std::seed_seq seq{static_cast<std::uint32_t>(m.seed),
                        static_cast<std::uint32_t>(m.seed >> 32), static_cast<std::uint32_t>(trial),
                        static_cast<std::uint32_t>(axis)};
      std::mt19937_64 rng(seq);
      std::normal_distribution<double> normal(0.0, m.noise_um);
      out.noise.resize(n);
      for (double& v : out.noise) v = normal(rng);
      sensor.noise = out.noise.data();
    } else {
      out.noise.clear();
    }
  } else {
    out.ym.clear(), out.em.clear(), out.noise.clear();
  }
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
    return {out.scratch.data(), nullptr, out.y.data(), out.u.data(), sensor};
  }
  return {ref.data(), l, out.y.data(), out.u.data(), sensor};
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
  for (std::size_t k = 0; k < out.em.size(); ++k) out.em[k] = ref[k] - out.ym[k];
  if (!std::isfinite(ss) || !std::isfinite(guard)) {
    std::size_t k = 0;
    while (k < n && std::isfinite(out.y[k]) && std::isfinite(out.u[k])) ++k;
    fail(sim.name(), ": the simulation produced a non-finite value at sample ", k,
         " (t = ", tr.t[std::min(k, n - 1)], " s): the loop or the learned signal has diverged");
  }
  return n ? std::sqrt(ss / static_cast<double>(n)) : 0.0;
}

}  // namespace

void TrialRunner::run_axis(int axis, const double* l, Architecture arch, AxisTrace& out,
                           int trial) const {
  const std::vector<double>& ref = axis == 0 ? trajectory_->x : trajectory_->y;
  const AxisSimulator& sim = this->axis(axis);
  const AxisRun io = prepare(ref, l, arch, out, sim.axis().measurement, axis, trial);
  sim.run(io.r, io.uff, ref.size(), io.y, io.u, io.sensor);
  out.error_rms = errors(ref, out, sim, *trajectory_);
}

void TrialRunner::run(const double* lx, const double* ly, Architecture arch, TrialTrace& out,
                      ContourMode contour, int trial) const {
  if (x_.integrator() == Integrator::exact && y_.integrator() == Integrator::exact) {
    // Both axes in one pass (their loops are independent).
    const AxisRun a = prepare(trajectory_->x, lx, arch, out.x, x_.axis().measurement, 0, trial);
    const AxisRun b = prepare(trajectory_->y, ly, arch, out.y, y_.axis().measurement, 1, trial);
    simulate_exact_pair(x_.linear_loop(), a, y_.linear_loop(), b, size());
    out.x.error_rms = errors(trajectory_->x, out.x, x_, *trajectory_);
    out.y.error_rms = errors(trajectory_->y, out.y, y_, *trajectory_);
  } else {
    run_axis(0, lx, arch, out.x, trial);
    run_axis(1, ly, arch, out.y, trial);
  }
  finish(out, contour);
}

void TrialRunner::run_position(int master, const double* master_l, const PositionTable& slave_view,
                               Architecture arch, TrialTrace& out, ContourMode contour,
                               int trial) const {
  const double* slave_table = slave_view.table;
  const int slave = 1 - master;
  AxisTrace& tm = master == 0 ? out.x : out.y;
  AxisTrace& ts = master == 0 ? out.y : out.x;
  const std::vector<double>& ref_m = master == 0 ? trajectory_->x : trajectory_->y;
  const std::vector<double>& ref_s = master == 0 ? trajectory_->y : trajectory_->x;
  const AxisSimulator& sim_m = axis(master);
  const AxisSimulator& sim_s = axis(slave);
  const std::size_t n = size();
  if (sim_m.integrator() == Integrator::exact && sim_s.integrator() == Integrator::exact) {
    const AxisRun a = prepare(ref_m, master_l, arch, tm, sim_m.axis().measurement, master, trial);
    AxisRun b = prepare(ref_s, nullptr, arch, ts, sim_s.axis().measurement, slave, trial);
    PositionCoupling c;
    if (slave_table) {
      ts.l.resize(n);
      c.table = slave_view;
      c.learned = ts.l.data();
      if (arch == Architecture::serial) {
        ts.scratch.resize(n);
        c.ref = ref_s.data();
        c.r_pid = ts.scratch.data();
        b.r = ts.scratch.data();
      } else {
        b.uff = ts.l.data();
      }
    }
    simulate_exact_pair(sim_m.linear_loop(), a, sim_s.linear_loop(), b, n,
                        slave_table ? &c : nullptr);
    tm.error_rms = errors(ref_m, tm, sim_m, *trajectory_);
    ts.error_rms = errors(ref_s, ts, sim_s, *trajectory_);
  } else {
    run_axis(master, master_l, arch, tm, trial);
    std::vector<double> ls;  // the slave's lookup (the slow integrator: an allocation is noise)
    if (slave_table) {
      ls.resize(n);
      lookup_position_table(slave_view, tm.seen_y().data(), n, ls.data());
    }
    run_axis(slave, slave_table ? ls.data() : nullptr, arch, ts, trial);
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
