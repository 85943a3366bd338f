// Identification bad input: every refusal names what is wrong; unusable outcomes are statuses.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/identification/axis_file.hpp"
#include "pdilc/identification/fit_assessment.hpp"
#include "pdilc/identification/identify.hpp"
#include "pdilc/identification/log_synthesis.hpp"

using namespace pdilc;
using namespace pdilc::ident;
using Catch::Contains;

namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("pdilc_ident_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

IoLog first_order_log(std::size_t n, std::uint64_t seed = 1) {
  AxisModel a;
  a.plant = {{5.0}, {1.0, 5.0}};
  const auto u = step_input(n, 20, 1.0);
  return noisy_log(u, simulate_open_loop(a, 1e-3, u), 1e-3, 0.005, 0.0, seed, "short log");
}

std::string csv_text(const std::vector<std::string>& rows) {
  std::string s = "t,u,y\n";
  for (const auto& r : rows) s += r + "\n";
  return s;
}

}  // namespace

TEST_CASE("a log too short is refused", "[identification][bad-input]") {
  REQUIRE_THROWS_WITH(first_order_log(30),
                      Contains("30 samples: a log needs at least 50 (too short)"));
  // Long enough in total, but the input changes too late.
  std::vector<double> u(200, 0.0), y(200, 0.0);
  for (size_t k = 180; k < 200; ++k) u[k] = 1.0;
  for (size_t k = 181; k < 200; ++k) y[k] = 0.1 * static_cast<double>(k - 180);
  REQUIRE_THROWS_WITH(make_io_log(u, y, 1e-3, "late step"),
                      Contains("leaving 20 samples of response"));
}

TEST_CASE("an input without excitation is refused", "[identification][bad-input]") {
  GaussianNoise g(5);
  std::vector<double> u(500, 0.0), y(500);
  for (double& v : y) v = 0.01 * g.next();
  REQUIRE_THROWS_WITH(make_io_log(u, y, 1e-3, "flat"),
                      Contains("the input u is 0 throughout: no excitation"));
  // A step that the output does not answer.
  for (size_t k = 100; k < 500; ++k) u[k] = 1.0;
  REQUIRE_THROWS_WITH(make_io_log(u, y, 1e-3, "dead"),
                      Contains("the output y does not respond to the input"));
}

TEST_CASE("NaN and non-uniform time are refused with file and line",
          "[identification][bad-input]") {
  std::vector<std::string> rows;
  for (int k = 0; k < 100; ++k)
    rows.push_back(std::to_string(k * 1e-3) + "," + (k >= 10 ? "1" : "0") + "," +
                   std::to_string(k >= 10 ? 0.01 * (k - 10) : 0.0));
  auto nan_rows = rows;
  nan_rows[40] = "0.04,1,nan";
  const std::string p1 = temp_path("nan.csv");
  write_file_atomic(p1, csv_text(nan_rows));
  REQUIRE_THROWS_WITH(read_io_log(p1),
                      Contains(p1 + ":42: column y: \"nan\": expected a finite number"));

  auto gap_rows = rows;
  gap_rows[60] = "0.0605,1,0.5";
  const std::string p2 = temp_path("gap.csv");
  write_file_atomic(p2, csv_text(gap_rows));
  REQUIRE_THROWS_WITH(read_io_log(p2), Contains(p2 + ":62: column t: step"));
  REQUIRE_THROWS_WITH(read_io_log(p2), Contains("(non-uniform time: a gap"));

  const std::string p3 = temp_path("ok.csv");
  write_file_atomic(p3, csv_text(rows));
  REQUIRE_THROWS_WITH(read_io_log(p3, 2e-3),
                      Contains("sample period 0.001 s: expected 0.002 s (--ts)"));
  REQUIRE_NOTHROW(read_io_log(p3, 1e-3));

  write_file_atomic(p3, "time,u,y\n0,0,0\n");
  REQUIRE_THROWS_WITH(
      read_io_log(p3),
      Contains(p3 + ":1: header \"time,u,y\" (3 columns \"time\", \"u\", \"y\", delimiter ',' "
                    "detected) has no column \"t\" for t: expected columns t, u, y, or pick them "
                    "with --columns T,U,Y"));

  // Logs made in code get the same check.
  std::vector<double> u(100, 1.0), y(100, 1.0);
  y[17] = std::nan("");
  REQUIRE_THROWS_WITH(make_io_log(u, y, 1e-3, "code log"),
                      Contains("code log sample 17: column y: nan"));
}

TEST_CASE("orders beyond what the data support are refused", "[identification][bad-input]") {
  const IoLog log = first_order_log(250);
  IdentifyOptions opt;
  opt.orders = ModelOrders{5, 6};
  REQUIRE_THROWS_WITH(identify(log, opt), Contains("orders too high for the data"));
  REQUIRE_THROWS_WITH(identify(log, opt),
                      Contains("need 13 parameters, but the log has 230 samples of response"));
  opt.orders = ModelOrders{0, 7};
  REQUIRE_THROWS_WITH(identify(log, opt), Contains("--den-order = 7: expected 1..6"));
  opt.orders = ModelOrders{3, 2};
  REQUIRE_THROWS_WITH(identify(log, opt), Contains("--num-order = 3: expected 0..2"));
  opt.orders = ModelOrders{0, 1};
  opt.starts = 0;
  REQUIRE_THROWS_WITH(identify(log, opt), Contains("--starts = 0: expected 1..50"));
  opt.starts = 3;
  opt.delay_mode = DelayMode::kFixed;
  opt.delay_s = -0.01;
  REQUIRE_THROWS_WITH(identify(log, opt), Contains("--delay = -0.01"));
}

