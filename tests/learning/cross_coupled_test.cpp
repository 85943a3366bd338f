// Cross-coupled ILC: the contour shares against the estimators of eqs. (10)-(15), CCILC with a
// zero coupling gain against TDILC, the contour error the coupling removes, and the bad inputs.
#include "pdilc/learning/cross_coupled.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "../cli_runner.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using pdilc::test::short_triangle;

TEST_CASE("CCILC contour shares are the estimators' contour errors times their gains",
          "[learning][ccilc]") {
  const Stage& st = builtin_paper_stage();
  const std::string traj = GENERATE("triangle", "parabola");
  const Trajectory tr = make_trajectory(traj, st.ts_s);
  const ContourReference ref = make_contour_reference(tr);
  const std::size_t n = tr.size();
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 5.0);
  std::vector<double> ex(n), ey(n), px(n), py(n);
  for (std::size_t k = 0; k < n; ++k) {
    ex[k] = g(rng), ey[k] = g(rng);
    px[k] = tr.x[k] - ex[k], py[k] = tr.y[k] - ey[k];
  }
  const ContourErrors est = ref.all(px.data(), py.data());
  struct Pair {
    ContourEstimator e;
    const std::vector<double>* eps;
  };
  for (const Pair& p : {Pair{ContourEstimator::koren_linear, &est.koren_linear},
                        Pair{ContourEstimator::koren_circular, &est.koren_circular},
                        Pair{ContourEstimator::yeh_hsu, &est.yeh_hsu}}) {
    std::vector<double> cx(n), cy(n), eps(n), gx(n), gy(n);
    contour_shares(ref, p.e, ex.data(), ey.data(), cx.data(), cy.data(), eps.data());
    ref.coupling_gains(p.e, ex.data(), ey.data(), gx.data(), gy.data());
    for (std::size_t k = 0; k < n; ++k) {
      REQUIRE(eps[k] == Approx((*p.eps)[k]).epsilon(1e-12).margin(1e-12));
      REQUIRE(cx[k] == Approx(gx[k] * eps[k]).epsilon(1e-14).margin(1e-14));
      REQUIRE(cy[k] == Approx(gy[k] * eps[k]).epsilon(1e-14).margin(1e-14));
    }
  }
  // On the triangle's straight legs Koren's linear gains are (-sin theta, cos theta) of the leg.
  std::vector<double> gx(n), gy(n);
  ref.coupling_gains(ContourEstimator::koren_linear, nullptr, nullptr, gx.data(), gy.data());
  if (traj == "triangle") {
    const std::size_t k = n / 4;  // on the rising leg, moving
    const double dx = tr.x[k + 1] - tr.x[k], dy = tr.y[k + 1] - tr.y[k];
    const double len = std::hypot(dx, dy);
    CHECK(gx[k] == Approx(-dy / len).epsilon(1e-12));
    CHECK(gy[k] == Approx(dx / len).epsilon(1e-12));
  }
}

namespace {

LearningSettings ccilc_settings(int iterations, const std::string& q) {
  LearningSettings ls;
  ls.controller = ControllerKind::ccilc;
  ls.iterations = iterations;
  ls.q = QFilterSpec::parse(q);
  return ls;
}

}  // namespace

