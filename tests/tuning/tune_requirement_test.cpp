// --require rho applies eq. (23) alone; --max-transient bounds the worst trial on the way to
// the limit; the noise in the stage is in the converged objective. Bad values are one line.
#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/analysis/noise_response.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/evaluator.hpp"
#include "pdilc/tuning/tune.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;

namespace {

TuneSettings settings(Requirement r) {
  TuneSettings s;
  s.controller = ControllerKind::tdilc;
  s.requirement = r;
  s.u_max = "none";
  return s;
}

// The paper's gains with a forgetting factor and no low-pass: G is triangular, so rho is exact
// (q |1 - a h(1)| < 1), while sigma exceeds 1: convergent, but not monotonic.
TuneCandidate convergent_not_monotonic(const Stage& st) {
  TuneCandidate c = baseline_candidate(st);
  c.q_cutoff_hz = 0.0;
  c.q_forgetting = 0.995;
  return c;
}

}  // namespace

TEST_CASE("the rho requirement drops the monotonic constraint and keeps eq. (23)",
          "[tune][require]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  const TuneCandidate c = convergent_not_monotonic(st);
  const Evaluation mono = Evaluator({st}, tr, settings(Requirement::monotonic)).evaluate(c);
  const Evaluation rho = Evaluator({st}, tr, settings(Requirement::rho)).evaluate(c);
  INFO(mono.constraints.worst());
  REQUIRE(mono.constraints.rho[0] < 1.0);
  REQUIRE(mono.constraints.rho[1] < 1.0);
  // Not monotonic: the monotonic constraint is violated under the default requirement.
  CHECK(std::max(mono.constraints.monotonic[0], mono.constraints.monotonic[1]) > 0.99);
  CHECK(std::max(mono.constraints.g[4], mono.constraints.g[5]) > 0.0);
  CHECK_FALSE(mono.feasible());
  // Under rho only, the same point's monotonic entries are inactive and eq. (23) holds.
  CHECK(rho.constraints.g[4] < 0.0);
  CHECK(rho.constraints.g[5] < 0.0);
  CHECK(rho.constraints.g[2] < 0.0);
  CHECK(rho.constraints.g[3] < 0.0);
  CHECK(rho.constraints.monotonic[0] == Approx(mono.constraints.monotonic[0]));
}

TEST_CASE("the transient constraint is the worst trial over the first, from a learning run",
          "[tune][require]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  TuneCandidate c = baseline_candidate(st);
  TuneSettings s = settings(Requirement::monotonic);
  s.max_transient = 1.5;
  const Evaluator ev({st}, tr, s);
  const Evaluation e = ev.evaluate(c);
  REQUIRE(e.limit_reached);
  // Independently: a long run of the same point, worst trial over trial 0 until the error is
  // within 1 % of the limit.
  const LearningRun run = ev.run(c, nullptr, 3000);
  double worst = 0.0;
  const double first = run.history.front().rms_contour;
  for (const auto& h : run.history) {
    worst = std::max(worst, h.rms_contour);
    if (h.iteration > 0 && h.rms_contour <= 1.01 * e.rms_contour) break;
  }
  CHECK(e.constraints.transient == Approx(worst / first).epsilon(1e-9));
  CHECK(e.constraints.g[8] == Approx((worst / first - 1.5) / 1.5).epsilon(1e-9));
}

TEST_CASE("measurement noise in the stage is in the converged objective", "[tune][noise]") {
  Stage st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  const TuneCandidate c = baseline_candidate(st);
  const Evaluation quiet = Evaluator({st}, tr, settings(Requirement::monotonic)).evaluate(c);
  for (int a = 0; a < 2; ++a) st.axis(a).measurement.noise_um = 0.01;
  const Evaluation noisy = Evaluator({st}, tr, settings(Requirement::monotonic)).evaluate(c);
  REQUIRE(quiet.limit_reached);
  CHECK(quiet.noise_contour == 0.0);
  CHECK(noisy.rms_contour == Approx(quiet.rms_contour));  // the noise-free limit is the same
  CHECK(noisy.noise_contour > 0.0);
  CHECK(noisy.expected_contour == Approx(std::hypot(noisy.rms_contour, noisy.noise_contour)));
  CHECK(noisy.objective == Approx(noisy.expected_contour));
  // The noise floor is never below the feedback loop's own noise through T, weighted.
  CHECK(noisy.expected_contour > noisy.noise_contour);
}

TEST_CASE("tune's --require and --max-transient bad values are one line",
          "[tune][require][bad-input]") {
  CHECK_THROWS_WITH(parse_requirement("sigma"), Catch::Contains("--require") &&
                                                    Catch::Contains("sigma") &&
                                                    Catch::Contains("monotonic"));
  TuneSettings s;
  s.max_transient = 0.5;
  CHECK_THROWS_WITH(s.validate(), Catch::Contains("--max-transient 0.5: expected 0 (none) or a "
                                                  "factor >= 1"));
  s.max_transient = 0.0;
  s.expand_factor = 1.0;
  CHECK_THROWS_WITH(s.validate(), Catch::Contains("TuneSettings::expand_factor 1: expected > 1"));
}

TEST_CASE("a tune on a noisy stage never reports the converged error below its noise floor",
          "[tune][noise]") {
  Stage st = builtin_paper_stage();
  for (int a = 0; a < 2; ++a) st.axis(a).measurement.noise_um = 0.01;
  TuneRequest req;
  req.stage = st;
  req.trajectory = test::short_triangle(st);
  req.settings.controller = ControllerKind::tdilc;
  req.settings.leads = {1};
  req.settings.architectures = {Architecture::parallel};
  req.settings.global_points = 12;
  req.settings.local_starts = 1;
  req.settings.max_evals = 40;
  req.settings.max_time_s = 600;
  req.space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  const TuneOutcome o = run_tune(req);
  const Evaluation& b = o.search.best;
  REQUIRE(b.limit_reached);
  CHECK(b.noise_contour > 0.0);
  CHECK(b.expected_contour >= b.noise_contour);
  CHECK(b.objective == Approx(b.expected_contour));
  const std::string table = format_tune_table(o);
  CHECK_THAT(table, Catch::Contains("with noise (noise-free"));
  bool line = false;
  for (const std::string& f : tune_findings(o))
    line = line || f.find("noise floor") != std::string::npos;
  CHECK(line);
  CHECK_THAT(o.summary(), Catch::Contains("(expected, with noise)"));
}
