// `pdilc learn CONFIG --trial RECORD --out NEXT`: one learning update from a trial measured on
// the machine (the config's own learning step on the measured errors), guarded by the safety
// rules; `pdilc learn --log LOG`: the learning curve so far.
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/export/export_linuxcnc.hpp"
#include "pdilc/export/linuxcnc_table.hpp"
#include "pdilc/export/machine_learning.hpp"
#include "pdilc/export/machine_units.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "pdilc/io/gnuplot.hpp"
#include "pdilc/io/json_util.hpp"

namespace pdilc::cli {
namespace {

// A refused update: the one exit status that means "nothing written, keep the table you have".
constexpr int kRefused = 5;

struct LearnArgs {
  std::string config, trial, out, log, plot, table;
  std::string machine_units = "mm";
  LearnOptions options;
  bool reset = false;
  bool json = false;
};

int show_log(const LearnArgs& a) {
  require(a.config.empty() && a.trial.empty() && a.out.empty() && a.table.empty() && !a.reset,
          "--log: expected alone (with --plot), not with a config, --trial, --out, --table or "
          "--reset");
  require(std::filesystem::exists(a.log), a.log, ": no such learning log");
  const std::vector<LearningLogRow> log = read_learning_log(a.log);
  require(!log.empty(), a.log, ": no trials: expected at least one row");
  std::cout << format_learning_log(log);
  std::string plot = a.plot;
  if (plot.empty()) plot = std::filesystem::path(a.log).replace_extension(".png").string();
  if (!a.plot.empty() || gnuplot_available()) {
    plot_learning_log(log, plot);
    std::cout << "wrote " << plot << "\n";
  } else {
    std::cout << "(no plot: gnuplot is not installed)\n";
  }
  return 0;
}

// NEXT's tables as pdilc_ff's table file (--table), in --machine-units, rendered before anything
// is written so that a config LinuxCNC cannot take leaves neither file behind.
std::string table_text(const LearnArgs& a, const TunedConfig& next) {
  if (a.table.empty()) return {};
  const ExportedController x =
      make_exported_controller(next, parse_machine_units(a.machine_units), a.out);
  validate_for_linuxcnc(x, a.out);
  return linuxcnc_table_file(x);
}

void write_next(const LearnArgs& a, const TunedConfig& next) {
  const std::string table = table_text(a, next);
  write_tuned_config(a.out, next);
  if (!a.table.empty()) write_file_atomic(a.table, table);
}

int run_learn(const LearnArgs& a) {
  if (!a.log.empty()) return show_log(a);
  require(!a.config.empty(), "learn: expected a tuned config (or --log LOG)");
  require(!a.out.empty(), "learn: expected --out NEXT (the next config)");
  require(a.plot.empty(), "--plot: expected with --log");
  const TunedConfig c = load_tuned_config(a.config);
  if (a.reset) {
    require(a.trial.empty(),
            "--reset: expected without --trial (it starts again from zero tables)");
    const TunedConfig next = reset_tables(c);
    write_next(a, next);
    if (a.json) {
      std::cout
          << nlohmann::json{{"reset", true}, {"predicted_rms_contour_um", next.rms_contour}}.dump(2)
          << "\n";
    } else {
      std::cout << "reset: zero tables (feedback only) in " << a.out << "; the model predicts "
                << format_number("%.4g", next.rms_contour) << " µm contour RMS\n";
    }
    return 0;
  }
  require(!a.trial.empty(), "learn: expected --trial RECORD (or --reset)");
  const Trajectory tr = tuned_config_trajectory(c);
  // A config whose tables do not fit its own trajectory is the config's fault: name its file.
  try {
    require_config_fits(c, tr);
  } catch (const Error& e) {
    fail(a.config, ": ", e.what());
  }
  const MeasuredTrial m =
      read_measured_trial(a.trial, tr, um_per_unit(parse_machine_units(a.machine_units)));
  const std::string log_path = learning_log_path(a.out);
  const std::vector<LearningLogRow> log = read_learning_log(log_path);
  const LearnOutcome o = learn_from_trial(c, m, log, a.options);
  if (o.accepted) write_next(a, o.next);
  append_learning_log(log_path, o.row);
  if (a.json) {
    nlohmann::json j = o.to_json();
    j["config"] = a.config;
    j["record"] = a.trial;
    j["log"] = log_path;
    if (o.accepted) j["next"] = a.out;
    require_finite_json(j);
    std::cout << j.dump(2) << "\n";
  } else if (o.accepted) {
    std::cout << o.summary() << "; wrote " << a.out << "\n";
  }
  if (!o.accepted)
    std::cerr << "pdilc: learn: refused: " << o.reason << "; " << a.out
              << " not written, keep the table applied\n";
  return o.accepted ? 0 : kRefused;
}

}  // namespace

void add_learn_command(CLI::App& app) {
  auto args = std::make_shared<LearnArgs>();
  CLI::App* sub = app.add_subcommand(
      "learn",
      "One learning update from a trial measured on the machine: CONFIG's tables and the "
      "trial's errors give the next config (docs/deploy.md, \"Learning on your machine\")");
  sub->footer(
      "Exit status: 0 the next config was written; 1 bad input (one line naming the file, line "
      "or sample and what was expected; nothing written); 5 the update was refused by a safety "
      "rule (--max-rise, --max-effort; one line; NEXT not written: keep the table applied). "
      "Every trial, accepted or refused, is appended to learning_log.csv in NEXT's folder.");
  sub->add_option("config", args->config, "the tuned config whose tables the trial applied");
  sub->add_option("--trial", args->trial,
                  "the measured trial: the export's HAL record (sim/hal_record.txt) or a CSV "
                  "t,x,y[,x_ref,y_ref] [s, um] at the config's sample time");
  sub->add_option("--out", args->out, "the next config (written whole or not at all)");
  sub->add_option("--machine-units", args->machine_units,
                  "position unit of a HAL record: mm, um or inch (as exported)")
      ->capture_default_str();
  sub->add_option("--max-rise", args->options.max_rise,
                  "refuse when the measured contour RMS exceeds the last accepted trial's, or "
                  "the feedback-only one, by more than this fraction")
      ->capture_default_str();
  sub->add_option("--max-step", args->options.max_step,
                  "cap on each table entry's change per trial [table units] (0: none)")
      ->capture_default_str();
  sub->add_option("--max-effort", args->options.max_effort,
                  "refuse a next table whose model trial needs a peak |u| beyond this bound: "
                  "auto (the stage's u_limit; none without one), none, or a number [input "
                  "units] for both axes")
      ->capture_default_str();
  sub->add_option("--path-tolerance", args->options.path_tolerance,
                  "refuse a record whose measured position is farther from the model's "
                  "prediction than this fraction of the travel (another trajectory, a shifted "
                  "record)")
      ->capture_default_str();
  sub->add_option("--reference-tolerance", args->options.reference_tolerance_um,
                  "largest deviation [um] of a record's x_ref, y_ref from the config's "
                  "trajectory (default: 1e-6 of the travel, at least 1 nm)");
  sub->add_flag("--reset", args->reset, "write NEXT with zero tables (feedback only)");
  sub->add_option("--table", args->table,
                  "also write NEXT's tables as the LinuxCNC table file of pdilc_ff (in "
                  "--machine-units), for pdilc_ff_load");
  sub->add_flag("--json", args->json, "print a JSON document on stdout");
  sub->add_option("--log", args->log, "print the learning curve of this learning log and plot it");
  sub->add_option("--plot", args->plot,
                  "with --log: the figure (.png or .svg; default: the log's name with .png)");
  on_run(sub, [args] { return run_learn(*args); });
}

}  // namespace pdilc::cli
