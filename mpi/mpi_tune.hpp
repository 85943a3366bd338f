#pragma once
// `pdilc tune` on the ranks of an MPI job: every rank builds the request from its own command
// line, the ranks agree that they can run (every rank's request built, the same on every rank,
// no more ranks than evaluations), then rank 0 runs the tune with its evaluations on all ranks
// (mpi_pool.hpp) while the others serve them. Only rank 0 reports: a failure on any rank
// becomes one error on rank 0 naming the rank, and the other ranks end silent with status 0.
// Rank 0's status is the job's: a rank that ended with status 1 first would make mpirun end
// the job, rank 0 with it, before rank 0 has printed its line.
#include <atomic>
#include <functional>
#include <optional>

#include "pdilc/mpi/mpi_pool.hpp"
#include "pdilc/tuning/tune.hpp"

namespace pdilc {

struct RankedTune {
  std::optional<TuneOutcome> outcome;  // rank 0; empty on the other ranks
};

// `make_request` runs on every rank (rank 0 may also prepare its report there); its
// pdilc::Error is that rank's failure. On rank 0 a failure anywhere throws pdilc::Error.
RankedTune run_tune_on_ranks(const MpiSession& session,
                             const std::function<TuneRequest()>& make_request,
                             const std::atomic<bool>* interrupt = nullptr,
                             const std::function<void(const SearchStatus&)>& progress = {});

}  // namespace pdilc
