// The learning limit: Anderson acceleration against a dense linear solve, the causal recursion
// against the accelerated map, the limit against long brute-force learning runs, and the bad
// inputs.
#include "pdilc/learning/learning_limit.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using pdilc::test::short_triangle;

namespace {

double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0, s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d += (a[i] - b[i]) * (a[i] - b[i]), s += b[i] * b[i];
  return std::sqrt(d / s);
}

// The brute force: learning itself, 20 000 trials, or fewer where the tables have stopped
// changing (by less than 1e-13 of their size from one trial to the next: nothing further
// iterations could change in the RMS values).
TrialTrace brute_force(LearningStep& step, int* trials) {
  Tables t = step.zero_tables(), next = t;
  TrialTrace trace;
  int j = 0;
  for (; j < 20000; ++j) {
    step.apply(t, next, trace, ContourMode::none);
    const double change = std::max(rel_diff(next[0], t[0]), rel_diff(next[1], t[1]));
    t.swap(next);
    if (change < 1e-13) break;
  }
  step.run_trial(&t, trace, ContourMode::per_sample);
  *trials = j + 1;
  return trace;
}

// The demo's tuned point of the tuner that scored iteration 100 (feedback x 4.39/3.14/0.883,
// y 3.76/2.79/5.00; learning x 0.192/0.1/0.00205, y 1.28/0.05/0.0141; lowpass:2:1.43).
void demo_point(Stage& st, LearningSettings& ls) {
  st.x.feedback = {4.39, 3.14, 0.883};
  st.y.feedback = {3.76, 2.79, 5.00};
  ls.gains_x = PidGains{0.192, 0.1, 0.00205};
  ls.gains_y = PidGains{1.28, 0.05, 0.0141};
  ls.q = QFilterSpec::parse("lowpass:2:1.43");
}

void check_against_brute_force(const char* trajectory, ControllerKind c, const char* q, bool demo) {
  Stage st = builtin_paper_stage();
  LearningSettings ls;
  ls.controller = c;
  if (demo)
    demo_point(st, ls);
  else
    ls.q = QFilterSpec::parse(q);
  const Trajectory tr = make_trajectory(trajectory, st.ts_s);
  const TrialRunner runner(st, tr, Integrator::exact);
  LearningStep step(runner, resolve_learning(st, tr, ls));
  const LearningLimit lim = converged_limit(step);
  int trials = 0;
  const TrialTrace brute = brute_force(step, &trials);
  INFO(trajectory << " " << to_string(c) << " Q = " << ls.q.to_string() << ": limit "
                  << lim.summary() << "; brute force " << brute.rms_contour << " µm after "
                  << trials << " trials");
  REQUIRE(lim.solved);
  CHECK(lim.rms_contour == Approx(brute.rms_contour).epsilon(0.005));
  CHECK(lim.rms_x == Approx(brute.rms_x).epsilon(0.005));
  CHECK(lim.rms_y == Approx(brute.rms_y).epsilon(0.005));
  // Far fewer trials than learning needs.
  CHECK(lim.trial_maps * 10 < trials);
}

}  // namespace

TEST_CASE("Anderson acceleration solves a linear fixed point like a dense solve", "[limit]") {
  // x = G x + c with a non-normal contraction (||G||_2 = 0.99): plain iteration needs
  // thousands of steps, Anderson a few tens.
  const int n = 200;
  std::mt19937 rng(3);
  std::normal_distribution<double> N01(0.0, 1.0);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    G(i, i) = 0.5 + 0.49 * std::cos(0.01 * i);
    for (int j = 0; j < i; ++j) G(i, j) = 0.02 * N01(rng) / (1.0 + (i - j));
  }
  G *= 0.99 / G.jacobiSvd().singularValues()(0);
  Eigen::VectorXd c(n);
  for (int i = 0; i < n; ++i) c(i) = N01(rng);
  const Eigen::VectorXd exact = (Eigen::MatrixXd::Identity(n, n) - G).partialPivLu().solve(c);
  Anderson acc(n, {});
  std::vector<double> x(n, 0.0), g(n), next;
  int steps = 0;
  for (; steps < 400; ++steps) {
    Eigen::Map<const Eigen::VectorXd> xm(x.data(), n);
    Eigen::Map<Eigen::VectorXd>(g.data(), n) = G * xm + c;
    if ((Eigen::Map<Eigen::VectorXd>(g.data(), n) - xm).norm() < 1e-12 * exact.norm()) break;
    acc.step(x, g, next);
    x.swap(next);
  }
  CHECK(steps < 150);
  CHECK((Eigen::Map<Eigen::VectorXd>(x.data(), n) - exact).norm() < 1e-9 * exact.norm());
  // The plain iteration is still far away after as many steps.
  Eigen::VectorXd plain = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < steps; ++k) plain = G * plain + c;
  CHECK((plain - exact).norm() > 1e-3 * exact.norm());
  CHECK(acc.restarts() == 0);  // a linear contraction never grows the residual
}

TEST_CASE("Anderson's safeguard restarts when the residual grows", "[limit]") {
  // g(x) = 2 x + 1 diverges under plain iteration: from x = 0 the residual is 1, from x = 1 it
  // is 2. The safeguard restarts there (the next step is the plain one); without it, the two
  // iterates extrapolate to the fixed point -1.
  for (double growth : {1.0, 1e9}) {
    AndersonOptions o;
    o.safeguard_growth = growth;
    Anderson acc(1, o);
    std::vector<double> x{0.0}, g{1.0}, next;
    CHECK_FALSE(acc.step(x, g, next));
    CHECK(next[0] == 1.0);  // no history yet: the plain step
    x = next, g = {2.0 * x[0] + 1.0};
    const bool restarted = acc.step(x, g, next);
    if (growth == 1.0) {
      CHECK(restarted);
      CHECK(acc.restarts() == 1);
      CHECK(next[0] == 3.0);
    } else {
      CHECK_FALSE(restarted);
      CHECK(next[0] == Approx(-1.0).margin(1e-12));
    }
  }
}

