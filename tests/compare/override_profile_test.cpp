// A feed override turned during the move (override-profile): a profile of equal values is the
// constant override bit for bit; a profile's trajectory stays on the contour and its master
// passes the same positions at the profile's speed; a time-indexed table is played by sample
// index (written out here) or resampled at the warp (against an independent inversion of the
// master's path); PDILC's frozen table is the learned one, unchanged.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/compare/condition_evaluation.hpp"
#include "pdilc/compare/time_scaling.hpp"
#include "tests/compare/frozen_support.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using pdilc::test::frozen;
using pdilc::test::short_triangle;

namespace {

// The profile 1 : 0.7 : 1.1 written out: linear from 1 at the start of the travel to 0.7 at its
// middle and 1.1 at its end.
double knob(double path) {
  path = std::clamp(path, 0.0, 1.0);
  return path < 0.5 ? 1.0 + (0.7 - 1.0) * path / 0.5 : 0.7 + (1.1 - 0.7) * (path - 0.5) / 0.5;
}
const std::vector<double> kProfile{1.0, 0.7, 1.1};

// The samples at the first value of v, and at its last.
std::size_t leading(const std::vector<double>& v) {
  std::size_t k = 0;
  while (k < v.size() && v[k] == v.front()) ++k;
  return k;
}
std::size_t trailing(const std::vector<double>& v) {
  std::size_t k = 0;
  while (k < v.size() && v[v.size() - 1 - k] == v.back()) ++k;
  return k;
}

// The frozen trial of `tables` on `trajectory` with `setup`, as the controller runs it.
TrialTrace frozen_trial(const FrozenController& c, const Trajectory& trajectory,
                        const LearningSetup& setup, const Tables& tables) {
  LearningStep step(TrialRunner(c.stage, trajectory, Integrator::exact), setup);
  TrialTrace trace;
  Tables next;
  step.apply(tables, next, trace, ContourMode::per_sample, 0);
  return trace;
}

}  // namespace

TEST_CASE("a profile of equal values is the constant override exactly", "[compare]") {
  const Trajectory tr = short_triangle(builtin_paper_stage());
  const std::size_t n = tr.size();
  for (double f : {0.8, 1.0, 1.25, 2.0}) {
    INFO("F " << f);
    // The warp of the constant override: s[k] = k F as a product, the scaled length.
    const std::vector<double> warp = feed_override_warp(tr, {f, f, f});
    REQUIRE(warp.size() == static_cast<std::size_t>(std::floor((n - 1) / f + 1e-9)) + 1);
    for (std::size_t k = 0; k < warp.size(); ++k) REQUIRE(warp[k] == static_cast<double>(k) * f);
    const Trajectory p = override_trajectory(tr, {f, f, f});
    const Trajectory c = scale_trajectory_time(tr, f);
    REQUIRE(p.size() == c.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      REQUIRE(p.t[k] == c.t[k]);
      REQUIRE(p.x[k] == c.x[k]);
      REQUIRE(p.y[k] == c.y[k]);
      // The master at the fractional sample k F of the nominal one, linearly interpolated.
      const double s = static_cast<double>(k) * f;
      const auto i = static_cast<std::size_t>(std::floor(s));
      const double want = i + 1 >= n ? tr.x.back() : tr.x[i] + (s - i) * (tr.x[i + 1] - tr.x[i]);
      REQUIRE(p.x[k] == Approx(want).margin(1e-12));
    }
  }
  // ... and in the comparison: the same numbers, played and resampled.
  const FrozenController fc = frozen(ControllerKind::tdilc, tr);
  for (TimeTablePlay play : {TimeTablePlay::resampled, TimeTablePlay::played}) {
    INFO(to_string(play));
    const ConditionResult a =
        evaluate_condition(fc, tr, parse_condition("override-profile:0.8:0.8"), 2, play);
    const ConditionResult b = evaluate_condition(fc, tr, parse_condition("override:0.8"), 2, play);
    REQUIRE(a.evaluated);
    REQUIRE(b.evaluated);
    CHECK(a.overridden);
    CHECK(a.play == play);
    CHECK(a.frozen.rms_contour == b.frozen.rms_contour);
    CHECK(a.relearned.rms_contour == b.relearned.rms_contour);
  }
}

