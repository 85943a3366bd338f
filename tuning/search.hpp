#pragma once
// The tuner's search: a global stage (a low-discrepancy multi-start over the unit cube of the
// free parameters, for every enumerated architecture and lead) evaluated in parallel threads,
// then local refinements (NLopt COBYLA, which takes the constraints directly) from the best
// points, also in parallel. The best point is kept by the search itself (COBYLA may return its
// last point rather than its best). Deterministic for a seed and an evaluation budget; a time
// budget or Ctrl-C cuts it short and keeps the best point so far.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "pdilc/tuning/evaluation_pool.hpp"
#include "pdilc/tuning/evaluator.hpp"
#include "pdilc/tuning/parameter_space.hpp"

namespace pdilc {

enum class TuneTermination { completed, max_evals, max_time, interrupted };
const char* to_string(TuneTermination t);

struct SearchStatus {
  long evaluations = 0;
  double elapsed_s = 0.0, budget_s = 0.0;
  double best_objective = 0.0;
  bool best_feasible = false;
  std::string phase;
};

struct SearchResult {
  TuneTermination termination = TuneTermination::completed;
  Evaluation best;
  bool found_feasible = false;
  long evaluations = 0;
  long feasible_evaluations = 0;
  double seconds = 0.0;
  std::string message;
  // The constraint most evaluations violated, for "every point is infeasible" messages.
  std::string most_violated;
  std::string summary() const;
};

// Halton points (bases: the first primes) with a Cranley-Patterson shift drawn from `seed`.
std::vector<std::vector<double>> halton_points(std::size_t count, std::size_t dimension,
                                               unsigned seed);

// `stop` is polled: setting it (Ctrl-C) ends the search with the best point so far. `pool`:
// where the evaluations run (null: the settings' threads of this process).
SearchResult run_search(const Evaluator& evaluator, const ParameterSpace& space,
                        const TuneCandidate& base, const std::atomic<bool>* stop = nullptr,
                        const std::function<void(const SearchStatus&)>& progress = {},
                        EvaluationPool* pool = nullptr);

// A local search from `start` alone, in its architecture and lead, within the evaluator's
// budget: the search continued after its box was widened (tune.cpp).
SearchResult run_refinement(const Evaluator& evaluator, const ParameterSpace& space,
                            const TuneCandidate& start, const std::atomic<bool>* stop = nullptr,
                            const std::function<void(const SearchStatus&)>& progress = {},
                            EvaluationPool* pool = nullptr);

}  // namespace pdilc
