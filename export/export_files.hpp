#pragma once
// `pdilc export`: from a tuned config, the files a controller loads (docs/export.md).
//   json      NAME.json                      neutral document (schema pdilc-controller-export v1)
//   linuxcnc  NAME.ini, NAME.hal             INI fragment and HAL file (pid loops, feedforward)
//             pdilc_ff.comp                  HAL component: the learned feedforward
//             sim/pdilc_plant.comp, sim/...  the closed-loop check in LinuxCNC's HAL (linear
//                                            stages whose trajectory can be rebuilt)
//   c         NAME.h                         C99 header: gains, tables, lookup functions
//   csv       NAME_ff.csv, NAME_gains.csv    tables and gains
// Every file states its units and the sample time it assumes, and is deterministic (no time
// stamp but the config's own). Nothing is written unless every file rendered: all files are
// first written (atomically) into a staging directory inside the output directory, then renamed
// into place; a failure removes the staging directory, so a failed export leaves no file, and
// in particular no half-written one.
#include <optional>
#include <string>
#include <vector>

#include "pdilc/export/exported_controller.hpp"
#include "pdilc/export/machine_units.hpp"
#include "pdilc/tuning/tuned_config.hpp"

namespace pdilc {

enum class ExportFormat { json, linuxcnc, c, csv };
// "json" | "linuxcnc" | "c" | "csv" | "all", or a comma-separated list of them; throws naming
// --format otherwise.
std::vector<ExportFormat> parse_export_formats(const std::string& text);
const char* to_string(ExportFormat f);

struct ExportOptions {
  std::vector<ExportFormat> formats{ExportFormat::json, ExportFormat::linuxcnc, ExportFormat::c,
                                    ExportFormat::csv};
  std::string out_dir;  // required
  // File and symbol prefix: a C identifier of at most 32 characters (HAL names are limited to
  // 47). Empty: default_export_name() of the config's file name.
  std::string name;
  MachineUnits units = MachineUnits::mm;
  // The plant of the closed-loop check's simulated stage (sim/pdilc_plant.comp) when it is not
  // the config's model: the plants, delays, saturation and friction of this stage
  // (with_true_plants(), tuned_trial.hpp). Unset: the config's own stage.
  std::optional<Stage> true_stage;
  void validate() const;  // throws naming --out, --name or --format
};

// The config's file name without directory and extension, made a C identifier ("pdilc" if
// nothing is left).
std::string default_export_name(const std::string& config_path);

struct ExportedFile {
  std::string file_name;    // inside the output directory ("sim/run.sh": in a subfolder)
  std::string description;  // one line for the report
  std::string content;
  bool executable = false;  // written with mode 0755 (a script)
};

// Renders every file of `options.formats` in memory; all checks happen here. `source` names
// the config inside the files. `notes` (if given) receives what was left out and why (the
// closed-loop check of a stage the exact path cannot simulate, say).
std::vector<ExportedFile> render_export(const TunedConfig& config, const std::string& source,
                                        const ExportOptions& options,
                                        std::vector<std::string>* notes = nullptr);
// Writes the files into out_dir as described above; returns their paths.
std::vector<std::string> write_export(const std::vector<ExportedFile>& files,
                                      const std::string& out_dir);

struct ExportReport {
  std::string config_path;
  std::vector<std::string> paths;
  std::vector<std::string> descriptions;
  std::vector<std::string> notes;
  std::string summary() const;  // one line per file, then the notes
};

// load_tuned_config(path) (which refuses anything but a tuned config), render, write.
ExportReport export_tuned_config(const std::string& config_path, ExportOptions options);

}  // namespace pdilc