TEST_CASE("a profile's trajectory stays on the contour and its master passes the same positions",
          "[compare]") {
  const Trajectory tr = short_triangle(builtin_paper_stage());
  const std::vector<double> warp = feed_override_warp(tr, kProfile);
  const Trajectory o = override_trajectory(tr, kProfile);
  REQUIRE(o.size() == warp.size());
  const double x0 = tr.x.front(), travel = tr.x.back() - tr.x.front();
  double worst_y = 0.0, worst_step = 0.0, worst_rate = 0.0, nominal_step = 0.0;
  for (std::size_t k = 1; k < tr.size(); ++k)
    nominal_step = std::max(nominal_step, tr.x[k] - tr.x[k - 1]);
  for (std::size_t k = 0; k < o.size(); ++k) {
    CHECK(o.t[k] == Approx(static_cast<double>(k) * tr.ts_s).margin(1e-12));
    worst_y = std::max(worst_y, std::abs(o.y[k] - tr.shape->eval(o.x[k]).f));
    if (k == 0) continue;
    REQUIRE(o.x[k] >= o.x[k - 1]);  // the master never backs off
    worst_step = std::max(worst_step, o.x[k] - o.x[k - 1]);
    // The path parameter advances by the knob's value where the master is.
    worst_rate =
        std::max(worst_rate, std::abs(warp[k] - warp[k - 1] - knob((o.x[k - 1] - x0) / travel)));
  }
  CHECK(worst_y < 1e-12);     // y = f(x): the geometry is unchanged
  CHECK(worst_rate < 1e-12);  // [samples]
  CHECK(o.x.front() == x0);
  CHECK(o.x.back() == Approx(tr.x.back()).margin(1e-9));
  // No position skipped: a step is at most the fastest knob (1.1) times the nominal one.
  CHECK(worst_step <= 1.1 * nominal_step * (1.0 + 1e-9));
  // The rests run at F1 = 1 (the same samples) and Fn = 1.1.
  CHECK(leading(o.x) == leading(tr.x));
  CHECK(std::abs(static_cast<double>(trailing(o.x)) - trailing(tr.x) / 1.1) <= 2.0);
  // Its duration: each nominal sample takes 1 / F samples at the knob's value there.
  double samples = 0.0;
  for (std::size_t j = 0; j + 1 < tr.size(); ++j) samples += 1.0 / knob((tr.x[j] - x0) / travel);
  CHECK(static_cast<double>(o.size()) == Approx(samples).epsilon(2e-3));
  CHECK(o.size() > tr.size());  // slower in the middle than the 1.1 at the end makes up
  CHECK_THAT(o.description, Catch::Contains("feed override 1:0.7:1.1 over the path"));
}

