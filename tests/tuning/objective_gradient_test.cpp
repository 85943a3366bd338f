// The objective's gradient in the search's unit cube against central differences of the
// evaluator's own objective coordinates (the chain rule through the linear and log scales), and
// the objective it reports against the evaluator's.
#include "pdilc/tuning/objective_gradient.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;

namespace {

void check_unit_gradient(ControllerKind controller, double weight_axes) {
  const Stage st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  TuneSettings ts;
  ts.controller = controller;
  ts.weight_axes = weight_axes;
  const Evaluator ev({st}, tr, ts);
  const ParameterSpace space = ParameterSpace::defaults(st, controller, st.ts_s);
  TuneCandidate base;
  for (int a = 0; a < 2; ++a) {
    base.feedback[a] = st.axis(a).feedback;
    base.learning[a] = st.axis(a).learning;
  }
  base.q_cutoff_hz = 5.0;
  base.q_forgetting = 0.95;
  std::vector<double> u = space.encode(base);
  const ObjectiveGradient g = objective_gradient(ev, space, u, base);
  REQUIRE(g.limit.solved);
  // The evaluator's limit at the same point: iterated (tolerance 1e-6), not solved.
  const LearningLimit lim = ev.limit(space.decode(u, base), 0.0);
  REQUIRE(lim.solved);
  CHECK(g.objective ==
        Approx(lim.rms_contour + weight_axes * (lim.rms_x + lim.rms_y)).epsilon(1e-4));
  const auto names = space.free_names();
  REQUIRE(g.gradient.size() == names.size());
  double largest = 0.0;
  for (double d : g.gradient) largest = std::max(largest, std::abs(d));
  REQUIRE(largest > 0.0);
  // The unit cube's step, large enough that the solves' 1e-10 residual stays far below the
  // difference; Richardson-extrapolated (truncation O(h^4)) because the widest default ranges
  // (learning kd spans -s h / theta..s h / theta, ~3 on this stage) make 2.5e-5 of a unit a
  // step whose O(h^2) error is ~1e-4 of the partial.
  const double h = 2.5e-5;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto central = [&](double step) {
      std::vector<double> p = u, m = u;
      p[i] += step, m[i] -= step;
      return (objective_gradient(ev, space, p, base).objective -
              objective_gradient(ev, space, m, base).objective) /
             (2.0 * step);
    };
    const double fd = (4.0 * central(0.5 * h) - central(h)) / 3.0;
    INFO(names[i] << ": analytic " << g.gradient[i] << ", central difference " << fd);
    CHECK(std::abs(g.gradient[i] - fd) <= 1e-5 * std::max(std::abs(fd), 1e-3 * largest));
  }
}

}  // namespace

TEST_CASE("objective gradient: unit-cube chain rule, TDILC and PDILC", "[gradient][tuning]") {
  SECTION("TDILC") { check_unit_gradient(ControllerKind::tdilc, 0.0); }
  SECTION("PDILC, with the axes' RMS weighted in") {
    check_unit_gradient(ControllerKind::pdilc, 0.5);
  }
}

TEST_CASE("objective gradient: refused where it does not exist", "[gradient][tuning]") {
  const Stage st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  TuneSettings ts;
  ts.objective.kind = ObjectiveKind::at;
  const Evaluator ev({st}, tr, ts);
  ParameterSpace space = ParameterSpace::defaults(st, ControllerKind::pdilc, st.ts_s);
  std::string why;
  CHECK_FALSE(objective_gradient_applies(ts, space, &why));
  CHECK(why == "the gradient is of the converged objective");
  CHECK_THROWS_WITH(objective_gradient(ev, space, space.encode(TuneCandidate{}), TuneCandidate{}),
                    "objective gradient: the gradient is of the converged objective");
  TuneSettings conv;
  space.apply("dx=0.01:0.1", "--free");
  CHECK_FALSE(objective_gradient_applies(conv, space, &why));
  CHECK(why == "dx changes the learning grid: no derivative");
}
