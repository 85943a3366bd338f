#pragma once
// One learning update from a trial measured on the machine (`pdilc learn`): the tuned config's
// learning step (LearningStep::update, the very update the simulator applies between trials:
// TDILC, PDILC with its grid, rests and index, CCILC) fed with the measured errors instead of
// simulated ones, guarded by safety rules. The next config is the input config with the next
// tables and the model's prediction of the trial that applies them.
//
// Refused (LearnOutcome::accepted false, the next config not to be written) when
//  - the measured contour RMS exceeds the last accepted trial's (from the learning log) by more
//    than max_rise, or the feedback-only trial's by more than max_rise: the measured one from
//    the log where it has one (a trial with zero tables), else the model's;
//  - the model's trial with the next tables needs a peak |u| beyond the control-effort bound of
//    an axis ("auto": the stage's u_limit where it has one, else none: a learned table may need
//    several times the feedback's effort, so only the machine's owner can name the bound).
// Bad input (a record of another length or sample time, a commanded path off the config's, a
// measured path farther from the model's prediction than path_tolerance) throws pdilc::Error.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "pdilc/export/learning_log.hpp"
#include "pdilc/export/measured_trial.hpp"
#include "pdilc/tuning/tuned_config.hpp"

namespace pdilc {

struct LearnOptions {
  double max_rise = 0.10;  // fraction of the previous (or feedback-only) contour RMS
  // Cap on each entry's change per trial [table units]; 0: none.
  double max_step = 0.0;
  std::string max_effort = "auto";  // "auto" (u_limit), "none" or a bound [input units]
  // Largest |measured - the model's prediction| allowed on each axis, as a fraction of the
  // larger axis travel: farther means the record is not this trajectory's trial (shifted by a
  // work offset or in time), not a plant that differs from the model.
  double path_tolerance = 0.25;
  double reference_tolerance_um = -1.0;  // < 0: default_reference_tolerance_um()
  void validate() const;                 // names the option
};

struct LearnOutcome {
  bool accepted = false;
  std::string reason;  // why the update was refused (one line), empty when accepted
  TunedConfig next;    // the next config (valid when accepted)
  LearningLogRow row;  // what the learning log records of this trial
  double effort_peak[2] = {0, 0}, effort_bound[2] = {0, 0};  // [input units] (bound 0: none)
  double feedback_only_contour = 0.0;                        // what the rise was checked against
  bool feedback_only_measured = false;                       // from the log (else the model's)
  std::string summary() const;                               // one line
  nlohmann::json to_json() const;
};

// The update from the trial `m` that applied c's tables; `log` the trials before it.
LearnOutcome learn_from_trial(const TunedConfig& c, const MeasuredTrial& m,
                              const std::vector<LearningLogRow>& log, const LearnOptions& o = {});

// The config with zero tables (feedback only) and the model's numbers for them.
TunedConfig reset_tables(const TunedConfig& c);

}  // namespace pdilc
