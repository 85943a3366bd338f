// `pdilc identify` end to end: the built binary on real files; exit status, stdout and stderr.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../cli_runner.hpp"
#include "ident_test_support.hpp"
#include "pdilc/base/atomic_file.hpp"
#include "pdilc/identification/axis_file.hpp"
#include "pdilc/identification/log_synthesis.hpp"
#include "pdilc/io/toml_fields.hpp"
#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;
using namespace pdilc::ident;
using Catch::Contains;
using pdilc::ident::testing::bundled_log_file;

namespace {

using Run = test::CliResult;

std::string tmp(const std::string& name) {
  // One directory per process: ctest -j runs the test cases of this file side by side.
  const auto dir =
      std::filesystem::temp_directory_path() / ("pdilc_cli_identify_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

Run run_cli(const std::string& args) { return test::run_cli(args); }

std::string write_log(const std::string& name, const TransferFunction& tf, double delay_s,
                      const std::vector<double>& u, std::uint64_t seed) {
  const auto y = simulate_open_loop_fine(tf, delay_s, 1e-3, u, 10);
  const IoLog log = noisy_log(u, y, 1e-3, 0.005, 0.0, seed, name);
  const std::string path = tmp(name);
  write_io_log(path, log);
  return path;
}

}  // namespace

TEST_CASE("identify a bundled log: text report, JSON, axis file and plots",
          "[identification][cli]") {
  const std::string log = bundled_log_file("y"), out = tmp("gy_axis.toml");
  std::filesystem::remove(out);
  Run r = run_cli("identify " + log + " --num-order 1 --den-order 2 --out " + out + " --json");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["num"].size() == 2);
  CHECK(j["den"].size() == 3);
  CHECK(j["den"][0].get<double>() == 1.0);
  CHECK(j["delay_s"].get<double>() == 0.0);
  CHECK(j["fit_percent"].get<double>() > 98.0);
  CHECK(j["stddev"]["num"].size() == 2);
  CHECK(j["stable"].get<bool>());
  CHECK(j["axis_file"]["path"].get<std::string>() == out);
  CHECK(j["dc_gain"].get<double>() == Approx(2.132 / 2.127).epsilon(0.01));

  // The axis file is a stage axis: axis_from_toml accepts it, the plant validates.
  const AxisModel axis = load_identified_axis(out);
  CHECK(axis.plant.num[1] == Approx(j["num"][1].get<double>()).epsilon(1e-12));
  CHECK(axis.delay_samples == 0);
  const TomlValue doc = parse_toml_file(out);
  CHECK_NOTHROW(axis_from_toml(TomlTable(doc, ""), 1e-3));
  // It stands in for an axis of a stage file, keeping the stage's gains.
  std::string stage_text =
      "name = \"identified\"\nts_s = 0.001\n[x]\n" + read_file(out) + "\n[y]\n" + read_file(out);
  // Indent nothing: re-rooting the axis' tables under [x] / [y] is the lead's --axis-x option; here
  // check that the plant lines alone make a valid stage axis.
  const auto first_table = read_file(out).find("\n[identified]");
  const std::string plant_lines = read_file(out).substr(0, first_table);
  stage_text = "ts_s = 0.001\n[x]\n" + plant_lines + "\n[y]\n" + plant_lines + "\n";
  CHECK_NOTHROW(parse_stage_toml(stage_text, "stage with identified axes"));

  // Text report and plots.
  const std::string png = tmp("gy.png"), svg = tmp("gy.svg");
  std::filesystem::remove(png);
  std::filesystem::remove(svg);
  r = run_cli("identify " + log + " --den-order 2 --plot " + png);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("model (m = 1, n = 2)"));
  CHECK_THAT(r.out, Contains("status: converged"));
  CHECK_THAT(r.out, Contains("plot: wrote " + png));
  std::ifstream is(png, std::ios::binary);
  char magic[4] = {};
  is.read(magic, 4);
  CHECK(std::string(magic + 1, 3) == "PNG");
  r = run_cli("identify " + log + " --den-order 2 --plot " + svg);
  REQUIRE(r.status == 0);
  CHECK_THAT(read_file(svg), Contains("<svg"));
  r = run_cli("identify " + log + " --den-order 2 --plot " + tmp("gy.txt"));
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("expected a file name ending in .png or .svg"));
}

TEST_CASE("identify --gains-from copies a stage's gains into the axis file",
          "[identification][cli]") {
  const std::string out = tmp("gx_axis.toml");
  const Run r = run_cli("identify " + bundled_log_file("x") + " --den-order 2 --out " + out +
                        " --gains-from paper --axis x");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const AxisModel axis = load_identified_axis(out);
  CHECK(axis.feedback == builtin_paper_stage().x.feedback);
  CHECK(axis.learning == builtin_paper_stage().x.learning);
}

