// `pdilc analyze` run as a process: its JSON against the library call, and its bad-input errors.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../cli_runner.hpp"
#include "pdilc/analysis/convergence.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/report/convergence_explanation.hpp"

using namespace pdilc;

namespace {

using Run = test::CliResult;

// `pdilc analyze ARGS` (tests/cli_runner.hpp: unique output files, so parallel tests never mix).
Run run_cli(const std::string& args) { return test::run_cli("analyze " + args); }

}  // namespace

TEST_CASE("pdilc analyze --json matches the library call", "[cli][convergence]") {
  const Run r = run_cli("--q forget:0.9 --json");
  REQUIRE(r.status == 0);
  REQUIRE(r.err.empty());
  const auto j = nlohmann::json::parse(r.out);
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = make_trajectory("triangle", st.ts_s);
  LearningSettings s;
  s.controller = ControllerKind::tdilc;
  s.q = QFilterSpec::parse("forget:0.9");
  const LearningSetup setup = resolve_learning(st, tr, s);
  const AxisLoop lx = AxisLoop::from_axis(st.x, st.ts_s, "x");
  const AxisLoop ly = AxisLoop::from_axis(st.y, st.ts_s, "y");
  ConvergenceReport rep = analyze_convergence(lx, ly, setup, tr.size());
  explain_convergence(rep, lx, ly, setup);
  REQUIRE(j["samples"] == tr.size());
  for (int a = 0; a < 2; ++a) {
    const auto& ax = j["axes"][Stage::axis_name(a)];
    const AxisConvergence& e = rep.axes[a];
    REQUIRE(ax["spectral_radius"].get<double>() == Approx(e.spectral_radius).epsilon(1e-14));
    REQUIRE(ax["norm2"].get<double>() == Approx(e.norm2).epsilon(1e-14));
    REQUIRE(ax["freq_sup"].get<double>() == Approx(e.freq_sup).epsilon(1e-14));
    REQUIRE(ax["freq_peak_hz"].get<double>() == Approx(e.freq_peak_hz).epsilon(1e-14));
    REQUIRE(ax["first_markov"].get<double>() == Approx(e.first_markov).epsilon(1e-14));
    REQUIRE(ax["method"] == "structure");
    REQUIRE(ax["asymptotically_stable"] == true);
    REQUIRE(ax["monotonic"] == true);
    REQUIRE(!e.explanation.empty());
    REQUIRE(ax["explanation"] == e.explanation);
    // eq. (24) is evaluated where the iteration converges.
    REQUIRE(ax["predicted"]["rms_error_um"].get<double>() <
            ax["predicted"]["rms_error0_um"].get<double>());
  }
}

TEST_CASE("pdilc analyze prints the table and the explanations", "[cli][convergence]") {
  const Run r = run_cli("--trajectory parabola");
  REQUIRE(r.status == 0);
  REQUIRE_THAT(r.out, Catch::Contains("axis p1"));
  REQUIRE_THAT(r.out, Catch::Contains("cannot hold with Q = I and positive learning gains"));
  const Run p = run_cli("--controller pdilc --samples 3000 --json");
  REQUIRE(p.status == 0);
  const auto j = nlohmann::json::parse(p.out);
  REQUIRE(j["samples"] == 3000);
  REQUIRE(j["axes"]["y"]["freq_exact"] == true);
  REQUIRE_THAT(j["notes"].dump(), Catch::Contains("constant") && Catch::Contains("nominal speed"));
}

TEST_CASE("pdilc analyze refuses bad input with one line on stderr",
          "[cli][convergence][bad-input]") {
  const auto bad = [](const std::string& args, const std::string& text) {
    const Run r = run_cli(args);
    INFO(args << " -> " << r.err);
    REQUIRE(r.status == 1);
    REQUIRE(r.out.empty());
    REQUIRE_THAT(r.err, Catch::StartsWith("pdilc: ") && Catch::Contains(text));
    REQUIRE(r.err.find('\n') == r.err.size() - 1);
  };
  bad("--controller fb", "--controller fb: feedback only has no learning iteration to analyse");
  bad("--controller mpc", "--controller mpc: expected fb, tdilc, pdilc or ccilc");
  bad("--q lowpass:2:600",
      "--q lowpass:2:600: cutoff 600 Hz is at or above the Nyquist frequency 500 Hz (sample rate "
      "1000 Hz)");
  bad("--q forget:2", "--q forget:2");
  bad("--q wobble", "--q wobble: expected none, forget:F or lowpass:ORDER:HZ");
  bad("--samples 1", "--samples 1: expected more than --lead + 1 = 2 samples");
  bad("--lead 0", "--lead 0: expected >= 1");
  bad("--learn-x 1,2", "--learn-x 1,2: expected three numbers KP,KI,KD");
  bad("--learn-y 1,x,2", "\"x\" is not a number");
  bad("--master z", "--master z: expected x or y");
  bad("--architecture sideways", "--architecture sideways: expected parallel or serial");
  bad("--controller pdilc --dx -1", "--dx -1: expected a position sampling distance > 0");
  bad("--stage /nonexistent/stage.toml", "/nonexistent/stage.toml");
}