TEST_CASE("played is the time-indexed table looked up by sample index, resampled is at the warp",
          "[compare]") {
  const Trajectory tr = short_triangle(builtin_paper_stage());
  const std::size_t n = tr.size();
  for (ControllerKind k : {ControllerKind::tdilc, ControllerKind::ccilc}) {
    const FrozenController fc = frozen(k, tr);
    for (const char* text : {"override-profile:1:0.7:1.1", "override:1.25", "override:0.8"}) {
      INFO(to_string(k) << " " << text);
      const Condition cond = parse_condition(text);
      std::vector<double> warp;
      const Trajectory o = override_trajectory(tr, cond.feed_profile(), 0, &warp);
      LearningSettings ls = fc.settings;
      ls.iterations = 2;
      const LearningSetup to = resolve_learning(fc.stage, o, ls);
      // Played, written out: entry k at sample k, the last entry beyond the table's end.
      Tables played;
      for (int a = 0; a < 2; ++a)
        for (std::size_t j = 0; j < o.size(); ++j)
          played[a].push_back(fc.limit[a][j < n ? j : n - 1]);
      const Tables t = transfer_tables(fc.setup, to, fc.limit, warp, TimeTablePlay::played);
      CHECK(t[0] == played[0]);
      CHECK(t[1] == played[1]);
      const ConditionResult rp = evaluate_condition(fc, tr, cond, 2, TimeTablePlay::played);
      const ConditionResult rr = evaluate_condition(fc, tr, cond, 2, TimeTablePlay::resampled);
      REQUIRE(rp.evaluated);
      REQUIRE(rr.evaluated);
      CHECK(rp.frozen.rms_contour == frozen_trial(fc, o, to, played).rms_contour);
      CHECK(rp.frozen.rms_contour != rr.frozen.rms_contour);  // two different tables
      // Resampled: the learned table where the nominal master was at this sample's position
      // (the master's path inverted, where it moves by more than 1e-4 µm a sample).
      const Tables r = transfer_tables(fc.setup, to, fc.limit, warp);
      for (int a = 0; a < 2; ++a) {
        const double scale =
            std::max(1e-12, std::abs(*std::max_element(
                                fc.limit[a].begin(), fc.limit[a].end(),
                                [](double u, double v) { return std::abs(u) < std::abs(v); })));
        double worst = 0.0;
        std::size_t checked = 0;
        for (std::size_t j = 0; j < o.size(); ++j) {
          const auto it = std::upper_bound(tr.x.begin(), tr.x.end(), o.x[j]);
          if (it == tr.x.begin() || it == tr.x.end()) continue;
          const std::size_t i = static_cast<std::size_t>(it - tr.x.begin()) - 1;
          if (tr.x[i + 1] - tr.x[i] < 1e-4) continue;
          const double s = i + (o.x[j] - tr.x[i]) / (tr.x[i + 1] - tr.x[i]);
          const double want = fc.limit[a][i] + (s - i) * (fc.limit[a][i + 1] - fc.limit[a][i]);
          worst = std::max(worst, std::abs(r[a][j] - want));
          ++checked;
        }
        CHECK(checked > o.size() / 3);
        CHECK(worst <= 1e-6 * scale);
      }
    }
    // Without an override the two are the same table.
    const ConditionResult np =
        evaluate_condition(fc, tr, parse_condition("nominal"), 2, TimeTablePlay::played);
    const ConditionResult nr = evaluate_condition(fc, tr, parse_condition("nominal"), 2);
    CHECK_FALSE(np.overridden);
    CHECK(np.frozen.rms_contour == nr.frozen.rms_contour);
  }
}

TEST_CASE("under a profile PDILC's frozen table is the learned one, unchanged", "[compare]") {
  const Trajectory tr = short_triangle(builtin_paper_stage());
  for (PdilcEnds ends : {PdilcEnds::time, PdilcEnds::pinned}) {
    INFO(to_string(ends));
    const FrozenController pd = frozen(ControllerKind::pdilc, tr, ends);
    std::vector<double> warp;
    const Trajectory o = override_trajectory(tr, kProfile, 0, &warp);
    const LearningSetup to = carry_over(pd.setup, o);
    const Tables t = transfer_tables(pd.setup, to, pd.limit, warp, TimeTablePlay::played);
    CHECK(t[0] == pd.limit[0]);
    CHECK(t[1] == pd.limit[1]);
    const Condition cond = parse_condition("override-profile:1:0.7:1.1");
    const ConditionResult a = evaluate_condition(pd, tr, cond, 2, TimeTablePlay::played);
    const ConditionResult b = evaluate_condition(pd, tr, cond, 2, TimeTablePlay::resampled);
    REQUIRE(a.evaluated);
    REQUIRE(b.evaluated);
    // It knows nothing of the override: how a time table would be applied does not matter.
    CHECK(a.frozen.rms_contour == b.frozen.rms_contour);
    CHECK(a.relearned.rms_contour == b.relearned.rms_contour);
    CHECK(a.frozen.rms_contour == frozen_trial(pd, o, to, pd.limit).rms_contour);
    CHECK(a.frozen.rms_contour > 0.0);
  }
}
