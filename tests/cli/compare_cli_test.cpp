// `pdilc compare` as a process: its bad inputs are one line on stderr and exit status 1,
// before any tuning starts.
#include <algorithm>
#include <catch2/catch.hpp>
#include <string>

#include "../cli_runner.hpp"

namespace {

std::string bad(const std::string& args) {
  const pdilc::test::CliResult r = pdilc::test::run_cli(args);
  CHECK(r.status == 1);
  CHECK(r.out.empty());
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  return r.err;
}

}  // namespace

TEST_CASE("compare bad input: learners, conditions, budget", "[cli][compare]") {
  CHECK_THAT(bad("compare --no-report --learners tdilc,nilc"),
             Catch::Contains("--learners: unknown learner 'nilc': expected tdilc, pdilc or "
                             "ccilc"));
  CHECK_THAT(bad("compare --no-report --conditions nominal,override:0"),
             Catch::Contains("--conditions: condition 'override:0': override factor 0: "
                             "expected F > 0"));
  CHECK_THAT(bad("compare --no-report --conditions nominal,override-profile:1:0"),
             Catch::StartsWith("pdilc: --conditions: condition 'override-profile:1:0': override "
                               "factor F2 = 0: expected > 0"));
  CHECK_THAT(bad("compare --no-report --conditions override-profile:1.2"),
             Catch::Contains("--conditions: condition 'override-profile:1.2': expected "
                             "override-profile:F1:F2[:...] (at least two speed factors"));
  CHECK_THAT(bad("compare --no-report --conditions override-profile:1:fast"),
             Catch::Contains("F2 'fast' is not a finite number"));
  CHECK_THAT(bad("compare --no-report --conditions master-friction:-1"),
             Catch::Contains("friction -1: expected F >= 0 [input units]"));
  CHECK_THAT(bad("compare --no-report --conditions noise:-1:0"),
             Catch::Contains("noise S = -1: expected S >= 0 [µm RMS]"));
  CHECK_THAT(bad("compare --no-report --conditions noise:0.01:-2"),
             Catch::Contains("quantisation Q = -2: expected Q >= 0 [µm]"));
  CHECK_THAT(bad("compare --no-report --conditions slow"),
             Catch::Contains("unknown condition 'slow'"));
  CHECK_THAT(bad("compare --no-report --max-time -1"),
             Catch::Contains("--max-time -1: expected > 0 [s]"));
  CHECK_THAT(bad("compare --no-report --relearn 0"), Catch::Contains("--relearn 0: expected"));
  CHECK_THAT(bad("compare --no-report --leads 0"), Catch::Contains("--leads 0"));
}
