// Learning on a machine that is not the model: the export's HAL simulation runs a true plant
// (--true-stage: the model with +15 % gain on x and an extra pole at 40 Hz on y), sim/learn.sh
// runs K trials in LinuxCNC's HAL with `pdilc learn` between them, and each trial must be the
// one `pdilc simulate --stage TRUE --config CONFIG --iterations K` computes, sample by sample.
#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/constants.hpp"
#include "pdilc/export/learning_log.hpp"
#include "pdilc/export/machine_learning.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/cli_runner.hpp"
#include "tests/export/export_test_support.hpp"
#include "tests/export/hal_test_support.hpp"

using namespace pdilc;

namespace {

// The model with +15 % gain on x and an extra pole at 40 Hz on y: 1 / (s / (2 pi 40) + 1).
Stage true_plant(const Stage& model) {
  Stage t = model;
  t.name = "true";
  t.description = "the model, +15 % gain on x, an extra pole at 40 Hz on y";
  for (double& b : t.x.plant.num) b *= 1.15;
  const double tau = 1.0 / (2.0 * kPi * 40.0);
  std::vector<double> den(t.y.plant.den.size() + 1, 0.0);
  for (std::size_t i = 0; i < t.y.plant.den.size(); ++i) {
    den[i] += tau * t.y.plant.den[i];
    den[i + 1] += t.y.plant.den[i];
  }
  t.y.plant.den = den;
  return t;
}

double peak(const std::vector<double>& v) {
  double p = 0.0;
  for (double x : v) p = std::max(p, std::abs(x));
  return p;
}

}  // namespace

TEST_CASE("learning in LinuxCNC's HAL on a true plant equals the simulation trial by trial",
          "[export][linuxcnc][halrun][learn]") {
  test::require_linuxcnc();
  const int K = 4;
  const std::string dir = test::export_scratch("learn_halrun");
  const TunedConfig tuned = test::make_short_pdilc_config(dir + "/tri.csv", PdilcIndex::commanded);
  const TunedConfig zero = reset_tables(tuned);
  write_tuned_config(dir + "/zero.toml", zero);
  const Stage truth = true_plant(tuned.stage);
  write_file_atomic(dir + "/true.toml", stage_to_toml(truth));
  const std::string out = dir + "/out";
  const auto e =
      test::run_cli("export " + test::q(dir + "/zero.toml") + " --out " + test::q(out) +
                    " --format linuxcnc --name short --true-stage " + test::q(dir + "/true.toml"));
  INFO(e.err);
  REQUIRE(e.status == 0);
  {
    test::RtapiReaper reaper;
    const int rc = test::run_logged("PDILC=" + test::q(PDILC_CLI_PATH) + " sh " +
                                        test::q(out + "/sim/learn.sh") + " " + std::to_string(K) +
                                        " " + test::q(dir + "/zero.toml") + " --reset",
                                    dir + "/learn.log");
    INFO(read_file(dir + "/learn.log"));
    REQUIRE(rc == 0);
  }
  CHECK(test::live_rtapi_processes() == 0);
  // One HAL session ran all K trials: its own counters (reset by every new session) count K
  // trials and K tables swapped in, and the components were compiled once.
  CHECK(read_file(out + "/sim/learn/session.txt") ==
        "trials " + std::to_string(K) + " tables-swapped " + std::to_string(K) + "\n");
  CHECK_THAT(read_file(dir + "/learn.log"), Catch::Matchers::Contains("trials in one HAL session"));
  const auto log = read_learning_log(out + "/sim/learn/learning_log.csv");
  REQUIRE(log.size() == static_cast<std::size_t>(K));
  // The simulator: the config's controller on the true plant, from zero tables.
  const auto s = test::run_cli("simulate --config " + test::q(dir + "/zero.toml") + " --stage " +
                               test::q(dir + "/true.toml") + " --iterations " +
                               std::to_string(K - 1) + " --json");
  REQUIRE(s.status == 0);
  const auto hist = nlohmann::json::parse(s.out).at("iterations");
  REQUIRE(hist.size() == static_cast<std::size_t>(K));
  const Trajectory tr = tuned_config_trajectory(tuned);
  TunedConfig cfg = zero;
  for (int j = 0; j < K; ++j) {
    INFO("trial " << j + 1);
    CHECK(log[j].accepted);
    CHECK(log[j].rms_contour == Approx(hist[j].at("rms_contour").get<double>()).epsilon(1e-9));
    // Sample by sample: the HAL record of trial j is pdilc's trial of config j-1 on the truth.
    const MeasuredTrial m =
        read_measured_trial(out + "/sim/learn/trial_" + std::to_string(j + 1) + ".txt", tr, 1000.0);
    const TrialTrace sim = run_tuned_trial(with_true_plants(cfg, truth), tr);
    for (int a = 0; a < 2; ++a) {
      const std::vector<double>& y = (a == 0 ? sim.x : sim.y).y;
      double d = 0.0;
      for (std::size_t k = 0; k < y.size(); ++k) d = std::max(d, std::abs(m.y[a][k] - y[k]));
      CHECK(d <= 1e-9 * peak(y));
    }
    cfg = load_tuned_config(out + "/sim/learn/config_" + std::to_string(j + 1) + ".toml");
  }
  // Learning on the true plant improves on the feedback-only trial it started from.
  CHECK(log[K - 1].rms_contour < 0.85 * log[0].rms_contour);
}