TEST_CASE("CCILC with a zero coupling gain is TDILC", "[learning][ccilc]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  const TrialRunner runner(st, tr, Integrator::exact);
  const std::string q = GENERATE("none", "lowpass:2:5");
  const Architecture arch = GENERATE(Architecture::parallel, Architecture::serial);
  CAPTURE(q, to_string(arch));
  LearningSettings cc = ccilc_settings(25, q);
  cc.architecture = arch;
  cc.gains_contour = PidGains{0.0, 0.0, 0.0};
  LearningSettings td = cc;
  td.controller = ControllerKind::tdilc;
  td.gains_contour.reset();
  const LearningRun a = run_learning(runner, resolve_learning(st, tr, cc));
  const LearningRun b = run_learning(runner, resolve_learning(st, tr, td));
  REQUIRE(a.history.size() == b.history.size());
  for (std::size_t j = 0; j < a.history.size(); ++j) {
    REQUIRE(std::abs(a.history[j].rms_x - b.history[j].rms_x) <= 1e-12 * b.history[j].rms_x);
    REQUIRE(std::abs(a.history[j].rms_y - b.history[j].rms_y) <= 1e-12 * b.history[j].rms_y);
    REQUIRE(std::abs(a.history[j].rms_contour - b.history[j].rms_contour) <=
            1e-12 * b.history[j].rms_contour);
  }
  for (int ax = 0; ax < 2; ++ax) {
    REQUIRE(a.learned[ax].size() == b.learned[ax].size());
    double scale = 0.0, diff = 0.0;
    for (std::size_t k = 0; k < a.learned[ax].size(); ++k) {
      scale = std::max(scale, std::abs(b.learned[ax][k]));
      diff = std::max(diff, std::abs(a.learned[ax][k] - b.learned[ax][k]));
    }
    CHECK(diff <= 1e-12 * scale);
  }
  // ... and a non-zero coupling gain changes the run (the test above is not vacuous).
  cc.gains_contour = PidGains{0.2, 0.0, 0.0};
  const LearningRun c = run_learning(runner, resolve_learning(st, tr, cc));
  CHECK(std::abs(c.final_record().rms_contour - b.final_record().rms_contour) >
        1e-6 * b.final_record().rms_contour);
}

TEST_CASE("CCILC bad input", "[learning][ccilc][cli]") {
  const auto r1 = test::run_cli("simulate --controller tdilc --learn-contour 0.1,0,0");
  CHECK(r1.status == 1);
  CHECK(r1.err ==
        "pdilc: --learn-contour: only --controller ccilc has contour learning gains (not "
        "tdilc)\n");
  const auto r2 = test::run_cli("simulate --controller ccilc --coupling spline");
  CHECK(r2.status == 1);
  CHECK(r2.err == "pdilc: --coupling spline: expected linear, circular or vector\n");
  const auto r3 = test::run_cli("simulate --controller ccilc --learn-contour 0.1,x,0");
  CHECK(r3.status == 1);
  CHECK(r3.err == "pdilc: --learn-contour 0.1,x,0: \"x\" is not a number (expected KP,KI,KD)\n");
  // A contour gain whose eq. (20) coefficients overflow (Kd / Ts).
  const auto r4 = test::run_cli("simulate --controller ccilc --learn-contour 0,0,1e306");
  CHECK(r4.status == 1);
  CHECK(r4.err ==
        "pdilc: --learn-contour kp = 0, ki = 0, kd = 1e+306 with the learning step h = 0.001 s "
        "(Ts) give a_c = inf, b_c = -inf (eq. (20)): expected finite learning coefficients "
        "(smaller gains)\n");
}

TEST_CASE("CCILC's coupling measurably reduces the contour error", "[learning][ccilc]") {
  // The built-in triangle, Table 1's gains, the paper-compatible zero-phase low-pass Q (second
  // order, 1 Hz), 300 trials (both have settled to 0.3 %): the same per-axis learning, with and
  // without the contour term (the default contour gains, the mean of the axes' gains).
  // Measured: TDILC 1.174 µm, CCILC 0.956 µm.
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = make_trajectory("triangle", st.ts_s);
  const TrialRunner runner(st, tr, Integrator::exact);
  LearningSettings cc = ccilc_settings(300, "lowpass:2:1");
  LearningSettings td = cc;
  td.controller = ControllerKind::tdilc;
  const LearningRun a = run_learning(runner, resolve_learning(st, tr, cc));
  const LearningRun b = run_learning(runner, resolve_learning(st, tr, td));
  REQUIRE(a.status == RunStatus::completed);
  REQUIRE(b.status == RunStatus::completed);
  CHECK(a.final_record().rms_contour < 0.9 * b.final_record().rms_contour);
  // It trades axis error for contour error, as cross-coupled control does: x tracks worse.
  CHECK(a.final_record().rms_x > b.final_record().rms_x);
}
