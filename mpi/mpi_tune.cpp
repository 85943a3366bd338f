#include "pdilc/mpi/mpi_tune.hpp"

// The C API only: the deprecated C++ bindings are not used (and do not compile -Wextra clean).
#define OMPI_SKIP_MPICXX 1
#include <mpi.h>

#include <cstdint>
#include <string>
#include <vector>

#include "pdilc/base/error.hpp"
#include "pdilc/mpi/evaluation_wire.hpp"
#include "pdilc/mpi/mpi_pool.hpp"

namespace pdilc {
namespace {

constexpr int kSetupError = 10;

}  // namespace

RankedTune run_tune_on_ranks(const MpiSession& session,
                             const std::function<TuneRequest()>& make_request,
                             const std::atomic<bool>* interrupt,
                             const std::function<void(const SearchStatus&)>& progress) {
  const int rank = session.rank(), size = session.size();
  TuneRequest req;
  std::string error;
  std::uint64_t mine[2] = {1, 0};  // built, digest
  try {
    req = make_request();
    // Each rank evaluates at least one point: more ranks than evaluations would idle.
    require(size <= req.settings.max_evals, "tune: ", size, " MPI ranks for --max-evals ",
            req.settings.max_evals, ": expected at most one rank per evaluation (mpirun -np ",
            req.settings.max_evals, " or fewer)");
    mine[1] = request_digest(req);
  } catch (const Error& e) {
    error = e.what();
    mine[0] = 0;
  }
  std::vector<std::uint64_t> all(2 * static_cast<std::size_t>(size));
  MPI_Allgather(mine, 2, MPI_UINT64_T, all.data(), 2, MPI_UINT64_T, MPI_COMM_WORLD);
  int failed = -1, differs = -1;
  for (int r = size - 1; r >= 0; --r) {
    if (all[2 * r] == 0) failed = r;
    if (all[2 * r] == 1 && all[0] == 1 && all[2 * r + 1] != all[1]) differs = r;
  }
  if (failed >= 0) {
    // The first rank that failed tells rank 0 why; rank 0 reports it.
    if (rank == failed && rank != 0)
      MPI_Send(error.data(), static_cast<int>(error.size()), MPI_CHAR, 0, kSetupError,
               MPI_COMM_WORLD);
    if (rank != 0) return {};
    if (failed == 0) fail(error);
    fail("MPI rank ", failed, ": ", receive_text(failed, kSetupError));
  }
  if (differs >= 0) {
    if (rank != 0) return {};
    fail("MPI rank ", differs,
         " built another tune than rank 0 (another stage, trajectory or options): every rank "
         "must read the same files with the same options");
  }
  if (rank != 0) {
    serve_evaluations(session, req);
    return {};
  }
  MpiEvaluationPool pool(session, interrupt);
  RankedTune out;
  try {
    out.outcome = run_tune(req, pool.stop_flag(), progress, &pool);
  } catch (const Error&) {
    pool.stop();
    if (!pool.failure().empty()) fail(pool.failure());
    throw;
  }
  pool.stop();
  // A rank that failed stopped the search: its result is not the run's.
  if (!pool.failure().empty()) fail(pool.failure());
  return out;
}

}  // namespace pdilc
