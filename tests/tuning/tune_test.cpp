// The tuner: constraints reject a known-unstable point and pass a known-feasible one, a fixed
// seed reproduces a run, and bad inputs are clear errors.
#include "pdilc/tuning/tune.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using pdilc::test::short_triangle;

namespace {

TuneSettings fast_settings() {
  TuneSettings s;
  s.controller = ControllerKind::tdilc;
  s.iterations = 20;
  s.global_points = 12;
  s.local_starts = 1;
  s.max_evals = 30;
  s.max_time_s = 300;
  s.threads = 2;
  return s;
}

}  // namespace

TEST_CASE("a known-unstable feedback point is rejected before any simulation", "[tune]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  TuneCandidate c = baseline_candidate(st);
  c.feedback[1].kd = 40.0;  // Kd/Ts = 40000 on G_y's non-minimum-phase zero
  // Independent evidence that this loop is unstable: the simulated loop grows without bound.
  {
    AxisModel y = st.y;
    y.feedback = c.feedback[1];
    const AxisLoop loop = AxisLoop::from_axis(y, st.ts_s, "y");
    std::vector<double> r(2000, 1.0), out(2000), u(2000);
    simulate_exact(loop, r.data(), nullptr, r.size(), out.data(), u.data());
    REQUIRE_FALSE(std::abs(out.back()) < 1e6);  // huge, or overflowed to inf/NaN
  }
  const Evaluator ev({st}, tr, fast_settings());
  const Evaluation e = ev.evaluate(c);
  CHECK_FALSE(e.feasible());
  CHECK_FALSE(e.constraints.stable[1]);
  CHECK(e.constraints.g[1] > 0.0);
  CHECK_FALSE(e.simulated);
  CHECK(e.objective == ev.penalty());
  CHECK(std::isfinite(e.objective));
  CHECK_THAT(e.constraints.worst(), Catch::Contains("y feedback stable"));
}

TEST_CASE("a known-feasible point passes every constraint and converges monotonically", "[tune]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  // Serial TDILC with a low-pass Q and small learning gains: the reference enters through the
  // complementary sensitivity, so a learning gain well below 1 contracts at every frequency the
  // Q filter passes.
  TuneCandidate c = baseline_candidate(st);
  c.architecture = Architecture::serial;
  c.learning[0] = {0.3, 0.0, 0.0};
  c.learning[1] = {0.3, 0.0, 0.0};
  c.q_cutoff_hz = 2.0;
  TuneSettings s = fast_settings();
  const Evaluator ev({st}, tr, s);
  const Evaluation e = ev.evaluate(c);
  INFO(e.constraints.worst());
  CHECK(e.feasible());
  CHECK(e.constraints.monotonic[0] < 1.0);
  CHECK(e.constraints.monotonic[1] < 1.0);
  // The learning run shows it: the error falls from iteration to iteration.
  const LearningRun run = ev.run(c);
  REQUIRE(run.status == RunStatus::completed);
  for (std::size_t j = 1; j < run.history.size(); ++j)
    CHECK(run.history[j].rms_x <= run.history[j - 1].rms_x * (1 + 1e-9));
  CHECK(run.final_record().rms_contour < 0.5 * run.history.front().rms_contour);
}

TEST_CASE("a fixed seed and evaluation budget reproduce the search exactly", "[tune]") {
  const Stage& st = builtin_paper_stage();
  TuneRequest req;
  req.stage = st;
  req.trajectory = short_triangle(st);
  req.settings = fast_settings();
  req.space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  const TuneOutcome a = run_tune(req), b = run_tune(req);
  CHECK(a.search.evaluations == b.search.evaluations);
  CHECK(a.search.best.objective == b.search.best.objective);
  CHECK(a.search.best.candidate.describe() == b.search.best.candidate.describe());
  CHECK(a.tuned_run.final_record().rms_contour == b.tuned_run.final_record().rms_contour);
}

TEST_CASE("the leads are a coordinate of the global points, not a multiple of them", "[tune]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  TuneSettings s = fast_settings();
  s.local_starts = 0;
  s.global_points = 10;
  s.max_evals = 1000;
  s.architectures = {Architecture::parallel, Architecture::serial};
  const ParameterSpace space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  const auto evaluations = [&](std::vector<int> leads) {
    s.leads = leads;
    const Evaluator ev({st}, tr, s);
    return run_search(ev, space, baseline_candidate(st), nullptr, {}).evaluations;
  };
  // The start point in every architecture x lead, then 10 points per architecture, each with
  // the lead its last coordinate picks.
  CHECK(evaluations({1}) == 2 + 20);
  CHECK(evaluations({1, 2, 3, 5, 8, 12, 20, 30, 50}) == 18 + 20);
}

TEST_CASE("tune bad inputs: a budget below one evaluation, an all-infeasible scenario",
          "[tune][bad-input]") {
  const Stage& st = builtin_paper_stage();
  TuneRequest req;
  req.stage = st;
  req.trajectory = short_triangle(st);
  req.settings = fast_settings();
  req.space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  SECTION("time budget too small") {
    req.settings.max_time_s = 1e-6;
    REQUIRE_THROWS_WITH(run_tune(req),
                        Catch::Contains("--max-time 1e-06 s is shorter than one evaluation"));
  }
  SECTION("every point infeasible") {
    req.settings.monotonic_margin = 0.99;  // sigma <= 0.01: no learning law gets there
    REQUIRE_THROWS_WITH(run_tune(req), Catch::Contains("none of the") &&
                                           Catch::Contains("is feasible") &&
                                           Catch::Contains("monotonic convergence"));
  }
  SECTION("settings") {
    req.settings.ms_max = 0.5;
    REQUIRE_THROWS_WITH(run_tune(req), Catch::Contains("--ms-max 0.5: expected > 1"));
  }
  SECTION("long run") {
    req.settings.long_run_iterations = -2;
    REQUIRE_THROWS_WITH(run_tune(req), Catch::Contains("--long-run -2: expected -1"));
  }
}

