// A model that fits its log exactly is a result, not an error: on a noise-free log the linear
// start is already the optimum, Levenberg-Marquardt does not move from it, and that is
// convergence (F12). A start that does not move on a log with noise left is still refused
// (bad_input_test.cpp, "a fit whose parameters never left their start is not converged").
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>

#include "pdilc/identification/identify.hpp"
#include "pdilc/identification/log_synthesis.hpp"

using namespace pdilc;
using namespace pdilc::ident;

namespace {

// The noise-free step response of 1 / (0.05 s + 1) = 20 / (s + 20) at 1 kHz.
IoLog exact_first_order_log() {
  AxisModel a;
  a.plant = {{20.0}, {1.0, 20.0}};
  const auto u = step_input(2000, 100, 1.0);
  return noisy_log(u, simulate_open_loop(a, 1e-3, u), 1e-3, 0.0, 0.0, 1, "exact log");
}

void check_true_model(const FitReport& r) {
  INFO(r.summary());
  REQUIRE(r.usable());
  CHECK(r.status == FitStatus::kConverged);
  REQUIRE(r.model.num.size() == 1);
  REQUIRE(r.model.den.size() == 2);
  CHECK(r.model.den[0] == Approx(1.0).epsilon(1e-6));
  CHECK(r.model.den[1] == Approx(20.0).epsilon(1e-6));
  CHECK(r.model.num[0] == Approx(20.0).epsilon(1e-6));
  CHECK(r.fit_percent > 99.9999);
}

}  // namespace

TEST_CASE("F12: a noise-free first-order log is identified exactly, not refused",
          "[identification][bad-input]") {
  IdentifyOptions opt;
  opt.orders = ModelOrders{0, 1};
  const FitReport r = identify(exact_first_order_log(), opt);
  CHECK_THAT(r.message, !Catch::Contains("did not move"));
  check_true_model(r);
}

TEST_CASE("F12: the same log written as a file and read back", "[identification][bad-input]") {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("pdilc_exact_" + std::to_string(::getpid()) + ".csv"))
                               .string();
  write_io_log(path, exact_first_order_log());
  IdentifyOptions opt;
  opt.orders = ModelOrders{0, 1};
  const FitReport r = identify(read_io_log(path), opt);
  std::filesystem::remove(path);
  check_true_model(r);
}
