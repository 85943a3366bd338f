// CCILC end to end in the tuner: the tuned point is certified by the joint lifted iteration of
// both axes and the coupling (recomputed here independently of the tuner), never by the
// per-axis analysis; a certified point neither diverges in its verification run nor under
// compare's nominal condition; its tuned config is written, read back and played as tuned.
#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/analysis/coupled_convergence.hpp"
#include "pdilc/compare/condition_evaluation.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "pdilc/learning/trial.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/evaluator.hpp"
#include "pdilc/tuning/tune.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using Catch::Contains;

namespace {

TuneRequest ccilc_request() {
  const Stage& st = builtin_paper_stage();
  TuneRequest req;
  req.stage = st;
  req.trajectory = test::short_triangle(st);
  req.settings.controller = ControllerKind::ccilc;
  req.settings.iterations = 20;
  req.settings.global_points = 12;
  req.settings.local_starts = 1;
  req.settings.max_evals = 30;
  req.settings.max_time_s = 300;
  req.settings.threads = 2;
  req.space = ParameterSpace::defaults(st, ControllerKind::ccilc, st.ts_s);
  return req;
}

const TuneOutcome& tuned_ccilc() {
  static const TuneOutcome o = run_tune(ccilc_request());
  return o;
}

// The joint iteration of a config's stage and setup, from the linear loops (no saturation, no
// friction), as an independent recomputation of the tuner's certificate.
CoupledConvergence joint_of(const Stage& stage, const LearningSetup& setup, const Trajectory& tr) {
  AxisLoop loops[2];
  for (int a = 0; a < 2; ++a) {
    AxisModel lin = stage.axis(a);
    lin.u_limit.reset();
    lin.friction = Friction{};
    loops[a] = AxisLoop::from_axis(lin, stage.ts_s, Stage::axis_name(a));
  }
  return analyze_coupled(loops[0], loops[1], setup, make_contour_reference(tr));
}

}  // namespace

TEST_CASE("tune certifies CCILC by its joint iteration, and a certified point never diverges",
          "[tune][ccilc]") {
  const TuneRequest req = ccilc_request();
  const TuneOutcome& o = tuned_ccilc();
  REQUIRE(o.coupled.has_value());
  const CoupledConvergence joint = joint_of(o.config.stage, o.tuned_setup, req.trajectory);
  CHECK(o.coupled->norm2 == Approx(joint.norm2).epsilon(1e-9));
  CHECK(o.coupled->spectral_radius == Approx(joint.spectral_radius).epsilon(1e-9));
  // The certificate is the joint one and the verification run's, never the per-axis one.
  CHECK(o.certified_monotonic == (joint.monotonic && !o.verification_diverged()));
  REQUIRE(o.config.coupled_certificate.has_value());
  CHECK(o.config.coupled_certificate->norm2 == Approx(joint.norm2).epsilon(1e-9));
  CHECK(o.config.notes.find("joint iteration") != std::string::npos);
  if (o.certified_monotonic) {
    CHECK(o.tuned_verification.status == RunStatus::completed);
    CHECK(o.diverged_at_trial() == 0);
    CHECK(o.summary().find("monotonic convergence certified") != std::string::npos);
    // compare's nominal condition on the tuned gains and their limit's tables.
    const Evaluator ev({req.stage}, req.trajectory, o.settings);
    FrozenController fc;
    fc.stage = ev.stage_with(o.search.best.candidate);
    for (int a = 0; a < 2; ++a) fc.stage.axis(a).measurement = Measurement{};
    fc.settings = ev.learning_settings(o.search.best.candidate);
    fc.setup = resolve_learning(fc.stage, req.trajectory, fc.settings);
    fc.limit = o.tuned_limit.learned;
    Condition nominal;
    nominal.kind = ConditionKind::nominal;
    const ConditionResult r = evaluate_condition(fc, req.trajectory, nominal, 10);
    INFO(r.message);
    CHECK(r.evaluated);
    CHECK(r.diverged_at == 0);
    CHECK(std::isfinite(r.relearned.rms_contour));
  } else {
    CHECK(o.summary().find("monotonic convergence certified") == std::string::npos);
  }
}

TEST_CASE("a given CCILC point is certified exactly when its joint iteration contracts",
          "[tune][ccilc]") {
  const TuneRequest req = ccilc_request();
  const Evaluator ev({req.stage}, req.trajectory, req.settings);
  // The paper's gains with a low-pass Q, and the same with learning gains far too high.
  for (double scale : {1.0, 400.0}) {
    TuneCandidate c = baseline_candidate(req.stage);
    for (int a = 0; a < 2; ++a) {
      c.learning[a].kp *= scale;
      c.learning[a].ki *= scale;
      c.learning[a].kd *= scale;
    }
    LearningSetup setup;
    const LearningRun run = ev.run(c, &setup, 60);
    const CoupledConvergence joint = joint_of(ev.stage_with(c), setup, req.trajectory);
    INFO("scale " << scale << ": " << joint.summary() << "; " << run.message);
    // Monotonic in the lifted 2-norm means the learned signal's distance to the limit never
    // grows, so the run cannot diverge; at scale 400 the joint iteration expands.
    if (joint.monotonic) CHECK(run.status == RunStatus::completed);
    if (scale > 1.0) {
      CHECK_FALSE(joint.monotonic);
      CHECK(joint.spectral_radius > 1.0);
    }
  }
}

