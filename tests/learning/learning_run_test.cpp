// Learning runs: TDILC against an independent implementation, iteration by iteration; the bad
// inputs; a diverging run stopped with its iteration and cause, nothing non-finite.
#include "pdilc/learning/learning_run.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "../cli_runner.hpp"
#include "pdilc/io/json_util.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/report/trial_output.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using pdilc::test::short_triangle;

namespace {

// An independent closed loop: the README's loop semantics written out with plain arrays from
// the continuous state space, discretised here by a truncated Taylor series of e^{A Ts}
// (converged to machine precision at Ts = 1 ms), not by plants/zoh.cpp.
struct PlainLoop {
  Eigen::MatrixXd Ad;
  Eigen::VectorXd Bd;
  Eigen::RowVectorXd C;
  double D, kp, ki, kd, ts;
  PlainLoop(const AxisModel& a, double ts_s) : ts(ts_s) {
    const auto ss = to_state_space(a.plant);
    const int n = ss.order();
    Eigen::MatrixXd term = Eigen::MatrixXd::Identity(n, n), sum = Eigen::MatrixXd::Identity(n, n);
    Eigen::MatrixXd integral = Eigen::MatrixXd::Identity(n, n) * ts;  // int_0^Ts e^{At} dt
    Eigen::MatrixXd iterm = integral;
    for (int k = 1; k < 30; ++k) {
      term = term * ss.A * ts / k;
      sum += term;
      iterm = iterm * ss.A * ts / (k + 1);
      integral += iterm;
    }
    Ad = sum, Bd = integral * ss.B, C = ss.C, D = ss.D;
    kp = a.feedback.kp, ki = a.feedback.ki, kd = a.feedback.kd;
  }
  // y, e for reference r and feedforward l (parallel architecture).
  void run(const std::vector<double>& r, const std::vector<double>& l,
           std::vector<double>& e) const {
    const std::size_t n = r.size();
    Eigen::VectorXd x = Eigen::VectorXd::Zero(Ad.rows());
    double sum = 0.0, eprev = 0.0, uprev = 0.0;
    e.assign(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      const double y = C.dot(x) + D * uprev;
      e[k] = r[k] - y;
      sum += e[k];
      const double u = kp * e[k] + ki * ts * sum + kd * (e[k] - eprev) / ts + l[k];
      eprev = e[k];
      x = Ad * x + Bd * u;
      uprev = u;
    }
  }
};

double rms_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}

}  // namespace

TEST_CASE("TDILC matches an independent implementation iteration by iteration", "[learning]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  LearningSettings ls;
  ls.controller = ControllerKind::tdilc;
  ls.iterations = 30;
  const LearningSetup setup = resolve_learning(st, tr, ls);
  const TrialRunner runner(st, tr, Integrator::exact);
  const LearningRun run = run_learning(runner, setup);
  REQUIRE(run.history.size() == 31);
  // The independent version: eq. (20) with dx -> Ts, lead 1, Q = I, the last sample held.
  const std::size_t n = tr.size();
  for (int a = 0; a < 2; ++a) {
    const PlainLoop loop(st.axis(a), st.ts_s);
    const PidGains& g = st.axis(a).learning;
    const double A = g.kp + st.ts_s * g.ki / 2 + g.kd / st.ts_s,
                 B = st.ts_s * g.ki / 2 - g.kd / st.ts_s;
    const std::vector<double>& r = a == 0 ? tr.x : tr.y;
    std::vector<double> l(n, 0.0), e;
    for (int j = 0; j <= 30; ++j) {
      loop.run(r, l, e);
      const double mine = rms_of(e);
      const double theirs = a == 0 ? run.history[j].rms_x : run.history[j].rms_y;
      INFO("axis " << a << " iteration " << j);
      REQUIRE(theirs == Approx(mine).epsilon(1e-6));
      std::vector<double> next(n);
      for (std::size_t k = 0; k + 1 < n; ++k) next[k] = l[k] + A * e[k + 1] + B * e[k];
      next[n - 1] = next[n - 2];
      if (j < 30) l = next;
    }
    // The learned signal applied in the last trial.
    double worst = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      worst = std::max(worst, std::abs(l[k] - run.learned[a][k]));
      scale = std::max(scale, std::abs(l[k]));
    }
    CHECK(worst <= 1e-6 * scale);
  }
}

