// --robust-stages: one controller for several stages, the worst case over them (the evaluator's
// worst case of the robust option), and its bad input: a missing file, another sample time.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/tune.hpp"
#include "pdilc/tuning/tune_scenario.hpp"
#include "tests/cli_runner.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using Catch::Contains;

namespace {

// The paper's stage with its y plant's damping changed: another machine of the line.
std::string other_stage_toml(const std::string& from, const std::string& to) {
  std::string t = builtin_paper_stage_toml();
  const std::size_t at = t.find(from);
  REQUIRE(at != std::string::npos);
  t.replace(at, from.size(), to);
  return t;
}

}  // namespace

TEST_CASE("robust stages: the tune's objective is the worst stage's", "[tune][robust-stages]") {
  const Stage& st = builtin_paper_stage();
  const Stage other = parse_stage_toml(
      other_stage_toml("den = [1.0, 2.76, 2.127]", "den = [1.0, 2.0, 2.127]"), "other.toml");
  TuneRequest req;
  req.stage = st;
  req.stages = {other};
  req.trajectory = test::short_triangle(st);
  req.settings.controller = ControllerKind::tdilc;
  req.settings.iterations = 20;
  req.settings.global_points = 12;
  req.settings.local_starts = 1;
  req.settings.max_evals = 30;
  req.settings.max_time_s = 300;
  req.settings.leads = {1};
  req.space = ParameterSpace::defaults(st, ControllerKind::tdilc, st.ts_s);
  REQUIRE(tune_plants(req).size() == 2);
  const TuneOutcome o = run_tune(req);
  REQUIRE(o.search.found_feasible);
  const TuneCandidate& best = o.search.best.candidate;
  const Evaluation a = Evaluator({st}, req.trajectory, o.settings).evaluate(best);
  const Evaluation b = Evaluator({other}, req.trajectory, o.settings).evaluate(best);
  // Feasible on each stage alone, and its objective is the worse of the two.
  CHECK(a.feasible());
  CHECK(b.feasible());
  CHECK(a.objective != b.objective);
  CHECK(o.search.best.objective == std::max(a.objective, b.objective));
}

TEST_CASE("robust stages: another sample time or a missing file is one line",
          "[tune][robust-stages][bad-input]") {
  const std::string dir = test::scratch_dir("robust_stages");
  test::write_text(dir + "/slow.toml", other_stage_toml("ts_s = 0.001", "ts_s = 0.002"));
  TuneScenario sc;
  sc.robust_stages = dir + "/slow.toml";
  CHECK_THROWS_WITH(make_tune_request(sc, builtin_paper_stage()),
                    "--robust-stages: " + dir +
                        "/slow.toml: ts_s = 0.002 s, the tuned stage's is 0.001 s: expected the "
                        "same sample time for every stage (one trajectory, one controller)");
  const auto slow =
      test::run_cli("tune --max-evals 10 --no-report --robust-stages '" + dir + "/slow.toml'");
  CHECK(slow.status == 1);
  CHECK(slow.out.empty());
  CHECK(slow.err == "pdilc: --robust-stages: " + dir +
                        "/slow.toml: ts_s = 0.002 s, the tuned stage's is 0.001 s: expected the "
                        "same sample time for every stage (one trajectory, one controller)\n");
  const auto missing =
      test::run_cli("tune --max-evals 10 --no-report --robust-stages '" + dir + "/none.toml'");
  CHECK(missing.status == 1);
  CHECK(missing.err ==
        "pdilc: --robust-stages: " + dir + "/none.toml: cannot open file (does it exist?)\n");
  const auto empty = test::run_cli("tune --max-evals 10 --no-report --robust-stages ','");
  CHECK(empty.status == 1);
  CHECK_THAT(empty.err, Contains("--robust-stages ',': expected stage files separated by commas"));
  // The library's own check, for a request built by a program.
  TuneRequest req;
  req.stage = builtin_paper_stage();
  req.stages = {load_stage_file(dir + "/slow.toml")};
  CHECK_THROWS_WITH(tune_plants(req), Contains("--robust-stages: stage 'paper' has Ts = 0.002 s"));
}

TEST_CASE("robust stages: a scenario file's robust_stages is the option's list",
          "[tune][robust-stages]") {
  TuneScenario sc;
  apply_tune_scenario("[tune]\nrobust_stages = [\"a.toml\", \"b.toml\"]\n", "s.toml", sc);
  CHECK(sc.robust_stages == "a.toml,b.toml");
  TuneScenario kept;
  kept.robust_stages = "c.toml";  // given on the command line: it wins
  apply_tune_scenario("[tune]\nrobust_stages = \"a.toml\"\n", "s.toml", kept,
                      [](const std::string& key) { return key == "robust_stages"; });
  CHECK(kept.robust_stages == "c.toml");
}