TEST_CASE("a tuned CCILC config is written, read back and played as tuned", "[tune][ccilc]") {
  const TuneRequest req = ccilc_request();
  const TuneOutcome& o = tuned_ccilc();
  const std::string text = tuned_config_to_toml(o.config);
  const TunedConfig back = parse_tuned_config(text, "tuned.toml");
  CHECK(tuned_config_to_toml(back) == text);
  CHECK(back.learning.controller == ControllerKind::ccilc);
  REQUIRE(back.learning.gains_contour.has_value());
  CHECK(back.learning.gains_contour->kp == o.tuned_setup.contour_gains.kp);
  CHECK(back.learning.gains_contour->ki == o.tuned_setup.contour_gains.ki);
  CHECK(back.learning.gains_contour->kd == o.tuned_setup.contour_gains.kd);
  CHECK(back.learning.coupling == o.tuned_setup.coupling);
  REQUIRE(back.coupled_certificate.has_value());
  CHECK(back.coupled_certificate->norm2 == o.config.coupled_certificate->norm2);
  // The settings read back resolve to the tuned setup's contour coefficients.
  const LearningSetup again = resolve_learning(back.stage, req.trajectory, back.learning);
  CHECK(again.contour_coeffs.a == o.tuned_setup.contour_coeffs.a);
  CHECK(again.contour_coeffs.b == o.tuned_setup.contour_coeffs.b);
  // Played, the tables give the config's own result (the trial the tuner recorded).
  const TrialTrace t = run_tuned_trial(back, req.trajectory);
  CHECK(t.rms_contour == Approx(o.config.rms_contour).epsilon(1e-9));
  CHECK(t.rms_x == Approx(o.config.rms_x).epsilon(1e-9));
}

TEST_CASE("ccilc config bad input: the joint certificate and the contour gains are required",
          "[tune][ccilc]") {
  const std::string text = tuned_config_to_toml(tuned_ccilc().config);
  const auto without = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto p = t.find(from);
    REQUIRE(p != std::string::npos);
    const auto e = t.find("\n[", p + 1);
    t.erase(p, (e == std::string::npos ? t.size() : e + 1) - p);
    if (!to.empty()) t.insert(p, to);
    return t;
  };
  CHECK_THROWS_WITH(parse_tuned_config(without("[result.certificate.coupled]", ""), "t.toml"),
                    Contains("t.toml:") && Contains("result.certificate.coupled: missing") &&
                        Contains("joint iteration"));
  CHECK_THROWS_WITH(parse_tuned_config(without("[learning.contour]", ""), "t.toml"),
                    Contains("t.toml:") && Contains("learning.contour"));
  // The same document read as TDILC has a coupling it cannot have.
  std::string td = text;
  td.replace(td.find("controller = \"ccilc\""), 20, "controller = \"tdilc\"");
  CHECK_THROWS_WITH(parse_tuned_config(td, "t.toml"), Contains("t.toml:") &&
                                                          Contains("learning.coupling") &&
                                                          Contains("only a ccilc config"));
  std::string bad = text;
  const auto c = bad.find("coupling = \"");
  REQUIRE(c != std::string::npos);
  bad.replace(c, bad.find('\n', c) - c, "coupling = \"sideways\"");
  CHECK_THROWS_WITH(parse_tuned_config(bad, "t.toml"),
                    Contains("t.toml:") && Contains("learning.coupling"));
}

TEST_CASE("a point whose verification run diverges is never called certified", "[tune][ccilc]") {
  // The tuned outcome with its verification run replaced by one that diverged after trial 3
  // (the history holds the trials that completed).
  TuneOutcome o = tuned_ccilc();
  REQUIRE(o.diverged_at_trial() == 0);
  o.tuned_verification.status = RunStatus::diverged;
  o.tuned_verification.history.resize(4);
  for (int j = 0; j < 4; ++j) o.tuned_verification.history[j].iteration = j;
  CHECK(o.diverged_at_trial() == 4);
  CHECK(o.certification_text() == "NOT certified: the verification run diverged at trial 4");
  CHECK(o.summary().find("monotonic convergence certified") == std::string::npos);
  CHECK_THAT(o.summary(), Contains("diverged at trial 4"));
}
