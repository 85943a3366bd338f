// A CCILC config goes the way of the others: `simulate --config` runs it, `export` writes every
// format, and LinuxCNC's HAL runs the exported controller as pdilc simulates it (<= 1e-9).
// CCILC's coupling acts in learning only: what the controller plays is a time-indexed table.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "pdilc/export/tuned_trial.hpp"
#include "tests/cli_runner.hpp"
#include "tests/export/export_test_support.hpp"
#include "tests/export/hal_test_support.hpp"

using namespace pdilc;
using Catch::Contains;
using pdilc::test::q;

namespace {

TunedConfig short_ccilc_config(const std::string& csv) {
  TunedConfig c = test::make_short_config(
      csv, builtin_paper_stage(),
      test::short_config_settings(ControllerKind::ccilc, Architecture::parallel),
      "short CCILC test config");
  c.coupled_certificate = AxisCertificate{0.9, 0.95, 0.97};  // by hand, as the others'
  return c;
}

}  // namespace

TEST_CASE("a CCILC config is simulated, exported in every format and read back",
          "[export][ccilc]") {
  const std::string dir = test::export_scratch("ccilc_cli");
  const TunedConfig c = short_ccilc_config(dir + "/short_triangle.csv");
  const std::string cfg = dir + "/short.toml";
  write_tuned_config(cfg, c);
  const TunedConfig back = load_tuned_config(cfg);
  CHECK(tuned_config_to_toml(back) == tuned_config_to_toml(c));
  // Played, its tables give the run's last trial.
  const TrialTrace t = run_tuned_trial(back, tuned_config_trajectory(back));
  CHECK(t.rms_contour == Approx(c.rms_contour).epsilon(1e-12));

  const auto s = test::run_cli("simulate --config " + q(cfg) + " --iterations 2 --json");
  INFO(s.err);
  REQUIRE(s.status == 0);
  CHECK_THAT(s.out, Contains("ccilc"));

  const std::string out = dir + "/out";
  const auto r = test::run_cli("export " + q(cfg) + " --format all --out " + q(out));
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(read_file(out + "/short.json"));
  CHECK(j["learning"]["controller"] == "ccilc");
  // The contour term in export units (mm: gains times 1000, as the axes' time-indexed ones).
  const PidGains& g = *c.learning.gains_contour;
  CHECK(j["learning"]["contour"]["kp"].get<double>() == Approx(1000.0 * g.kp).epsilon(1e-15));
  CHECK(j["learning"]["contour"]["coupling"] == to_string(c.learning.coupling));
  CHECK(j["certificate"]["coupled"]["norm2"].get<double>() == 0.95);
  const std::string h = read_file(out + "/short.h");
  CHECK_THAT(h, Contains("\"ccilc\""));
  CHECK_THAT(h, Contains("_CONTOUR_LEARN_A ") && Contains("_COUPLED_NORM2 0.95"));
  CHECK_THAT(read_file(out + "/short_ff.csv"), Contains("ccilc"));
}

TEST_CASE("a CCILC controller in LinuxCNC's HAL is pdilc's, sample by sample",
          "[export][ccilc][linuxcnc][halrun]") {
  test::require_linuxcnc();
  const std::string dir = test::export_scratch("ccilc_hal");
  const TunedConfig c = short_ccilc_config(dir + "/short_triangle.csv");
  const std::string cfg = dir + "/short.toml";
  write_tuned_config(cfg, c);
  test::RtapiReaper reaper;
  const auto r = test::run_cli("export " + q(cfg) + " --format linuxcnc --out " + q(dir + "/out") +
                               " --check-linuxcnc --json --reset-hal");
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["samples"].get<std::size_t>() == c.feedforward[0].size());
  CHECK(j["max_rel_diff"].get<double>() <= 1e-9);
  CHECK(j["passed"].get<bool>());
  CHECK(j["pdilc"]["rms_contour"].get<double>() == Approx(c.rms_contour).epsilon(1e-12));
}
