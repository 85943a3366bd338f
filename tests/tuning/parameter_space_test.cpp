// The tuner's decision variables: parsing, bounds, scaling, and their bad inputs.
#include "pdilc/tuning/parameter_space.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/base/constants.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/evaluator.hpp"
#include "pdilc/tuning/search.hpp"
#include "pdilc/tuning/search_box.hpp"

using namespace pdilc;

TEST_CASE("parameter space: free and fixed parameters, unit-cube round trip", "[tune]") {
  auto s = ParameterSpace::defaults(builtin_paper_stage(), ControllerKind::tdilc, 1e-3);
  s.apply("fb.x.kp=1:100:log", "--free");
  s.apply("learn.y.kp=0.25", "--fix");
  CHECK(s.get("fb.x.kp").free);
  CHECK(s.get("fb.x.kp").scale == Scale::log);
  CHECK_FALSE(s.get("learn.y.kp").free);
  CHECK(s.get("learn.y.kp").value == 0.25);
  const auto names = s.free_names();
  REQUIRE(names.size() == s.dimension());
  // The centre of the cube is the geometric mean on a log scale, the midpoint on a linear one.
  const TuneCandidate c = s.decode(std::vector<double>(s.dimension(), 0.5), TuneCandidate{});
  CHECK(c.feedback[0].kp == Approx(10.0).epsilon(1e-12));
  CHECK(c.learning[1].kp == 0.25);
  CHECK(c.learning[0].kp == Approx(0.0).margin(1e-15));  // [-2, 2] linear
  std::vector<double> u(s.dimension());
  for (std::size_t i = 0; i < u.size(); ++i) u[i] = 0.1 + 0.8 * std::fmod(0.37 * (i + 1), 1.0);
  const auto back = s.encode(s.decode(u, TuneCandidate{}));
  for (std::size_t i = 0; i < u.size(); ++i) CHECK(back[i] == Approx(u[i]).epsilon(1e-12));
  // Points outside the cube (COBYLA may step out) are clamped onto its faces.
  const TuneCandidate out = s.decode(std::vector<double>(s.dimension(), 1.7), TuneCandidate{});
  CHECK(out.feedback[0].kp == Approx(100.0).epsilon(1e-12));
}

TEST_CASE("parameter space bad inputs name the option", "[tune][bad-input]") {
  {
    // Q's DC gain: fixed at 1 by default, free with the low-pass on request, within its
    // physical range (0, 1].
    ParameterSpace p = ParameterSpace::defaults(builtin_paper_stage(), ControllerKind::tdilc, 1e-3);
    CHECK_FALSE(p.get("q.forget").free);
    CHECK(p.get("q.forget").value == 1.0);
    CHECK(p.get("q.cutoff_hz").free);
    p.apply("q.forget=0.9:1", "--free");
    CHECK_NOTHROW(p.check_free_parameters());
    p.apply("q.forget=0.9:1.2", "--free");
    CHECK_THROWS_WITH(p.check_free_parameters(),
                      Catch::Contains("--free q.forget=0.9:1.2: the forgetting factor (Q's DC "
                                      "gain) is physical in (0, 1]: expected 0 < LO <= HI <= 1"));
    p.apply("q.forget=0:1", "--free");
    CHECK_THROWS_WITH(p.check_free_parameters(), Catch::Contains("--free q.forget=0:1: "));
    p.apply("q.forget=1.5", "--fix");
    CHECK_THROWS_WITH(p.check_free_parameters(),
                      Catch::Contains("--fix q.forget=1.5: the forgetting factor (Q's DC gain) is "
                                      "physical in (0, 1]: expected 0 < F <= 1"));
    p.apply("q.forget=1", "--fix");
    CHECK_NOTHROW(p.check_free_parameters());
  }
  auto s = ParameterSpace::defaults(builtin_paper_stage(), ControllerKind::pdilc, 0.03);
  REQUIRE_THROWS_WITH(s.apply("fb.x.kp=5:1", "--free"),
                      Catch::Contains("--free fb.x.kp=5:1: lower bound 5 > upper bound 1"));
  REQUIRE_THROWS_WITH(s.apply("fb.z.kp=1:2", "--free"),
                      Catch::Contains("--free: unknown parameter \"fb.z.kp\""));
  REQUIRE_THROWS_WITH(s.apply("fb.x.kp=-1:2:log", "--free"),
                      Catch::Contains("a log scale needs bounds > 0"));
  REQUIRE_THROWS_WITH(s.apply("fb.x.kp", "--free"),
                      Catch::Contains("expected NAME=LO:HI[:log] or NAME=VALUE"));
  REQUIRE_THROWS_WITH(s.apply("fb.x.kp=abc", "--fix"), Catch::Contains("\"abc\" is not a number"));
}