TEST_CASE("learning settings: every bad input is a clear error", "[learning][bad-input]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  LearningSettings ls;
  ls.controller = ControllerKind::tdilc;
  SECTION("iterations <= 0") {
    ls.iterations = 0;
    REQUIRE_THROWS_WITH(resolve_learning(st, tr, ls),
                        Catch::Contains("--iterations 0: expected at least 1"));
  }
  SECTION("a lead longer than the trajectory") {
    ls.lead = static_cast<int>(tr.size());
    REQUIRE_THROWS_WITH(resolve_learning(st, tr, ls),
                        Catch::Contains("longer than the trajectory"));
  }
  SECTION("a Q cutoff at or above Nyquist") {
    ls.q = QFilterSpec::parse("lowpass:2:500");
    REQUIRE_THROWS_WITH(resolve_learning(st, tr, ls), Catch::Contains("Nyquist"));
  }
  SECTION("PDILC dx <= 0 or longer than the contour") {
    ls.controller = ControllerKind::pdilc;
    ls.dx_um = 0.0;
    REQUIRE_THROWS_WITH(resolve_learning(st, tr, ls),
                        Catch::Contains("--dx 0: expected a position sampling distance > 0"));
    ls.dx_um = 1000.0;
    REQUIRE_THROWS_WITH(resolve_learning(st, tr, ls),
                        Catch::Contains("longer than the master's travel"));
  }
  SECTION("PDILC with a master that reverses, or crawls while the slave moves") {
    ls.controller = ControllerKind::pdilc;
    Trajectory back = tr;  // x runs back by 1 µm between 0.8 and 0.82 s (0.05 µm a sample)
    for (std::size_t k = 800; k < back.size(); ++k)
      back.x[k] -= std::min(1.0, 0.05 * static_cast<double>(k - 800));
    REQUIRE_THROWS_WITH(
        resolve_learning(st, back, ls),
        Catch::Contains("the master x reverses from t = 0.8") && Catch::Contains("--master y"));
    Trajectory crawl = tr;  // y moves 5 µm while x stands still from 0.5 to 0.6 s
    for (std::size_t k = 500; k < crawl.size(); ++k) {
      crawl.x[k] = k <= 600 ? tr.x[500] : tr.x[k] - (tr.x[600] - tr.x[500]);
      crawl.y[k] += 5.0 * std::min(1.0, static_cast<double>(k - 500) / 100.0);
    }
    REQUIRE_THROWS_WITH(
        resolve_learning(st, crawl, ls),
        Catch::Contains("the slave y moves") && Catch::Contains("is not a function of x"));
  }
}

TEST_CASE("a diverging run stops at the bound with its iteration and cause, all finite",
          "[learning]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  LearningSettings ls;
  ls.controller = ControllerKind::tdilc;
  ls.iterations = 2000;
  ls.gains_x = PidGains{40.0, 0.0, 0.0};  // |1 - a h(1)| far above 1 in the serial architecture
  ls.architecture = Architecture::serial;
  ls.divergence_factor = 1e3;
  const LearningSetup setup = resolve_learning(st, tr, ls);
  const TrialRunner runner(st, tr, Integrator::exact);
  const LearningRun run = run_learning(runner, setup);
  REQUIRE(run.status == RunStatus::diverged);
  CHECK_THAT(run.message, Catch::Contains("diverged at iteration") &&
                              Catch::Contains("likely cause") && Catch::Contains("condition (23)"));
  CHECK(run.history.size() < 2001);
  for (const auto& h : run.history) {
    CHECK(std::isfinite(h.rms_x));
    CHECK(h.rms_x <= 1e3 * run.history.front().rms_x);
  }
  // The JSON document and the CSV files of the run are finite (they would refuse otherwise).
  const auto j = run_to_json(st, tr, setup, run,
                             runner.contour().all(run.last.x.y.data(), run.last.y.y.data()).rms());
  REQUIRE_NOTHROW(require_finite_json(j));
  CHECK(j["status"] == "diverged");
  REQUIRE_NOTHROW(write_run_outputs(test::scratch_dir("diverged"), st, tr, setup, run));
}

