// A tune's config carries the learning limit's tables: one trial of the config, as the exporters
// and the LinuxCNC check run it, gives the limit's contour RMS, and the tune report shows the
// model-based references beside the tuned PD-type law.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "pdilc/export/tuned_trial.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/tuning/tune.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;

TEST_CASE("a tuned config carries the learning limit's tables", "[tune][export][limit]") {
  const Stage& st = builtin_paper_stage();
  const ControllerKind kind = GENERATE(ControllerKind::tdilc, ControllerKind::pdilc);
  CAPTURE(to_string(kind));
  TuneRequest req;
  req.stage = st;
  req.trajectory = test::short_triangle(st);
  req.settings.controller = kind;
  req.settings.architectures = {Architecture::parallel};
  req.settings.leads = {1, 2};
  req.settings.iterations = 20;
  req.settings.global_points = 8;
  req.settings.local_starts = 1;
  req.settings.max_evals = 20;
  LearningSettings probe;
  probe.controller = kind;
  req.space = ParameterSpace::defaults(st, kind, resolve_learning(st, req.trajectory, probe).step);
  const TuneOutcome o = run_tune(req);
  REQUIRE(o.tuned_limit.reached());
  CHECK(o.config.feedforward_source == "limit");
  CHECK(o.config.rms_contour == o.tuned_limit.rms_contour);
  // Through the file, as `pdilc export` reads it.
  const std::string path = "tuned_limit_" + std::to_string(getpid()) + ".toml";
  write_tuned_config(path, o.config);
  const TunedConfig back = load_tuned_config(path);
  std::remove(path.c_str());
  CHECK(back.feedforward_source == "limit");
  const TrialTrace t = run_tuned_trial(back, req.trajectory);
  CHECK(t.rms_contour == Approx(o.tuned_limit.rms_contour).epsilon(1e-9));
  // Not the table after J = 20 trials: learning is still on its way there.
  CHECK(std::abs(o.tuned_run.final_record().rms_contour - o.tuned_limit.rms_contour) >
        1e-6 * o.tuned_limit.rms_contour);

  // The references: norm-optimal and adjoint on the tuned point's loop, in table and JSON.
  REQUIRE(o.references.size() == 2);
  CHECK(o.references[0].spec.to_string().rfind("norm-optimal:", 0) == 0);
  CHECK(o.references[1].spec.to_string().rfind("adjoint:", 0) == 0);
  const std::string table = format_tune_table(o);
  CHECK_THAT(table, Catch::Contains("References, what the stage model permits"));
  CHECK_THAT(table, Catch::Contains("| reference: norm-optimal, w = 0.001 | "));
  const nlohmann::json j = tune_to_json(o);
  REQUIRE(j.at("references").size() == 2);
  CHECK(j["references"][0]["reached"] == o.references[0].reached);
  CHECK(j["tuned"]["feedforward_source"] == "limit");
}
