// The verdict paragraph is computed from the numbers: flipping PDILC's and TDILC's results
// flips what it says about the paper's claim and which learner is best.
#include "pdilc/compare/verdict.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "pdilc/compare/compare_report.hpp"

using namespace pdilc;

namespace {

ConditionResult result(const std::string& label, double frozen, double relearned,
                       double rest = 0.9) {
  ConditionResult c;
  c.condition = label;
  c.evaluated = true;
  c.frozen = {frozen, frozen, frozen};
  c.relearned = {relearned, relearned, relearned};
  c.rest_share = rest;
  return c;
}

LearnerResult learner(ControllerKind k, double nominal, double fast) {
  LearnerResult l;
  l.learner = k;
  l.tuned = true;
  l.limit_rms_contour = nominal;
  l.conditions = {result("nominal", nominal, nominal), result("override:1.25", fast, fast)};
  return l;
}

CompareOutcome outcome(double td_nominal, double pd_nominal) {
  CompareOutcome o;
  o.scenario = "triangle";
  o.conditions = {"nominal", "override:1.25"};
  o.learners = {learner(ControllerKind::tdilc, td_nominal, 2.0),
                learner(ControllerKind::pdilc, pd_nominal, 1.0),
                learner(ControllerKind::ccilc, 0.5, 3.0)};
  return o;
}

}  // namespace

TEST_CASE("the verdict follows the numbers", "[compare]") {
  const std::string a = compare_verdict(outcome(0.3, 0.4));  // TDILC better at nominal
  const std::string b = compare_verdict(outcome(0.4, 0.3));  // PDILC better at nominal
  CHECK(a != b);
  CHECK_THAT(a, Catch::Contains("nominal: TDILC (0.3 µm, 25 % below PDILC's 0.4 µm)"));
  CHECK_THAT(a, Catch::Contains("holds here only in override:1.25 frozen (1 µm against 2 µm) and "
                                "override:1.25 relearned (1 µm against 2 µm); in the other 2 "
                                "comparisons (nominal frozen and nominal relearned) PDILC's "
                                "contour RMS is 1.33 times TDILC's."));
  // PDILC's error sits in the rests (90 %): without them it would be 0.4 sqrt(0.1) = 0.1265 µm,
  // below TDILC's 0.3 µm, so the end treatment is named, not the position domain.
  CHECK_THAT(a, Catch::Contains("90 % of PDILC's squared contour error (nominal, frozen)"));
  CHECK_THAT(a, Catch::Contains("would be 0.1265 µm, not above TDILC's 0.3 µm: what separates "
                                "PDILC from TDILC lies in the rests"));
  CHECK_THAT(b, Catch::Contains("nominal: PDILC (0.3 µm, 25 % below TDILC's 0.4 µm)"));
  CHECK_THAT(b, Catch::Contains("The paper's claim (PDILC better than TDILC) holds under every "
                                "condition"));
  // All against: the ratio range.
  CompareOutcome worse = outcome(0.3, 0.6);
  worse.learners[1].conditions[1] = result("override:1.25", 3.0, 5.0);
  CHECK_THAT(compare_verdict(worse),
             Catch::Contains("does not hold here under any condition: PDILC's contour RMS is "
                             "1.5-2.5 times TDILC's in all 4 comparisons"));
  CHECK_THAT(a, Catch::Contains("override:1.25: PDILC (1 µm, 50 % below TDILC's 2 µm)"));
  // CCILC against TDILC at nominal, relearned: 0.5 against 0.3.
  CHECK_THAT(a, Catch::Contains("CCILC moves the nominal relearned contour RMS by +67 %"));

  // PDILC's end-treatment variant: its nominal number against the pinned one.
  CompareOutcome e = outcome(0.3, 0.4);
  LearnerResult hybrid = learner(ControllerKind::pdilc, 0.25, 1.0);
  hybrid.ends_variant = PdilcEnds::time;
  e.learners.push_back(hybrid);
  const std::string ve = compare_verdict(e);
  CHECK_THAT(ve, Catch::Contains("With the same gains and the rests learned in time (a hybrid "
                                 "table), PDILC's converged contour RMS is 0.25 µm (nominal) "
                                 "instead of 0.4 µm: the end treatment alone moves it by -38 %, "
                                 "below TDILC's 0.3 µm."));
  CHECK_THAT(ve, Catch::Contains("nominal: PDILC-ENDS-TIME (0.25 µm"));
  e.learners.back().conditions[0] = result("nominal", 0.36, 0.36);
  CHECK_THAT(compare_verdict(e), Catch::Contains("moves it by -10 %, still not below TDILC's "
                                                 "0.3 µm."));
  // The claim is about the tuned PDILC, not its variant.
  CHECK_THAT(ve, Catch::Contains("and does not") || Catch::Contains("in the other 2"));

  // Little error in the rests: the verdict points at the motion instead.
  CompareOutcome c = outcome(0.3, 0.4);
  c.learners[1].conditions[0].rest_share = 0.1;
  c.learners[1].cell_um = 0.2;
  c.learners[1].cell_samples = 1.0;
  const std::string v = compare_verdict(c);
  CHECK_THAT(v, Catch::Contains("10 % of PDILC's squared contour error"));
  CHECK_THAT(v, Catch::Contains("would still be 0.3795 µm, above TDILC's 0.3 µm"));
  CHECK_THAT(v, Catch::Contains("position cell (0.2 µm) spans 1 sample at cruise speed"));
  c.learners[1].cell_samples = 4.0;
  CHECK_THAT(compare_verdict(c), Catch::Contains("spans 4 samples at cruise speed: its table is "
                                                 "constant over them"));
}

