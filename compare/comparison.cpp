#include "pdilc/compare/comparison.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/compare/verdict.hpp"
#include "pdilc/io/delimited_text.hpp"

namespace pdilc {

void CompareRequest::validate() const {
  require(!learners.empty(), "--learners: expected at least one of tdilc, pdilc, ccilc");
  require(!conditions.empty(), "--conditions: expected at least one condition");
  require(relearn_iterations >= 1 && relearn_iterations <= LearningSettings::kMaxIterations,
          "--relearn ", relearn_iterations, ": expected 1..", LearningSettings::kMaxIterations);
  // The tune options every learner shares (budget, architectures, leads): checked before any
  // tune, so that a bad one is an error, not a reason for every learner's exclusion.
  (void)scenario.resolved_settings();
}

const ConditionResult* LearnerResult::find(const std::string& label) const {
  for (const auto& c : conditions)
    if (c.condition == label) return &c;
  return nullptr;
}

bool CompareOutcome::any_compared() const {
  for (const auto& l : learners)
    for (const auto& c : l.conditions)
      if (c.evaluated) return true;
  return false;
}

const LearnerResult* CompareOutcome::find(ControllerKind k) const {
  for (const auto& l : learners)
    if (l.learner == k && !l.is_variant()) return &l;
  return nullptr;
}

const LearnerResult* CompareOutcome::variant(ControllerKind k) const {
  for (const auto& l : learners)
    if (l.learner == k && l.ends_variant) return &l;
  return nullptr;
}

const LearnerResult* CompareOutcome::played(ControllerKind k) const {
  for (const auto& l : learners)
    if (l.learner == k && l.play_variant == TimeTablePlay::played) return &l;
  return nullptr;
}

std::string LearnerResult::name() const {
  std::string n = to_string(learner);
  if (ends_variant) n += std::string("-ends-") + to_string(*ends_variant);
  if (play_variant) n += std::string("-") + to_string(*play_variant);
  return n;
}

std::vector<ControllerKind> parse_learners(const std::string& list, const std::string& option) {
  std::vector<ControllerKind> out;
  for (const std::string& cell : split_cells(list, ',')) {
    ControllerKind k = ControllerKind::fb;
    try {
      k = parse_controller(cell);
    } catch (const Error&) {
      fail(option, ": unknown learner '", cell, "': expected tdilc, pdilc or ccilc");
    }
    require(k != ControllerKind::fb, option,
            ": fb has nothing to learn: expected tdilc, pdilc "
            "or ccilc");
    for (ControllerKind o : out) require(o != k, option, ": learner '", cell, "' is given twice");
    out.push_back(k);
  }
  require(!out.empty(), option, ": expected at least one of tdilc, pdilc, ccilc");
  return out;
}

double master_peak_u(const Stage& stage, const Trajectory& trajectory) {
  const TrialRunner runner(stage, trajectory, Integrator::exact);
  AxisTrace t;
  runner.run_axis(0, nullptr, Architecture::parallel, t);
  double peak = 0.0;
  for (double u : t.u) peak = std::max(peak, std::abs(u));
  return peak;
}

namespace {

// The tuned PDILC's gains with the other end treatment: its own limit (noise-free, on the
// nominal trajectory) and the same conditions.
LearnerResult end_variant(const LearnerResult& tuned, FrozenController fc,
                          const Trajectory& trajectory, const std::vector<Condition>& conditions,
                          int relearn) {
  LearnerResult r = tuned;
  r.conditions.clear();
  const PdilcEnds ends =
      fc.settings.ends == PdilcEnds::pinned ? PdilcEnds::time : PdilcEnds::pinned;
  r.ends_variant = ends;
  fc.settings.ends = ends;
  fc.setup = resolve_learning(fc.stage, trajectory, fc.settings);
  LearningStep step(TrialRunner(fc.stage, trajectory, Integrator::exact), fc.setup);
  LimitOptions lo;
  lo.keep_trial = false;
  const LearningLimit lim = converged_limit(step, lo);
  fc.limit = lim.learned;
  r.setup = fc.setup.describe();
  r.limit_rms_contour = lim.rms_contour;
  r.limit_reached = lim.solved;  // its learning's rho is not analysed here
  r.certified_monotonic = false;
  r.tune_seconds = 0.0;
  for (const Condition& c : conditions)
    r.conditions.push_back(evaluate_condition(fc, trajectory, c, relearn));
  return r;
}

// The tuned time-indexed table played by sample index under the feed overrides; the other
// conditions apply the same table as the learner's own row (the identity warp): copied.
LearnerResult played_variant(const LearnerResult& tuned, const FrozenController& fc,
                             const Trajectory& trajectory, const std::vector<Condition>& conditions,
                             int relearn) {
  LearnerResult r = tuned;
  r.play_variant = TimeTablePlay::played;
  for (std::size_t i = 0; i < conditions.size(); ++i)
    if (tuned.conditions[i].overridden)
      r.conditions[i] =
          evaluate_condition(fc, trajectory, conditions[i], relearn, TimeTablePlay::played);
  return r;
}

LearnerResult compare_learner(const CompareRequest& req, const Trajectory& trajectory,
                              ControllerKind kind, const std::vector<Condition>& conditions,
                              const std::atomic<bool>* stop, std::vector<LearnerResult>& variants) {
  LearnerResult r;
  r.learner = kind;
  TuneScenario sc = req.scenario;
  sc.controller = to_string(kind);
  TuneRequest tr;
  TuneOutcome o;
  try {
    // PDILC on a master that reverses throws here (resolving its grid).
    tr = make_tune_request(sc, req.stage, trajectory);
    o = run_tune(tr, stop);
  } catch (const Error& e) {
    r.reason = e.what();
    return r;
  }
  r.tuned = true;
  r.gains = o.search.best.candidate;
  r.setup = o.tuned_setup.describe();
  r.limit_rms_contour = o.tuned_limit.rms_contour;
  r.limit_reached = o.tuned_limit.reached();
  r.certified_monotonic = o.certified_monotonic;
  r.tune_seconds = o.seconds;
  const Evaluator ev({tr.stage}, trajectory, o.settings);
  FrozenController fc;
  fc.stage = ev.stage_with(r.gains);
  for (int a = 0; a < 2; ++a) fc.stage.axis(a).measurement = Measurement{};
  fc.settings = ev.learning_settings(r.gains);
  fc.setup = resolve_learning(fc.stage, trajectory, fc.settings);
  fc.limit = o.tuned_limit.learned;
  if (kind == ControllerKind::pdilc && fc.setup.nominal_speed_um_s > 0.0) {
    r.cell_um = fc.setup.grid.dx;
    r.cell_samples = fc.setup.grid.sample_grid()
                         ? 1.0
                         : fc.setup.grid.dx / (fc.setup.nominal_speed_um_s * req.stage.ts_s);
    r.ends = fc.setup.ends;
    r.index = fc.setup.index;
  }
  for (const Condition& c : conditions)
    r.conditions.push_back(evaluate_condition(fc, trajectory, c, req.relearn_iterations));
  if (kind == ControllerKind::pdilc && req.pdilc_end_variant)
    variants.push_back(end_variant(r, fc, trajectory, conditions, req.relearn_iterations));
  const bool any_override =
      std::any_of(conditions.begin(), conditions.end(),
                  [](const Condition& c) { return !c.feed_profile().empty(); });
  if (time_indexed(kind) && any_override)
    variants.push_back(played_variant(r, fc, trajectory, conditions, req.relearn_iterations));
  return r;
}

}  // namespace

CompareOutcome run_compare(const CompareRequest& req, const std::atomic<bool>* stop) {
  const auto t0 = std::chrono::steady_clock::now();
  req.validate();
  const Trajectory& trajectory = req.trajectory;
  require(trajectory.size() >= 2, "compare: the trajectory has no samples");
  CompareOutcome out;
  out.scenario = trajectory.name;
  out.master_peak_u = master_peak_u(req.stage, trajectory);
  std::vector<Condition> conditions = req.conditions;
  for (Condition& c : conditions)
    if (c.kind == ConditionKind::master_friction && !c.friction)
      // Three significant digits: a label that reads back as the same value.
      c.friction = std::stod(significant(kDefaultFrictionFraction * out.master_peak_u, 3));
  for (const Condition& c : conditions) out.conditions.push_back(c.label());
  for (ControllerKind k : req.learners) {
    std::vector<LearnerResult> variants;
    out.learners.push_back(compare_learner(req, trajectory, k, conditions, stop, variants));
    out.learners.insert(out.learners.end(), variants.begin(), variants.end());
  }
  out.verdict = compare_verdict(out);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace pdilc
