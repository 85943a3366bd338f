// A learner that diverges under a condition: its cell says "diverged at trial N", and the
// report never calls it certified there.
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "pdilc/compare/compare_report.hpp"
#include "pdilc/compare/condition_evaluation.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using Catch::Contains;

namespace {

// CCILC on the paper's stage with learning gains far beyond what its loop tolerates
// (|1 - a h(1)| >> 1 for every axis): each relearning trial multiplies the error.
FrozenController exploding_ccilc(const Trajectory& tr) {
  FrozenController c;
  c.stage = builtin_paper_stage();
  for (int a = 0; a < 2; ++a) c.stage.axis(a).learning = {3e5, 0.0, 0.0};
  c.settings.controller = ControllerKind::ccilc;
  c.settings.q = QFilterSpec::parse("none");
  c.setup = resolve_learning(c.stage, tr, c.settings);
  LearningStep step(TrialRunner(c.stage, tr, Integrator::exact), c.setup);
  for (int a = 0; a < 2; ++a) c.limit[a].assign(step.table_size(a), 0.0);
  return c;
}

Condition nominal() {
  Condition c;
  c.kind = ConditionKind::nominal;
  return c;
}

}  // namespace

TEST_CASE("a diverging learner gets a 'diverged at trial N' cell and is not certified there",
          "[compare][ccilc]") {
  const Trajectory tr = test::short_triangle(builtin_paper_stage());
  const FrozenController fc = exploding_ccilc(tr);
  const ConditionResult r = evaluate_condition(fc, tr, nominal(), 10);
  INFO(r.message);
  CHECK_FALSE(r.evaluated);
  // The frozen trial (zero tables) is the feedback-only loop: finite; learning then explodes.
  REQUIRE(r.diverged_at >= 2);
  CHECK(r.diverged_at <= 11);
  CHECK_THAT(r.message, Contains("diverged at trial " + std::to_string(r.diverged_at)));

  // A well-behaved condition result for a second column: the same learner relearning once.
  CompareOutcome o;
  o.scenario = tr.name;
  o.conditions = {"nominal"};
  LearnerResult l;
  l.learner = ControllerKind::ccilc;
  l.tuned = true;
  l.certified_monotonic = true;  // as a (wrong) per-axis certificate would claim
  l.limit_rms_contour = 0.1;
  l.limit_reached = true;
  l.conditions = {r};
  o.learners = {l};
  const std::string table = format_compare_table(o);
  CHECK_THAT(table, Contains("| diverged at trial " + std::to_string(r.diverged_at) + " |"));
  CHECK_THAT(table, !Contains("failed"));
  const std::string dir = "compare_divergence_cell_report";
  const std::string md = write_compare_report(o, dir);
  CHECK_THAT(md, Contains("NOT certified under nominal, where it diverges"));
  CHECK_THAT(md, !Contains("(monotonic convergence certified)"));
  const auto j = compare_to_json(o);
  CHECK(j["learners"]["ccilc"]["conditions"]["nominal"]["diverged_at_trial"].get<int>() ==
        r.diverged_at);
}
