// `pdilc simulate`, `reproduce` and `tune` run as processes: their documents, their files, and
// every bad input as one line on stderr with exit status 1.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../cli_runner.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;
namespace fs = std::filesystem;

namespace {

void bad(const std::string& args, const std::string& text) {
  const auto r = test::run_cli(args);
  INFO(args << " -> " << r.err);
  REQUIRE(r.status == 1);
  REQUIRE_THAT(r.err, Catch::StartsWith("pdilc: ") && Catch::Contains(text));
  REQUIRE(r.err.find('\n') == r.err.size() - 1);  // one line
}

}  // namespace

TEST_CASE("simulate --json: feedback only equals the library's trial", "[cli][simulate]") {
  const auto r = test::run_cli("simulate --trajectory parabola --json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["iterations"].size() == 1);
  const Stage& st = builtin_paper_stage();
  const TrialRunner runner(st, make_trajectory("parabola", st.ts_s), Integrator::exact);
  TrialTrace t;
  runner.run(nullptr, nullptr, Architecture::parallel, t);
  CHECK(j["iterations"][0]["iteration"] == 0);
  CHECK(j["iterations"][0]["rms_x"].get<double>() == Approx(t.rms_x).epsilon(1e-12));
  CHECK(j["iterations"][0]["rms_y"].get<double>() == Approx(t.rms_y).epsilon(1e-12));
  CHECK(j["iterations"][0]["rms_contour"].get<double>() == Approx(t.rms_contour).epsilon(1e-12));
  CHECK(j["contour_estimators"]["exact"].get<double>() == Approx(t.rms_contour).epsilon(1e-12));
}

TEST_CASE("simulate with learning: one entry per iteration, CSV files with units",
          "[cli][simulate]") {
  const std::string dir = test::scratch_dir("simulate_out");
  const auto r = test::run_cli("simulate --controller pdilc --iterations 3 --json --out " + dir);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["iterations"].size() == 4);
  for (int i = 0; i < 4; ++i) CHECK(j["iterations"][i]["iteration"] == i);
  for (const char* f :
       {"trial_first.csv", "trial_last.csv", "history.csv", "learned_x.csv", "learned_y.csv"})
    CHECK(fs::exists(dir + "/" + f));
  const std::string csv = test::slurp(dir + "/trial_last.csv");
  CHECK_THAT(csv,
             Catch::Contains("# units: t [s]") && Catch::Contains("t,x_ref,x,x_err,x_u,x_learned"));
  // The CVODE path gives the same numbers on the linear paper stage.
  const auto c = test::run_cli("simulate --integrator cvode --json");
  REQUIRE(c.status == 0);
  const auto e = test::run_cli("simulate --json");
  CHECK(nlohmann::json::parse(c.out)["iterations"][0]["rms_x"].get<double>() ==
        Approx(nlohmann::json::parse(e.out)["iterations"][0]["rms_x"].get<double>()).epsilon(1e-6));
}

TEST_CASE("simulate refuses bad input with one line naming file, line and field",
          "[cli][simulate][bad-input]") {
  const std::string dir = test::scratch_dir("simulate_bad");
  std::string stage = builtin_paper_stage_toml();
  // An unstable closed loop: Kd = 40 on G_y's right-half-plane zero.
  std::string unstable = stage;
  unstable.replace(unstable.find("[y.feedback]\nkp = 3.0\nki = 2.0\nkd = 1.0"), 38,
                   "[y.feedback]\nkp = 3.0\nki = 2.0\nkd = 40.0");
  test::write_text(dir + "/unstable.toml", unstable);
  bad("simulate --stage " + dir + "/unstable.toml",
      "y: feedback PID (kp = 3, ki = 2, kd = 40) gives an unstable closed loop");
  bad("simulate --stage " + dir + "/unstable.toml", "poles z = ");
  std::string zero_ts = stage;
  zero_ts.replace(zero_ts.find("ts_s = 0.001"), 12, "ts_s = 0.0  ");
  test::write_text(dir + "/ts.toml", zero_ts);
  bad("simulate --stage " + dir + "/ts.toml",
      "ts.toml:10: ts_s: expected a sample period > 0 [s], got 0.0");
  std::string unknown = stage;
  unknown.replace(unknown.find("delay_samples = 0"), 17, "delays_samples = 0");
  test::write_text(dir + "/unknown.toml", unknown);
  bad("simulate --stage " + dir + "/unknown.toml",
      "unknown.toml:16: x.delays_samples: unknown key");
  std::string improper = stage;
  improper.replace(improper.find("num = [-0.0631, 2.132]"), 22, "num = [1.0, -0.0631, 2.132, 1.0]");
  test::write_text(dir + "/improper.toml", improper);
  bad("simulate --stage " + dir + "/improper.toml", "improper transfer function");
  bad("simulate --stage " + dir + "/missing.toml", "missing.toml: cannot open file");
  test::write_text(dir + "/bad.csv", "t,x,y\n0,0,0\n0.001,nan,0\n");
  bad("simulate --trajectory " + dir + "/bad.csv",
      "bad.csv:3: column x: \"nan\": expected a finite number");
  bad("simulate --controller tdilc --iterations 0", "--iterations 0: expected at least 1");
  bad("simulate --controller pdilc --dx -1", "--dx -1: expected a position sampling distance > 0");
  bad("simulate --controller tdilc --q lowpass:2:700", "Nyquist");
  bad("simulate --integrator rk4", "--integrator rk4: expected exact or cvode");
}

