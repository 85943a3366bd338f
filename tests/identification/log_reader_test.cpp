// Reading logs as real rigs write them: a UTF-8 byte-order mark, ';' or tab separators, more
// columns than t, u, y under other names, jittered timestamps, decimal commas. The values read
// must be exactly the ones written; every refusal names the file, the line and what was found.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <sstream>

#include "../cli_runner.hpp"
#include "ident_test_support.hpp"
#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/constants.hpp"
#include "pdilc/identification/io_log.hpp"

using namespace pdilc;
using namespace pdilc::ident;
using Catch::Contains;

namespace {

std::string tmp(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("pdilc_log_reader_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// A first-order log with timestamps jittered by up to `jitter` [s], written with `sep` under the
// header "index<sep>time_s<sep>torque<sep>temp<sep>position", values with 17 digits.
struct Written {
  std::string path;
  IoLog truth;
};
Written jittered_file(const std::string& name, char sep, double jitter, bool bom,
                      bool decimal_comma = false, double wander = 0.0) {
  AxisModel a;
  a.plant = {{5.0}, {1.0, 5.0}};
  const auto u = square_input(800, 50, 200, 1.0);
  const IoLog truth = noisy_log(u, simulate_open_loop(a, 1e-3, u), 1e-3, 0.005, 0.0, 3, name);
  GaussianNoise g(9);
  std::ostringstream os;
  os.precision(17);
  if (bom) os << "\xEF\xBB\xBF";
  os << "# a logger's comment\n";
  os << "index" << sep << "time_s" << sep << "torque" << sep << "temp" << sep << "position\n";
  for (size_t k = 0; k < truth.size(); ++k) {
    // Jitter bounded by `jitter`, plus a slow wander of the clock (amplitude `wander`).
    const double t = truth.t[k] + std::max(-jitter, std::min(jitter, jitter * g.next())) +
                     wander * std::sin(2 * kPi * static_cast<double>(k) / 400.0);
    std::ostringstream row;
    row.precision(17);
    row << k << sep << t << sep << truth.u[k] << sep << 21.5 << sep << truth.y[k];
    std::string r = row.str();
    if (decimal_comma)
      for (char& c : r)
        if (c == '.') c = ',';
    os << r << "\n";
  }
  const std::string path = tmp(name);
  write_file_atomic(path, os.str());
  return {path, truth};
}

}  // namespace

TEST_CASE("a log with a BOM, ',' separators, extra columns and jittered timestamps is read",
          "[identification][log-reader]") {
  const Written w = jittered_file("semicolon.csv", ';', 5e-6, true);  // 0.5 % of Ts
  const IoLog log = read_io_log(w.path, std::nullopt, parse_log_columns("time_s,torque,position"));
  REQUIRE(log.size() == w.truth.size());
  for (size_t k = 0; k < log.size(); ++k) {
    REQUIRE(log.u[k] == w.truth.u[k]);
    REQUIRE(log.y[k] == w.truth.y[k]);
  }
  CHECK(log.ts_s == Approx(1e-3).epsilon(1e-4));  // the mean step: jitter averages out
  REQUIRE(log.warnings.size() == 1);
  CHECK_THAT(log.warnings[0], Contains("timestamps jitter: up to"));
  CHECK_THAT(log.warnings[0], Contains("% of the step, at"));
  CHECK_THAT(log.warnings[0], Contains(w.path + ":"));  // names the line of the worst one
  CHECK_THAT(log.warnings[0], Contains("the nominal Ts = "));
  // The same columns by 1-based index, and mixed.
  const IoLog by_index = read_io_log(w.path, std::nullopt, parse_log_columns("2,3,5"));
  CHECK(by_index.y == log.y);
  CHECK(read_io_log(w.path, 1e-3, parse_log_columns("TIME_S,3,position")).u == log.u);
}

TEST_CASE("tab separators and decimal commas", "[identification][log-reader]") {
  const Written w = jittered_file("tab.tsv", '\t', 0.0, false, true);
  const IoLog log = read_io_log(w.path, std::nullopt, parse_log_columns("time_s,torque,position"));
  REQUIRE(log.size() == w.truth.size());
  for (size_t k = 0; k < log.size(); ++k) REQUIRE(log.y[k] == w.truth.y[k]);
  CHECK(log.warnings.empty());
}

TEST_CASE("a spreadsheet export: every header name and value in double quotes",
          "[identification][log-reader]") {
  // Quotes around the first and last cells too (lines that start and end with '"').
  const std::string path = tmp("quoted.csv");
  std::ostringstream os;
  os << "\"t\",\"u\",\"y\"\n";
  for (int k = 0; k < 60; ++k)
    os << "\"" << k * 0.001 << "\",\"" << (k >= 10) << "\",\"" << 0.25 * k << "\"\n";
  write_file_atomic(path, os.str());
  const IoLog log = read_io_log(path);
  REQUIRE(log.size() == 60);
  for (int k = 0; k < 60; ++k) {
    REQUIRE(log.t[k] == Approx(k * 0.001).margin(1e-15));
    REQUIRE(log.u[k] == (k >= 10 ? 1.0 : 0.0));
    REQUIRE(log.y[k] == 0.25 * k);
  }
}

TEST_CASE("log reader refusals name the file, the line, the columns and the delimiter",
          "[identification][log-reader]") {
  const Written w = jittered_file("wide.csv", ';', 0.0, true);
  // Default columns t, u, y are not there: the header, its columns and the delimiter are named.
  REQUIRE_THROWS_WITH(
      read_io_log(w.path),
      Contains(w.path + ":2: header \"index;time_s;torque;temp;position\" (5 columns \"index\", "
                        "\"time_s\", \"torque\", \"temp\", \"position\", delimiter ';' detected) "
                        "has no column \"t\" for t"));
  REQUIRE_THROWS_WITH(read_io_log(w.path, std::nullopt, parse_log_columns("2,3,9")),
                      Contains("column y = 9 is not a 1-based index of them (1..5)"));
  REQUIRE_THROWS_WITH(parse_log_columns("time,torque"),
                      Contains("--columns \"time,torque\": expected three columns T,U,Y"));
  // Jitter beyond 1 % of the step is non-uniform time: a jumpy clock fails at a step, a
  // wandering one (every step nearly right) off the grid.
  const Written j = jittered_file("jitter.csv", ',', 3e-5, false);
  REQUIRE_THROWS_WITH(
      read_io_log(j.path, std::nullopt, parse_log_columns("time_s,torque,position")),
      Contains("s from the previous row: expected a uniform step of 0.001 s "
               "(non-uniform time"));
  const Written wd = jittered_file("wander.csv", ',', 0.0, false, false, 3e-5);
  REQUIRE_THROWS_WITH(
      read_io_log(wd.path, std::nullopt, parse_log_columns("time_s,torque,position")),
      Contains("off the uniform grid of step"));
  REQUIRE_THROWS_WITH(
      read_io_log(wd.path, std::nullopt, parse_log_columns("time_s,torque,position")),
      Contains("expected within 1 % of the step (non-uniform time"));
  // A short row.
  std::string text = read_file(w.path);
  const auto pos = text.find("\n10;");
  text.replace(pos, text.find('\n', pos + 1) - pos, "\n10;0.01;1");
  const std::string p = tmp("short_row.csv");
  write_file_atomic(p, text);
  REQUIRE_THROWS_WITH(read_io_log(p, std::nullopt, parse_log_columns("time_s,torque,position")),
                      Contains(p + ":13: 3 fields: expected 5 like the header on line 2"));
  // A cell that is not a number names the column by its role and its header name.
  text = read_file(w.path);
  const auto row = text.find("\n20;");
  const auto last = text.rfind(';', text.find('\n', row + 1));
  text.replace(last + 1, text.find('\n', row + 1) - last - 1, "n/a");
  write_file_atomic(p, text);
  REQUIRE_THROWS_WITH(read_io_log(p, std::nullopt, parse_log_columns("time_s,torque,position")),
                      Contains(p + ":23: column y (\"position\"): \"n/a\" is not a number"));
}

TEST_CASE("identify on a wide ',' log with --columns, --initial-state and --feedthrough",
          "[identification][log-reader][cli]") {
  const Written w = jittered_file("cli_wide.csv", ';', 2e-6, true);
  test::CliResult r = test::run_cli("identify " + w.path +
                                    " --columns time_s,torque,5 --num-order 0 --den-order 1");
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("warning: timestamps jitter"));
  CHECK_THAT(r.out, Contains("initial state zero: the output rests"));
  r = test::run_cli("identify " + w.path +
                    " --columns time_s,torque,5 --den-order 1 --num-order 0 --initial-state "
                    "estimate --feedthrough --json");
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("\"feedthrough\": true"));
  CHECK_THAT(r.out, Contains("\"estimated\": true"));
  r = test::run_cli("identify " + w.path + " --den-order 1");
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("delimiter ';' detected) has no column \"t\""));
  r = test::run_cli("identify " + w.path + " --columns time_s,torque,5 --initial-state maybe");
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("--initial-state \"maybe\": expected zero, estimate or auto"));
}