TEST_CASE("the long run continues the tuned and the paper's runs beyond the budget", "[tune]") {
  const Stage& st = builtin_paper_stage();
  TuneRequest req;
  req.stage = st;
  req.trajectory = short_triangle(st);
  req.settings = fast_settings();  // J = 20: the long run has 10 J = 200 iterations
  req.settings.objective = TuneObjective::parse("at:20", 1000);
  req.space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  const TuneOutcome o = run_tune(req);
  REQUIRE(o.tuned_long.status == RunStatus::completed);
  REQUIRE(o.tuned_long.final_record().iteration == 200);
  // The same deterministic trials: its first J + 1 records are the budget's run.
  const auto& h = o.tuned_run.history;
  REQUIRE(h.size() == 21);
  for (std::size_t j = 0; j < h.size(); ++j) {
    CHECK(o.tuned_long.history[j].rms_contour == h[j].rms_contour);
    CHECK(o.baseline_long.history[j].rms_x == o.baseline_run.history[j].rms_x);
  }
  const nlohmann::json js = tune_to_json(o);
  CHECK(js["tuned"]["long_run"]["iterations"] == 200);
  CHECK(js["tuned"]["long_run"]["rms_contour"].get<double>() ==
        o.tuned_long.final_record().rms_contour);
  double worst = 0.0;
  for (const auto& r : o.tuned_long.history)
    if (r.iteration > 20) worst = std::max(worst, r.rms_contour);
  CHECK(js["tuned"]["long_run"]["max_rms_contour_after_budget"].get<double>() == worst);
  CHECK_THAT(o.long_run_summary(), Catch::Contains("Beyond the budget (200 iterations"));
  CHECK_THAT(format_tune_table(o), Catch::Contains("Beyond the budget"));

  req.settings.long_run_iterations = 0;  // off: nothing run, nothing reported
  const TuneOutcome off = run_tune(req);
  CHECK(off.tuned_long.history.empty());
  CHECK_FALSE(tune_to_json(off)["tuned"].contains("long_run"));
  CHECK(off.long_run_summary().empty());

  // The converged objective needs none by default: its verification run learns until settled.
  TuneSettings converged = fast_settings();
  CHECK(converged.long_run_length() == 0);
  converged.long_run_iterations = 50;
  CHECK(converged.long_run_length() == 50);
}

TEST_CASE("a stop request (Ctrl-C) ends the search with the best point so far", "[tune]") {
  const Stage& st = builtin_paper_stage();
  TuneSettings s = fast_settings();
  s.max_evals = 1000;
  s.global_points = 500;
  const Evaluator ev({st}, short_triangle(st), s);
  const ParameterSpace space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  std::atomic<bool> stop{false};
  long seen = 0;
  const SearchResult r =
      run_search(ev, space, baseline_candidate(st), &stop, [&](const SearchStatus& status) {
        seen = status.evaluations;
        if (status.evaluations >= 4) stop = true;  // what the SIGINT handler does
      });
  CHECK(r.termination == TuneTermination::interrupted);
  CHECK(r.evaluations < 200);
  CHECK(std::isfinite(r.best.objective));
  // The stop came from the progress callback, which saw the evaluations the result counts.
  CHECK(seen >= 4);
  CHECK(r.evaluations >= seen);
}

TEST_CASE("robust tuning evaluates the worst case over perturbed plants", "[tune]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  // Standard deviations of 2 % of every coefficient (den's leading 1 fixed).
  std::vector<double> num[2], den[2];
  for (int a = 0; a < 2; ++a) {
    for (double c : st.axis(a).plant.num) num[a].push_back(0.02 * std::abs(c));
    for (std::size_t i = 0; i < st.axis(a).plant.den.size(); ++i)
      den[a].push_back(i == 0 ? 0.0 : 0.02 * std::abs(st.axis(a).plant.den[i]));
  }
  const auto perturbed = perturbed_stages(st, num, den, 4, 1.0, 7);
  REQUIRE(perturbed.size() == 4);
  for (const auto& p : perturbed) {
    CHECK(p.x.plant.den.front() == 1.0);
    CHECK(p.x.plant.num != st.x.plant.num);
    for (std::size_t i = 0; i < p.y.plant.num.size(); ++i)
      CHECK(std::abs(p.y.plant.num[i] - st.y.plant.num[i]) <=
            0.02 * std::abs(st.y.plant.num[i]) + 1e-15);
  }
  TuneSettings s = fast_settings();
  std::vector<Stage> all{st};
  all.insert(all.end(), perturbed.begin(), perturbed.end());
  const Evaluator nominal({st}, tr, s), robust(all, tr, s);
  const TuneCandidate c = baseline_candidate(st);
  const Evaluation en = nominal.evaluate(c), er = robust.evaluate(c);
  // The worst case is at least the nominal case, objective and every constraint value.
  CHECK(er.objective >= en.objective);
  for (std::size_t i = 0; i < en.constraints.g.size(); ++i)
    CHECK(er.constraints.g[i] >= en.constraints.g[i] - 1e-12);
  // And it is the worst of the single-plant evaluations.
  double worst = 0.0;
  for (const auto& p : all) worst = std::max(worst, Evaluator({p}, tr, s).evaluate(c).objective);
  CHECK(er.objective == Approx(worst).epsilon(1e-12));
}
