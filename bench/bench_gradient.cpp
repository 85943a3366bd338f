// The exact gradient of the learning limit's contour RMS (limit_gradient: the limit solved by
// GMRES, one adjoint solve per axis) against the limit alone (converged_limit, as the tuner
// evaluates it), on a triangle of 6000 samples, both axes, at the demo's tuned point: what a
// gradient costs a local search, in units of one objective evaluation's limit. With the peak
// |u| gradients (one more adjoint solve per axis) for the constraints.
#include <benchmark/benchmark.h>

#include <cmath>

#include "bench_trajectories.hpp"
#include "pdilc/analysis/limit_gradient.hpp"
#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;
using pdilc::bench::triangle_6000;

namespace {

// The demo's tuned point (README, "What the demo shows", step 3): PDILC, parallel, m = 1.
LearningStep tuned_step() {
  Stage st = builtin_paper_stage();
  st.x.feedback = {1.22, 0.454, 0.374};
  st.y.feedback = {39.5, 0.183, 4.96};
  LearningSettings s;
  s.controller = ControllerKind::pdilc;
  s.gains_x = PidGains{0.0462, 0.1, 0.0603};
  s.gains_y = PidGains{1.79, 0.05, 0.0451};
  s.q = QFilterSpec::parse("lowpass:2:1.107");
  const Trajectory tr = triangle_6000(st);
  return LearningStep(TrialRunner(st, tr, Integrator::exact), resolve_learning(st, tr, s));
}

// state.range(0): the solves' tolerance, 10^-range.
void gradient(benchmark::State& state, bool u_peak) {
  LearningStep step = tuned_step();
  LimitGradientOptions o;
  o.u_peak = u_peak;
  o.tolerance = std::pow(10.0, -static_cast<double>(state.range(0)));
  LimitGradient g;
  for (auto _ : state) {
    g = limit_gradient(step, o);
    double sink = g.gradient.cutoff_hz;
    benchmark::DoNotOptimize(sink);
  }
  if (!g.solved) state.SkipWithError(("gradient not solved: " + g.message).c_str());
  state.counters["applications"] = g.applications;
  state.counters["rms_contour_um"] = g.rms_contour;
}

void BM_LimitGradient(benchmark::State& s) { gradient(s, false); }
void BM_LimitGradientWithPeakInput(benchmark::State& s) { gradient(s, true); }

void BM_LimitOnly(benchmark::State& state) {
  LearningStep step = tuned_step();
  LimitOptions lo;
  lo.keep_trial = false;  // as the tuner calls it
  LearningLimit lim;
  for (auto _ : state) {
    lim = converged_limit(step, lo);
    double sink = lim.rms_contour;
    benchmark::DoNotOptimize(sink);
  }
  state.counters["trial_maps"] = lim.trial_maps;
  state.counters["rms_contour_um"] = lim.rms_contour;
}

}  // namespace

BENCHMARK(BM_LimitGradient)->Arg(6)->Arg(8)->Arg(10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LimitGradientWithPeakInput)->Arg(8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LimitOnly)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
