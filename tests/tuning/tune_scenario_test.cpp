// Tune scenario files as a library reads them: every key fills the same struct the command line
// fills; a bad value is reported on its line, whether the command line overrides it or not;
// integers are range-checked like the options (threads = 4294967298 used to run as 2).
#include "pdilc/tuning/tune_scenario.hpp"

#include <catch2/catch.hpp>
#include <fstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/temp_files.hpp"
#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;
using Catch::Contains;

TEST_CASE("tune scenario: the tune table fills the scenario", "[tuning][scenario]") {
  TuneScenario s;
  apply_tune_scenario(
      "[tune]\nstage = \"my.toml\"\ntrajectory = \"parabola\"\ncontroller = \"tdilc\"\n"
      "iterations = 7\nlong_run = 0\narchitectures = [\"serial\"]\nleads = [1, 2]\n"
      "free = [\"fb.x.kp=1:10:log\"]\nfix = [\"learn.x.ki=0.1\"]\nq_order = 3\n"
      "weight_axes = 0.5\nms_max = 1.8\nu_max = 4.5\nseed = 4000000000\nmax_evals = 30\n"
      "max_time_s = 12.5\nthreads = 1\nrobust = true\nrobust_plants = 3\nout = \"o\"\n",
      "s.toml", s);
  CHECK(s.stage == "my.toml");
  CHECK(s.trajectory == "parabola");
  CHECK(s.controller == "tdilc");
  CHECK(s.architectures == "serial");
  CHECK(s.leads == "1,2");
  CHECK(s.free == std::vector<std::string>{"fb.x.kp=1:10:log"});
  CHECK(s.fix == std::vector<std::string>{"learn.x.ki=0.1"});
  CHECK(s.out == "o");
  CHECK(s.settings.iterations == 7);
  CHECK(s.settings.long_run_iterations == 0);
  CHECK(s.settings.q_order == 3);
  CHECK(s.settings.weight_axes == 0.5);
  CHECK(s.settings.ms_max == 1.8);
  CHECK(s.settings.u_max == "4.5");
  CHECK(s.settings.seed == 4000000000u);
  CHECK(s.settings.max_evals == 30);
  CHECK(s.settings.max_time_s == 12.5);
  CHECK(s.settings.threads == 1);
  CHECK(s.settings.robust);
  CHECK(s.settings.robust_plants == 3);
  const TuneSettings r = s.resolved_settings();
  CHECK(r.controller == ControllerKind::tdilc);
  CHECK(r.architectures == std::vector<Architecture>{Architecture::serial});
  CHECK(r.leads == std::vector<int>{1, 2});
  // Keys the command line gave are left alone.
  TuneScenario k;
  k.settings.iterations = 50;
  apply_tune_scenario("[tune]\niterations = 7\nthreads = 1\n", "s.toml", k,
                      [](const std::string& key) { return key == "iterations"; });
  CHECK(k.settings.iterations == 50);
  CHECK(k.settings.threads == 1);
}