TEST_CASE("the iteration limit with a usable fit is a warning, not a failure",
          "[identification][bad-input]") {
  const IoLog log = first_order_log(2000);
  IdentifyOptions opt;
  opt.orders = ModelOrders{1, 3};
  opt.ceres.max_iterations = 1;
  const FitReport r = identify(log, opt);
  INFO(r.summary());
  CHECK(r.status == FitStatus::kIterationLimit);
  CHECK(r.usable());
  CHECK_THAT(r.summary(), Contains("status: iteration limit"));
  CHECK_THAT(r.summary(),
             Contains("warning: Ceres stopped at the iteration limit (--max-iterations 1)"));
  CHECK_NOTHROW(identified_axis_toml(r));
}

TEST_CASE("a fit whose parameters never left their start is not converged",
          "[identification][bad-input]") {
  const IoLog log = first_order_log(2000);
  IdentifyOptions opt;
  opt.orders = ModelOrders{0, 1};       // no nested orders below: every start is a guess
  opt.ceres.gradient_tolerance = 1e30;  // Ceres stops at its first iterate
  const FitReport r = identify(log, opt);
  INFO(r.summary());
  CHECK(r.status == FitStatus::kNotConverged);
  CHECK_FALSE(r.usable());
  CHECK_THAT(r.message, Contains("the parameters did not move from their start"));
  REQUIRE_THROWS_WITH(identified_axis_toml(r), Contains("the fit is not converged"));
  // The same log fits when Ceres may move.
  opt.ceres.gradient_tolerance = 1e-12;
  CHECK(identify(log, opt).status == FitStatus::kConverged);
}

TEST_CASE("integrating and unstable plants come out as unstable fits",
          "[identification][bad-input]") {
  for (const TransferFunction& tf : {TransferFunction{{2.0}, {1.0, 2.0, 0.0}},  // 2 / (s (s + 2))
                                     TransferFunction{{1.5}, {1.0, 2.5, -1.5}}}) {  // poles 0.5, -3
    AxisModel a;
    a.plant = tf;
    const auto u = step_input(4000, 100, 1.0);
    const IoLog log = noisy_log(u, simulate_open_loop(a, 1e-3, u), 1e-3, 0.005, 0.0, 9, "runaway");
    IdentifyOptions opt;
    opt.orders = ModelOrders{0, 2};
    const FitReport r = identify(log, opt);
    INFO(r.summary());
    CHECK(r.status == FitStatus::kUnstable);
    CHECK_THAT(r.message, Contains("the fit drove a pole to s = 0"));
    CHECK_THAT(r.message, Contains("integrating plant"));
    REQUIRE_THROWS_WITH(identified_axis_toml(r), Contains("the fit is unstable"));
  }
}

TEST_CASE("an undamped or unstable result says so with its poles", "[identification][bad-input]") {
  // Poles on the imaginary axis at 37 and 77 rad/s: undamped, not integrating.
  const std::vector<std::complex<double>> undamped{
      {-1e-5, 37.0}, {-1e-5, -37.0}, {-1e-5, 77.0}, {-1e-5, -77.0}};
  const std::string u = stability_problem(undamped, 10.0);
  CHECK_THAT(u, Contains("the fit drove the damping of the poles -1e-05+37j, -1e-05-37j"));
  CHECK_THAT(u, Contains("undamped as far as the log can tell"));
  CHECK_THAT(u, !Contains("integrating"));
  CHECK_THAT(stability_problem({{0.5, 0.0}, {-3.0, 0.0}}, 10.0),
             Contains("the fit has unstable poles 0.5 rad/s"));
  CHECK_THAT(stability_problem({{-1e-6, 0.0}, {-3.0, 0.0}}, 10.0),
             Contains("the fit drove a pole to s = 0"));
  CHECK(stability_problem({{-0.5, 2.0}, {-0.5, -2.0}}, 10.0).empty());
  // A lightly damped oscillator logged far shorter than its decay: the fit reports it undamped.
  AxisModel a;
  const double w = 40.0;
  a.plant = {{w * w}, {1.0, 2e-5 * w, w * w}};  // damping ratio 1e-5, decay time 2500 s
  const auto uin = step_input(3000, 100, 1.0);
  const IoLog log =
      noisy_log(uin, simulate_open_loop(a, 1e-3, uin), 1e-3, 0.005, 0.0, 21, "oscillator");
  IdentifyOptions opt;
  opt.orders = ModelOrders{0, 2};
  const FitReport r = identify(log, opt);
  INFO(r.summary());
  CHECK(r.status == FitStatus::kUnstable);
  CHECK_THAT(r.message, Contains("undamped as far as the log can tell"));
  CHECK_THAT(r.message, Contains("+40"));
}

TEST_CASE("F2: a log longer than the sample limit is refused at the first row beyond it",
          "[identification][bad-input]") {
  // 3 M rows: read to the end, then identified, they printed nothing for minutes.
  const std::string p = temp_path("long.csv");
  {
    std::string text = "t,u,y\n";
    text.reserve(6 + 6 * 3'000'000);
    for (int k = 0; k < 3'000'000; ++k) text += "0,0,0\n";
    std::ofstream(p) << text;
  }
  REQUIRE_THROWS_WITH(read_io_log(p),
                      p + ":2000002: sample 2000001: more than the 2000000 samples a log may have "
                          "(the fit's time grows with the samples: identify a part of the log, "
                          "or a log sampled more slowly)");
  std::filesystem::remove(p);
}
