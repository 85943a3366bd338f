#pragma once
// One trial of the two-axis stage on a trajectory: both feedback loops, the learned signals
// they receive, and the resulting errors. A trial is what a learning controller repeats.
#include <memory>
#include <vector>

#include "pdilc/geometry/contour_error.hpp"
#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/sim/architecture.hpp"
#include "pdilc/sim/axis_simulator.hpp"
#include "pdilc/sim/position_grid.hpp"

namespace pdilc {

struct AxisTrace {
  std::vector<double> r;  // reference [µm]
  std::vector<double> y;  // true output [µm]
  std::vector<double> e;  // tracking error r - y [µm]
  std::vector<double> u;  // controller output (PID + feedforward) [input units]
  std::vector<double> l;  // learned signal applied in this trial (empty: none)
  // With a measurement model (AxisModel::measurement), what the controller saw; else empty.
  std::vector<double> ym;       // measured output [µm]
  std::vector<double> em;       // measured error r - ym [µm]
  std::vector<double> noise;    // the trial's noise samples [µm]
  std::vector<double> scratch;  // reference the PID sees in the serial architecture
  double error_rms = 0.0;       // RMS of e [µm]
  double rms_e() const;
  // What a controller knows: the measured output and error (the true ones without a model).
  const std::vector<double>& seen_y() const { return ym.empty() ? y : ym; }
  const std::vector<double>& seen_e() const { return em.empty() ? e : em; }
};

struct TrialTrace {
  AxisTrace x, y;
  std::vector<double> contour;                         // exact signed contour error [µm]
  double rms_x = 0.0, rms_y = 0.0, rms_contour = 0.0;  // [µm]
};

// How much contour error a trial computes: none, its RMS only (the inner loops), or every
// sample (reports, CSV files).
enum class ContourMode { none, rms, per_sample };

// The stage on one trajectory, ready to run trials: immutable, thread-safe.
class TrialRunner {
 public:
  TrialRunner(const Stage& stage, const Trajectory& trajectory, Integrator integrator,
              const CvodeOptions& cvode = {});
  TrialRunner(const AxisSimulator& x, const AxisSimulator& y, const Trajectory& trajectory);

  // Runs one trial with learned signals lx, ly (nullptr: none) entering as `arch` says.
  // Fills `out` (reusing its storage); computes the exact contour error when `contour`.
  // `trial` numbers the trial for the measurement noise (new noise in every trial).
  void run(const double* lx, const double* ly, Architecture arch, TrialTrace& out,
           ContourMode contour = ContourMode::per_sample, int trial = 0) const;
  // Runs one PDILC trial: the master (axis `master`) receives `master_l` (its table already
  // looked up at its reference positions); the slave's learned signal at each sample k is
  // slave.at(k, measured master at k) (causal; slave.table == nullptr: none). With both axes on
  // the exact path the two loops run in one pass; the result is the same as running the master,
  // looking up, then running the slave.
  void run_position(int master, const double* master_l, const PositionTable& slave,
                    Architecture arch, TrialTrace& out,
                    ContourMode contour = ContourMode::per_sample, int trial = 0) const;
  // Runs one axis alone (the master, which depends on nothing else).
  void run_axis(int axis, const double* l, Architecture arch, AxisTrace& out, int trial = 0) const;
  // Fills the RMS values and (when `contour`) the exact contour error of a trace whose axes
  // have been run.
  void finish(TrialTrace& trace, ContourMode contour = ContourMode::per_sample) const;

  // The same stage and trajectory under other feedback gains (the contour reference is kept).
  TrialRunner with_feedback(const PidGains& x, const PidGains& y) const;

  const Trajectory& trajectory() const { return *trajectory_; }
  const ContourReference& contour() const { return *contour_; }
  const AxisSimulator& axis(int i) const { return i == 0 ? x_ : y_; }
  std::size_t size() const { return trajectory_->size(); }

 private:
  AxisSimulator x_, y_;
  // Shared, immutable: copies of a runner (with_feedback) cost nothing per sample.
  std::shared_ptr<const Trajectory> trajectory_;
  std::shared_ptr<const ContourReference> contour_;
};

ContourReference make_contour_reference(const Trajectory& trajectory);
double rms(const std::vector<double>& v);
double rms(const double* v, std::size_t n);

}  // namespace pdilc
