// pdilc learn's library side: one learning update from a measured trial. The trials are the
// model's own (run_tuned_trial), written to the record formats a machine produces and read back,
// so that K updates must reproduce the simulator's learning run trial by trial; the safety rules
// and every bad record are checked by their messages.
#include "pdilc/export/machine_learning.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/export/linuxcnc_names.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "tests/export/export_test_support.hpp"

using namespace pdilc;

namespace {

// A trial as the record CSV "t,x,y[,x_ref,y_ref]" at full precision.
std::string trial_csv(const TrialTrace& t, double ts, bool with_ref) {
  std::string s = with_ref ? "t,x,y,x_ref,y_ref\n" : "t,x,y\n";
  char buf[200];
  for (std::size_t k = 0; k < t.x.y.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g", static_cast<double>(k) * ts, t.x.y[k],
                  t.y.y[k]);
    s += buf;
    if (with_ref) {
      std::snprintf(buf, sizeof buf, ",%.17g,%.17g", t.x.r[k], t.y.r[k]);
      s += buf;
    }
    s += "\n";
  }
  return s;
}

// A trial as halsampler -t writes the export's recording: "k pos_x pos_y u_x u_y", positions in
// mm, every value times 2^100, printed with %f.
std::string trial_hal_record(const TrialTrace& t) {
  const double s = std::ldexp(1.0, linuxcnc::kRecordScaleExponent);
  std::string out;
  char buf[600];
  for (std::size_t k = 0; k < t.x.y.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%zu %f %f %f %f\n", k, t.x.y[k] / 1000.0 * s,
                  t.y.y[k] / 1000.0 * s, t.x.u[k] * s, t.y.u[k] * s);
    out += buf;
  }
  return out;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  REQUIRE(a.size() == b.size());
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

double peak(const std::vector<double>& v) {
  double p = 0.0;
  for (double x : v) p = std::max(p, std::abs(x));
  return p;
}

// K trials on the model: each recorded to `format`, read back, and learned from; returns the
// log rows. The tables applied in trial K and the RMS of each trial must equal run_learning's.
void check_learning_equals_simulation(const TunedConfig& tuned, const std::string& dir, bool hal) {
  const int K = 4;
  const Trajectory tr = tuned_config_trajectory(tuned);
  TunedConfig c = reset_tables(tuned);
  std::vector<LearningLogRow> log;
  for (int j = 0; j < K; ++j) {
    const TrialTrace t = run_tuned_trial(c, tr);
    const std::string rec = dir + "/trial" + std::to_string(j) + (hal ? ".txt" : ".csv");
    write_file_atomic(rec, hal ? trial_hal_record(t) : trial_csv(t, tr.ts_s, j % 2 == 1));
    const MeasuredTrial m = read_measured_trial(rec, tr, 1000.0);
    // The record formats lose no bit (the HAL record's mm, converted here, the last few).
    REQUIRE(max_abs_diff(m.y[0], t.x.y) <= (hal ? 1e-14 * peak(t.x.y) : 0.0));
    REQUIRE(max_abs_diff(m.y[1], t.y.y) <= (hal ? 1e-14 * peak(t.y.y) : 0.0));
    const LearnOutcome o = learn_from_trial(c, m, log);
    REQUIRE(o.accepted);
    log.push_back(o.row);
    c = o.next;
  }
  // The simulator: the same settings, K updates after the feedback-only trial.
  Stage stage = tuned.stage;
  LearningSettings s = tuned.learning;
  s.iterations = K;
  const LearningSetup setup = resolve_learning(stage, tr, s);
  const LearningRun run = run_learning(TrialRunner(stage, tr, Integrator::exact), setup);
  REQUIRE(run.history.size() == static_cast<std::size_t>(K + 1));
  for (int j = 0; j < K; ++j) {
    CHECK(log[j].rms_contour == Approx(run.history[j].rms_contour).epsilon(1e-12));
    CHECK(log[j].rms_x == Approx(run.history[j].rms_x).epsilon(1e-12));
  }
  // The tables after K updates are the ones run_learning applied in trial K.
  for (int a = 0; a < 2; ++a) {
    INFO("axis " << a);
    CHECK(max_abs_diff(c.feedforward[a], run.learned[a]) <= 1e-12 * peak(run.learned[a]));
    CHECK(peak(c.feedforward[a]) > 0.0);
  }
  CHECK(c.rms_contour == Approx(run.history[K].rms_contour).epsilon(1e-12));
  CHECK(c.feedforward_source == "trials");
}

}  // namespace

