// The reference laws' and cross-coupled ILC's own costs on the built-in triangle (N = 6107):
// the norm-optimal law's Riccati recursion (once per setup) and its per-trial passes, the lifted
// loop norm that bounds the adjoint step, the tune report's reference rows, and the coupled
// convergence analysis of CCILC. One learning iteration of each law is in bench_learning.cpp.
#include <benchmark/benchmark.h>

#include "pdilc/analysis/coupled_convergence.hpp"
#include "pdilc/learning/norm_optimal.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/reference_laws.hpp"

using namespace pdilc;

namespace {

const Trajectory& triangle() {
  static const Trajectory tr = make_trajectory("triangle", builtin_paper_stage().ts_s);
  return tr;
}

LoopModel x_model() {
  const Stage& st = builtin_paper_stage();
  return LoopModel(AxisLoop::from_axis(st.x, st.ts_s, "x"), Architecture::parallel,
                   triangle().size());
}

void BM_NormOptimalRiccati(benchmark::State& state) {
  const LoopModel m = x_model();
  for (auto _ : state) benchmark::DoNotOptimize(NormOptimalLaw(m, 1e-3).weight());
}

void BM_NormOptimalIncrement(benchmark::State& state) {
  const LoopModel m = x_model();
  const NormOptimalLaw law(m, 1e-3);
  std::vector<double> e(m.samples(), 1.0), d(m.samples());
  for (auto _ : state) {
    law.increment(e.data(), d.data());
    benchmark::DoNotOptimize(d[0]);
  }
}

void BM_LoopNorm(benchmark::State& state) {
  const LoopModel m = x_model();
  for (auto _ : state) benchmark::DoNotOptimize(lifted_loop_norm(m).norm);
}

void BM_ReferenceRows(benchmark::State& state) {
  const Stage& st = builtin_paper_stage();
  const TrialRunner runner(st, triangle(), Integrator::exact);
  const QFilterSpec q = QFilterSpec::parse("lowpass:2:1");
  for (auto _ : state)
    benchmark::DoNotOptimize(reference_rows(st, runner, Architecture::parallel, q).size());
}

void BM_CoupledAnalysis(benchmark::State& state) {
  const Stage& st = builtin_paper_stage();
  LearningSettings ls;
  ls.controller = ControllerKind::ccilc;
  ls.q = QFilterSpec::parse(state.range(0) == 0 ? "none" : "lowpass:2:1");
  const LearningSetup s = resolve_learning(st, triangle(), ls);
  const ContourReference ref = make_contour_reference(triangle());
  const AxisLoop lx = AxisLoop::from_axis(st.x, st.ts_s, "x");
  const AxisLoop ly = AxisLoop::from_axis(st.y, st.ts_s, "y");
  for (auto _ : state) benchmark::DoNotOptimize(analyze_coupled(lx, ly, s, ref).norm2);
  state.SetLabel(state.range(0) == 0 ? "Q = none (rho by structure)"
                                     : "lowpass:2:1 (rho by Arnoldi)");
}

}  // namespace

BENCHMARK(BM_NormOptimalRiccati)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NormOptimalIncrement)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoopNorm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReferenceRows)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CoupledAnalysis)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
