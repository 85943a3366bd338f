// rho of a non-triangular G on long trials: above AnalysisOptions::rho_arnoldi_dimension, sigma < 1
// bounds rho without Arnoldi; Arnoldi's warm start from sigma's singular vectors finds the same
// eigenvalue as a random start. The references are dense eigenvalues of the operator's matrix
// (the operator itself equals the independently built G: convergence_test.cpp).
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>

#include "pdilc/analysis/convergence.hpp"
#include "pdilc/analysis/krylov.hpp"
#include "pdilc/analysis/lifted_operator.hpp"
#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;

namespace {

// A TDILC point whose zero-phase low-pass Q makes G full and sigma < 1 (the tuned point of a
// long path: stiff feedback, learning with a lead of one sample).
struct LowpassPoint {
  Stage stage = builtin_paper_stage();
  LearningSetup setup;
  LowpassPoint() {
    stage.x.feedback = {24.248, 0.79189, 1.7833};
    stage.y.feedback = {60.0, 4.5099, 5.0};
    LearningSettings s;
    s.controller = ControllerKind::tdilc;
    s.gains_x = PidGains{1.2544, 0.1, 5.5549e-05};
    s.gains_y = PidGains{2.0, 0.05, 0.00060621};
    s.q = QFilterSpec::parse("lowpass:2:4.6536");
    setup = resolve_learning(stage, make_trajectory("triangle", stage.ts_s), s);
  }
  AxisLoop loop(int axis) const {
    return AxisLoop::from_axis(stage.axis(axis), stage.ts_s, Stage::axis_name(axis));
  }
};

double dense_rho_of(const AxisLoop& loop, const LearningSetup& s, int axis, std::size_t N) {
  LiftedIteration it(loop, s, axis, N);
  Eigen::EigenSolver<Eigen::MatrixXd> es(dense_iteration_matrix(it), false);
  REQUIRE(es.info() == Eigen::Success);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("above rho_arnoldi_dimension, sigma < 1 bounds rho without Arnoldi",
          "[convergence][long]") {
  const LowpassPoint p;
  const std::size_t N = 700;
  for (int axis : {0, 1}) {
    const AxisLoop loop = p.loop(axis);
    const double rho = dense_rho_of(loop, p.setup, axis, N);
    AnalysisOptions o;
    o.dense_always = 100;  // Krylov methods at N = 700, as on a long trial
    const AxisConvergence full = analyze_axis(loop, p.setup, axis, N, o);
    REQUIRE(full.rho_method == RhoMethod::arnoldi);
    REQUIRE(full.spectral_radius == Approx(rho).epsilon(1e-8));
    REQUIRE(full.rho_applications > 0);
    REQUIRE(full.norm2 < 1.0);
    REQUIRE(full.norm2 > rho);  // non-normal: the bound is not the eigenvalue

    o.rho_arnoldi_dimension = 500;
    const AxisConvergence lng = analyze_axis(loop, p.setup, axis, N, o);
    REQUIRE(lng.rho_method == RhoMethod::bound);
    REQUIRE_FALSE(lng.rho_reliable);
    REQUIRE(lng.rho_applications == 0);
    REQUIRE(lng.spectral_radius >= rho);
    REQUIRE(lng.spectral_radius == Approx(full.norm2).epsilon(1e-6));
    REQUIRE_THAT(lng.rho_note, Catch::Contains("exceeds 500") && Catch::Contains("rho <= "));
    REQUIRE(lng.asymptotically_stable);  // the verdict rests on sigma < 1
    REQUIRE(lng.monotonic == full.monotonic);

    // rho alone on a long trial: sigma is computed for the bound all the same.
    o.norm2 = false;
    const AxisConvergence alone = analyze_axis(loop, p.setup, axis, N, o);
    REQUIRE(alone.rho_method == RhoMethod::bound);
    REQUIRE(alone.rho_applications == 0);
    REQUIRE(alone.spectral_radius == Approx(full.norm2).epsilon(1e-5));
    REQUIRE(alone.norm2 == 0.0);  // not asked for: not reported
    REQUIRE(alone.asymptotically_stable);
  }
}

TEST_CASE("Arnoldi from sigma's singular vectors finds the eigenvalue a random start finds",
          "[convergence][long]") {
  const LowpassPoint p;
  const std::size_t N = 700;
  for (int axis : {0, 1}) {
    const AxisLoop loop = p.loop(axis);
    AnalysisOptions o;
    o.dense_always = 100;
    const AxisConvergence warm = analyze_axis(loop, p.setup, axis, N, o);
    o.rho_warm_start = false;
    const AxisConvergence cold = analyze_axis(loop, p.setup, axis, N, o);
    REQUIRE(warm.rho_method == RhoMethod::arnoldi);
    REQUIRE(cold.rho_method == RhoMethod::arnoldi);
    REQUIRE(warm.spectral_radius == Approx(cold.spectral_radius).epsilon(1e-9));
    REQUIRE(warm.spectral_radius == Approx(dense_rho_of(loop, p.setup, axis, N)).epsilon(1e-8));
  }
  // A start vector of the right size is used as given: Arnoldi from an eigenvector of a diagonal
  // map converges at once to its eigenvalue's modulus when that is the largest.
  LinearMap D;
  D.dim = 50;
  const auto diag = [](const double* v, double* out) {
    for (int i = 0; i < 50; ++i) out[i] = (i == 7 ? -0.9 : 0.5 * i / 50.0) * v[i];
  };
  D.apply = diag;
  D.apply_transpose = diag;
  std::vector<double> e7(50, 1e-3);
  e7[7] = 1.0;
  int apps = 0;
  REQUIRE(arnoldi_rho(D, false, 1e-12, 1000, apps, e7.data()) == Approx(0.9).epsilon(1e-10));
  REQUIRE(apps > 0);
}