TEST_CASE("learn: TDILC updates from recorded CSV trials equal the simulator's", "[learn]") {
  const std::string dir = test::export_scratch("learn_tdilc");
  check_learning_equals_simulation(test::make_short_tdilc_config(dir + "/tri.csv"), dir, false);
}

TEST_CASE("learn: PDILC updates from HAL records equal the simulator's, both indexes", "[learn]") {
  for (PdilcIndex index : {PdilcIndex::commanded, PdilcIndex::measured}) {
    INFO("index " << static_cast<int>(index));
    const std::string dir = test::export_scratch("learn_pdilc");
    check_learning_equals_simulation(test::make_short_pdilc_config(dir + "/tri.csv", index), dir,
                                     true);
  }
}

namespace {

struct Fixture {
  std::string dir;
  TunedConfig c;
  Trajectory tr;
  TrialTrace t;  // the model's trial applying c's tables
  Fixture() : dir(test::export_scratch("learn_rules")) {
    c = test::make_short_tdilc_config(dir + "/tri.csv");
    tr = tuned_config_trajectory(c);
    t = run_tuned_trial(c, tr);
  }
  MeasuredTrial record(const TrialTrace& trace, const std::string& name = "rec.csv",
                       bool ref = false) const {
    write_file_atomic(dir + "/" + name, trial_csv(trace, tr.ts_s, ref));
    return read_measured_trial(dir + "/" + name, tr, 1000.0);
  }
  std::string bad(const std::string& text, const std::string& name = "bad.csv") const {
    write_file_atomic(dir + "/" + name, text);
    return message_of(
        [&] { learn_from_trial(c, read_measured_trial(dir + "/" + name, tr, 1000.0), {}); });
  }
};

}  // namespace

TEST_CASE("learn: the model's own trial is accepted, its numbers the model's", "[learn]") {
  const Fixture f;
  const LearnOutcome o = learn_from_trial(f.c, f.record(f.t), {});
  REQUIRE(o.accepted);
  CHECK(o.row.rms_contour == Approx(o.row.predicted_contour).epsilon(1e-12));
  CHECK(o.row.rms_contour == Approx(f.c.rms_contour).epsilon(1e-9));
  CHECK(o.row.table_change > 0.0);
  CHECK(o.summary().find("trial 1: RMS x") == 0);
}

TEST_CASE("learn: --max-rise refuses a trial worse than the previous one", "[learn]") {
  const Fixture f;
  std::vector<LearningLogRow> log(1);
  log[0].trial = 1, log[0].accepted = true, log[0].table_peak = 1.0;
  log[0].rms_contour = f.c.rms_contour / 1.2;  // this trial is 20 % worse
  const LearnOutcome o = learn_from_trial(f.c, f.record(f.t), log);
  CHECK_FALSE(o.accepted);
  CHECK(o.reason.find("exceeds trial 1's") != std::string::npos);
  CHECK(o.reason.find("by more than 10 % (--max-rise)") != std::string::npos);
  CHECK(o.row.table_change == 0.0);
  LearnOptions wide;
  wide.max_rise = 0.25;  // 20 % is within 25 %
  CHECK(learn_from_trial(f.c, f.record(f.t), log, wide).accepted);
}

TEST_CASE("learn: --max-rise refuses a trial worse than feedback only", "[learn]") {
  const Fixture f;
  // The measured y carries a ripple the model never predicted: far worse than feedback only.
  TrialTrace worse = f.t;
  const double fb = reset_tables(f.c).rms_contour;
  for (std::size_t k = 0; k < worse.y.y.size(); ++k)
    worse.y.y[k] += 2.0 * fb * std::sin(0.05 * static_cast<double>(k));
  const LearnOutcome model = learn_from_trial(f.c, f.record(worse), {});
  CHECK_FALSE(model.accepted);
  CHECK(model.reason.find("the model's feedback-only") != std::string::npos);
  // A measured feedback-only trial in the log is the reference when there is one.
  std::vector<LearningLogRow> log(2);
  log[0].trial = 1, log[0].accepted = true, log[0].table_peak = 0.0, log[0].rms_contour = 1e6;
  log[1].trial = 2, log[1].accepted = true, log[1].table_peak = 1.0, log[1].rms_contour = 1e6;
  CHECK(learn_from_trial(f.c, f.record(worse), log).accepted);
  log[0].rms_contour = fb;
  const LearnOutcome measured = learn_from_trial(f.c, f.record(worse), log);
  CHECK_FALSE(measured.accepted);
  CHECK(measured.reason.find("measured feedback-only trial's (trial 1)") != std::string::npos);
}

