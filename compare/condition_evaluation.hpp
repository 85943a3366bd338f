#pragma once
// A tuned learning controller under one condition (condition.hpp): its table frozen at the
// learning limit, and after relearning a few iterations from there.
#include <string>

#include "pdilc/compare/condition.hpp"
#include "pdilc/compare/time_scaling.hpp"
#include "pdilc/learning/learning_step.hpp"

namespace pdilc {

// A controller as tuned on the nominal trajectory: its stage (the tuned feedback and learning
// gains), its learning settings, the setup they resolve to, and its tables at the limit.
struct FrozenController {
  Stage stage;
  LearningSettings settings;
  LearningSetup setup;
  Tables limit;
};

struct RmsValues {
  double rms_x = 0.0, rms_y = 0.0, rms_contour = 0.0;  // [µm]
};

struct ConditionResult {
  std::string condition;  // its label
  bool evaluated = false;
  // Under a feed override (override, override-profile): the trajectory was warped, and a
  // time-indexed table was played or resampled (`play`).
  bool overridden = false;
  TimeTablePlay play = TimeTablePlay::resampled;
  std::string message;  // why not evaluated (a simulation failed, or the learning diverged)
  // The trial at which it diverged (1: the frozen trial, 1 + j: the j-th relearned one): a
  // non-finite or exploding error (over the setup's divergence factor times the frozen
  // trial's), or a simulation that could not go on; 0: it did not diverge.
  int diverged_at = 0;
  RmsValues frozen;     // the trial applying the limit's tables (adapted to the condition)
  RmsValues relearned;  // the trial after `relearn` learning iterations from them
  // Fraction of the frozen trial's squared contour error that lies in the rests, while the
  // master's reference stands still before and after the motion (in [0, 1]).
  double rest_share = 0.0;
};

// Fraction of sum(contour^2) at the samples where `master` equals its first or its last value
// (the rests before and after the motion); 0 for a zero error.
double rest_share(const std::vector<double>& contour, const std::vector<double>& master);

// Evaluates `c` under `condition` on `nominal` (the trajectory it was tuned on): override and
// override-profile warp the time axis (time_scaling.hpp; the path measured along the master of
// c.settings, the same for every learner), a time-indexed table is then applied as `play` says
// (PDILC's is carried over as it is), master-friction adds Coulomb friction to the master
// axis (x; PDILC: its master) on the CVODE path, noise puts the measurement model on both axes
// while learning and evaluating. A master-friction condition must have its value resolved.
// Simulation failures are reported in the result; bad settings throw pdilc::Error.
ConditionResult evaluate_condition(const FrozenController& c, const Trajectory& nominal,
                                   const Condition& condition, int relearn = 10,
                                   TimeTablePlay play = TimeTablePlay::resampled);

}  // namespace pdilc
