#include "pdilc/compare/condition_evaluation.hpp"

#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/compare/time_scaling.hpp"

namespace pdilc {

double rest_share(const std::vector<double>& contour, const std::vector<double>& master) {
  require(contour.size() == master.size() && !master.empty(),
          "rest_share: contour and master of different lengths");
  double rest = 0.0, all = 0.0;
  for (std::size_t k = 0; k < contour.size(); ++k) {
    const double e2 = contour[k] * contour[k];
    all += e2;
    if (master[k] == master.front() || master[k] == master.back()) rest += e2;
  }
  return all > 0.0 ? rest / all : 0.0;
}

namespace {

RmsValues values_of(const TrialTrace& t) { return {t.rms_x, t.rms_y, t.rms_contour}; }

// A trial whose errors are non-finite, or beyond `factor` times the frozen trial's contour
// RMS [µm] (relearned trials only), diverged.
bool diverged(const TrialTrace& t, const RmsValues* frozen, double factor) {
  if (!std::isfinite(t.rms_x) || !std::isfinite(t.rms_y) || !std::isfinite(t.rms_contour))
    return true;
  return frozen && frozen->rms_contour > 0.0 && t.rms_contour > factor * frozen->rms_contour;
}

}  // namespace

ConditionResult evaluate_condition(const FrozenController& c, const Trajectory& nominal,
                                   const Condition& condition, int relearn, TimeTablePlay play) {
  require(relearn >= 1 && relearn <= LearningSettings::kMaxIterations, "relearning iterations ",
          relearn, ": expected 1..", LearningSettings::kMaxIterations);
  ConditionResult r;
  r.condition = condition.label();
  Stage stage = c.stage;
  Trajectory trajectory = nominal;
  Integrator integrator = Integrator::exact;
  // The identity warp unless a feed override warps the time axis.
  std::vector<double> warp(nominal.size());
  for (std::size_t k = 0; k < warp.size(); ++k) warp[k] = static_cast<double>(k);
  const int master = c.settings.controller == ControllerKind::pdilc ? c.setup.master : 0;
  switch (condition.kind) {
    case ConditionKind::nominal:
      break;
    case ConditionKind::override_speed:
    case ConditionKind::override_profile:
      trajectory = override_trajectory(nominal, condition.feed_profile(), c.settings.master, &warp);
      r.overridden = true;
      break;
    case ConditionKind::master_friction:
      require(condition.friction.has_value(),
              "evaluate_condition: master-friction without a resolved value");
      stage.axis(master).friction.coulomb = *condition.friction;
      integrator = Integrator::cvode;
      break;
    case ConditionKind::noise:
      for (int a = 0; a < 2; ++a) {
        stage.axis(a).measurement.noise_um = condition.noise_um;
        stage.axis(a).measurement.quantization_um = condition.quantization_um;
      }
      break;
  }
  LearningSettings ls = c.settings;
  ls.iterations = relearn;
  // PDILC's table is applied as learned: its grid and layout carried over to the trajectory
  // (the nodes at the master's position, the rests by the sample count), with no knowledge of
  // an override. The time-indexed tables are played by sample index or resampled with the
  // override's warp (`play`).
  LearningSetup setup = ls.controller == ControllerKind::pdilc
                            ? carry_over(c.setup, trajectory)
                            : resolve_learning(stage, trajectory, ls);
  setup.iterations = relearn;
  if (time_indexed(ls.controller)) r.play = play;
  Tables tables = transfer_tables(c.setup, setup, c.limit, warp, r.play);
  int trial = 0;  // the trial being run, from 1 (the frozen trial)
  const auto diverge = [&](const std::string& what) {
    r.evaluated = false;
    r.diverged_at = trial;
    r.message = "diverged at trial " + std::to_string(trial) + what;
  };
  try {
    LearningStep step(TrialRunner(stage, trajectory, integrator), setup);
    TrialTrace trace;
    Tables next;
    // The first relearning trial applies the frozen tables: it is the frozen trial.
    for (int j = 0; j < relearn; ++j) {
      trial = j + 1;
      step.apply(tables, next, trace, j == 0 ? ContourMode::per_sample : ContourMode::none, j);
      if (diverged(trace, j == 0 ? nullptr : &r.frozen, setup.divergence_factor)) {
        diverge(": non-finite or exploding errors");
        return r;
      }
      if (j == 0) {
        r.frozen = values_of(trace);
        r.rest_share = rest_share(trace.contour, master == 0 ? trajectory.x : trajectory.y);
      }
      tables.swap(next);
    }
    trial = relearn + 1;
    step.run_trial(&tables, trace, ContourMode::rms, relearn);
    if (diverged(trace, &r.frozen, setup.divergence_factor)) {
      diverge(": non-finite or exploding errors");
      return r;
    }
    r.relearned = values_of(trace);
    r.evaluated = true;
  } catch (const Error& e) {
    // A simulation that cannot go on after learning trials (CVODE failing on an exploding
    // input, say) is the learning diverging; in the frozen trial it is the condition itself.
    if (trial > 1)
      diverge(std::string(" (") + e.what() + ")");
    else
      r.message = e.what();
  }
  return r;
}

}  // namespace pdilc
