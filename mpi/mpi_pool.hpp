#pragma once
// The tuner's evaluations on the ranks of an MPI job (`mpirun -np K pdilc tune ...`). Rank 0
// runs the search; its pool hands each evaluation to a free rank (rank 0 itself among them) and
// waits for the result. Ranks 1..K-1 serve: they build the same request from the same command
// line, and evaluate the jobs rank 0 sends until it says stop. A job is a candidate and which of
// the search's evaluators to use (evaluation_wire.hpp); its result arrives bit for bit what this
// process would have computed, so the search is the threaded run's.
//
// Waiting is polling with short sleeps, not MPI's busy-waiting receive: an idle rank (rank 0's
// sequential phases, the report) would otherwise spin on a core the others need.
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <vector>

#include "pdilc/tuning/evaluation_pool.hpp"
#include "pdilc/tuning/tune.hpp"

namespace pdilc {

// Whether this process was started by an MPI launcher (OpenMPI's mpirun, or any PMI/PMIx one):
// only then does pdilc initialise MPI.
bool launched_by_mpirun();

// MPI initialised (calls serialized from several threads) for the session's lifetime.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

// Rank 0's pool: concurrency() is the number of ranks.
class MpiEvaluationPool final : public EvaluationPool {
 public:
  // `interrupt` (Ctrl-C) is forwarded to stop_flag().
  MpiEvaluationPool(const MpiSession& session, const std::atomic<bool>* interrupt);
  ~MpiEvaluationPool() override;
  int concurrency() const override { return size_; }
  Evaluation evaluate(const Evaluator& ev, const TuneCandidate& c) override;
  // Set once a rank failed (or the run was interrupted): the search's stop flag, so that a
  // failed rank ends the search at once.
  const std::atomic<bool>* stop_flag() const { return &stop_; }
  // The first rank's failure, "MPI rank R: ..." (empty: none).
  std::string failure() const;
  // Tells every serving rank to return. Once; the destructor does it too.
  void stop();

 private:
  int acquire();
  void release(int slot, bool usable);
  Evaluation remote(int rank, const Evaluator& ev, const TuneCandidate& c);

  int size_;
  const std::atomic<bool>* interrupt_;
  std::atomic<bool> stop_{false};
  std::mutex mpi_;  // MPI calls, one thread at a time
  mutable std::mutex slots_m_;
  std::condition_variable slots_cv_;
  std::vector<int> free_;  // ranks without a job (0: this one)
  std::string failure_;
  bool stopped_ = false;
};

// Ranks 1..K-1: evaluates rank 0's jobs with the evaluators of `request` until rank 0 says stop.
// A job that cannot be read (or an evaluator that cannot be made) is reported to rank 0 as this
// rank's failure; an exception inside an evaluation goes back as that evaluation's, exactly as
// the search would have caught it on a thread.
void serve_evaluations(const MpiSession& session, const TuneRequest& request);

// A text message of any length from `source` with `tag` (probe, size, receive), on
// MPI_COMM_WORLD.
std::string receive_text(int source, int tag);

}  // namespace pdilc
