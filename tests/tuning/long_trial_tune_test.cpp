// The monotonic constraint on a long trial: with integral action the frequency bound is 1 at DC
// for a Q of unit DC gain and sigma tends to it as N grows, so the margin on sigma alone
// (--monotonic-band 0, the former default) rejects a loop that converges monotonically; on a
// trial of more than TuneSettings::monotonic_band_above samples the default also accepts the
// margin on the band away from DC with sigma < 1, and the tuner finds a certified point where
// the former default finds none.
#include <catch2/catch.hpp>

#include "bench/bench_long_path.hpp"
#include "pdilc/analysis/convergence.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/evaluator.hpp"
#include "pdilc/tuning/search.hpp"
#include "pdilc/tuning/tune.hpp"

using namespace pdilc;

namespace {

// 20 s of the long path: 20 001 samples (the 6 s path's motion with more periods of the sine).
const Trajectory& path20() {
  static const Trajectory t = bench::long_path(20.0, builtin_paper_stage().ts_s);
  return t;
}

TuneSettings settings(double band_hz) {
  TuneSettings s;
  s.controller = ControllerKind::tdilc;
  s.architectures = {Architecture::parallel};
  s.leads = {1};
  s.u_max = "none";
  s.monotonic_band_hz = band_hz;
  s.global_points = 16;
  s.local_starts = 1;
  s.max_evals = 24;
  s.max_time_s = 600;
  s.threads = 2;
  return s;
}

// The tuned TDILC point of the 6 s path (Q = lowpass:2:4.6536, unit DC gain).
TuneCandidate tuned_point() {
  TuneCandidate c = baseline_candidate(builtin_paper_stage());
  c.feedback[0] = {24.248, 0.79189, 1.7833};
  c.feedback[1] = {60.0, 4.5099, 5.0};
  c.learning[0] = {1.2544, 0.1, 5.5549e-05};
  c.learning[1] = {2.0, 0.05, 0.00060621};
  c.q_cutoff_hz = 4.6536, c.q_forgetting = 1.0, c.q_order = 2, c.lead = 1;
  c.architecture = Architecture::parallel;
  return c;
}

// The full analysis of candidate c on the path (what certifies a tuned point), per axis.
std::vector<AxisConvergence> certify(const TuneCandidate& c, const TuneSettings& s) {
  const Stage tuned = Evaluator({builtin_paper_stage()}, path20(), s).stage_with(c);
  LearningSettings ls;
  ls.controller = ControllerKind::tdilc;
  ls.architecture = c.architecture;
  ls.lead = c.lead;
  ls.gains_x = c.learning[0], ls.gains_y = c.learning[1];
  ls.q = c.q_spec();
  const LearningSetup setup = resolve_learning(tuned, path20(), ls);
  std::vector<AxisConvergence> out;
  for (int a = 0; a < 2; ++a)
    out.push_back(analyze_axis(AxisLoop::from_axis(tuned.axis(a), tuned.ts_s, Stage::axis_name(a)),
                               setup, a, path20().size()));
  return out;
}

}  // namespace

TEST_CASE("on a long trial the band margin accepts what the margin on sigma rejects",
          "[tune][long]") {
  const Stage& st = builtin_paper_stage();
  REQUIRE(path20().size() == 20001);
  REQUIRE(path20().size() > TuneSettings{}.monotonic_band_above);
  const TuneCandidate c = tuned_point();
  const Evaluation old_default = Evaluator({st}, path20(), settings(0.0)).evaluate(c);
  const Evaluation band = Evaluator({st}, path20(), settings(0.1)).evaluate(c);
  INFO(old_default.constraints.worst());
  // sigma of y is above 0.99 at this length (0.9900 at 6 001, 0.9936 at 60 001): the margin on
  // sigma rejects it; sigma < 1 holds.
  CHECK(old_default.constraints.norm2[1] > 0.99);
  CHECK(old_default.constraints.norm2[1] < 1.0);
  CHECK(old_default.constraints.g[5] > 0.0);
  CHECK_FALSE(old_default.feasible());
  CHECK(band.feasible());
  CHECK(band.constraints.g[5] <= 0.0);
  // A trial of no more than monotonic_band_above samples keeps the margin on sigma alone.
  TuneSettings short_rule = settings(0.1);
  short_rule.monotonic_band_above = path20().size();
  CHECK_FALSE(Evaluator({st}, path20(), short_rule).evaluate(c).feasible());

  // Independently of the tuner: the full analysis' band bound (N-independent) and sigma < 1.
  const std::vector<AxisConvergence> r = certify(c, settings(0.1));
  for (int a = 0; a < 2; ++a) {
    INFO("axis " << a << ": sigma " << r[a].norm2 << ", band sup " << r[a].band_sup << ", bound "
                 << r[a].freq_sup);
    CHECK(r[a].freq_sup == Approx(1.0).epsilon(1e-9));  // 0 Hz: the integral action
    CHECK(r[a].band_sup < 0.99);
    CHECK(r[a].band_sup > 0.9);
    CHECK(r[a].monotonic);
  }
}

TEST_CASE("a tune on a long trial finds a certified point where the margin on sigma finds none",
          "[tune][long]") {
  const Stage& st = builtin_paper_stage();
  const ParameterSpace space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  const TuneCandidate base = tuned_point();
  const SearchResult old_default =
      run_search(Evaluator({st}, path20(), settings(0.0)), space, base);
  const SearchResult band = run_search(Evaluator({st}, path20(), settings(0.1)), space, base);
  INFO(old_default.summary() << " / " << band.summary());
  CHECK_FALSE(old_default.found_feasible);
  REQUIRE(band.found_feasible);
  // The certificate: the full analysis of the best point, sigma < 1 on both axes.
  const std::vector<AxisConvergence> r = certify(band.best.candidate, settings(0.1));
  for (int a = 0; a < 2; ++a) {
    INFO("axis " << a << ": sigma " << r[a].norm2 << ", band sup " << r[a].band_sup);
    CHECK(r[a].monotonic);
    CHECK(r[a].band_sup <= 0.99 + 1e-9);
  }
}

TEST_CASE("a negative monotonic band is refused naming the option", "[tune][bad-input]") {
  TuneSettings s;
  s.monotonic_band_hz = -0.5;
  REQUIRE_THROWS_WITH(s.validate(), Catch::Contains("--monotonic-band -0.5: expected >= 0 Hz (0: "
                                                    "the margin on sigma alone)"));
  s.monotonic_band_hz = 0.0;
  REQUIRE_NOTHROW(s.validate());
  AnalysisOptions o;
  o.band_hz = -1.0;
  REQUIRE_THROWS_WITH(o.validate(), Catch::Contains("analysis options: band_hz = -1: expected >= "
                                                    "0 Hz"));
}