TEST_CASE("PDILC's --index and --ends: bad values and a master that rests mid-path",
          "[cli][simulate][bad-input][pdilc]") {
  const std::string dir = test::scratch_dir("simulate_pdilc_bad");
  bad("simulate --controller pdilc --index sideways", "--index");
  bad("simulate --controller pdilc --index sideways", "commanded");
  bad("simulate --controller pdilc --ends middle", "--ends");
  bad("simulate --controller pdilc --ends middle", "time");
  // A straight line whose master stops for 50 ms half-way (the slave stops with it).
  std::string csv = "t,x,y\n";
  double x = 0.0;
  for (int k = 0; k <= 1200; ++k) {
    if (k >= 100 && k < 1100 && !(k >= 600 && k < 650)) x += 0.05;
    csv +=
        std::to_string(k * 0.001) + "," + std::to_string(x) + "," + std::to_string(0.5 * x) + "\n";
  }
  test::write_text(dir + "/pause.csv", csv);
  bad("simulate --controller pdilc --index measured --trajectory " + dir + "/pause.csv",
      "--index measured: the master x rests mid-path");
  // The commanded index learns it (the resting samples look up one node).
  const auto ok = test::run_cli("simulate --controller pdilc --iterations 2 --json --trajectory " +
                                dir + "/pause.csv");
  INFO(ok.err);
  CHECK(ok.status == 0);
}

TEST_CASE("reproduce writes its tables, figures and report, JSON as the issue gives it",
          "[cli][reproduce]") {
  const std::string dir = test::scratch_dir("reproduce");
  const auto r = test::run_cli("reproduce --iterations 5 --json --out " + dir);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* s : {"triangle", "parabola"})
    for (const char* c : {"fb", "tdilc", "pdilc"})
      for (const char* k : {"rms_x", "rms_y", "rms_contour"}) CHECK(j[s][c][k].is_number());
  const std::string md = test::slurp(dir + "/report.md");
  CHECK_THAT(md, Catch::Contains("| FB + PDILC |") && Catch::Contains("What the analysis says") &&
                     Catch::Contains("Table II"));
  for (const char* s : {"triangle", "parabola"})
    for (const char* f : {"_contour_rms.png", "_xy.png", "_axis_errors.png"}) {
      const std::string png = dir + "/" + s + f;
      REQUIRE(fs::exists(png));
      CHECK(test::slurp(png).substr(1, 3) == "PNG");
    }
}

TEST_CASE("tune refuses bad input and writes no tuned config", "[cli][tune][bad-input]") {
  const std::string dir = test::scratch_dir("tune_bad");
  bad("tune --free fb.x.kp=5:1 --out " + dir, "--free fb.x.kp=5:1: lower bound 5 > upper bound 1");
  bad("tune --max-time 0.000001 --out " + dir, "--max-time 1e-06 s is shorter than one evaluation");
  bad("tune --controller fb --out " + dir, "has nothing to learn");
  CHECK_FALSE(fs::exists(dir + "/tuned.toml"));
}

TEST_CASE("tune --scenario: the file's settings apply, the command line wins", "[cli][tune]") {
  const std::string dir = test::scratch_dir("tune_scenario");
  test::write_text(
      dir + "/s.toml",
      "[tune]\ncontroller = \"tdilc\"\niterations = 5\narchitectures = [\"serial\"]\n"
      "max_evals = 12\nglobal_points = 8\nlocal_starts = 1\nu_max = \"none\"\nlong_run = 30\n"
      "free = "
      "[\"fb.x.kp=1:10:log\"]\n"
      // the known-feasible learning law of tests/tuning/tune_test.cpp, fixed
      "fix = [\"learn.x.kp=0.3\", \"learn.y.kp=0.3\", \"learn.x.kd=0\", \"learn.y.kd=0\", "
      "\"q.cutoff_hz=2\", \"q.forget=1\", \"fb.y.kp=3\", \"fb.y.ki=2\", \"fb.y.kd=1\", "
      "\"fb.x.ki=1\", \"fb.x.kd=1\"]\n");
  const auto r = test::run_cli("tune --scenario " + dir + "/s.toml --no-report --json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["evaluations"].get<long>() <= 12);
  CHECK(j["tuned"]["gains"]["architecture"] == "serial");
  CHECK(j["tuned"]["gains"]["feedback"]["x"]["kp"].get<double>() >= 1.0);
  CHECK(j["tuned"]["gains"]["feedback"]["x"]["kp"].get<double>() <= 10.0);
  CHECK(j["tuned"]["long_run"]["iterations"] == 30);
  CHECK(j["baseline"]["long_run"]["iterations"] == 30);
  const auto o = test::run_cli("tune --scenario " + dir +
                               "/s.toml --max-evals 6 --long-run 0 --no-report --json");
  REQUIRE(o.status == 0);
  CHECK(nlohmann::json::parse(o.out)["evaluations"].get<long>() <= 6);
  CHECK_FALSE(nlohmann::json::parse(o.out)["tuned"].contains("long_run"));
  // The example scenario file of the docs is a valid one (run here with a tiny budget).
  const auto ex = test::run_cli("tune --scenario " + std::string(PDILC_SOURCE_DIR) +
                                "/examples/tune_scenario.toml --iterations 2 --max-evals 2 "
                                "--long-run 0 --no-report --json");
  CHECK(ex.status == 0);
  test::write_text(dir + "/bad.toml", "[tune]\niterations = 5\nmax_evalz = 3\n");
  bad("tune --scenario " + dir + "/bad.toml", "bad.toml:3: tune.max_evalz: unknown key");
}