TEST_CASE("the causal recursion equals the accelerated map", "[limit]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  // (serial with forget:0.99 has rho = 0.99 |1 - a p1| > 1: no limit to compare)
  for (const char* q : {"forget:0.99", "forget:0.9"}) {
    for (Architecture arch : {Architecture::parallel, Architecture::serial}) {
      if (arch == Architecture::serial && std::string(q) == "forget:0.99") continue;
      LearningSettings ls;
      ls.controller = ControllerKind::tdilc;
      ls.q = QFilterSpec::parse(q);
      ls.architecture = arch;
      const TrialRunner runner(st, tr, Integrator::exact);
      LearningStep step(runner, resolve_learning(st, tr, ls));
      REQUIRE(limit_has_recursion(step));
      const LearningLimit iir = converged_limit(step);
      LimitOptions o;
      o.allow_iir = false;
      o.tolerance = 1e-11;
      o.max_trial_maps = 2000;
      const LearningLimit acc = converged_limit(step, o);
      INFO(q << " " << to_string(arch) << ": " << iir.summary() << " / " << acc.summary());
      CHECK(iir.method == LimitMethod::iir);
      CHECK(acc.method == LimitMethod::anderson);
      REQUIRE(iir.solved);
      CHECK(iir.residual < 1e-12);  // one map of the recursion's limit returns it
      CHECK(iir.trial_maps == 2);
      for (int a = 0; a < 2; ++a) CHECK(rel_diff(iir.learned[a], acc.learned[a]) < 1e-7);
      CHECK(iir.rms_contour == Approx(acc.rms_contour).epsilon(1e-7));
    }
  }
  // A low-pass Q or PDILC has no recursion.
  LearningSettings ls;
  ls.controller = ControllerKind::tdilc;
  ls.q = QFilterSpec::parse("lowpass:2:5");
  const TrialRunner runner(st, tr, Integrator::exact);
  CHECK_FALSE(limit_has_recursion(LearningStep(runner, resolve_learning(st, tr, ls))));
  ls.controller = ControllerKind::pdilc;
  ls.q = QFilterSpec::parse("forget:0.99");
  CHECK_FALSE(limit_has_recursion(LearningStep(runner, resolve_learning(st, tr, ls))));
}

TEST_CASE("limit = 20 000-iteration learning: triangle, Table 1, lowpass:2:1, TDILC",
          "[limit][slow]") {
  check_against_brute_force("triangle", ControllerKind::tdilc, "lowpass:2:1", false);
}
TEST_CASE("limit = 20 000-iteration learning: triangle, Table 1, lowpass:2:1, PDILC",
          "[limit][slow]") {
  check_against_brute_force("triangle", ControllerKind::pdilc, "lowpass:2:1", false);
}
TEST_CASE("limit = 20 000-iteration learning: parabola, Table 1, lowpass:2:1, TDILC",
          "[limit][slow]") {
  check_against_brute_force("parabola", ControllerKind::tdilc, "lowpass:2:1", false);
}
TEST_CASE("limit = 20 000-iteration learning: parabola, Table 1, lowpass:2:1, PDILC",
          "[limit][slow]") {
  check_against_brute_force("parabola", ControllerKind::pdilc, "lowpass:2:1", false);
}
TEST_CASE("limit = 20 000-iteration learning: triangle and parabola, the demo's point",
          "[limit][slow]") {
  check_against_brute_force("triangle", ControllerKind::pdilc, "", true);
  check_against_brute_force("parabola", ControllerKind::pdilc, "", true);
}
TEST_CASE("limit = 20 000-iteration learning: triangle and parabola, forget:0.99",
          "[limit][slow]") {
  for (const char* tr : {"triangle", "parabola"})
    for (ControllerKind c : {ControllerKind::tdilc, ControllerKind::pdilc})
      check_against_brute_force(tr, c, "forget:0.99", false);
}

TEST_CASE("learning limit: bad inputs are clear errors", "[limit][bad-input]") {
  Stage st = builtin_paper_stage();
  st.y.measurement.noise_um = 0.01;
  const Trajectory tr = short_triangle(st);
  LearningSettings ls;
  ls.controller = ControllerKind::tdilc;
  {
    const TrialRunner noisy(st, tr, Integrator::exact);
    LearningStep step(noisy, resolve_learning(st, tr, ls));
    REQUIRE_THROWS_WITH(converged_limit(step),
                        Catch::Contains("axis y has a measurement model: the limit is of the "
                                        "noise-free iteration"));
  }
  st.y.measurement = Measurement{};
  const TrialRunner runner(st, tr, Integrator::exact);
  LearningStep step(runner, resolve_learning(st, tr, ls));
  Tables start = step.zero_tables();
  start[0].resize(3);
  REQUIRE_THROWS_WITH(
      converged_limit(step, {}, &start),
      Catch::Contains("start table x has 3 entries: expected " + std::to_string(tr.size())));
  LimitOptions bad;
  bad.tolerance = 0.0;
  REQUIRE_THROWS_WITH(converged_limit(step, bad),
                      Catch::Contains("limit tolerance 0: expected 0 < tolerance < 1"));
  bad = {};
  bad.anderson.memory = -1;
  REQUIRE_THROWS_WITH(converged_limit(step, bad), Catch::Contains("Anderson memory -1"));
}
