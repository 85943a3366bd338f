// The learning limit (converged_limit: Anderson acceleration of the trial-to-trial map), the
// tuner's objective, on a triangle of 6000 samples, both axes. The goals: <= 10 ms cold (from
// zero tables) and <= 3 ms warm (from the limit of a neighbouring point, as a local search
// step would start it) at the demo's tuned point; the paper's gains for comparison.
#include <benchmark/benchmark.h>

#include "bench_trajectories.hpp"
#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;
using pdilc::bench::triangle_6000;

namespace {

// The demo's tuned point (README, "What the demo shows", step 3): PDILC, parallel, m = 1.
struct Point {
  Stage stage;
  LearningSettings settings;
};

Point tuned_point(double learn_scale = 1.0) {
  Point p{builtin_paper_stage(), {}};
  p.stage.x.feedback = {1.22, 0.454, 0.374};
  p.stage.y.feedback = {39.5, 0.183, 4.96};
  p.settings.controller = ControllerKind::pdilc;
  p.settings.gains_x = PidGains{0.0462 * learn_scale, 0.1, 0.0603 * learn_scale};
  p.settings.gains_y = PidGains{1.79 * learn_scale, 0.05, 0.0451 * learn_scale};
  p.settings.q = QFilterSpec::parse("lowpass:2:1.107");
  return p;
}

Point paper_point() {
  Point p{builtin_paper_stage(), {}};
  p.settings.controller = ControllerKind::pdilc;
  p.settings.q = QFilterSpec::parse("lowpass:2:1");
  return p;
}

void limit(benchmark::State& state, const Point& p, const Tables* start) {
  const Trajectory tr = triangle_6000(p.stage);
  const LearningSetup setup = resolve_learning(p.stage, tr, p.settings);
  LearningStep step(TrialRunner(p.stage, tr, Integrator::exact), setup);
  LimitOptions lo;
  lo.keep_trial = false;  // as the tuner calls it
  LearningLimit lim;
  for (auto _ : state) {
    lim = converged_limit(step, lo, start);
    // DoNotOptimize on a copy: given lim.rms_contour itself, the counter below read back a
    // denormal garbage value here (Google Benchmark 1.7.1, GCC 12, -O3).
    double sink = lim.rms_contour;
    benchmark::DoNotOptimize(sink);
  }
  if (!lim.solved) state.SkipWithError(("limit not solved: " + lim.message).c_str());
  state.counters["trial_maps"] = lim.trial_maps;
  state.counters["rms_contour_um"] = lim.rms_contour;
  state.counters["samples"] = static_cast<double>(tr.size());
}

void BM_LimitTunedCold(benchmark::State& s) { limit(s, tuned_point(), nullptr); }

// Warm: from the limit of the point with learning gains 1 % smaller.
void BM_LimitTunedWarm(benchmark::State& s) {
  const Point near = tuned_point(0.99);
  const Trajectory tr = triangle_6000(near.stage);
  LearningStep step(TrialRunner(near.stage, tr, Integrator::exact),
                    resolve_learning(near.stage, tr, near.settings));
  const LearningLimit start = converged_limit(step);
  limit(s, tuned_point(), &start.learned);
}

void BM_LimitPaperCold(benchmark::State& s) { limit(s, paper_point(), nullptr); }

}  // namespace

BENCHMARK(BM_LimitTunedCold)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LimitTunedWarm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LimitPaperCold)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