TEST_CASE("an excluded learner is reported with its reason, never dropped", "[compare]") {
  CompareOutcome o = outcome(0.3, 0.4);
  o.learners[1] = LearnerResult{};
  o.learners[1].learner = ControllerKind::pdilc;
  o.learners[1].reason = "the master reverses";
  o.verdict = compare_verdict(o);
  CHECK_THAT(o.verdict, Catch::Contains("PDILC is excluded: the master reverses."));
  CHECK_THAT(o.verdict, Catch::Contains("cannot be checked here"));
  const nlohmann::json j = compare_to_json(o);
  CHECK(j["learners"]["pdilc"]["tuned"] == false);
  CHECK(j["learners"]["pdilc"]["reason"] == "the master reverses");
  CHECK(j["learners"]["tdilc"]["conditions"]["override:1.25"]["relearned"]["rms_contour"] == 2.0);
  CHECK_THAT(format_compare_table(o), Catch::Contains("| pdilc | not tuned | - | - |"));
  CompareOutcome none;
  none.scenario = "x";
  none.learners = {o.learners[1]};
  CHECK_FALSE(none.any_compared());
  CHECK_THAT(compare_verdict(none), Catch::Contains("No learner could be compared on x."));
}

TEST_CASE("the verdict says where position indexing wins under the feed overrides", "[compare]") {
  // PDILC frozen: 1 µm at override:1.25, 0.5 at the profile; TDILC resampled 2 / 0.4, played
  // 3 / 0.6: PDILC wins against the played table under both overrides, against the resampled
  // one only at 1.25.
  CompareOutcome o = outcome(0.3, 0.4);
  const std::string profile = "override-profile:1:0.7:1.1";
  o.conditions.push_back(profile);
  o.learners[0].conditions.push_back(result(profile, 0.4, 0.4));    // TDILC
  o.learners[1].conditions.push_back(result(profile, 0.5, 0.5));    // PDILC
  o.learners[2].conditions.push_back(result(profile, 0.45, 0.45));  // CCILC
  for (LearnerResult& l : o.learners)
    for (ConditionResult& c : l.conditions) c.overridden = c.condition != "nominal";
  LearnerResult played = o.learners[0];
  played.play_variant = TimeTablePlay::played;
  played.conditions[1] = result("override:1.25", 3.0, 2.5);
  played.conditions[2] = result(profile, 0.6, 0.41);
  for (ConditionResult& c : played.conditions) c.overridden = c.condition != "nominal";
  o.learners.insert(o.learners.begin() + 1, played);
  CHECK(o.played(ControllerKind::tdilc) == &o.learners[1]);
  CHECK(o.find(ControllerKind::tdilc) == &o.learners[0]);
  const std::string v = compare_verdict(o);
  CHECK_THAT(v, Catch::Contains(
                    "\n\nPosition indexing under the feed overrides (frozen contour RMS, PDILC's "
                    "table applied as learned):\n- Against TDILC's table played by sample index "
                    "(it does not know the override): PDILC's frozen table wins under every "
                    "override: override:1.25 (1 µm against 3 µm) and override-profile:1:0.7:1.1 "
                    "(0.5 µm against 0.6 µm).\n- Against TDILC's table resampled with the "
                    "override (the best a time-indexed table can do): PDILC's frozen table wins "
                    "in override:1.25 (1 µm against 2 µm); loses in override-profile:1:0.7:1.1 "
                    "(0.5 µm against 0.4 µm)."));
  // CCILC has no played row here: only its resampled table is compared.
  CHECK_THAT(v, Catch::Contains("\n- Against CCILC's table resampled with the override (the best "
                                "a time-indexed table can do): PDILC's frozen table wins in "
                                "override:1.25 (1 µm against 3 µm); loses in "
                                "override-profile:1:0.7:1.1 (0.5 µm against 0.45 µm)."));
  CHECK_THAT(v, !Catch::Contains("CCILC's table played"));
  // The played row is not a contender for the best per condition.
  CHECK_THAT(v, !Catch::Contains("TDILC-PLAYED"));
  // Flip the numbers: the bullets follow.
  o.learners[1].conditions[1] = result("override:1.25", 0.9, 0.9);
  o.learners[1].conditions[1].overridden = true;
  CHECK_THAT(compare_verdict(o),
             Catch::Contains("(it does not know the override): PDILC's frozen table wins in "
                             "override-profile:1:0.7:1.1 (0.5 µm against 0.6 µm); loses in "
                             "override:1.25 (1 µm against 0.9 µm)."));
  o.learners[1].conditions[2] = result(profile, 0.45, 0.45);
  o.learners[1].conditions[2].overridden = true;
  CHECK_THAT(compare_verdict(o),
             Catch::Contains("(it does not know the override): PDILC's frozen table loses under "
                             "every override: override:1.25 (1 µm against 0.9 µm) and "
                             "override-profile:1:0.7:1.1 (0.5 µm against 0.45 µm)."));
  // Within 1 %: level, not a win (PDILC on the sample grid against a resampled time table).
  o.learners[1].conditions[1] = result("override:1.25", 1.005, 1.0);
  o.learners[1].conditions[1].overridden = true;
  CHECK_THAT(compare_verdict(o),
             Catch::Contains("(it does not know the override): PDILC's frozen table is level "
                             "with it (within 1 %) in override:1.25 (1 µm against 1.005 µm); "
                             "loses in override-profile:1:0.7:1.1 (0.5 µm against 0.45 µm)."));
  o.learners[1].conditions[2] = result(profile, 0.4999, 0.4);
  o.learners[1].conditions[2].overridden = true;
  CHECK_THAT(compare_verdict(o),
             Catch::Contains("(it does not know the override): PDILC's frozen table is level "
                             "with it (within 1 %) under every override: override:1.25 (1 µm "
                             "against 1.005 µm) and override-profile:1:0.7:1.1 (0.5 µm against "
                             "0.4999 µm)."));
  // No override among the conditions: no bullets.
  CHECK_THAT(compare_verdict(outcome(0.3, 0.4)), !Catch::Contains("Position indexing"));
  // The table names the played row.
  CHECK_THAT(format_compare_table(o), Catch::Contains("| tdilc-played | "));
  CHECK(compare_to_json(o)["learners"]["tdilc-played"]["table"] == "played");
}
