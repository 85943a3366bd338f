#pragma once
// Where the tuner's evaluations run. The search asks the pool for evaluations (one at a time
// from each of its workers, or a batch of independent ones) instead of calling the evaluator
// itself, so that the same search runs on threads of this process (ThreadedEvaluationPool, the
// default) or on the ranks of an MPI job (the optional pdilc::mpi component). A pool changes
// where an evaluation runs, never its value: Evaluator::evaluate is a pure function of its
// candidate, so a fixed seed and evaluation budget give the same search on any pool.
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "pdilc/tuning/evaluator.hpp"

namespace pdilc {

class EvaluationPool {
 public:
  virtual ~EvaluationPool() = default;
  // How many evaluations run at once: the search runs that many workers.
  virtual int concurrency() const = 0;
  // ev.evaluate(c), wherever the pool runs it. Thread-safe (up to concurrency() callers at
  // once, and more: they wait); throws what the evaluation threw.
  virtual Evaluation evaluate(const Evaluator& ev, const TuneCandidate& c) = 0;

  // Runs f(0), ..., f(count - 1) on concurrency() threads of this process, each index once
  // (parallel_for: f must not throw).
  void for_each(std::size_t count, const std::function<void(std::size_t)>& f);
  // The evaluations of independent candidates, in their order; nullopt where the evaluation
  // threw.
  std::vector<std::optional<Evaluation>> evaluate_all(const Evaluator& ev,
                                                      const std::vector<TuneCandidate>& cs);
};

// The evaluations on `threads` threads of this process.
class ThreadedEvaluationPool final : public EvaluationPool {
 public:
  explicit ThreadedEvaluationPool(int threads) : threads_(threads) {}
  int concurrency() const override { return threads_; }
  Evaluation evaluate(const Evaluator& ev, const TuneCandidate& c) override {
    return ev.evaluate(c);
  }

 private:
  int threads_;
};

}  // namespace pdilc
