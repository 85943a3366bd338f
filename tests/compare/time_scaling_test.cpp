// A feed-rate override: the trajectory at another speed with its geometry unchanged, an
// override of 1 that is the nominal condition exactly, TDILC's table resampled onto the scaled
// time axis against an independent interpolation, PDILC's table reused as it is (carried over);
// the other conditions against the nominal one.
#include "pdilc/compare/time_scaling.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/compare/comparison.hpp"
#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/compare/frozen_support.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using pdilc::test::frozen;
using pdilc::test::short_triangle;

namespace {

// The independent reference: linear interpolation in time of the samples (t_j, v_j) at t.
double interpolate_in_time(const std::vector<double>& t, const std::vector<double>& v, double at) {
  if (at >= t.back()) return v.back();
  const auto it = std::upper_bound(t.begin(), t.end(), at);
  const std::size_t j = static_cast<std::size_t>(it - t.begin()) - 1;
  return v[j] + (at - t[j]) / (t[j + 1] - t[j]) * (v[j + 1] - v[j]);
}

}  // namespace

TEST_CASE("a trajectory at another speed keeps its contour and scales its time axis", "[compare]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  const Trajectory same = scale_trajectory_time(tr, 1.0);
  REQUIRE(same.size() == tr.size());
  for (std::size_t k = 0; k < tr.size(); ++k) {
    REQUIRE(same.t[k] == tr.t[k]);
    REQUIRE(same.x[k] == tr.x[k]);
    REQUIRE(same.y[k] == tr.y[k]);
  }
  for (double f : {0.8, 1.25, 2.0}) {
    INFO("factor " << f);
    const Trajectory s = scale_trajectory_time(tr, f);
    CHECK(s.size() == static_cast<std::size_t>(std::floor((tr.size() - 1) / f + 1e-9)) + 1);
    CHECK(s.x.front() == tr.x.front());
    CHECK(s.x.back() == Approx(tr.x.back()).margin(1e-9));
    // The master at sample k is the original master at time k Ts f (the motion profile's
    // analytic position; linear interpolation between samples is within max|x''| Ts^2 / 8,
    // bounded here by the largest second difference of the samples).
    TriangleSpec spec = default_triangle_spec();
    spec.motion.length_um = 40.0, spec.motion.speed_um_s = 30.0;
    double worst_x = 0.0, worst_y = 0.0, d2 = 0.0;
    for (std::size_t k = 1; k + 1 < tr.size(); ++k)
      d2 = std::max(d2, std::abs(tr.x[k + 1] - 2.0 * tr.x[k] + tr.x[k - 1]));
    for (std::size_t k = 0; k < s.size(); ++k) {
      double x, v, a;
      spec.motion.eval(std::min(static_cast<double>(k) * st.ts_s * f, tr.t.back()), x, v, a);
      worst_x = std::max(worst_x, std::abs(s.x[k] - x));
      worst_y = std::max(worst_y, std::abs(s.y[k] - tr.shape->eval(s.x[k]).f));
      CHECK(s.t[k] == Approx(static_cast<double>(k) * st.ts_s).margin(1e-12));
    }
    CHECK(worst_x <= 1.01 * d2 / 8.0 + 1e-12);  // [µm]
    CHECK(worst_y < 1e-12);                     // on the contour: the geometry is unchanged
  }
}

TEST_CASE("an override of 1.0 equals the nominal condition exactly", "[compare]") {
  const Trajectory tr = short_triangle(builtin_paper_stage());
  struct Case {
    ControllerKind k;
    PdilcEnds ends;
  };
  for (const Case c : {Case{ControllerKind::tdilc, PdilcEnds::pinned},
                       Case{ControllerKind::pdilc, PdilcEnds::pinned},
                       Case{ControllerKind::pdilc, PdilcEnds::time},
                       Case{ControllerKind::ccilc, PdilcEnds::pinned}}) {
    INFO(to_string(c.k) << " ends " << to_string(c.ends));
    const FrozenController fc = frozen(c.k, tr, c.ends);
    const ConditionResult n = evaluate_condition(fc, tr, parse_condition("nominal"), 3);
    const ConditionResult o = evaluate_condition(fc, tr, parse_condition("override:1"), 3);
    REQUIRE(n.evaluated);
    REQUIRE(o.evaluated);
    CHECK(o.condition == "override:1");
    CHECK(n.frozen.rms_contour > 0.0);
    CHECK(o.frozen.rms_contour == n.frozen.rms_contour);
    CHECK(o.frozen.rms_x == n.frozen.rms_x);
    CHECK(o.frozen.rms_y == n.frozen.rms_y);
    CHECK(o.relearned.rms_contour == n.relearned.rms_contour);
    CHECK(o.rest_share == n.rest_share);
    // ... and another speed is another result (the comparison above is not vacuous).
    const ConditionResult f = evaluate_condition(fc, tr, parse_condition("override:1.25"), 3);
    REQUIRE(f.evaluated);
    CHECK(f.frozen.rms_contour != n.frozen.rms_contour);
  }
}