TEST_CASE("tune scenario: bad values on their line, checked like the options",
          "[tuning][scenario][bad-input]") {
  const auto bad = [](const std::string& body, const std::string& message) {
    TuneScenario s;
    INFO(body);
    REQUIRE_THROWS_WITH(apply_tune_scenario("[tune]\nq_order = 2\n" + body + "\n", "s.toml", s),
                        Contains(message));
    // The same when the command line overrides the key: the file itself is wrong.
    TuneScenario k;
    REQUIRE_THROWS_WITH(apply_tune_scenario("[tune]\nq_order = 2\n" + body + "\n", "s.toml", k,
                                            [](const std::string&) { return true; }),
                        Contains(message));
  };
  // As an int, 4294967298 would be 2: accepted, while --threads 1000 is refused.
  bad("threads = 4294967298",
      "s.toml:3: tune.threads: expected an integer in [1, 2147483647], got 4294967298");
  bad("threads = 1000", "s.toml:3: tune.threads: --threads 1000: expected 1..64");
  bad("iterations = 0", "s.toml:3: tune.iterations: expected an integer in [1, 100000], got 0");
  bad("iterations = 2.5",
      "s.toml:3: tune.iterations: expected an integer in [1, 100000], got floating");
  bad("seed = -1", "s.toml:3: tune.seed: expected an integer in [0, 4294967295], got -1");
  bad("max_evals = 0", "s.toml:3: tune.max_evals: expected an integer in [1, ");
  bad("leads = [1, 4294967297]", "s.toml:3: tune.leads[1]: expected an integer in [1, 2000000]");
  bad("leads = \"1,x\"",
      "s.toml:3: tune.leads: lead 1,x: \"x\": expected an integer in [1, 2000000]");
  bad("controller = \"fb\"",
      "s.toml:3: tune.controller: tune: --controller fb has nothing to learn");
  bad("controller = \"pdlic\"", "s.toml:3: tune.controller: --controller pdlic: expected");
  bad("architectures = [\"sideways\"]", "s.toml:3: tune.architectures: --architecture sideways");
  bad("free = [\"fb.x.kp=5:1\"]",
      "s.toml:3: tune.free: free[0] fb.x.kp=5:1: lower bound 5 > upper");
  bad("fix = [\"nonsense=1\"]", "s.toml:3: tune.fix: ");
  bad("ms_max = 0.5", "s.toml:3: tune.ms_max: --ms-max 0.5: expected > 1");
  bad("u_max = -2", "s.toml:3: tune.u_max: --u-max -2.0: expected auto, none or a bound > 0");
  bad("max_time_s = inf", "s.toml:3: tune.max_time_s: expected a finite number");
  bad("robust = 1", "s.toml:3: tune.robust: expected true or false, got integer");
  bad("max_evalz = 3", "s.toml:3: tune.max_evalz: unknown key");
  bad("require = \"sigma\"", "s.toml:3: tune.require: --require sigma: expected");
  bad("max_transient = 0.5", "s.toml:3: tune.max_transient: --max-transient 0.5: expected 0");
  bad("expand_box = 2", "s.toml:3: tune.expand_box: expected true or false, got integer");
  bad("local = \"bfgs\"", "s.toml:3: tune.local: --local bfgs: expected mma, slsqp or cobyla");
}

TEST_CASE("tune scenario: the request of a scenario", "[tuning][scenario]") {
  TuneScenario s;
  s.controller = "tdilc";
  s.architectures = "serial";
  s.leads = "2";
  s.free = {"fb.x.kp=1:10:log"};
  s.fix = {"learn.x.ki=0.2"};
  const TuneRequest r = make_tune_request(s, builtin_paper_stage());
  CHECK(r.trajectory.name == "triangle");
  CHECK(r.settings.controller == ControllerKind::tdilc);
  CHECK(r.settings.leads == std::vector<int>{2});
  CHECK(r.space.get("fb.x.kp").free);
  CHECK(r.space.get("fb.x.kp").upper == 10.0);
  CHECK_FALSE(r.space.get("learn.x.ki").free);
  CHECK(r.space.get("learn.x.ki").value == 0.2);
  s.settings.robust = true;
  REQUIRE_THROWS_WITH(make_tune_request(s, builtin_paper_stage()),
                      Contains("--robust needs identified axes with standard deviations"));
}

TEST_CASE("tune scenario: an axis file's identified noise enters the converged objective",
          "[tuning][scenario][noise]") {
  TemporaryDirectory dir("tune-noise");
  const std::string file = dir.path() + "/x.toml";
  std::ofstream(file) << "[identified]\nts_s = 0.001\nresidual_std = 0.0123\n";
  TuneScenario s;
  s.axis_x = file;
  const TuneRequest r = make_tune_request(s, builtin_paper_stage());
  CHECK(r.settings.objective_noise_um[0] == 0.0123);
  CHECK(r.settings.objective_noise_um[1] == 0.0);
  // A stage with its own measurement model keeps it: the file's value is not used.
  Stage st = builtin_paper_stage();
  st.x.measurement.noise_um = 0.002;
  CHECK(make_tune_request(s, st).settings.objective_noise_um[0] == 0.0);
}
