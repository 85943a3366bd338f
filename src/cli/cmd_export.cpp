// `pdilc export CONFIG.toml --format ... --out DIR`: from a tuned config, write what a
// controller loads (docs/export.md); with --check-linuxcnc, then run the exported controller for
// one trial in LinuxCNC's HAL and compare it with pdilc's simulation of that trial.
#include <algorithm>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "pdilc/export/export_files.hpp"
#include "pdilc/export/linuxcnc_check.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "pdilc/plants/stage_file.hpp"

namespace pdilc::cli {
namespace {

struct ExportArgs {
  std::string config;
  std::string format = "all";
  std::string out;
  std::string machine_units = "mm";
  std::string name;
  std::string true_stage;
  bool check_linuxcnc = false;
  bool reset_hal = false;
  bool json = false;
};

int run_export(const ExportArgs& a) {
  ExportOptions o;
  o.formats = parse_export_formats(a.format);
  o.units = parse_machine_units(a.machine_units);
  o.out_dir = a.out;
  o.name = a.name;
  if (!a.true_stage.empty()) o.true_stage = load_stage(a.true_stage);
  const bool linuxcnc =
      std::find(o.formats.begin(), o.formats.end(), ExportFormat::linuxcnc) != o.formats.end();
  require(!a.check_linuxcnc || linuxcnc, "--check-linuxcnc: expected --format linuxcnc or all ",
          "(the check runs the exported LinuxCNC files)");
  require(a.check_linuxcnc || (!a.json && !a.reset_hal),
          "--json and --reset-hal: expected together with --check-linuxcnc");
  const ExportReport r = export_tuned_config(a.config, o);
  if (!a.check_linuxcnc) {
    std::cout << r.summary();
    return 0;
  }
  if (!a.json) std::cout << r.summary() << "\n";
  LinuxcncCheckOptions co;
  co.reset_hal = a.reset_hal;
  // With a true stage, the HAL trial runs on its plants, and so does pdilc's trial it is
  // compared with.
  TunedConfig config = load_tuned_config(a.config);
  if (o.true_stage) config = with_true_plants(config, *o.true_stage);
  const LinuxcncCheck chk = check_linuxcnc(config, a.out, o.units, co);
  if (a.json)
    std::cout << chk.to_json().dump(2) << "\n";
  else
    std::cout << chk.summary();
  return chk.passed() ? 0 : 4;
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* sub = app.add_subcommand(
      "export",
      "Write a tuned config as a neutral JSON document, LinuxCNC INI/HAL files and HAL "
      "components, a C header and CSV tables (units and sample time stated in every file)");
  sub->add_option("config", args->config, "tuned config (TOML, kind = \"pdilc-tuned-config\")")
      ->required();
  sub->add_option("--format", args->format,
                  "json, linuxcnc, c, csv or all; or a comma-separated list")
      ->capture_default_str();
  sub->add_option("--out", args->out, "output directory (created if missing)")->required();
  sub->add_option("--machine-units", args->machine_units,
                  "position unit of the exported numbers: mm, um or inch (pdilc works in um; "
                  "LinuxCNC takes mm or inch)")
      ->capture_default_str();
  sub->add_option("--name", args->name,
                  "file and symbol prefix (a C identifier); default: the config's file name");
  sub->add_flag("--check-linuxcnc", args->check_linuxcnc,
                "after exporting, run one trial of the exported controller in LinuxCNC's HAL "
                "(DIR/sim/run.sh; root) and compare it sample by sample with pdilc's "
                "simulation (exit status 4 if they differ by more than 1e-9)");
  sub->add_flag("--reset-hal", args->reset_hal,
                "with --check-linuxcnc: stop a HAL session a crashed run left behind (never on a "
                "running machine)");
  sub->add_flag("--json", args->json, "with --check-linuxcnc: print the comparison as JSON");
  sub->add_option("--true-stage", args->true_stage,
                  "stage file (or 'paper') whose plants the closed-loop check's simulated stage "
                  "(sim/pdilc_plant.comp) runs instead of the config's model; the controller "
                  "stays the config's");
  on_run(sub, [args] { return run_export(*args); });
}

}  // namespace pdilc::cli
