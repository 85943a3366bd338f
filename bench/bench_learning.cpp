// One learning iteration (both axes: trial + update) on the paper's stage, with and without the
// exact contour error, and the whole `pdilc reproduce` computation. The goals: an
// iteration <= 0.1 ms without contour error and <= 0.2 ms with it on 6000 samples; reproduce
// (2 contours x 3 controllers x 200 iterations, no figures) <= 0.5 s.
#include <benchmark/benchmark.h>

#include "bench_trajectories.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/report/reproduce.hpp"

using namespace pdilc;
using pdilc::bench::triangle_6000;

namespace {

void learning_iterations(benchmark::State& state, ControllerKind kind, bool contour,
                         const std::string& law = "pd") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = triangle_6000(st);
  const TrialRunner runner(st, tr, Integrator::exact);
  LearningSettings ls;
  ls.controller = kind;
  ls.iterations = 200;
  ls.law = LawSpec::parse(law);
  const LearningSetup setup = resolve_learning(st, tr, ls);
  RunOptions ro;
  ro.contour_each_iteration = contour;
  ro.keep_first_trial = false;
  for (auto _ : state) {
    const LearningRun run = run_learning(runner, setup, ro);
    benchmark::DoNotOptimize(run.history.back());
  }
  // Per learning iteration (trial of both axes + update): 201 trials per run, the seconds per
  // trial shown as per_iteration (Google Benchmark prints it with its unit).
  state.counters["samples"] = static_cast<double>(tr.size());
  state.counters["per_iteration"] = benchmark::Counter(
      201.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_TdilcIteration(benchmark::State& s) {
  learning_iterations(s, ControllerKind::tdilc, false);
}
void BM_TdilcIterationWithContour(benchmark::State& s) {
  learning_iterations(s, ControllerKind::tdilc, true);
}
void BM_PdilcIteration(benchmark::State& s) {
  learning_iterations(s, ControllerKind::pdilc, false);
}
void BM_PdilcIterationWithContour(benchmark::State& s) {
  learning_iterations(s, ControllerKind::pdilc, true);
}

// The reference laws and cross-coupled ILC in the same trials (docs/learning.md).
void BM_NormOptimalIteration(benchmark::State& s) {
  learning_iterations(s, ControllerKind::tdilc, false, "norm-optimal:0.001");
}
void BM_AdjointIteration(benchmark::State& s) {
  learning_iterations(s, ControllerKind::tdilc, false, "adjoint:17,13");
}
void BM_CcilcIteration(benchmark::State& s) {
  learning_iterations(s, ControllerKind::ccilc, false);
}

// The exact contour RMS of one trial of the 6000-sample paper triangle: the feedback-only trial
// (arg 0) and the last of 200 TDILC iterations (arg 1). The paths that the learning loop really
// hands to the contour error (bench_contour uses synthetic ones).
void BM_ContourOfTrial(benchmark::State& state) {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = triangle_6000(st);
  const TrialRunner runner(st, tr, Integrator::exact);
  LearningSettings ls;
  ls.controller = ControllerKind::tdilc;
  ls.iterations = 200;
  const LearningRun run = run_learning(runner, resolve_learning(st, tr, ls));
  const TrialTrace& t = state.range(0) == 0 ? run.first : run.last;
  for (auto _ : state)
    benchmark::DoNotOptimize(runner.contour().exact_rms(t.x.y.data(), t.y.y.data()));
  state.counters["per_sample_ns"] = benchmark::Counter(
      static_cast<double>(tr.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(state.range(0) == 0 ? "feedback-only trial" : "after 200 TDILC iterations");
}

void BM_Reproduce(benchmark::State& state) {
  const Stage& st = builtin_paper_stage();
  ReproduceSettings rs;
  rs.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const ReproduceResult r = run_reproduce(st, rs);
    benchmark::DoNotOptimize(r.seconds);
  }
}

}  // namespace

BENCHMARK(BM_TdilcIteration)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TdilcIterationWithContour)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdilcIteration)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PdilcIterationWithContour)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NormOptimalIteration)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AdjointIteration)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CcilcIteration)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ContourOfTrial)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Reproduce)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
