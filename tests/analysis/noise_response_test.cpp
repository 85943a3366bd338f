// The stationary noise response of the learning iteration against what long noisy learning
// runs measure: after convergence, the mean of RMS^2 - RMS_limit^2 over 200 trials of each of
// three seeds is the noise's variance (the cross term averages out), TDILC and PDILC. One seed
// alone scatters by about 15 % on x: the learning's slow modes (rho ~ 0.98) keep a trial's
// noise for ~50 trials, so 200 trials hold only a few independent samples of them.
#include "pdilc/analysis/noise_response.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;

namespace {

// The tuned TDILC point of the built-in comparison (docs/learning.md).
Stage tuned_stage(double noise_um) {
  Stage st = builtin_paper_stage();
  st.x.feedback = PidGains{24.248, 0.79189, 1.7833};
  st.y.feedback = PidGains{60.0, 4.5099, 5.0};
  st.x.learning = PidGains{1.2544, 0.1, 5.5549e-05};
  st.y.learning = PidGains{2.0, 0.05, 0.00060621};
  for (int a = 0; a < 2; ++a) st.axis(a).measurement.noise_um = noise_um;
  return st;
}

AxisLoop loop_of(const Stage& st, int a) {
  AxisModel lin = st.axis(a);
  lin.measurement = Measurement{};
  return AxisLoop::from_axis(lin, st.ts_s, Stage::axis_name(a));
}

}  // namespace

TEST_CASE("the noise response equals the variance that long noisy learning runs measure",
          "[analysis][noise]") {
  const double sigma = 0.05;  // [µm]
  const ControllerKind kind = GENERATE(ControllerKind::tdilc, ControllerKind::pdilc);
  INFO(to_string(kind));
  const Stage noisy = tuned_stage(sigma), quiet = tuned_stage(0.0);
  const Trajectory tr = make_triangle(noisy.ts_s);
  LearningSettings ls;
  ls.controller = kind;
  ls.q = QFilterSpec::parse("lowpass:2:4.653608592542723");
  const LearningSetup setup = resolve_learning(quiet, tr, ls);
  // The deterministic limit.
  LearningStep step(TrialRunner(quiet, tr, Integrator::exact), setup);
  const LearningLimit lim = converged_limit(step);
  REQUIRE(lim.solved);
  double predicted[2];
  for (int a = 0; a < 2; ++a) {
    const NoiseResponse nr = noise_response(loop_of(quiet, a), setup, a, sigma);
    REQUIRE(nr.bounded);
    CHECK(nr.feedback_um2 > 0.0);
    CHECK(nr.learning_um2 > 0.0);
    predicted[a] = nr.variance_um2();
  }
  const ContourNoiseWeights w = contour_noise_weights(tr);
  const double predicted_c = w.wx * predicted[0] + w.wy * predicted[1];
  // Long noisy runs: 400 trials to converge (rho ~ 0.98: 0.98^400 ~ 3e-4 of the transient
  // left), then the mean over 200 trials, for three seeds.
  double vx = 0.0, vy = 0.0, vc = 0.0;
  int count = 0;
  for (std::uint64_t seed : {1u, 7u, 1234u}) {
    INFO("seed " << seed);
    Stage st = noisy;
    for (int a = 0; a < 2; ++a) st.axis(a).measurement.seed = seed;
    LearningSettings nls = ls;
    nls.iterations = 600;
    const LearningRun run =
        run_learning(TrialRunner(st, tr, Integrator::exact), resolve_learning(st, tr, nls));
    REQUIRE(run.status == RunStatus::completed);
    int trials = 0;
    for (const auto& h : run.history) {
      if (h.iteration <= 400) continue;
      vx += h.rms_x * h.rms_x - lim.rms_x * lim.rms_x;
      vy += h.rms_y * h.rms_y - lim.rms_y * lim.rms_y;
      vc += h.rms_contour * h.rms_contour - lim.rms_contour * lim.rms_contour;
      ++count, ++trials;
    }
    REQUIRE(trials == 200);
  }
  vx /= count, vy /= count, vc /= count;
  CHECK(vx == Approx(predicted[0]).epsilon(0.10));
  CHECK(vy == Approx(predicted[1]).epsilon(0.10));
  CHECK(vc == Approx(predicted_c).epsilon(0.10));
  // The noise is not negligible in these runs: the check is of the noise, not of the limit.
  CHECK(predicted_c > 0.02 * lim.rms_contour * lim.rms_contour);
}

TEST_CASE("without learning the noise response is the feedback loop's own", "[analysis][noise]") {
  // A first-order check independent of the learning: with the controller fb, the variance is
  // sigma^2 mean |T|^2, which is below sigma^2 for a loop whose |T| <= 1 mostly (and zero for
  // zero noise).
  const Stage st = tuned_stage(0.0);
  const Trajectory tr = make_triangle(st.ts_s);
  LearningSettings ls;
  ls.controller = ControllerKind::fb;
  const LearningSetup setup = resolve_learning(st, tr, ls);
  const NoiseResponse zero = noise_response(loop_of(st, 0), setup, 0, 0.0);
  CHECK(zero.variance_um2() == 0.0);
  const NoiseResponse nr = noise_response(loop_of(st, 0), setup, 0, 0.1);
  CHECK(nr.learning_um2 == 0.0);
  // The same integral on a 16x finer grid: the midpoint rule has converged.
  const NoiseResponse fine = noise_response(loop_of(st, 0), setup, 0, 0.1, 65536);
  CHECK(nr.feedback_um2 == Approx(fine.feedback_um2).epsilon(1e-3));
  CHECK_THROWS_WITH(noise_response(loop_of(st, 0), setup, 2, 0.1),
                    Catch::Contains("axis 2: expected 0 or 1"));
}

TEST_CASE("the contour's noise weights follow the path's direction", "[analysis][noise]") {
  Trajectory tr;
  tr.ts_s = 1e-3;
  for (int k = 0; k < 100; ++k) {
    tr.t.push_back(k * 1e-3);
    tr.x.push_back(k < 10 ? 0.0 : k - 10.0);  // rests, then moves along x only
    tr.y.push_back(0.0);
  }
  const ContourNoiseWeights w = contour_noise_weights(tr);
  // Along x, the normal is y: only y's noise is contour error.
  CHECK(w.wx == Approx(0.0).margin(1e-12));
  CHECK(w.wy == Approx(1.0));
  for (auto& y : tr.y) y = 0.0;
  for (std::size_t k = 0; k < tr.size(); ++k) tr.y[k] = tr.x[k];  // 45 degrees
  const ContourNoiseWeights d = contour_noise_weights(tr);
  CHECK(d.wx == Approx(0.5));
  CHECK(d.wy == Approx(0.5));
}
