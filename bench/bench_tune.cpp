// The whole `pdilc tune` on the paper's triangle scenario (PDILC, the converged objective, the
// evaluation budget of `pdilc demo`): the goal is <= 20 s on this 2-core machine. Arg 0: lead 1
// only (what the demo searches); arg 1: the default leads 1..50. One iteration each: a
// half-minute job, measured as a benchmark, never as a timed test.
#include <benchmark/benchmark.h>

#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/tune.hpp"

using namespace pdilc;

static void BM_TuneTrianglePdilc(benchmark::State& state) {
  const Stage& st = builtin_paper_stage();
  TuneRequest req;
  req.stage = st;
  req.trajectory = make_trajectory("triangle", st.ts_s);
  req.settings.controller = ControllerKind::pdilc;
  req.settings.max_evals = 1200;
  if (state.range(0) == 0) req.settings.leads = {1};
  LearningSettings probe;
  probe.controller = ControllerKind::pdilc;
  req.space = ParameterSpace::defaults(st, ControllerKind::pdilc,
                                       resolve_learning(st, req.trajectory, probe).step);
  double converged = 0.0, ratio = 0.0;
  long evals = 0;
  int lead = 0;
  for (auto _ : state) {
    const TuneOutcome o = run_tune(req);
    converged = o.tuned_limit.rms_contour;
    ratio = converged / o.baseline_limit.rms_contour;
    evals = o.search.evaluations;
    lead = o.search.best.candidate.lead;
  }
  state.counters["converged_um"] = converged;
  state.counters["tuned_over_paper"] = ratio;
  state.counters["evaluations"] = static_cast<double>(evals);
  state.counters["lead"] = lead;
}
BENCHMARK(BM_TuneTrianglePdilc)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK_MAIN();