TEST_CASE("learn: --max-effort refuses a table beyond the control-effort bound", "[learn]") {
  const Fixture f;
  LearnOptions o;
  o.max_effort = "0.001";
  const LearnOutcome out = learn_from_trial(f.c, f.record(f.t), {}, o);
  CHECK_FALSE(out.accepted);
  CHECK(out.reason.find("beyond the bound 0.001 [input units] (--max-effort 0.001)") !=
        std::string::npos);
  o.max_effort = "none";
  CHECK(learn_from_trial(f.c, f.record(f.t), {}, o).accepted);
  // auto: the stage's u_limit; none on the paper's stage, which has none.
  const LearnOutcome a = learn_from_trial(f.c, f.record(f.t), {});
  CHECK(a.accepted);
  CHECK(a.effort_bound[0] == 0.0);
  CHECK(a.effort_peak[1] > 0.0);
  TunedConfig lim = f.c;
  lim.stage.y.u_limit = 0.5 * a.effort_peak[1];
  const LearnOutcome l = learn_from_trial(lim, f.record(f.t), {});
  CHECK_FALSE(l.accepted);
  CHECK(l.reason.find("peak |u_y|") != std::string::npos);
  CHECK(l.reason.find("(--max-effort auto)") != std::string::npos);
  o.max_effort = "lots";
  CHECK(message_of([&] { o.validate(); }) ==
        "--max-effort lots: expected auto, none or a bound > 0 [input units]");
}

TEST_CASE("learn: --max-step caps each entry's change, --reset gives zero tables", "[learn]") {
  const Fixture f;
  const LearnOutcome free = learn_from_trial(f.c, f.record(f.t), {});
  LearnOptions o;
  o.max_step = free.row.table_change / 4.0;
  const LearnOutcome capped = learn_from_trial(f.c, f.record(f.t), {}, o);
  REQUIRE(capped.accepted);
  CHECK(capped.row.table_change == Approx(o.max_step));
  for (int a = 0; a < 2; ++a)
    for (std::size_t i = 0; i < f.c.feedforward[a].size(); ++i) {
      const double d = capped.next.feedforward[a][i] - f.c.feedforward[a][i];
      const double want = free.next.feedforward[a][i] - f.c.feedforward[a][i];
      REQUIRE(std::abs(d) <= o.max_step * (1 + 1e-12));
      if (std::abs(want) <= o.max_step) REQUIRE(d == Approx(want).margin(1e-15));
    }
  const TunedConfig z = reset_tables(f.c);
  CHECK(peak(z.feedforward[0]) == 0.0);
  CHECK(peak(z.feedforward[1]) == 0.0);
  Stage s = f.c.stage;
  const LearningRun fb =
      run_learning(TrialRunner(s, f.tr, Integrator::exact), resolve_learning(s, f.tr, [&] {
                     LearningSettings l = f.c.learning;
                     l.iterations = 1;
                     return l;
                   }()));
  CHECK(z.rms_contour == Approx(fb.history[0].rms_contour).epsilon(1e-12));
}

TEST_CASE("learn: the record's commanded positions are checked against the trajectory", "[learn]") {
  const Fixture f;
  CHECK(learn_from_trial(f.c, f.record(f.t, "ref.csv", true), {}).accepted);
  TrialTrace off = f.t;
  off.y.r[700] += 0.5;  // µm: another path than the config's
  const std::string msg =
      message_of([&] { learn_from_trial(f.c, f.record(off, "ref_off.csv", true), {}); });
  CHECK(msg.find(f.dir + "/ref_off.csv:702: sample 700: y_ref = ") == 0);
  CHECK(msg.find("by 0.5 µm, the largest deviation: expected at most 0.001 µm") !=
        std::string::npos);
}

