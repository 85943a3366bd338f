// PDILC's lookup index and its rests: the commanded index on the sample grid is TDILC's
// arithmetic at nominal speed, every variant's learning limit is what a long run reaches, and
// the bad input of --index and the master's shape is refused with a message.
#include <catch2/catch.hpp>
#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;

namespace {

// The tuned TDILC point of the built-in comparison: the gains at which PDILC's ends were
// measured (docs/learning.md).
Stage tuned_stage() {
  Stage st = builtin_paper_stage();
  st.x.feedback = PidGains{24.248, 0.79189, 1.7833};
  st.y.feedback = PidGains{60.0, 4.5099, 5.0};
  st.x.learning = PidGains{1.2544, 0.1, 5.5549e-05};
  st.y.learning = PidGains{2.0, 0.05, 0.00060621};
  return st;
}

LearningSettings settings(ControllerKind c, PdilcEnds ends = PdilcEnds::time,
                          PdilcIndex index = PdilcIndex::commanded) {
  LearningSettings s;
  s.controller = c;
  s.q = QFilterSpec::parse("lowpass:2:4.653608592542723");
  s.ends = ends;
  s.index = index;
  return s;
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

}  // namespace

TEST_CASE("PDILC looked up at the commanded position equals TDILC at nominal speed",
          "[learning][pdilc][index]") {
  const Stage st = tuned_stage();
  const Trajectory tr = test::short_triangle(st);
  const TrialRunner runner(st, tr, Integrator::exact);
  LearningSettings ts = settings(ControllerKind::tdilc), ps = settings(ControllerKind::pdilc);
  ts.iterations = ps.iterations = 25;
  const LearningSetup tset = resolve_learning(st, tr, ts);
  const LearningSetup pset = resolve_learning(st, tr, ps);
  // One table entry per reference sample: the rests, then one node per moving sample.
  REQUIRE(pset.grid.sample_grid());
  REQUIRE(pset.table_size() == tr.size());
  REQUIRE(pset.rest_before > 0);
  REQUIRE(pset.rest_after > 0);
  const LearningRun t = run_learning(runner, tset);
  const LearningRun p = run_learning(runner, pset);
  REQUIRE(t.history.size() == p.history.size());
  for (std::size_t j = 0; j < t.history.size(); ++j) {
    INFO("iteration " << j);
    CHECK(rel(p.history[j].rms_x, t.history[j].rms_x) <= 1e-9);
    CHECK(rel(p.history[j].rms_y, t.history[j].rms_y) <= 1e-9);
    CHECK(rel(p.history[j].rms_contour, t.history[j].rms_contour) <= 1e-9);
  }
  // The learning did something: the comparison is not of two feedback-only runs (after 25
  // trials the error is still in its transient; the limit below is far below it).
  CHECK(std::abs(t.final_record().rms_contour - t.history.front().rms_contour) >
        0.05 * t.history.front().rms_contour);
  for (int a = 0; a < 2; ++a) {
    REQUIRE(p.learned[a].size() == t.learned[a].size());
    double worst = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < t.learned[a].size(); ++i) {
      worst = std::max(worst, std::abs(p.learned[a][i] - t.learned[a][i]));
      scale = std::max(scale, std::abs(t.learned[a][i]));
    }
    CHECK(worst <= 1e-9 * scale);
  }
  // And their learning limits.
  LearningStep tstep(runner, tset), pstep(runner, pset);
  const LearningLimit tl = converged_limit(tstep), pl = converged_limit(pstep);
  REQUIRE(tl.solved);
  REQUIRE(pl.solved);
  CHECK(rel(pl.rms_contour, tl.rms_contour) <= 1e-9);
  CHECK(rel(pl.rms_x, tl.rms_x) <= 1e-9);
  CHECK(rel(pl.rms_y, tl.rms_y) <= 1e-9);
  CHECK(tl.rms_contour < 0.5 * t.history.front().rms_contour);
}

TEST_CASE("every PDILC variant's limit is what 20 000 learning trials reach",
          "[learning][pdilc][index][limit]") {
  const Stage st = tuned_stage();
  const Trajectory tr = test::short_triangle(st);
  const TrialRunner runner(st, tr, Integrator::exact);
  const auto ends = GENERATE(PdilcEnds::time, PdilcEnds::pinned);
  const auto index = GENERATE(PdilcIndex::commanded, PdilcIndex::measured);
  CAPTURE(to_string(ends), to_string(index));
  LearningSettings s = settings(ControllerKind::pdilc, ends, index);
  s.iterations = 20000;
  const LearningSetup setup = resolve_learning(st, tr, s);
  RunOptions ro;
  ro.contour_each_iteration = false;
  ro.keep_first_trial = false;
  const LearningRun run = run_learning(runner, setup, ro);
  REQUIRE(run.status == RunStatus::completed);
  LearningStep step(runner, setup);
  LimitOptions lo;
  lo.tolerance = 1e-9;
  lo.max_trial_maps = 2000;
  const LearningLimit lim = converged_limit(step, lo);
  REQUIRE(lim.solved);
  CHECK(rel(lim.rms_contour, run.final_record().rms_contour) <= 0.005);
  CHECK(rel(lim.rms_x, run.final_record().rms_x) <= 0.005);
  CHECK(rel(lim.rms_y, run.final_record().rms_y) <= 0.005);
  // The limit compared is not the start: learning moved the error (on this short triangle
  // the pinned table ends above the feedback-only error, the others far below it).
  CHECK(std::abs(lim.rms_contour - run.history.front().rms_contour) >
        0.2 * run.history.front().rms_contour);
  if (ends == PdilcEnds::time) CHECK(lim.rms_contour < 0.5 * run.history.front().rms_contour);
}

