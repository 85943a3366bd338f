// `pdilc tune --controller ccilc` on the built-in stage writes its tuned config (it used to fail
// writing it, the result lost), certified by the joint iteration, and `export` reads it.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/tuning/tuned_config.hpp"
#include "tests/cli_runner.hpp"

using namespace pdilc;
using Catch::Contains;

TEST_CASE("tune --controller ccilc writes a config that reads back and exports",
          "[cli][tune][ccilc]") {
  const std::string dir = test::scratch_dir("tune_ccilc");
  const auto r = test::run_cli("tune --controller ccilc --max-evals 60 --out '" + dir + "/t'");
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("expected tdilc or pdilc") == std::string::npos);
  const TunedConfig c = load_tuned_config(dir + "/t/tuned.toml");
  CHECK(c.learning.controller == ControllerKind::ccilc);
  REQUIRE(c.coupled_certificate.has_value());
  // Certified only by the joint iteration, and then its sigma is below 1.
  const bool certified =
      r.out.find("monotonic convergence certified (the joint iteration") != std::string::npos;
  CHECK(certified == (c.coupled_certificate->norm2 < 1.0));
  CHECK_THAT(r.out, Contains("coupled (x, y):"));
  CHECK_THAT(read_file(dir + "/t/report.md"), Contains("The joint iteration: coupled (x, y)"));
  const auto e =
      test::run_cli("export '" + dir + "/t/tuned.toml' --format json --out '" + dir + "/e'");
  INFO(e.err);
  CHECK(e.status == 0);
  const auto j = nlohmann::json::parse(read_file(dir + "/e/tuned.json"));
  CHECK(j["learning"]["controller"] == "ccilc");
  CHECK(j["certificate"]["coupled"]["norm2"].get<double>() == c.coupled_certificate->norm2);
}