TEST_CASE("Halton points: deterministic for a seed, in the unit cube, low discrepancy", "[tune]") {
  const auto a = halton_points(500, 6, 7), b = halton_points(500, 6, 7),
             c = halton_points(500, 6, 8);
  CHECK(a == b);
  CHECK(a != c);
  // Each coordinate fills [0,1) evenly: every tenth of the interval holds 50 +- 3 of 500 points.
  for (std::size_t d = 0; d < 6; ++d) {
    int bins[10] = {0};
    for (const auto& p : a) {
      REQUIRE(p[d] >= 0.0);
      REQUIRE(p[d] < 1.0);
      ++bins[static_cast<int>(p[d] * 10)];
    }
    for (int k = 0; k < 10; ++k) CHECK(std::abs(bins[k] - 50) <= 3);
  }
}

TEST_CASE("CCILC's contour learning gains are decision variables of its space only", "[tune]") {
  const Stage& st = builtin_paper_stage();
  const auto s = ParameterSpace::defaults(st, ControllerKind::ccilc, st.ts_s);
  CHECK(s.get("learn.c.kp").free);
  CHECK(s.get("learn.c.kd").free);
  // The range of the axes' learning gains (the smaller of the two scales, search_box.hpp).
  const BoxScales scales = box_scales(st);
  const double l = std::min(scales.learning[0], scales.learning[1]);
  CHECK(s.get("learn.c.kp").upper == Approx(l).epsilon(1e-15));
  // kd: the D term's gain kd w at the box's lowest Q cutoff (0.5 Hz) equals l.
  CHECK(s.get("learn.c.kd").upper * 2.0 * kPi * 0.5 == Approx(l).epsilon(1e-12));
  CHECK_FALSE(s.get("learn.c.ki").free);
  CHECK(s.get("learn.c.ki").value == 0.5 * (st.x.learning.ki + st.y.learning.ki));
  std::vector<double> u(s.dimension(), 0.5);
  const auto names = s.free_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == "learn.c.kp") u[i] = 0.75;  // kp = l/2 on [-l, l]
  const TuneCandidate c = s.decode(u, TuneCandidate{});
  REQUIRE(c.contour.has_value());
  CHECK(c.contour->kp == Approx(0.5 * l).epsilon(1e-12));
  CHECK_THAT(c.describe(), Catch::Contains("contour learning "));
  // The evaluator hands them to the setup (eq. (C3)).
  TuneSettings ts;
  ts.controller = ControllerKind::ccilc;
  const Trajectory tr = make_trajectory("triangle", st.ts_s);
  const Evaluator ev({st}, tr, ts);
  const LearningSetup setup = resolve_learning(ev.stage_with(c), tr, ev.learning_settings(c));
  CHECK(setup.contour_gains.kp == c.contour->kp);
  CHECK(setup.contour_gains.kd == c.contour->kd);
  // The other learners have no contour gains.
  auto t = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  CHECK_THROWS_WITH(t.apply("learn.c.kp=0.5", "--fix"),
                    Catch::Contains("--fix: unknown parameter \"learn.c.kp\""));
}
