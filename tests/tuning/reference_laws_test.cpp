// The tune report's reference rows: the model-based laws' limit against long learning runs of
// the same laws, its fixed-point residual on the runner, the JSON, and the bad settings.
#include "pdilc/tuning/reference_laws.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;

TEST_CASE("reference rows: the limit of the model-based laws is where their learning goes",
          "[tuning][reference]") {
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = make_trajectory("triangle", st.ts_s);
  const TrialRunner runner(st, tr, Integrator::exact);
  const QFilterSpec q = QFilterSpec::parse("lowpass:2:1");
  const std::vector<ReferenceRow> rows = reference_rows(st, runner, Architecture::parallel, q);
  REQUIRE(rows.size() == 2);
  for (const ReferenceRow& r : rows) {
    CAPTURE(r.law, r.note);
    REQUIRE(r.reached);
    CHECK(r.map_residual < 1e-8);  // one more trial changes the limit by nothing but rounding
    CHECK(r.rms_contour > 0.0);
    CHECK(r.rms_contour < 1.0);
  }
  // Brute force: each law's own learning run (sigma <= 0.94 per trial: settled by 600 trials,
  // 0.94^600 ~ 1e-16).
  for (const ReferenceRow& r : rows) {
    CAPTURE(r.law);
    LearningSettings s;
    s.controller = ControllerKind::tdilc;
    s.law = r.spec;
    s.q = q;
    s.iterations = 600;
    RunOptions ro;
    ro.contour_each_iteration = false;
    ro.keep_first_trial = false;
    const LearningRun run = run_learning(runner, resolve_learning(st, tr, s), ro);
    REQUIRE(run.status == RunStatus::completed);
    CHECK(r.rms_contour == Approx(run.final_record().rms_contour).epsilon(1e-6));
    CHECK(r.rms_x == Approx(run.final_record().rms_x).epsilon(1e-6));
    CHECK(r.rms_y == Approx(run.final_record().rms_y).epsilon(1e-6));
  }
  // Far below TDILC with Table 1's learning gains and the same Q (1.17 µm, docs/learning.md).
  CHECK(rows[0].rms_contour < rows[1].rms_contour);

  const nlohmann::json j = reference_rows_to_json(rows);
  REQUIRE(j.size() == 2);
  CHECK(j[0].at("spec") == "norm-optimal:0.001");
  CHECK(j[1].at("reached") == true);
  CHECK(j[1].at("rms_contour").is_number());
  const std::string md = format_reference_rows(rows);
  CHECK(md.find("| reference: norm-optimal, w = 0.001 | ") != std::string::npos);
  CHECK(md.find(" | limit; sigma <= 0.7") != std::string::npos);  // measured: 0.7105 (y)
  CHECK(md.find("| reference: adjoint, gamma = ") != std::string::npos);
}

TEST_CASE("a tune's reference rows are those of its tuned point", "[tuning][reference]") {
  // A tuned point by hand: other feedback gains, serial, another Q (the rows follow all three).
  TuneRequest req;
  req.stage = builtin_paper_stage();
  req.trajectory = make_trajectory("triangle", req.stage.ts_s);
  TuneOutcome o;
  o.config.stage = req.stage;
  o.config.stage.x.feedback = {3.0, 2.0, 0.5};
  o.config.learning.architecture = Architecture::serial;
  o.config.learning.q = QFilterSpec::parse("lowpass:2:2");
  const std::vector<ReferenceRow> got = tune_reference_rows(req, o);
  const TrialRunner runner(o.config.stage, req.trajectory, Integrator::exact);
  const std::vector<ReferenceRow> want = reference_rows(
      o.config.stage, runner, Architecture::serial, QFilterSpec::parse("lowpass:2:2"));
  const std::vector<ReferenceRow> paper =
      reference_rows(req.stage, TrialRunner(req.stage, req.trajectory, Integrator::exact),
                     Architecture::parallel, QFilterSpec::parse("lowpass:2:1"));
  REQUIRE(got.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    CAPTURE(want[i].law);
    CHECK(got[i].reached == want[i].reached);
    CHECK(got[i].rms_contour == want[i].rms_contour);
    CHECK(got[i].law == want[i].law);
    CHECK(got[i].rms_contour != paper[i].rms_contour);  // not the paper's scenario
  }
}

TEST_CASE("reference settings bad input", "[tuning][reference]") {
  ReferenceSettings r;
  r.weight = 0.0;
  CHECK_THROWS_WITH(r.validate(),
                    "reference settings: weight = 0: expected w > 0 [µm^2 per input unit^2]");
  r = ReferenceSettings{};
  r.step_fraction = 1.0;
  CHECK_THROWS_WITH(r.validate(),
                    "reference settings: step_fraction = 1: expected 0 < fraction < "
                    "1 (of 2/||P||^2)");
}