TEST_CASE("a PDILC trial in one pass equals master, lookup, then slave", "[learning][pdilc]") {
  Stage st = builtin_paper_stage();
  st.x.measurement.noise_um = 0.05;  // the slave looks up at the *measured* master position
  st.x.measurement.quantization_um = 0.01;
  st.y.measurement.noise_um = 0.02;
  const Trajectory tr = short_triangle(st);
  const std::size_t n = tr.size();
  const PositionGrid grid = PositionGrid::covering(0.0, 40.0, 0.05);
  // A table with time-indexed ends: 100 samples before the position cells, 90 after.
  const std::size_t before = 100, after = 90;
  std::vector<double> master_l(n), table(before + grid.nodes + after);
  for (std::size_t k = 0; k < n; ++k) master_l[k] = 0.3 * std::sin(0.01 * k);
  for (std::size_t i = 0; i < table.size(); ++i) table[i] = 0.5 * std::cos(0.02 * i);
  const PositionTable view{&grid, table.data(), before, n - after, before, after};

  // A plant of order 5 takes the pair kernel's fallback (one axis after the other).
  Stage high = st;
  // The same loop, realised with order 5: num and den times (s + a) for a few a (cancelled poles).
  for (double a = 30.0; high.y.plant.order() < 5; a *= 2.0) {
    high.y.plant = series(high.y.plant, TransferFunction{{1.0, a}, {1.0, a}});
  }
  // An index, not GENERATE_COPY(st, high): under Catch2 2.13 that handed the later passes a Stage
  // in the first pass's dead stack frame (AddressSanitizer: stack-use-after-return).
  const Stage& stage = GENERATE(0, 1) == 0 ? st : high;
  auto arch = GENERATE(Architecture::parallel, Architecture::serial);
  auto master = GENERATE(0, 1);
  CAPTURE(stage.y.plant.order(), static_cast<int>(arch), master);
  TrialRunner runner(stage, tr, Integrator::exact);
  TrialTrace one;
  runner.run_position(master, master_l.data(), view, arch, one, ContourMode::rms, 3);

  // Reference: the master alone, the slave's table looked up at what the master measured, the
  // slave alone.
  TrialTrace ref;
  AxisTrace& tm = master == 0 ? ref.x : ref.y;
  AxisTrace& ts = master == 0 ? ref.y : ref.x;
  runner.run_axis(master, master_l.data(), arch, tm, 3);
  // The lookup written out: time-indexed before sample 100 and from sample n - 90 on.
  std::vector<double> ls(n);
  for (std::size_t k = 0; k < n; ++k)
    ls[k] = k < before       ? table[k]
            : k >= n - after ? table[before + grid.nodes + (k - (n - after))]
                             : table[before + grid.cell(tm.seen_y()[k])];
  runner.run_axis(1 - master, ls.data(), arch, ts, 3);
  runner.finish(ref, ContourMode::rms);

  const AxisTrace& om = master == 0 ? one.x : one.y;
  const AxisTrace& os = master == 0 ? one.y : one.x;
  REQUIRE(os.l.size() == n);
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    worst = std::max({worst, std::abs(om.y[k] - tm.y[k]), std::abs(os.y[k] - ts.y[k]),
                      std::abs(os.u[k] - ts.u[k]), std::abs(os.l[k] - ls[k])});
  }
  CHECK(worst <= 1e-12);
  CHECK(one.rms_contour == Approx(ref.rms_contour).epsilon(1e-12));
  CHECK(one.rms_x == Approx(ref.rms_x).epsilon(1e-12));
  CHECK(one.rms_y == Approx(ref.rms_y).epsilon(1e-12));
  // The lookup moved the slave: the check above compares something that is not all zeros.
  CHECK(rms_of(ls) > 0.1);
}

TEST_CASE("PDILC learns the same on CVODE (master, lookup, slave) as on the exact pair path",
          "[learning][pdilc][cvode]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  LearningSettings ls;
  ls.controller = ControllerKind::pdilc;
  ls.iterations = 4;
  const LearningSetup s = resolve_learning(st, tr, ls);
  const LearningRun exact = run_learning(TrialRunner(st, tr, Integrator::exact), s);
  const LearningRun cvode = run_learning(TrialRunner(st, tr, Integrator::cvode), s);
  REQUIRE(exact.history.size() == 5);
  REQUIRE(cvode.history.size() == 5);
  for (std::size_t j = 0; j < exact.history.size(); ++j) {
    CHECK(cvode.history[j].rms_x == Approx(exact.history[j].rms_x).epsilon(1e-6));
    CHECK(cvode.history[j].rms_y == Approx(exact.history[j].rms_y).epsilon(1e-6));
    CHECK(cvode.history[j].rms_contour == Approx(exact.history[j].rms_contour).epsilon(1e-6));
  }
  // Learning happened: the contour error moved.
  CHECK(exact.history.back().rms_contour < 0.99 * exact.history.front().rms_contour);
}
