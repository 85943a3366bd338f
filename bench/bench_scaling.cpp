// Cost against the trial length (docs/performance.md, "Scaling with the trial length"): the long
// path (bench_long_path.hpp) of 6 s, 60 s and 600 s at 1 kHz (6001, 60 001, 600 001 samples) at
// one TDILC point with a zero-phase low-pass Q, for
//  - simulate: 50 learning iterations of both axes (`pdilc simulate --iterations 50`),
//  - the learning limit (eq. (24), the tuner's objective),
//  - the convergence analysis of both axes (`pdilc analyze`: rho, sigma, the frequency bound),
//  - one evaluation of the tuner (constraints and objective at one candidate).
// The goal: the analysis at 10x N within 12x its cost. Each row runs once (600 001 samples of
// 50 trials is seconds of work): read the real time.
#include <benchmark/benchmark.h>

#include "bench_long_path.hpp"
#include "pdilc/analysis/convergence.hpp"
#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/evaluator.hpp"

using namespace pdilc;

namespace {

// The tuned TDILC point of the 6 s path (parallel, m = 1, Q = lowpass:2:4.6536).
struct Point {
  Stage stage = builtin_paper_stage();
  LearningSettings settings;
  Trajectory path;
  explicit Point(double seconds) {
    stage.x.feedback = {24.248, 0.79189, 1.7833};
    stage.y.feedback = {60.0, 4.5099, 5.0};
    settings.controller = ControllerKind::tdilc;
    settings.gains_x = PidGains{1.2544, 0.1, 5.5549e-05};
    settings.gains_y = PidGains{2.0, 0.05, 0.00060621};
    settings.q = QFilterSpec::parse("lowpass:2:4.6536");
    path = bench::long_path(seconds, stage.ts_s);
  }
  LearningSetup setup() const { return resolve_learning(stage, path, settings); }
  AxisLoop loop(int axis) const {
    return AxisLoop::from_axis(stage.axis(axis), stage.ts_s, Stage::axis_name(axis));
  }
};

double seconds_of(const benchmark::State& state) { return static_cast<double>(state.range(0)); }

void BM_Simulate50(benchmark::State& state) {
  const Point p(seconds_of(state));
  Point q = p;
  q.settings.iterations = 50;
  const LearningSetup s = q.setup();
  RunOptions o;
  o.contour_each_iteration = false;
  double rms = 0.0;
  for (auto _ : state) {
    const LearningRun run = run_learning(TrialRunner(p.stage, p.path, Integrator::exact), s, o);
    // DoNotOptimize on a copy (Google Benchmark 1.7.1 garbles the counter otherwise).
    double sink = run.final_record().rms_contour;
    benchmark::DoNotOptimize(sink);
    rms = sink;
  }
  state.counters["samples"] = static_cast<double>(p.path.size());
  state.counters["rms_contour_um"] = rms;
}

void BM_Limit(benchmark::State& state) {
  const Point p(seconds_of(state));
  LearningStep step(TrialRunner(p.stage, p.path, Integrator::exact), p.setup());
  LimitOptions lo;
  lo.keep_trial = false;  // as the tuner calls it
  LearningLimit lim;
  for (auto _ : state) {
    lim = converged_limit(step, lo);
    double sink = lim.rms_contour;
    benchmark::DoNotOptimize(sink);
  }
  if (!lim.solved) state.SkipWithError(("limit not solved: " + lim.message).c_str());
  state.counters["trial_maps"] = lim.trial_maps;
  state.counters["rms_contour_um"] = lim.rms_contour;
}

// Arg 1: 0 everything (the CLI's numbers), 1 rho only, 2 sigma only, 3 the frequency bound only,
// 4 everything with Arnoldi from a random start instead of sigma's singular vectors, 5 everything
// with Arnoldi at every dimension (the analysis before its long-trial rule).
void BM_Analysis(benchmark::State& state) {
  const Point p(seconds_of(state));
  const LearningSetup s = p.setup();
  AnalysisOptions o;
  const auto part = state.range(1);
  o.spectral_radius = part != 2 && part != 3;
  o.norm2 = part != 1 && part != 3;
  o.frequency = part != 1 && part != 2;
  o.rho_warm_start = part != 4;
  if (part == 5) o.rho_arnoldi_dimension = 1u << 30;
  ConvergenceReport r;
  for (auto _ : state) {
    r = analyze_convergence(p.loop(0), p.loop(1), s, p.path.size(), o);
    benchmark::DoNotOptimize(r);
  }
  for (int a = 0; a < 2; ++a) {
    const std::string ax = a ? "y_" : "x_";
    state.counters[ax + "rho"] = r.axes[a].spectral_radius;
    state.counters[ax + "rho_reliable"] = r.axes[a].rho_reliable;
    state.counters[ax + "sigma"] = r.axes[a].norm2;
    state.counters[ax + "GtG"] = r.axes[a].norm2_applications;
    state.counters[ax + "arnoldi"] = r.axes[a].rho_applications;
  }
}

void BM_TuneEvaluation(benchmark::State& state) {
  const Point p(seconds_of(state));
  TuneSettings ts;
  ts.controller = ControllerKind::tdilc;
  ts.leads = {1};
  ts.architectures = {Architecture::parallel};
  const Evaluator ev({p.stage}, p.path, ts);
  TuneCandidate c;
  for (int a = 0; a < 2; ++a) c.feedback[a] = p.stage.axis(a).feedback;
  c.learning[0] = *p.settings.gains_x;
  c.learning[1] = *p.settings.gains_y;
  c.q_cutoff_hz = 4.6536;
  Evaluation e;
  for (auto _ : state) {
    e = ev.evaluate(c);
    benchmark::DoNotOptimize(e);
  }
  state.counters["objective_um"] = e.objective;
  state.counters["feasible"] = e.feasible();
}

void lengths(benchmark::internal::Benchmark* b) {
  for (int s : {6, 60, 600}) b->Args({s});
}
void analysis_lengths(benchmark::internal::Benchmark* b) {
  for (int part : {0, 1, 2, 3, 4})
    for (int s : {6, 60, 600}) b->Args({s, part});
  for (int s : {6, 60}) b->Args({s, 5});
}

}  // namespace

BENCHMARK(BM_Simulate50)
    ->Apply(lengths)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Limit)->Apply(lengths)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Analysis)
    ->Apply(analysis_lengths)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TuneEvaluation)
    ->Apply(lengths)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