TEST_CASE("the rests learned in time beat the pinned ends on the tuned point",
          "[learning][pdilc][index][limit]") {
  // The built-in triangle at the tuned TDILC point: the hybrid table learned as one sequence
  // (rest, nodes, rest) reaches TDILC's limit on the sample grid, and within a few per cent of
  // it on the paper's uniform grid at the measured master; pinned ends stay far above.
  const Stage st = tuned_stage();
  const Trajectory tr = make_trajectory("triangle", st.ts_s);
  const TrialRunner runner(st, tr, Integrator::exact);
  const auto limit_of = [&](const LearningSettings& s) {
    LearningStep step(runner, resolve_learning(st, tr, s));
    const LearningLimit l = converged_limit(step);
    REQUIRE(l.solved);
    return l.rms_contour;
  };
  const double tdilc = limit_of(settings(ControllerKind::tdilc));
  const double commanded = limit_of(settings(ControllerKind::pdilc));
  const double measured =
      limit_of(settings(ControllerKind::pdilc, PdilcEnds::time, PdilcIndex::measured));
  const double pinned =
      limit_of(settings(ControllerKind::pdilc, PdilcEnds::pinned, PdilcIndex::measured));
  INFO("TDILC " << tdilc << ", commanded " << commanded << ", measured " << measured << ", pinned "
                << pinned << " µm");
  CHECK(rel(commanded, tdilc) <= 1e-9);
  CHECK(measured <= 0.095);
  CHECK(pinned > 2.0 * measured);
}

TEST_CASE("PDILC's index and master shape: bad input is refused with a message",
          "[learning][pdilc][index][bad-input]") {
  CHECK_THROWS_WITH(parse_pdilc_index("sideways"),
                    Catch::Contains("--index") && Catch::Contains("commanded"));
  CHECK_THROWS_WITH(parse_pdilc_ends("middle"),
                    Catch::Contains("--ends") && Catch::Contains("time"));
  const Stage& st = builtin_paper_stage();
  // A master that rests mid-path: refused with --index measured, learned with commanded.
  Trajectory tr = test::short_triangle(st);
  const std::size_t n = tr.size(), mid = n / 2;
  for (std::size_t k = mid; k < mid + 50; ++k) tr.x[k] = tr.x[mid];
  for (std::size_t k = mid + 50; k < n; ++k) tr.x[k] = std::max(tr.x[k], tr.x[mid]);
  tr.y[mid] = tr.y[mid];  // the slave stays on the contour: y is a function of x
  for (std::size_t k = mid; k < mid + 50; ++k) tr.y[k] = tr.y[mid];
  LearningSettings s = settings(ControllerKind::pdilc, PdilcEnds::time, PdilcIndex::measured);
  CHECK_THROWS_WITH(resolve_learning(st, tr, s), Catch::Contains("--index measured") &&
                                                     Catch::Contains("rests mid-path") &&
                                                     Catch::Contains("--index commanded"));
  s.index = PdilcIndex::commanded;
  const LearningSetup ok = resolve_learning(st, tr, s);
  CHECK(ok.grid.sample_grid());
  CHECK(ok.grid.nodes < n - ok.rest_before - ok.rest_after);  // the resting samples add no node
  // A master that reverses.
  Trajectory back = test::short_triangle(st);
  for (std::size_t k = mid; k < mid + 20; ++k) back.x[k] = back.x[mid] - 0.5;
  CHECK_THROWS_WITH(resolve_learning(st, back, s),
                    Catch::Contains("reverses") && Catch::Contains("--controller tdilc"));
}

TEST_CASE("the sample grid looks up by interpolation between its nodes", "[learning][pdilc]") {
  const PositionGrid g = PositionGrid::from_nodes({0.0, 1.0, 3.0, 6.0});
  const std::vector<double> table{10.0, 20.0, 40.0, 70.0};
  const PositionTable view{&g, table.data(), 0, PositionTable::kNever, 0, 0};
  // On a node: exactly its value; between nodes: the line between them; beyond: held.
  CHECK(view.at(5, 1.0) == 20.0);
  CHECK(view.at(5, 2.0) == Approx(30.0).epsilon(1e-15));
  CHECK(view.at(5, 4.5) == Approx(55.0).epsilon(1e-15));
  CHECK(view.at(5, -1.0) == 10.0);
  CHECK(view.at(5, 9.0) == 70.0);
  CHECK_THROWS_WITH(PositionGrid::from_nodes({0.0, 1.0, 1.0}),
                    Catch::Contains("node 2") && Catch::Contains("strictly increasing"));
  // Rests by the sample count: a longer rest holds its last entry.
  const std::vector<double> hybrid{1.0, 2.0, 10.0, 20.0, 40.0, 70.0, 7.0, 8.0};
  const PositionTable h{&g, hybrid.data(), 4, 20, 2, 2};
  CHECK(h.at(0, 0.0) == 1.0);
  CHECK(h.at(1, 0.0) == 2.0);
  CHECK(h.at(3, 0.0) == 2.0);  // the rest is longer on this trajectory: held
  CHECK(h.at(4, 2.0) == Approx(30.0).epsilon(1e-15));
  CHECK(h.at(20, 6.0) == 7.0);
  CHECK(h.at(21, 6.0) == 8.0);
  CHECK(h.at(30, 6.0) == 8.0);
}
