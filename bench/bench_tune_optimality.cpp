// Evidence of optimality: the default `pdilc tune` (nothing else: seed 1, its evaluation
// budget) against the best of ten seeds at ten times that budget, on the built-in triangle.
// The gap is what the default search leaves on the table (docs/tuning.md). One iteration each;
// the ten long searches take ~100x the default's time: run it on free cores, e.g.
//   build/bench_tune_optimality --benchmark_filter='/10/10'
// Arguments: (seeds, budget factor, controller 0 = pdilc, 1 = tdilc). The time budget is lifted
// for the long searches (they stop at their evaluation budget), so the load on the machine
// changes their wall time, not their result.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/tune_scenario.hpp"

using namespace pdilc;

static void BM_TuneOptimalityGap(benchmark::State& state) {
  const int seeds = static_cast<int>(state.range(0));
  const long factor = state.range(1);
  TuneScenario sc;
  sc.controller = state.range(2) == 0 ? "pdilc" : "tdilc";
  const Stage& st = builtin_paper_stage();
  double def = 0.0, best = 1e300, worst = 0.0, def_s = 0.0;
  long def_evals = 0;
  unsigned best_seed = 0;
  for (auto _ : state) {
    const TuneRequest req = make_tune_request(sc, st);
    const TuneOutcome d = run_tune(req);
    def = d.search.best.objective, def_s = d.seconds, def_evals = d.search.evaluations;
    for (int k = 1; k <= seeds; ++k) {
      TuneRequest r = req;
      r.settings.seed = static_cast<unsigned>(k);
      r.settings.max_evals = req.settings.max_evals * factor;
      r.settings.max_time_s = 1e6;
      const TuneOutcome o = run_tune(r);
      if (o.search.best.feasible() && o.search.best.objective < best)
        best = o.search.best.objective, best_seed = r.settings.seed;
      worst = std::max(worst, o.search.best.objective);
    }
  }
  state.counters["default_um"] = def;
  state.counters["default_s"] = def_s;
  state.counters["default_evals"] = static_cast<double>(def_evals);
  state.counters["best_um"] = best;
  state.counters["best_seed"] = best_seed;
  state.counters["worst_long_um"] = worst;
  state.counters["gap_percent"] = 100.0 * (def - best) / best;
}
BENCHMARK(BM_TuneOptimalityGap)
    ->Args({10, 10, 0})
    ->Args({10, 10, 1})
    ->Args({3, 3, 0})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();
BENCHMARK_MAIN();
