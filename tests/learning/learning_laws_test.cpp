// The reference laws and cross-coupled ILC as LearningLaw implementations of the trial map: the
// law a setup runs, the CCILC map against eqs. (C1)-(C4) written out independently, the
// model-based map against its dense lifted form, and the bad inputs.
#include "pdilc/learning/learning_laws.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/learning/learning_run.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using pdilc::test::short_triangle;

namespace {

LearningSetup setup_of(const Trajectory& tr, ControllerKind c, const std::string& law = "pd",
                       const std::string& q = "none") {
  LearningSettings s;
  s.controller = c;
  s.law = LawSpec::parse(law);
  s.q = QFilterSpec::parse(q);
  s.coupling = ContourEstimator::koren_linear;
  return resolve_learning(builtin_paper_stage(), tr, s);
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

TEST_CASE("each setup runs its own law in the trial map", "[learning][step][ccilc][norm-optimal]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  const TrialRunner runner(st, tr, Integrator::exact);
  CHECK(LearningStep(runner, setup_of(tr, ControllerKind::tdilc)).law().name() == "pd-type");
  CHECK(LearningStep(runner, setup_of(tr, ControllerKind::pdilc)).law().name() == "pd-type");
  CHECK(LearningStep(runner, setup_of(tr, ControllerKind::ccilc)).law().name() == "cross-coupled");
  CHECK(
      LearningStep(runner, setup_of(tr, ControllerKind::tdilc, "norm-optimal:0.01")).law().name() ==
      "norm-optimal");
  CHECK(LearningStep(runner, setup_of(tr, ControllerKind::tdilc, "adjoint:10")).law().name() ==
        "adjoint");
}

TEST_CASE("the CCILC map is eqs. (C1)-(C4) on the trial's errors", "[learning][step][ccilc]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  const std::size_t n = tr.size();
  const TrialRunner runner(st, tr, Integrator::exact);
  const LearningSetup s = setup_of(tr, ControllerKind::ccilc);
  LearningStep step(runner, s);
  // A first trial with some learned signal, so that both axes' errors are not the feedback ones.
  Tables l = step.zero_tables(), next;
  for (std::size_t k = 0; k < n; ++k) {
    l[0][k] = 0.3 * std::sin(6.0 * k / n);
    l[1][k] = -0.2 * std::cos(4.0 * k / n);
  }
  TrialTrace trace;
  step.apply(l, next, trace, ContourMode::none);
  // Koren's linear gains from the reference chords alone: g = (-sin th, cos th) of r(k) -> r(k+1).
  const double ac = s.contour_coeffs.a, bc = s.contour_coeffs.b;
  REQUIRE(ac != 0.0);
  double worst = 0.0;
  for (int a = 0; a < 2; ++a) {
    const std::vector<double>& e = a == 0 ? trace.x.e : trace.y.e;
    const auto share = [&](std::size_t k) {
      const std::size_t k1 = std::min(k + 1, n - 1), k0 = k1 - 1;
      const double dx = tr.x[k1] - tr.x[k0], dy = tr.y[k1] - tr.y[k0], len = std::hypot(dx, dy);
      if (len == 0.0) return std::nan("");  // a rest: compared below only where moving
      const double gx = -dy / len, gy = dx / len;
      const double eps = gx * trace.x.e[k] + gy * trace.y.e[k];  // (C1)
      return (a == 0 ? gx : gy) * eps;                           // (C2)
    };
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double ci1 = share(i + 1), ci = share(i);
      if (std::isnan(ci1) || std::isnan(ci)) continue;
      const double v = l[a][i] + s.coeffs[a].a * e[i + 1] + s.coeffs[a].b * e[i] + ac * ci1 +
                       bc * ci;  // (C3), m = 1, Q = none (C4)
      worst = std::max(worst, std::abs(next[a][i] - v));
    }
  }
  CHECK(worst <= 1e-12 * std::max(max_abs(next[0]), max_abs(next[1])));
  // update() alone is the per-axis part: (C3) without the contour term.
  const CrossCoupledLaw& law = dynamic_cast<const CrossCoupledLaw&>(step.law());
  std::vector<double> alone(n);
  law.update(0, l[0].data(), trace.x.e.data(), n, alone.data());
  std::vector<double> td(n);
  learning_update(l[0].data(), trace.x.e.data(), n, 1, s.coeffs[0], QFilter(), td.data());
  CHECK(alone == td);
}

TEST_CASE("the model-based map is l + L e with the dense lifted L", "[learning][step][adjoint]") {
  // Adjoint law: L = gamma P^T, P the dense lifted loop from its Markov parameters.
  const Stage& st = builtin_paper_stage();
  TriangleSpec sp = default_triangle_spec();
  sp.motion.length_um = 6.0;
  sp.motion.speed_um_s = 30.0;
  sp.height_um = 3.0;
  sp.round_um = 0.5;
  const Trajectory tr = make_triangle(st.ts_s, sp);
  const std::size_t n = tr.size();
  REQUIRE(n <= 1000);  // dense P: small
  const TrialRunner runner(st, tr, Integrator::exact);
  const double gamma = 12.0;
  const LearningSetup s =
      setup_of(tr, ControllerKind::tdilc, "adjoint:" + std::to_string(gamma), "none");
  LearningStep step(runner, s);
  Tables l = step.zero_tables(), next;
  TrialTrace trace;
  step.apply(l, next, trace, ContourMode::none);
  for (int a = 0; a < 2; ++a) {
    const std::vector<double> h =
        markov_parameters(runner.axis(a).linear_loop(), Architecture::parallel,
                          static_cast<int>(n));  // h(1) .. h(n)
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t i = 1; i < n; ++i)
      for (std::size_t j = 0; j < i; ++j) P(i, j) = h[i - j - 1];  // y(i) = sum h(i-j) l(j)
    const std::vector<double>& e = a == 0 ? trace.x.e : trace.y.e;
    const Eigen::VectorXd d =
        gamma * P.transpose() * Eigen::Map<const Eigen::VectorXd>(e.data(), n);
    double worst = 0.0;
    for (std::size_t i = 0; i + 1 < n; ++i) worst = std::max(worst, std::abs(next[a][i] - d(i)));
    CHECK(worst <= 1e-10 * d.cwiseAbs().maxCoeff());
    CHECK(next[a][n - 1] == next[a][n - 2]);  // the last sample holds
  }
}

TEST_CASE("learning laws of the trial map: bad input", "[learning][step][bad-input]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  const TrialRunner runner(st, tr, Integrator::exact);
  CHECK_THROWS_WITH(ModelBasedLaw(setup_of(tr, ControllerKind::tdilc)),
                    "model-based learning law: the setup has law pd without a model-based law on "
                    "both axes (resolve_model_laws)");
  CHECK_THROWS_WITH(CrossCoupledLaw(runner, setup_of(tr, ControllerKind::tdilc)),
                    "cross-coupled learning law: controller tdilc: expected ccilc");
  const Trajectory longer = make_trajectory("triangle", st.ts_s);
  CHECK_THROWS_WITH(CrossCoupledLaw(runner, setup_of(longer, ControllerKind::ccilc)),
                    "cross-coupled learning law: the setup has " + std::to_string(longer.size()) +
                        " samples, the trajectory " + std::to_string(tr.size()));
}
