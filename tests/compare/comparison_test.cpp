// The whole comparison on a short triangle with a tiny budget: every learner tuned and
// evaluated under every condition, the JSON document of the issue, the default friction; a
// trajectory whose master reverses excludes PDILC with its reason and still compares the others.
// (CCILC with a zero coupling gain equals TDILC to 1e-12: tests/learning/cross_coupled_test.cpp.)
#include "pdilc/compare/comparison.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "pdilc/compare/compare_report.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using pdilc::test::short_triangle;

namespace {

CompareRequest tiny_request(const Trajectory& tr) {
  CompareRequest req;
  req.stage = builtin_paper_stage();
  req.trajectory = tr;
  TuneSettings& s = req.scenario.settings;
  s.iterations = 20;
  s.long_run_iterations = 0;
  s.global_points = 6;
  s.local_starts = 1;
  s.max_evals = 14;
  s.max_time_s = 300;
  s.threads = 2;
  req.scenario.architectures = "parallel";
  req.scenario.leads = "1";
  req.conditions = parse_conditions("nominal,override:1.25,master-friction,noise:0.01:0.005");
  req.relearn_iterations = 3;
  return req;
}

}  // namespace

TEST_CASE("compare tunes every learner and evaluates it under every condition", "[compare]") {
  const Stage& st = builtin_paper_stage();
  const CompareRequest req = tiny_request(short_triangle(st));
  const CompareOutcome o = run_compare(req);
  // tdilc and its table played by sample index, pdilc and its end-treatment variant, ccilc and
  // its played table.
  REQUIRE(o.learners.size() == 6);
  // The variant: the end treatment the tuner did not search (it tunes the default, in time).
  REQUIRE(o.learners[3].ends_variant == PdilcEnds::pinned);
  const std::string variant = "pdilc-ends-pinned";
  CHECK(o.learners[3].name() == variant);
  CHECK(o.variant(ControllerKind::pdilc) == &o.learners[3]);
  CHECK(o.find(ControllerKind::pdilc) == &o.learners[2]);
  CHECK(o.find(ControllerKind::tdilc) == &o.learners[0]);
  CHECK(o.played(ControllerKind::tdilc) == &o.learners[1]);
  CHECK(o.learners[1].name() == "tdilc-played");
  CHECK(o.played(ControllerKind::ccilc) == &o.learners[5]);
  CHECK(o.learners[5].name() == "ccilc-played");
  CHECK(o.played(ControllerKind::pdilc) == nullptr);
  // The default friction: 5 % of the master's feedback-only peak |u|, to three digits.
  REQUIRE(o.master_peak_u > 0.0);
  const std::string friction = o.conditions[2];
  CHECK_THAT(friction, Catch::StartsWith("master-friction:"));
  const double f = std::stod(friction.substr(16));
  CHECK(f == Approx(0.05 * o.master_peak_u).epsilon(5e-3));
  const nlohmann::json j = compare_to_json(o);
  CHECK(j["scenario"] == "triangle");
  CHECK(j["learners"][variant]["variant_of"] == "pdilc");
  CHECK(j["learners"][variant]["ends"] == "pinned");
  // The variant has the tuned PDILC's gains, and its own limit.
  CHECK(j["learners"][variant]["gains"] == j["learners"]["pdilc"]["gains"]);
  CHECK(j["learners"][variant]["converged_rms_contour"] !=
        j["learners"]["pdilc"]["converged_rms_contour"]);
  CHECK_THAT(o.verdict, Catch::Contains("With the same gains and the rests in pinned end cells"));
  // The played rows: the same table as their learner's, played by sample index under the
  // override (another number), the learner's own numbers without one.
  for (const char* name : {"tdilc", "ccilc"}) {
    INFO(name);
    const auto& own = j["learners"][name];
    const auto& played = j["learners"][std::string(name) + "-played"];
    CHECK(played["variant_of"] == name);
    CHECK(played["table"] == "played");
    CHECK(played["gains"] == own["gains"]);
    CHECK(played["conditions"]["override:1.25"]["table"] == "played");
    CHECK(own["conditions"]["override:1.25"]["table"] == "resampled");
    CHECK(played["conditions"]["override:1.25"]["frozen"]["rms_contour"] !=
          own["conditions"]["override:1.25"]["frozen"]["rms_contour"]);
    CHECK(played["conditions"]["nominal"] == own["conditions"]["nominal"]);
    CHECK(played["conditions"]["noise:0.01:0.005"] == own["conditions"]["noise:0.01:0.005"]);
  }
  CHECK_THAT(o.verdict, Catch::Contains("Position indexing under the feed overrides"));
  CHECK_THAT(o.verdict, Catch::Contains("- Against TDILC's table played by sample index"));
  for (const char* name :
       {"tdilc", "tdilc-played", "pdilc", "pdilc-ends-pinned", "ccilc", "ccilc-played"}) {
    INFO(name);
    const auto& l = j["learners"][name];
    REQUIRE(l["tuned"] == true);
    CHECK(l["gains"]["feedback"]["x"]["kp"].get<double>() > 0.0);
    for (const std::string& c : o.conditions) {
      INFO(c);
      for (const char* phase : {"frozen", "relearned"})
        for (const char* key : {"rms_x", "rms_y", "rms_contour"})
          CHECK(l["conditions"][c][phase][key].get<double>() > 0.0);
    }
    // Frozen at nominal is the tuned limit's trial: the tuner's converged value.
    CHECK(l["conditions"]["nominal"]["frozen"]["rms_contour"].get<double>() ==
          Approx(l["converged_rms_contour"].get<double>()).epsilon(1e-9));
  }
  CHECK(j["verdict"].get<std::string>() == o.verdict);
  CHECK_THAT(o.verdict, Catch::Contains("Best contour RMS on triangle per condition: nominal:"));
  CHECK(j["seconds"].get<double>() > 0.0);
  const std::string table = format_compare_table(o);
  CHECK_THAT(table, Catch::Contains("| ccilc | "));
  CHECK_THAT(table, Catch::Contains("| tdilc-played | "));
  CHECK_THAT(table, Catch::Contains("override:1.25 frozen / relearned"));
}

TEST_CASE("a master that reverses excludes PDILC with its reason and compares the others",
          "[compare]") {
  const Stage& st = builtin_paper_stage();
  Trajectory tr = short_triangle(st);
  tr.name = "reversing";
  tr.shape = nullptr;
  // The master backs off by 2 µm over the last quarter of the trial.
  const std::size_t n = tr.size(), from = 3 * n / 4;
  for (std::size_t k = from; k < n; ++k)
    tr.x[k] = tr.x[from] - 2.0 * static_cast<double>(k - from) / static_cast<double>(n - from);
  CompareRequest req = tiny_request(tr);
  req.learners = {ControllerKind::tdilc, ControllerKind::pdilc};
  req.conditions = parse_conditions("nominal");
  const CompareOutcome o = run_compare(req);
  REQUIRE(o.learners.size() == 2);
  CHECK(o.learners[0].tuned);
  CHECK_FALSE(o.learners[1].tuned);
  CHECK_THAT(o.learners[1].reason, Catch::Contains("revers"));
  CHECK(o.any_compared());
  CHECK_THAT(o.verdict, Catch::Contains("PDILC is excluded: "));
  CHECK(compare_to_json(o)["learners"]["pdilc"]["reason"] == o.learners[1].reason);
}