TEST_CASE("at another speed PDILC's table is the same table and TDILC's is resampled",
          "[compare]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  for (double f : {0.8, 1.25}) {
    INFO("factor " << f);
    const Trajectory fast = scale_trajectory_time(tr, f);
    const std::vector<double> warp = feed_override_warp(tr, {f, f});
    REQUIRE(warp.size() == fast.size());
    for (ControllerKind k : {ControllerKind::tdilc, ControllerKind::ccilc}) {
      const FrozenController fc = frozen(k, tr);
      const LearningSetup to = resolve_learning(fc.stage, fast, fc.settings);
      const Tables t = transfer_tables(fc.setup, to, fc.limit, warp);
      for (int a = 0; a < 2; ++a) {
        REQUIRE(t[a].size() == fast.size());
        double worst = 0.0;
        for (std::size_t j = 0; j < fast.size(); ++j)
          worst = std::max(
              worst, std::abs(t[a][j] - interpolate_in_time(tr.t, fc.limit[a], fast.t[j] * f)));
        CHECK(worst < 1e-9);
      }
    }
    // PDILC (the default hybrid table, and the pinned table): carried over to the faster
    // trajectory, the same table, entry by entry.
    for (PdilcEnds ends : {PdilcEnds::time, PdilcEnds::pinned}) {
      INFO(to_string(ends));
      const FrozenController pd = frozen(ControllerKind::pdilc, tr, ends);
      const LearningSetup to = carry_over(pd.setup, fast);
      REQUIRE(to.grid.nodes == pd.setup.grid.nodes);
      REQUIRE(to.table_size() == pd.setup.table_size());
      const Tables t = transfer_tables(pd.setup, to, pd.limit, warp);
      for (int a = 0; a < 2; ++a) {
        REQUIRE(t[a] == pd.limit[a]);
        CHECK(*std::max_element(t[a].begin(), t[a].end()) > 0.0);
      }
      // The rests act by the sample count on the new trajectory: they start at its own
      // samples (the master leaves its start and arrives at its end at other samples).
      if (ends == PdilcEnds::time) {
        std::size_t first_move = 1;
        while (fast.x[first_move] == fast.x[0]) ++first_move;
        CHECK(to.k_move == first_move);
        CHECK(to.k_move != pd.setup.k_move);  // the rest is 1/F as long
        CHECK(to.k_arrive != pd.setup.k_arrive);
      }
    }
  }
  // Different grids are refused.
  const FrozenController pd = frozen(ControllerKind::pdilc, tr);
  LearningSettings other = pd.settings;
  other.dx_um = 0.05;
  const LearningSetup coarse = resolve_learning(pd.stage, tr, other);
  CHECK_THROWS_WITH(transfer_tables(pd.setup, coarse, pd.limit, feed_override_warp(tr, {1, 1})),
                    Catch::Contains("the position grid differs"));
  // A trajectory of another path cannot carry the table.
  Trajectory longer = tr;
  for (double& x : longer.x) x *= 1.1;
  CHECK_THROWS_WITH(carry_over(pd.setup, longer),
                    Catch::Contains("carry_over") && Catch::Contains("expected the same path"));
}

TEST_CASE("master friction and encoder noise change the frozen controller's result", "[compare]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle(st);
  const FrozenController fc = frozen(ControllerKind::tdilc, tr);
  const ConditionResult n = evaluate_condition(fc, tr, parse_condition("nominal"), 3);
  // Zero friction on the CVODE path: the same plant as the exact path (to its tolerances).
  const ConditionResult f0 = evaluate_condition(fc, tr, parse_condition("master-friction:0"), 3);
  const double peak = master_peak_u(st, tr);
  Condition friction = parse_condition("master-friction");
  friction.friction = 0.05 * peak;
  const ConditionResult f = evaluate_condition(fc, tr, friction, 3);
  const ConditionResult z = evaluate_condition(fc, tr, parse_condition("noise:0.01:0.005"), 3);
  REQUIRE(n.evaluated);
  REQUIRE(f0.evaluated);
  REQUIRE(f.evaluated);
  REQUIRE(z.evaluated);
  CHECK(f0.frozen.rms_contour == Approx(n.frozen.rms_contour).epsilon(1e-3));
  // Friction at 5 % of the master's peak |u| slows the master; it repeats from trial to trial,
  // so relearning removes part of the error it causes.
  CHECK(f.frozen.rms_x > 1.2 * n.frozen.rms_x);
  CHECK(f.relearned.rms_x < f.frozen.rms_x);
  CHECK(z.frozen.rms_contour != n.frozen.rms_contour);
  CHECK(std::isfinite(z.relearned.rms_contour));
  CHECK_THROWS_WITH(evaluate_condition(fc, tr, parse_condition("master-friction"), 3),
                    Catch::Contains("without a resolved value"));
}

TEST_CASE("the rests' share of the squared contour error", "[compare]") {
  // Samples 0, 1 and 3 are rests (the master at its first or last value): (1 + 1) / 6.
  CHECK(rest_share({1.0, 1.0, 2.0, 0.0}, {0.0, 0.0, 0.5, 1.0}) == Approx(1.0 / 3.0).epsilon(1e-15));
  CHECK(rest_share({0.0, 0.0}, {0.0, 1.0}) == 0.0);
}
