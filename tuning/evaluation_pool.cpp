#include "pdilc/tuning/evaluation_pool.hpp"

#include "pdilc/base/parallel_for.hpp"

namespace pdilc {

void EvaluationPool::for_each(std::size_t count, const std::function<void(std::size_t)>& f) {
  parallel_for(count, concurrency(), f);
}

std::vector<std::optional<Evaluation>> EvaluationPool::evaluate_all(
    const Evaluator& ev, const std::vector<TuneCandidate>& cs) {
  std::vector<std::optional<Evaluation>> out(cs.size());
  for_each(cs.size(), [&](std::size_t i) {
    try {
      out[i] = evaluate(ev, cs[i]);
    } catch (const std::exception&) {
      out[i].reset();  // the caller decides what an unusable point is
    }
  });
  return out;
}

}  // namespace pdilc
