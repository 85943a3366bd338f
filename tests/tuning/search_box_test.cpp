// The search box: its default scaled to the stage, the parameters that end on a bound, and a
// bound the optimum touches widened only where nothing but the box stops it.
#include "pdilc/tuning/search_box.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/analysis/sensitivity.hpp"
#include "pdilc/base/constants.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/tune.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;

namespace {

AxisLoop linear_loop(const Stage& st, int a) {
  AxisModel lin = st.axis(a);
  lin.measurement = Measurement{};
  return AxisLoop::from_axis(lin, st.ts_s, Stage::axis_name(a));
}

}  // namespace

TEST_CASE("the default box is two decades around the stage's PID and |a H| <= 2 for learning",
          "[tune][box]") {
  const Stage& st = builtin_paper_stage();
  const BoxScales s = box_scales(st);
  const ParameterSpace space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  for (int a = 0; a < 2; ++a) {
    const std::string ax = Stage::axis_name(a);
    const PidGains& g = st.axis(a).feedback;  // all three nonzero: taken as they are
    CHECK(s.feedback[a].kp == g.kp);
    CHECK(space.get("fb." + ax + ".kp").lower == Approx(g.kp / 100));
    CHECK(space.get("fb." + ax + ".kd").upper == Approx(g.kd * 100));
    // The learning scale, against a dense sweep of |H| for both architectures done here.
    double peak_min = 1e300;
    const AxisLoop loop = linear_loop(st, a);
    for (Architecture arch : {Architecture::parallel, Architecture::serial}) {
      const LearnedSignalLoop h = learned_signal_loop(loop, arch);
      double peak = 0.0;
      for (int i = 1; i <= 20000; ++i) peak = std::max(peak, std::abs(h.response(kPi * i / 20000)));
      peak_min = std::min(peak_min, peak);
    }
    CHECK(s.learning[a] == Approx(std::max(2.0, 2.0 / peak_min)).epsilon(0.02));
    CHECK(space.get("learn." + ax + ".kp").upper == Approx(s.learning[a]));
    // kd: the D term's gain kd w reaches the kp bound at Q's lowest cutoff in the box.
    const ParameterDef& fc = space.get("q.cutoff_hz");
    CHECK(space.get("learn." + ax + ".kd").upper * 2.0 * kPi * fc.lower ==
          Approx(s.learning[a]).epsilon(1e-12));
    CHECK(space.get("learn." + ax + ".kd").lower == -space.get("learn." + ax + ".kd").upper);
  }
}

TEST_CASE("a zero integral or derivative gain is scaled by the loop's crossover", "[tune][box]") {
  Stage st = builtin_paper_stage();
  st.x.feedback.ki = 0.0;
  st.x.feedback.kd = 0.0;
  const BoxScales s = box_scales(st);
  const double wc = s.crossover_rad_s[0];
  REQUIRE(wc > 0.0);
  // |G C| = 1 at the crossover found (within the sweep's resolution), checked here.
  AxisLoop loop = linear_loop(st, 0).with_pid(PidGains{st.x.feedback.kp, 0.0, 0.0});
  const double w = wc * st.ts_s;
  CHECK(std::abs(plant_response(loop, w) * pid_response(loop, w)) == Approx(1.0).epsilon(0.05));
  CHECK(s.feedback[0].ki == Approx(0.1 * st.x.feedback.kp * wc));
  CHECK(s.feedback[0].kd == Approx(st.x.feedback.kp / wc));
}

TEST_CASE("parameters on a bound are listed, and a bound widens by its scale", "[tune][box]") {
  ParameterSpace space =
      ParameterSpace::defaults(builtin_paper_stage(), ControllerKind::tdilc, 1e-3);
  space.set_free("fb.x.kp", 1.0, 100.0, Scale::log);
  space.set_free("learn.x.kp", -2.0, 2.0, Scale::linear);
  TuneCandidate c = baseline_candidate(builtin_paper_stage());
  set_candidate_value(c, "fb.x.kp", 99.9);      // within 1 % of the log range of 100
  set_candidate_value(c, "learn.x.kp", -1.99);  // within 1 % of -2
  const auto contacts = at_bounds(space, c);
  REQUIRE(contacts.size() >= 2);
  bool kp = false, lkp = false;
  for (const auto& b : contacts) {
    if (b.name == "fb.x.kp") kp = b.upper && b.bound == 100.0;
    if (b.name == "learn.x.kp") lkp = !b.upper && b.bound == -2.0;
  }
  CHECK(kp);
  CHECK(lkp);
  CHECK_THAT(contacts.front().summary(), Catch::Contains("at its"));
  ParameterSpace wider = space;
  CHECK(widen_bound(wider, {"fb.x.kp", true, 99.9, 100.0, ""}, 10.0) == Approx(1000.0));
  CHECK(wider.get("fb.x.kp").lower == 1.0);
  CHECK(widen_bound(wider, {"learn.x.kp", false, -1.99, -2.0, ""}, 3.0) == Approx(-10.0));
  CHECK(physical_bound({"q.forget", true, 1.0, 1.0, ""}));
  CHECK_FALSE(physical_bound({"q.cutoff_hz", true, 200.0, 200.0, ""}));
  // Q's DC gain widened downwards stays a gain: 0.9 - 9 x 0.1 would be 0.
  wider.set_free("q.forget", 0.9, 1.0, Scale::linear);
  CHECK(widen_bound(wider, {"q.forget", false, 0.9, 0.9, ""}, 10.0) == Approx(0.01));
  CHECK(wider.get("q.forget").upper == 1.0);
  CHECK_NOTHROW(wider.check_free_parameters());
}

TEST_CASE("a box that limits the optimum is widened, and says so", "[tune][box]") {
  const Stage& st = builtin_paper_stage();
  TuneRequest req;
  req.stage = st;
  req.trajectory = test::short_triangle(st);
  req.settings.controller = ControllerKind::tdilc;
  req.settings.leads = {1};
  req.settings.architectures = {Architecture::parallel};
  req.settings.global_points = 24;
  req.settings.local_starts = 1;
  req.settings.max_evals = 60;
  req.settings.max_time_s = 600;
  req.space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  // Q's cutoff held at 1 Hz at most: a wider Q learns more of the reference (the tuned points
  // have 8-10 Hz), so the optimum sits on this upper bound with every constraint inactive.
  req.space.set_free("q.cutoff_hz", 0.25, 1.0, Scale::log);
  req.settings.u_max = "none";  // the effort bound would be active there on this short path
  req.settings.expand_box = false;
  const TuneOutcome off = run_tune(req);
  bool limited = false;
  std::string contacts;
  for (const auto& b : off.at_bounds) contacts += b.summary() + "; ";
  INFO("on a bound: " << contacts << " best " << off.search.best.candidate.describe());
  for (const auto& b : off.at_bounds)
    if (b.name == "q.cutoff_hz" && b.upper)
      limited = limited || b.reason.find("the box limits it") != std::string::npos;
  CHECK(limited);
  CHECK(off.widened.empty());
  req.settings.expand_box = true;
  const TuneOutcome on = run_tune(req);
  REQUIRE_FALSE(on.widened.empty());
  std::string widened;
  for (const auto& w : on.widened) widened += w + "; ";
  CHECK_THAT(widened, Catch::Contains("q.cutoff_hz upper bound 1 -> 10"));
  CHECK(on.search.best.objective < off.search.best.objective);
  for (const auto& b : on.at_bounds) CHECK(b.reason.find("the box limits it") == std::string::npos);
}
