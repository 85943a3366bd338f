// `pdilc simulate`: feedback only, or a learning controller over iterations, on one scenario.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/output_directory.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/base/utf8.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "pdilc/io/csv.hpp"
#include "pdilc/io/json_util.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/report/trial_output.hpp"
#include "pdilc/tuning/tuned_config.hpp"
#include "progress.hpp"
#include "scenario_options.hpp"

namespace pdilc::cli {

void add_simulate_command(CLI::App& app) {
  auto* sub = app.add_subcommand("simulate",
                                 "simulate the stage on a trajectory (feedback, TDILC or PDILC)");
  struct Opts {
    ScenarioOptions scenario;
    LearningOptions learning;
    std::string out, config;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  o->scenario.add_to(sub);
  o->learning.add_to(sub);
  sub->add_option("--config", o->config,
                  "a tuned config (pdilc tune): its stage, trajectory and learning settings; "
                  "with --stage, its controller on that stage's plants (a true plant other than "
                  "the model)");
  sub->add_option(
      "--out", o->out,
      "directory for CSV time series (first and last trial), history and learned tables");
  sub->add_flag("--json", o->json, "print a JSON document on stdout");
  on_run(sub, [o, sub]() {
    // The report directory's staging directory first: a bad --out fails before the run.
    std::optional<OutputDirectory> out;
    if (!o->out.empty()) out.emplace(o->out);
    Stage stage;
    Trajectory tr;
    LearningSettings settings;
    if (!o->config.empty()) {
      // The tuned config fixes the stage, the scenario and the learning settings.
      TunedConfig c = load_tuned_config(o->config);
      // --stage (or an axis file) given: the config's gains and settings on those plants.
      if (sub->count("--stage") + sub->count("--axis-x") + sub->count("--axis-y") > 0)
        c = with_true_plants(c, o->scenario.load_stage());
      stage = c.stage;
      tr = make_trajectory(c.trajectory, stage.ts_s);
      settings = c.learning;
      settings.iterations = o->learning.iterations;  // --iterations, checked as such below
    } else {
      stage = o->scenario.load_stage();
      tr = o->scenario.load_trajectory(stage);
      settings = o->learning.settings();
    }
    const LearningSetup setup = resolve_learning(stage, tr, settings);
    const TrialRunner runner(stage, tr, o->scenario.parsed_integrator());
    RunOptions ro;
    Progress progress("simulate");
    ro.on_iteration = [&](const IterationRecord& r) {
      progress.show("iteration " + std::to_string(r.iteration) + " of " +
                    std::to_string(setup.iterations) + ", RMS contour " +
                    format_number("%.4f", r.rms_contour) + " µm");
      return true;
    };
    const LearningRun run = run_learning(runner, setup, ro);
    const ContourErrors estimators = runner.contour().all(run.last.x.y.data(), run.last.y.y.data());
    if (out) {
      write_run_outputs(out->staging(), stage, tr, setup, run);
      out->commit();
    }
    if (o->json) {
      nlohmann::json j = run_to_json(stage, tr, setup, run, estimators.rms());
      j["integrator"] = o->scenario.integrator;
      require_finite_json(j);
      std::cout << j.dump(2) << "\n";
      // stdout is a JSON document for a program; a person (or a log) reads stderr.
      if (run.status != RunStatus::completed)
        std::cerr << "pdilc: simulate: " << printable(run.message) << "\n";
    } else {
      std::cout << "stage " << stage.name << " (" << stage.description << "), integrator "
                << o->scenario.integrator << "\ntrajectory " << tr.name << ": " << tr.description
                << "\ncontroller " << setup.describe() << "\n\n"
                << format_history_table(run) << "\n"
                << format_estimators(estimators.rms()) << "\n";
      if (run.status != RunStatus::completed) std::cout << run.message << "\n";
      if (!o->out.empty()) std::cout << "wrote " << o->out << "/\n";
    }
    return run.status == RunStatus::completed ? 0 : 4;
  });
}

}  // namespace pdilc::cli
