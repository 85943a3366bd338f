#include "pdilc/mpi/mpi_pool.hpp"

// The C API only: the deprecated C++ bindings are not used (and do not compile -Wextra clean).
#define OMPI_SKIP_MPICXX 1
#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <thread>

#include "pdilc/base/error.hpp"
#include "pdilc/mpi/evaluation_wire.hpp"

namespace pdilc {
namespace {

enum Tag { kJob = 1, kResult = 2, kEvaluationError = 3, kFailed = 4, kStop = 5 };

using Clock = std::chrono::steady_clock;

// A reply's wait: 50 µs between polls costs < 0.5 % of a 10 ms evaluation.
constexpr auto kPoll = std::chrono::microseconds(50);
// An idle server polls every 50 µs for its first 20 ms idle, then every 1 ms (rank 0's
// sequential phases take seconds: a 1 ms sleep keeps an idle rank's core free).
constexpr auto kIdlePoll = std::chrono::milliseconds(1);
constexpr auto kBusyWindow = std::chrono::milliseconds(20);

std::vector<double> receive_numbers(int source, int tag) {
  MPI_Status st;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_DOUBLE, &n);
  std::vector<double> m(static_cast<std::size_t>(n));
  MPI_Recv(m.data(), n, MPI_DOUBLE, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return m;
}

void send_text(const std::string& s, int dest, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

void send_numbers(const std::vector<double>& m, int dest, int tag) {
  MPI_Send(m.data(), static_cast<int>(m.size()), MPI_DOUBLE, dest, tag, MPI_COMM_WORLD);
}

}  // namespace

std::string receive_text(int source, int tag) {
  MPI_Status st;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return s;
}

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

MpiSession::MpiSession() {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    fail("MPI: the library does not allow calls from several threads (MPI_THREAD_SERIALIZED)");
  }
}

MpiSession::~MpiSession() { MPI_Finalize(); }

MpiEvaluationPool::MpiEvaluationPool(const MpiSession& session, const std::atomic<bool>* interrupt)
    : size_(session.size()), interrupt_(interrupt) {
  require(session.rank() == 0, "MpiEvaluationPool: on rank 0 only");
  // Other ranks first: the calling thread then waits, leaving this rank's core to the
  // search's own work (the local phase's gradients).
  for (int r = 0; r < size_; ++r) free_.push_back(r);
}

MpiEvaluationPool::~MpiEvaluationPool() { stop(); }

std::string MpiEvaluationPool::failure() const {
  std::lock_guard<std::mutex> l(slots_m_);
  return failure_;
}

int MpiEvaluationPool::acquire() {
  std::unique_lock<std::mutex> l(slots_m_);
  slots_cv_.wait(l, [&] { return !free_.empty(); });
  const int slot = free_.back();  // the highest rank free
  free_.pop_back();
  return slot;
}

void MpiEvaluationPool::release(int slot, bool usable) {
  {
    std::lock_guard<std::mutex> l(slots_m_);
    if (usable) free_.insert(free_.begin(), slot);
    // A failed rank is never used again; this rank (0) always remains, so callers never wait
    // for a slot that cannot come.
  }
  slots_cv_.notify_one();
}

Evaluation MpiEvaluationPool::evaluate(const Evaluator& ev, const TuneCandidate& c) {
  if (interrupt_ && interrupt_->load()) stop_ = true;
  const int slot = acquire();
  if (slot == 0) {
    struct Release {
      MpiEvaluationPool* p;
      ~Release() { p->release(0, true); }
    } release_on_exit{this};
    return ev.evaluate(c);
  }
  bool usable = true;
  try {
    Evaluation e = remote(slot, ev, c);
    release(slot, true);
    return e;
  } catch (const Error&) {  // the rank failed (remote() recorded why)
    usable = false;
    release(slot, usable);
    throw;
  } catch (...) {  // the evaluation itself threw: the rank is fine
    release(slot, usable);
    throw;
  }
}

Evaluation MpiEvaluationPool::remote(int rank, const Evaluator& ev, const TuneCandidate& c) {
  {
    std::lock_guard<std::mutex> l(mpi_);
    require(!stopped_, "MPI: the evaluation pool was stopped");
    send_numbers(pack_job(EvaluatorKey::of(ev), c), rank, kJob);
  }
  for (;;) {
    {
      std::lock_guard<std::mutex> l(mpi_);
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(rank, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
      if (flag) {
        std::string text;
        if (st.MPI_TAG == kResult) {
          const std::vector<double> m = receive_numbers(rank, kResult);
          try {
            return unpack_evaluation(m);
          } catch (const Error& e) {
            text = e.what();
          }
        } else {
          text = receive_text(rank, st.MPI_TAG);
          if (st.MPI_TAG == kEvaluationError) throw std::runtime_error(text);
        }
        const std::string why = "MPI rank " + std::to_string(rank) + ": " + text;
        {
          std::lock_guard<std::mutex> s(slots_m_);
          if (failure_.empty()) failure_ = why;
        }
        stop_ = true;
        fail(why);
      }
    }
    std::this_thread::sleep_for(kPoll);
  }
}

void MpiEvaluationPool::stop() {
  std::lock_guard<std::mutex> l(mpi_);
  if (stopped_) return;
  stopped_ = true;
  for (int r = 1; r < size_; ++r) MPI_Send(nullptr, 0, MPI_CHAR, r, kStop, MPI_COMM_WORLD);
}

void serve_evaluations(const MpiSession& session, const TuneRequest& request) {
  require(session.rank() > 0, "serve_evaluations: on ranks 1.. only");
  const std::vector<Stage> plants = tune_plants(request);
  std::map<EvaluatorKey, std::unique_ptr<Evaluator>> evaluators;
  auto last_job = Clock::now();
  for (;;) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      std::this_thread::sleep_for(Clock::now() - last_job < kBusyWindow ? kPoll : kIdlePoll);
      continue;
    }
    if (st.MPI_TAG == kStop) {
      MPI_Recv(nullptr, 0, MPI_CHAR, 0, kStop, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return;
    }
    const std::vector<double> job = receive_numbers(0, st.MPI_TAG);
    const Evaluator* ev = nullptr;
    TuneCandidate c;
    try {
      require(st.MPI_TAG == kJob, "MPI: unexpected message tag ", st.MPI_TAG, " from rank 0");
      EvaluatorKey key;
      unpack_job(job, key, c);
      auto& slot = evaluators[key];
      if (!slot) {
        require(key.plants <= plants.size(), "MPI: a job for ", key.plants,
                " plants, the request has ", plants.size());
        const std::vector<Stage> some(plants.begin(),
                                      plants.begin() + static_cast<long>(key.plants));
        slot =
            std::make_unique<Evaluator>(some, request.trajectory, key.settings(request.settings));
      }
      ev = slot.get();
    } catch (const std::exception& e) {
      send_text(e.what(), 0, kFailed);
      continue;
    }
    try {
      send_numbers(pack_evaluation(ev->evaluate(c)), 0, kResult);
    } catch (const std::exception& e) {
      send_text(e.what(), 0, kEvaluationError);
    }
    last_job = Clock::now();
  }
}

}  // namespace pdilc