TEST_CASE("learn: every bad record is one line naming the file, line and what was expected",
          "[learn]") {
  const Fixture f;
  const std::string good = trial_csv(f.t, f.tr.ts_s, false);
  const std::size_t n = f.tr.size();
  const std::string p = f.dir + "/bad.csv";
  // One sample short.
  const std::string short_text = good.substr(0, good.rfind('\n', good.size() - 2) + 1);
  CHECK(f.bad(short_text) == p + ": " + std::to_string(n - 1) + " samples: expected " +
                                 std::to_string(n) +
                                 " (one per sample of the config's trajectory " + f.tr.name + ")");
  // Another sample time: the same samples at 2 ms.
  TrialTrace t = f.t;
  CHECK(f.bad(trial_csv(t, 2.0 * f.tr.ts_s, false))
            .find(p + ":3: column t: step 0.002 s from " +
                  "the previous row: expected a uniform "
                  "step of 0.001 s") == 0);
  // A NaN.
  std::string nan = good;
  const std::size_t row3 = nan.find('\n', nan.find('\n', nan.find('\n') + 1) + 1) + 1;  // line 4
  nan.replace(row3, nan.find(',', row3) - row3, "nan");
  CHECK(f.bad(nan).find(p + ":4: column t") == 0);
  // Missing columns.
  CHECK(f.bad("t,x\n0,1\n") == p + ":1: header is \"t,x\": expected exactly \"t,x,y\"");
  // Another trajectory: shifted by a work offset of 1 mm.
  TrialTrace shifted = f.t;
  for (double& v : shifted.x.y) v += 1000.0;
  write_file_atomic(p, trial_csv(shifted, f.tr.ts_s, false));
  const std::string off =
      message_of([&] { learn_from_trial(f.c, read_measured_trial(p, f.tr, 1000.0), {}); });
  CHECK(off.find(p + ":") == 0);
  CHECK(off.find(": sample ") != std::string::npos);
  CHECK(off.find(" µm off the model's prediction for this trial (") != std::string::npos);
  CHECK(off.find(" on " + f.tr.name + ": expected within 10 µm (--path-tolerance 0.25") !=
        std::string::npos);
  // The HAL record: a NaN, a lost period, the wrong length.
  const std::string hal = trial_hal_record(f.t);
  const std::string h = f.dir + "/bad.txt";
  std::string hal_nan = hal;
  hal_nan.replace(hal_nan.find("\n5 ") + 3,
                  hal_nan.find(' ', hal_nan.find("\n5 ") + 3) - (hal_nan.find("\n5 ") + 3), "nan");
  CHECK(f.bad(hal_nan, "bad.txt") == h + ":6: column 2: not finite");
  std::string lost = hal;
  lost.erase(lost.find("\n5 ") + 1, lost.find('\n', lost.find("\n5 ") + 1) - lost.find("\n5 "));
  CHECK(f.bad(lost, "bad.txt") ==
        h + ":6: sample 6: expected 5 (the sampler lost or reordered " + "periods)");
  CHECK(f.bad(hal.substr(0, hal.find("\n10 ") + 1), "bad.txt") ==
        h + ": 10 samples: expected " + std::to_string(n) + " (one per servo period of the trial)");
  CHECK(f.bad("", "bad.txt").find(h + ": empty file: expected a HAL record") == 0);
}

TEST_CASE("learn: a config whose tables do not fit, or without learning, is refused", "[learn]") {
  const Fixture f;
  TunedConfig c = f.c;
  c.feedforward[0].pop_back();
  c.feedforward[1].pop_back();
  const MeasuredTrial m = f.record(f.t);
  CHECK(message_of([&] {
          learn_from_trial(c, m, {});
        }).find("tuned config: feedforward.samples = " + std::to_string(f.tr.size() - 1)) == 0);
  std::string text = tuned_config_to_toml(f.c);
  const std::size_t at = text.find("controller = \"tdilc\"");
  REQUIRE(at != std::string::npos);
  text.replace(at, 20, "controller = \"fb\"");
  CHECK(message_of([&] { parse_tuned_config(text, "fb.toml"); }).find("fb.toml") == 0);
}

TEST_CASE("a true stage lends its plants to the config's controller", "[learn]") {
  const Fixture f;
  Stage t = builtin_paper_stage();
  t.x.plant.num[0] *= 1.15;
  t.y.delay_samples = 2;
  t.x.feedback = PidGains{9.0, 9.0, 9.0};  // the true stage's gains are not the controller's
  const TunedConfig c = with_true_plants(f.c, t);
  CHECK(c.stage.x.plant.num == t.x.plant.num);
  CHECK(c.stage.y.delay_samples == 2);
  CHECK(c.stage.x.feedback.kp == f.c.stage.x.feedback.kp);
  CHECK(c.stage.y.learning.kp == f.c.stage.y.learning.kp);
  CHECK(c.feedforward[0] == f.c.feedforward[0]);
  t.ts_s = 2e-3;
  CHECK(message_of([&] { with_true_plants(f.c, t); }) ==
        "true stage paper: ts_s = 0.002 s but the config's stage has 0.001 s: expected the same "
        "sample time");
}