TEST_CASE("identify --delay auto with a fractional delay writes a whole-sample axis file",
          "[identification][cli]") {
  const auto u = square_input(6000, 100, 300, 1.0);
  const std::string log = write_log("fo_delay.csv", {{20.0}, {1.0, 20.0}}, 12.4e-3, u, 77);
  const std::string out = tmp("fo_axis.toml");
  std::filesystem::remove(out);
  Run r = run_cli("identify " + log + " --num-order 0 --den-order 1 --delay auto --out " + out);
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("rounded to 12 whole samples"));
  const AxisModel axis = load_identified_axis(out);
  CHECK(axis.delay_samples == 12);
  const TomlValue doc = parse_toml_file(out);
  const double est = toml::find<double>(doc, "identified", "delay_s_estimate");
  CHECK(est == Approx(12.4e-3).margin(0.1e-3));

  r = run_cli("identify " + log + " --num-order 0 --den-order 1 --delay 0.0124 --json");
  REQUIRE(r.status == 0);
  CHECK(nlohmann::json::parse(r.out)["delay_s"].get<double>() == Approx(0.0124).epsilon(1e-12));
}

TEST_CASE("identify --orders auto prints the comparison", "[identification][cli]") {
  const auto u = square_input(4000, 100, 500, 1.0);
  const std::string log = write_log("second.csv", {{30.0}, {1.0, 7.0, 30.0}}, 0.0, u, 5);
  const Run r = run_cli("identify " + log + " --orders auto --max-order 3");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("orders compared by BIC"));
  CHECK_THAT(r.out, Contains("  -> 0  2"));
  CHECK_THAT(r.out, Contains("model (m = 0, n = 2)"));
}

TEST_CASE("identify refuses bad input and writes no file for an unusable fit",
          "[identification][cli]") {
  // An integrating plant: the fit hits the stability boundary; no axis file.
  const auto u = step_input(4000, 100, 1.0);
  const std::string ramp = write_log("ramp.csv", {{2.0}, {1.0, 2.0, 0.0}}, 0.0, u, 3);
  const std::string out = tmp("ramp_axis.toml");
  std::filesystem::remove(out);
  Run r = run_cli("identify " + ramp + " --num-order 0 --den-order 2 --out " + out);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("the fit is unstable"));
  CHECK_THAT(r.err, Contains("no axis file written"));
  CHECK_FALSE(std::filesystem::exists(out));

  // The iteration limit with a usable fit: a warning, exit 0, the file written.
  r = run_cli("identify " + bundled_log_file("y") + " --den-order 3 --max-iterations 1 --out " +
              out);
  CHECK(r.status == 0);
  CHECK_THAT(r.out, Contains("status: iteration limit"));
  CHECK_THAT(r.out, Contains("warning: Ceres stopped at the iteration limit"));
  CHECK(std::filesystem::exists(out));
  std::filesystem::remove(out);

  const std::string bad = tmp("bad.csv");
  write_file_atomic(bad, "t,u,y\n0,0,0\n0.001,1,nan\n");
  r = run_cli("identify " + bad);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("pdilc: " + bad + ":3: column y: \"nan\": expected a finite number"));

  r = run_cli("identify " + bundled_log_file("y") + " --delay soon");
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("--delay \"soon\": expected none, auto or a delay in seconds >= 0"));
  r = run_cli("identify " + bundled_log_file("y") + " --num-order 1");
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("without --den-order"));
  r = run_cli("identify " + bundled_log_file("y") + " --den-order 2 --ts 0.002");
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("expected 0.002 s (--ts)"));
  r = run_cli("identify " + tmp("missing.csv"));
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("cannot open"));
}

TEST_CASE("identified axis files are checked when loaded", "[identification][cli]") {
  const std::string good = tmp("gy_axis_check.toml");
  REQUIRE(run_cli("identify " + bundled_log_file("y") + " --den-order 2 --out " + good).status ==
          0);
  const std::string text = read_file(good);
  const auto tamper = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto pos = t.find(from);
    REQUIRE(pos != std::string::npos);
    t.replace(pos, from.size(), to);
    const std::string p = tmp("tampered.toml");
    write_file_atomic(p, t);
    return p;
  };
  REQUIRE_THROWS_WITH(load_identified_axis(tamper("num_order = 1", "num_order = 2")),
                      Contains("identified.num_order: = 2: num has 2 coefficients"));
  REQUIRE_THROWS_WITH(load_identified_axis(tamper("ts_s = 0.001", "ts_s = -1.0")),
                      Contains("identified.ts_s"));
  REQUIRE_THROWS_WITH(
      load_identified_axis(tamper("\n[identified]\n", "\n[identified]\nmystery = 1\n")),
      Contains("mystery"));
  REQUIRE_THROWS_WITH(load_identified_axis(tamper("den = [1.0, ", "den = [1.0, -")),
                      Contains("not stable"));
}
