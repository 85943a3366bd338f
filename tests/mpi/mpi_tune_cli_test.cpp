// `mpirun -np K pdilc tune`: the evaluations on MPI ranks give the threaded run's result, and a
// rank that cannot run, ranks that disagree, or more ranks than evaluations end the run with
// one line on rank 0 and exit status 1, nothing written.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/cli_runner.hpp"

using namespace pdilc;
using Catch::Contains;

namespace {

// mpirun with `ranks`: each entry the pdilc arguments of one rank (MPMD: rank r runs the r-th
// command line), or of the program `programs[r]` where one is given. -q: mpirun's own banner
// about a non-zero exit status is not pdilc's output.
test::CliResult mpirun(const std::vector<std::string>& ranks,
                       const std::vector<std::string>& programs = {}) {
  std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " PDILC_MPIEXEC
                    " -q --oversubscribe";
  for (std::size_t r = 0; r < ranks.size(); ++r) {
    const bool other = r < programs.size() && !programs[r].empty();
    cmd += std::string(r ? " :" : "") + " -np 1 " + (other ? programs[r] : PDILC_CLI_PATH) + " " +
           ranks[r];
  }
  static int counter = 0;
  const std::string base = std::string(PDILC_BINARY_DIR) + "/mpi_test_" +
                           std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const int raw = std::system((cmd + " >" + base + ".out 2>" + base + ".err").c_str());
  test::CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = test::slurp(base + ".out");
  r.err = test::slurp(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

const std::string kTune =
    "tune --controller tdilc --leads 1 --architectures parallel --max-evals 40 --max-time 1000 "
    "--seed 3";
const std::string kSmallTune = kTune + " --no-report --json";

}  // namespace

TEST_CASE("mpirun -np 2 tune gives the threaded run's result", "[mpi][cli][tune]") {
  const auto threaded = test::run_cli(kSmallTune + " --threads 2");
  INFO(threaded.err);
  REQUIRE(threaded.status == 0);
  const auto ranks = mpirun({kSmallTune, kSmallTune});
  INFO(ranks.err);
  REQUIRE(ranks.status == 0);
  CHECK(ranks.err.empty());
  const auto a = nlohmann::json::parse(threaded.out), b = nlohmann::json::parse(ranks.out);
  // The same evaluations, the same best point, the same certificate and limit.
  CHECK(a["evaluations"] == b["evaluations"]);
  CHECK(a["tuned"]["gains"] == b["tuned"]["gains"]);
  CHECK(a["tuned"]["rms_contour_converged"] == b["tuned"]["rms_contour_converged"]);
  CHECK(a["tuned"]["norm2"] == b["tuned"]["norm2"]);
  CHECK(a["tuned"] == b["tuned"]);
  CHECK(a["baseline"] == b["baseline"]);
}

TEST_CASE("mpirun tune: a rank that cannot run ends the run with one line",
          "[mpi][cli][tune][bad-input]") {
  const std::string dir = test::scratch_dir("mpi_tune_bad");
  // Rank 1 alone misses a file (a node without the shared directory): rank 0 names the rank.
  const auto missing =
      mpirun({kSmallTune, kSmallTune + " --robust-stages '" + dir + "/none.toml'"});
  CHECK(missing.status == 1);
  CHECK(missing.out.empty());
  CHECK(missing.err == "pdilc: MPI rank 1: --robust-stages: " + dir +
                           "/none.toml: cannot open file (does it exist?)\n");
  // Rank 1 reads another stage: it would compute other evaluations.
  std::string other = builtin_paper_stage_toml();
  const std::size_t at = other.find("den = [1.0, 2.76, 2.127]");
  REQUIRE(at != std::string::npos);
  other.replace(at, 24, "den = [1.0, 2.80, 2.127]");
  test::write_text(dir + "/other.toml", other);
  const auto differs = mpirun({kTune + " --out '" + dir + "/r'",
                               kTune + " --out '" + dir + "/r' --stage '" + dir + "/other.toml'"});
  CHECK(differs.status == 1);
  CHECK(differs.err ==
        "pdilc: MPI rank 1 built another tune than rank 0 (another stage, trajectory or "
        "options): every rank must read the same files with the same options\n");
  CHECK(!std::filesystem::exists(dir + "/r"));
  // More ranks than evaluations.
  const std::string two = "tune --max-evals 2 --no-report";
  const auto many = mpirun({two, two, two});
  CHECK(many.status == 1);
  CHECK(many.err ==
        "pdilc: tune: 3 MPI ranks for --max-evals 2: expected at most one rank per evaluation "
        "(mpirun -np 2 or fewer)\n");
  // Bad input on every rank: one line (rank 0's), not one per rank.
  const auto all_bad = mpirun({kSmallTune + " --robust-stages '" + dir + "/none.toml'",
                               kSmallTune + " --robust-stages '" + dir + "/none.toml'"});
  CHECK(all_bad.status == 1);
  CHECK(all_bad.err ==
        "pdilc: --robust-stages: " + dir + "/none.toml: cannot open file (does it exist?)\n");
}

TEST_CASE("mpirun tune: a rank killed during the search ends the run, nothing written",
          "[mpi][cli][tune]") {
  const std::string dir = test::scratch_dir("mpi_tune_killed");
  // Rank 1 is killed (SIGKILL) 2 s into a search that takes longer: mpirun ends the job, with
  // the killed rank's status; rank 0's report is never committed, and nothing waits forever.
  const std::string big =
      "tune --controller tdilc --leads 1 --architectures parallel "
      "--max-evals 400 --max-time 1000 --seed 3 --out '" +
      dir + "/r'";
  const auto r = mpirun({big, "-s KILL 2 " PDILC_CLI_PATH " " + big}, {"", "timeout"});
  CHECK(r.status == 128 + 9);
  CHECK(r.out.empty());
  CHECK(!std::filesystem::exists(dir + "/r/tuned.toml"));
}
