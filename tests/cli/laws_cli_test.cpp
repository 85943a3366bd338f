// The reference laws (norm-optimal, adjoint) and cross-coupled ILC through `pdilc simulate` and
// `pdilc analyze` run as processes: their JSON against the library call, and their bad inputs.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "../cli_runner.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;

namespace {

// The one line of a bad input: exit status 1, nothing on stdout.
std::string bad(const std::string& args) {
  const test::CliResult r = test::run_cli(args);
  CHECK(r.status == 1);
  CHECK(r.out.empty());
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  return r.err;
}

}  // namespace

TEST_CASE("simulate --law runs the model-based law in the learning trials", "[cli][norm-optimal]") {
  const std::string law = GENERATE("norm-optimal:0.002", "adjoint:20,15");
  const auto r =
      test::run_cli("simulate --controller tdilc --law " + law + " --iterations 4 --json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = make_trajectory("triangle", st.ts_s);
  LearningSettings s;
  s.controller = ControllerKind::tdilc;
  s.law = LawSpec::parse(law);
  s.iterations = 4;
  const LearningRun run =
      run_learning(TrialRunner(st, tr, Integrator::exact), resolve_learning(st, tr, s));
  CHECK(j.at("law") == LawSpec::parse(law).to_string());
  const auto& h = j.at("iterations");
  REQUIRE(h.size() == run.history.size());
  for (std::size_t i = 0; i < h.size(); ++i)
    CHECK(h[i].at("rms_contour").get<double>() ==
          Approx(run.history[i].rms_contour).epsilon(1e-12));
  // Learning happens: the contour error falls well below the feedback-only value.
  CHECK(run.final_record().rms_contour < 0.5 * run.history[0].rms_contour);
}

TEST_CASE("analyze reports the model-based laws and the coupled CCILC iteration",
          "[cli][norm-optimal][ccilc]") {
  const auto r = test::run_cli("analyze --law norm-optimal:0.01 --json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j.at("law") == "norm-optimal:0.01");
  for (const char* a : {"x", "y"}) {
    const auto& ax = j.at("axes").at(a);
    CHECK(ax.at("method") == "symmetric");
    CHECK(ax.at("by_construction") == true);
    CHECK(ax.at("monotonic") == true);
    CHECK(ax.at("law") == "norm-optimal, w = 0.01");
  }
  const auto c = test::run_cli("analyze --controller ccilc --q lowpass:2:1 --json");
  REQUIRE(c.status == 0);
  const auto k = nlohmann::json::parse(c.out);
  const auto& co = k.at("coupled");
  CHECK(co.at("coupling") == "circular");
  CHECK(co.at("linearised") == true);
  CHECK(co.at("monotonic").is_boolean());
  CHECK(co.at("norm2").get<double>() > 0.0);
  CHECK(co.at("spectral_radius").get<double>() > 0.0);
  CHECK(k.at("axes").at("x").at("predicted").is_null());  // eq. (24) is not the coupled limit
  const auto s = test::run_cli(
      "simulate --controller ccilc --learn-contour 0.5,0,0 --iterations 2 "
      "--json");
  REQUIRE(s.status == 0);
  const auto js = nlohmann::json::parse(s.out);
  CHECK(js.at("controller") == "ccilc");
  CHECK(js.at("coupling").at("estimator") == "circular");
  CHECK(js.at("coupling").at("contour_gains").at("kp") == 0.5);
}

TEST_CASE("the reference laws' and CCILC's bad inputs", "[cli][norm-optimal][adjoint][ccilc]") {
  CHECK(bad("simulate --controller tdilc --law norm-optimal:0") ==
        "pdilc: --law norm-optimal: the weight w of axis x is 0: expected w > 0 (the weight of the "
        "change of the learned signal)\n");
  CHECK(bad("analyze --law norm-optimal:-1") ==
        "pdilc: --law norm-optimal: the weight w of axis x is -1: expected w > 0 (the weight of "
        "the change of the learned signal)\n");
  // Outside (0, 2/||P||^2) on either side: the message states the bound.
  const std::string neg = bad("simulate --controller tdilc --law adjoint:-3");
  CHECK(
      neg.rfind("pdilc: adjoint step gamma = -3 for axis x: expected 0 < gamma < 2/||P||^2 = 34.6",
                0) == 0);
  CHECK(neg.find("(||P||_2 = 0.2404") != std::string::npos);
  CHECK(bad("analyze --law adjoint:10,0")
            .find("adjoint step gamma = 0 for axis y: expected 0 < "
                  "gamma < 2/||P||^2 = 27.26") != std::string::npos);
  // Above the bound: the message states it (||P||_2 of the built-in triangle's x loop).
  const std::string e = bad("simulate --controller tdilc --law adjoint:40");
  CHECK(e.rfind("pdilc: adjoint step gamma = 40 for axis x: expected 0 < gamma < 2/||P||^2 = 34.6",
                0) == 0);
  CHECK(e.find("(||P||_2 = 0.2404") != std::string::npos);
  CHECK(bad("analyze --law adjoint:20,30")
            .find("for axis y: expected 0 < gamma < 2/||P||^2 = "
                  "27.26") != std::string::npos);
  CHECK(bad("simulate --controller pdilc --law norm-optimal:1") ==
        "pdilc: --law norm-optimal:1: a model-based law is a time-domain law: expected "
        "--controller tdilc (not pdilc)\n");
  CHECK(bad("simulate --controller tdilc --law adjoint:1 --lead 2") ==
        "pdilc: --lead 2: the adjoint law uses the whole loop model (every delay is in it): "
        "expected --lead 1\n");
  CHECK(bad("analyze --controller ccilc --samples 500") ==
        "pdilc: --samples: CCILC's coupling gains follow the trajectory's contour: analyse it on "
        "the trajectory itself (without --samples)\n");
}
