// The tuner's objective: its forms, the bad ones as one clear line (library and command line),
// and the converged objective equal to the learning limit of the same candidate.
#include "pdilc/tuning/tune_objective.hpp"

#include <catch2/catch.hpp>

#include "pdilc/base/error.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/evaluator.hpp"
#include "pdilc/tuning/tune.hpp"
#include "pdilc/tuning/tune_scenario.hpp"
#include "tests/cli_runner.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;

TEST_CASE("tune objective: converged, at:J and mean:J round trip", "[tune][objective]") {
  const TuneObjective c = TuneObjective::parse("converged", 100000);
  CHECK(c.kind == ObjectiveKind::converged);
  CHECK(c.to_string() == "converged");
  const TuneObjective a = TuneObjective::parse("at:250", 100000);
  CHECK(a.kind == ObjectiveKind::at);
  CHECK(a.iterations == 250);
  CHECK(a.to_string() == "at:250");
  const TuneObjective m = TuneObjective::parse("mean:40", 100000);
  CHECK(m.kind == ObjectiveKind::mean);
  CHECK(m.iterations == 40);
  CHECK(TuneObjective::parse(m.to_string(), 100000).iterations == 40);
  // at:J sets the scenario's iterations J.
  TuneScenario sc;
  sc.objective = "at:37";
  CHECK(sc.resolved_settings().iterations == 37);
  CHECK(sc.resolved_settings().objective.kind == ObjectiveKind::at);
  sc.objective = "converged";
  CHECK(sc.resolved_settings().iterations == 100);  // the default J of the report's column
}

TEST_CASE("tune objective: bad forms are one clear error", "[tune][objective][bad-input]") {
  const auto msg = [](const std::string& text) {
    try {
      (void)TuneObjective::parse(text, 100000);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK_THAT(msg("fastest"), Catch::Contains("--objective fastest: unknown objective \"fastest\""));
  CHECK_THAT(msg("at:0"), Catch::Contains("--objective at:0: J = 0 is out of range"));
  CHECK_THAT(msg("mean:-5"), Catch::Contains("--objective mean:-5: J = -5 is out of range"));
  CHECK_THAT(msg("at:"), Catch::Contains("--objective at:: J is missing"));
  CHECK_THAT(msg("at"), Catch::Contains("J is missing"));
  CHECK_THAT(msg("mean:ten"), Catch::Contains("J = ten is not an integer"));
  CHECK_THAT(msg("at:200000"), Catch::Contains("J = 200000 is out of range"));
  CHECK_THAT(msg("at:1"), Catch::Contains("(no error)"));
  for (const std::string& m : {msg("fastest"), msg("at:0")})
    CHECK_THAT(m,
               Catch::Contains("expected converged, at:J or mean:J with J an integer 1..100000"));
}

TEST_CASE("tune --objective: bad input exits 1 with one line",
          "[tune][objective][bad-input][cli]") {
  for (const char* bad : {"fastest", "at:0", "mean:-1"}) {
    const auto r = test::run_cli(std::string("tune --no-report --objective ") + bad);
    CAPTURE(bad, r.err);
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Catch::Contains(std::string("--objective ") + bad + ":"));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
}

TEST_CASE("the converged objective is the learning limit, rho >= 1 gets the penalty",
          "[tune][objective]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  TuneSettings s;
  s.controller = ControllerKind::tdilc;
  const Evaluator ev({st}, tr, s);
  // The paper's gains with Q = lowpass:2:1 converge (rho < 1) ...
  const TuneCandidate base = baseline_candidate(st);
  const Evaluation e = ev.evaluate(base);
  REQUIRE(std::max(e.constraints.rho[0], e.constraints.rho[1]) < 1.0);
  REQUIRE(e.limit_reached);
  const LearningLimit lim = ev.limit(base, 0.5);
  REQUIRE(lim.reached());
  CHECK(e.objective == Approx(lim.rms_contour).epsilon(1e-12));
  CHECK(e.rms_contour == Approx(lim.rms_contour).epsilon(1e-12));
  // ... and learned long enough, a run gets there (2000 iterations: rho ~ 0.97).
  const LearningRun run = ev.run(base, nullptr, 3000);
  CHECK(run.final_record().rms_contour == Approx(lim.rms_contour).epsilon(5e-3));
  // Q = none: rho >= 1, never an objective value.
  const Evaluation lit = ev.evaluate(literal_candidate(st));
  CHECK(std::max(lit.constraints.rho[0], lit.constraints.rho[1]) >= 1.0);
  CHECK_FALSE(lit.limit_reached);
  CHECK(lit.objective == ev.penalty());
}
