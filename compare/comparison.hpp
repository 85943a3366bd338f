#pragma once
// `pdilc compare` as a library call: tune each learning law (TDILC, PDILC, CCILC) to its
// converged optimum on one stage and trajectory under the same constraints and budget, then
// evaluate every tuned controller under every condition (condition.hpp), frozen at its limit
// and after relearning. A learner that cannot be tuned feasibly (or cannot run on the
// trajectory, e.g. PDILC on a master that reverses) is kept in the outcome with its reason.
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "pdilc/compare/condition_evaluation.hpp"
#include "pdilc/tuning/tune_scenario.hpp"

namespace pdilc {

struct CompareRequest {
  // Stage, trajectory and tune settings shared by all learners (its controller is replaced by
  // each learner's); seed, threads, budget (max_time_s per learner) apply to each tune.
  TuneScenario scenario;
  Stage stage;            // the scenario's stage, loaded (its axis files applied)
  Trajectory trajectory;  // the scenario's trajectory, made on that stage's Ts
  std::vector<ControllerKind> learners{ControllerKind::tdilc, ControllerKind::pdilc,
                                       ControllerKind::ccilc};
  std::vector<Condition> conditions = default_conditions();
  int relearn_iterations = 10;
  // PDILC: also evaluate its tuned gains with the other end treatment (a variant row).
  bool pdilc_end_variant = true;
  void validate() const;  // throws naming the option
};

struct LearnerResult {
  ControllerKind learner = ControllerKind::tdilc;
  // Set for PDILC's end-treatment variant: the tuned PDILC's gains with the other treatment of
  // the rests (the tuner's default learns them in time, a hybrid table; the variant pins them).
  std::optional<PdilcEnds> ends_variant;
  // Set for a time-indexed learner's played variant (TDILC, CCILC): the same tuned table,
  // played by sample index under the feed overrides (the learner's own row resamples it with
  // the override); without an override the two are the same table, and its results are copied.
  std::optional<TimeTablePlay> play_variant;
  // "tdilc", ..., "pdilc-ends-pinned", "tdilc-played" for the variants
  std::string name() const;
  bool is_variant() const { return ends_variant.has_value() || play_variant.has_value(); }
  bool tuned = false;
  std::string reason;  // why not tuned (excluded), one line
  TuneCandidate gains;
  std::string setup;               // the tuned setup, one line
  double limit_rms_contour = 0.0;  // the tuned objective: the converged contour RMS [µm]
  bool limit_reached = false;
  bool certified_monotonic = false;
  // PDILC: its position cell Δx [µm] and the samples the master takes to cross it at cruise.
  // (The sample grid: the mean node spacing, one sample.)
  double cell_um = 0.0, cell_samples = 0.0;
  PdilcEnds ends = PdilcEnds::time;  // PDILC: its rests and its slave's lookup
  PdilcIndex index = PdilcIndex::commanded;
  double tune_seconds = 0.0;
  std::vector<ConditionResult> conditions;  // in the request's order
  const ConditionResult* find(const std::string& label) const;
};

struct CompareOutcome {
  std::string scenario;                 // the trajectory's name
  std::vector<std::string> conditions;  // resolved labels, in order
  double master_peak_u = 0.0;           // feedback-only peak |u| of the master [input units]
  std::vector<LearnerResult> learners;  // in the request's order
  std::string verdict;                  // compare_verdict(*this)
  double seconds = 0.0;
  bool any_compared() const;  // at least one learner evaluated under a condition
  const LearnerResult* find(ControllerKind k) const;     // the learner itself, not a variant
  const LearnerResult* variant(ControllerKind k) const;  // its end-treatment variant
  const LearnerResult* played(ControllerKind k) const;   // its played variant
};

// Parses "tdilc,pdilc,ccilc" (at least one, no duplicates; fb has nothing to learn).
std::vector<ControllerKind> parse_learners(const std::string& list,
                                           const std::string& option = "--learners");

// The default master friction: kDefaultFrictionFraction x the master's peak |u| under feedback
// only (the stage's gains) on the trajectory, and that peak.
double master_peak_u(const Stage& stage, const Trajectory& trajectory);

CompareOutcome run_compare(const CompareRequest& request, const std::atomic<bool>* stop = nullptr);

}  // namespace pdilc
