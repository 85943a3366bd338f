// The gradient local search (--local mma): it reaches the optimum of a 1-D slice of the
// tuner's objective found independently by brute force on a fine grid, a fixed seed and budget
// reproduce a search with it, it falls back to COBYLA (saying so) where there is no gradient,
// and a bad --local is a clear error.
#include "pdilc/tuning/local_search.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/search.hpp"
#include "pdilc/tuning/tune.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;

namespace {

TuneSettings gradient_settings() {
  TuneSettings s;
  s.controller = ControllerKind::tdilc;
  s.local = LocalMethod::mma;
  s.architectures = {Architecture::parallel};
  s.leads = {1};
  s.global_points = 8;
  s.local_starts = 1;
  s.max_evals = 60;
  s.max_time_s = 300;
  s.threads = 2;
  return s;
}

}  // namespace

TEST_CASE("gradient local search reaches a 1-D slice's brute-forced optimum", "[tune][gradient]") {
  const Stage st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  const TuneSettings s = gradient_settings();
  const Evaluator ev({st}, tr, s);
  ParameterSpace space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  // A monotonically converging point (serial, small learning gains, a 2 Hz low-pass Q).
  TuneCandidate base = baseline_candidate(st);
  base.architecture = Architecture::serial;
  base.learning[0] = {0.3, 0.0, 0.0};
  base.learning[1] = {0.3, 0.0, 0.0};
  base.q_cutoff_hz = 2.0;
  // Only the Q cutoff is free; everything else at the values above.
  const std::string free = "q.cutoff_hz";
  for (const auto& n : space.free_names())
    if (n != free) space.set_fixed(n, candidate_value(base, n));
  REQUIRE(space.dimension() == 1);
  // The brute force: the best feasible objective on 401 points of the slice.
  double grid_best = 1e300, grid_u = -1.0;
  std::vector<double> feasible;
  for (int i = 0; i <= 400; ++i) {
    const double u = i / 400.0;
    const Evaluation e = ev.evaluate(space.decode({u}, base));
    if (!e.feasible()) continue;
    feasible.push_back(u);
    if (e.objective < grid_best) grid_best = e.objective, grid_u = u;
  }
  REQUIRE(grid_u >= 0.0);
  // From the feasible grid point farthest from the grid's optimum (a local method starts
  // where the global stage found a feasible point).
  double start = grid_u;
  for (double u : feasible)
    if (std::abs(u - grid_u) > std::abs(start - grid_u)) start = u;
  REQUIRE(std::abs(start - grid_u) > 0.1);
  double best = 1e300, best_u = -1.0;
  long budget_taken = 0;
  LocalSearchHooks hooks;
  hooks.evaluate = [&](const std::vector<double>& u, Evaluation* e) {
    ++budget_taken;
    *e = ev.evaluate(space.decode(u, base));
    if (e->feasible() && e->objective < best) best = e->objective, best_u = u[0];
    return true;
  };
  hooks.reserve = [&] { return ++budget_taken, true; };
  const std::string error = gradient_local_search(ev, space, base, {start}, 200, hooks);
  CHECK(error.empty());
  CHECK(budget_taken <= 200);
  INFO("grid optimum " << grid_best << " at u = " << grid_u << "; mma " << best
                       << " at u = " << best_u);
  // The grid's spacing is 1/400: the local search must do at least as well as the grid point,
  // less the objective's change over half a grid step (here < 1e-3 relative).
  CHECK(best <= grid_best * (1.0 + 1e-3));
  CHECK(std::abs(best_u - grid_u) <= 2.0 / 400.0);
}

TEST_CASE("a fixed seed and budget reproduce a search with the gradient local phase",
          "[tune][gradient]") {
  const Stage st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  const TuneSettings s = gradient_settings();
  const Evaluator ev({st}, tr, s);
  const ParameterSpace space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  const SearchResult a = run_search(ev, space, baseline_candidate(st), nullptr, {});
  const SearchResult b = run_search(ev, space, baseline_candidate(st), nullptr, {});
  CHECK_THAT(a.message, Catch::Contains("charged for gradients"));
  CHECK(a.evaluations == b.evaluations);
  CHECK(a.evaluations <= s.max_evals);
  CHECK(a.best.objective == b.best.objective);
  for (int ax = 0; ax < 2; ++ax) {
    CHECK(a.best.candidate.feedback[ax].kp == b.best.candidate.feedback[ax].kp);
    CHECK(a.best.candidate.learning[ax].kp == b.best.candidate.learning[ax].kp);
  }
}

TEST_CASE("the gradient local search falls back to COBYLA where the objective has no gradient",
          "[tune][gradient]") {
  const Stage st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  TuneSettings s = gradient_settings();
  s.objective = TuneObjective::parse("at:5", LearningSettings::kMaxIterations);
  s.iterations = 5;
  s.max_evals = 20;
  const Evaluator ev({st}, tr, s);
  const ParameterSpace space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  const SearchResult r = run_search(ev, space, baseline_candidate(st), nullptr, {});
  CHECK_THAT(r.message, Catch::Contains("local search by COBYLA (no gradient: the gradient is of "
                                        "the converged objective)"));
}

TEST_CASE("tune's --local bad value", "[tune][bad-input]") {
  CHECK_THROWS_WITH(parse_local_method("bfgs"), "--local bfgs: expected mma, slsqp or cobyla");
}
