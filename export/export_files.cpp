#include "pdilc/export/export_files.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <sstream>
#include <system_error>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/enum_names.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/temp_files.hpp"
#include "pdilc/export/export_c_header.hpp"
#include "pdilc/export/export_csv.hpp"
#include "pdilc/export/export_json.hpp"
#include "pdilc/export/export_linuxcnc.hpp"
#include "pdilc/export/linuxcnc_components.hpp"
#include "pdilc/export/linuxcnc_loader.hpp"
#include "pdilc/export/linuxcnc_names.hpp"
#include "pdilc/export/linuxcnc_sim.hpp"
#include "pdilc/export/linuxcnc_table.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "pdilc/sim/axis_simulator.hpp"

namespace fs = std::filesystem;

namespace pdilc {
namespace {

constexpr std::size_t kMaxNameLength = 32;

bool is_c_identifier(const std::string& s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char ch) {
    const auto b = static_cast<unsigned char>(ch);
    return b < 0x80 && (std::isalnum(b) || ch == '_');
  });
}

constexpr EnumName<ExportFormat> kFormatNames[] = {{ExportFormat::json, "json"},
                                                   {ExportFormat::linuxcnc, "linuxcnc"},
                                                   {ExportFormat::c, "c"},
                                                   {ExportFormat::csv, "csv"}};

bool has(const std::vector<ExportFormat>& v, ExportFormat f) {
  return std::find(v.begin(), v.end(), f) != v.end();
}

// The closed-loop check's sim/ folder, or nothing (with a note) where it cannot be made: the
// exact path simulates linear stages only, and the check needs the tuned trajectory.
std::vector<ExportedFile> linuxcnc_check_files(const Stage& plant, const ExportedController& c,
                                               const std::string& n,
                                               const std::optional<Trajectory>& trajectory,
                                               const std::string& trajectory_error,
                                               std::vector<std::string>* notes) {
  const auto skip = [&](const std::string& why) {
    if (notes)
      notes->push_back(std::string(linuxcnc::kSimDir) +
                       "/ (the closed-loop check) not written: " + why);
    return std::vector<ExportedFile>{};
  };
  for (int a = 0; a < 2; ++a)
    if (!plant.axis(a).is_linear())
      return skip(std::string("axis ") + Stage::axis_name(a) +
                  " has actuator saturation or friction, which the exact simulation it is "
                  "compared with cannot represent");
  if (!trajectory)
    return skip("the trajectory the config was tuned on cannot be rebuilt: " + trajectory_error);
  const Trajectory& tr = *trajectory;
  if (!c.position_indexed() && tr.size() != c.table_size)
    return skip("the trajectory " + tr.name + " has " + std::to_string(tr.size()) +
                " samples, the time-indexed tables " + std::to_string(c.table_size) +
                " (the trajectory file changed since the tune?)");
  return linuxcnc_sim_files(c, plant, tr, n);
}

}  // namespace

std::vector<ExportFormat> parse_export_formats(const std::string& text) {
  std::vector<ExportFormat> out;
  const auto add = [&](ExportFormat f) {
    if (!has(out, f)) out.push_back(f);
  };
  std::istringstream is(text);
  std::string item;
  bool any = false;
  std::string expected = "\": expected ";
  for (const auto& n : kFormatNames) expected += std::string(n.name) + ", ";
  expected.resize(expected.size() - 2);  // the last ", "
  expected += " or all (or a comma-separated list)";
  while (std::getline(is, item, ',')) {
    any = true;
    ExportFormat f{};
    if (item == "all")
      for (const auto& n : kFormatNames) add(n.value);
    else if (enum_lookup(kFormatNames, item, f))
      add(f);
    else
      fail("--format \"", item, expected);
  }
  require(any && !text.empty() && text.back() != ',', "--format \"", text, expected);
  return out;
}

const char* to_string(ExportFormat f) { return enum_name(kFormatNames, f); }

void ExportOptions::validate() const {
  require(!out_dir.empty(), "--out: expected an output directory");
  require(!formats.empty(), "--format: expected at least one of json, linuxcnc, c, csv");
  require(
      is_c_identifier(name), "--name \"", name,
      "\": expected a C identifier (letters, digits, _; not starting with a digit): it prefixes "
      "the file names and the C and HAL symbols");
  require(name.size() <= kMaxNameLength, "--name \"", name, "\" has ", name.size(),
          " characters: expected at most ", kMaxNameLength, " (HAL names are limited to 47)");
}

std::string default_export_name(const std::string& config_path) {
  std::string stem = fs::path(config_path).stem().string();
  std::string out;
  for (char ch : stem) {
    const auto b = static_cast<unsigned char>(ch);
    out += (b < 0x80 && std::isalnum(b)) ? ch : '_';
  }
  if (out.empty() || std::all_of(out.begin(), out.end(), [](char ch) { return ch == '_'; }))
    return "pdilc";
  if (std::isdigit(static_cast<unsigned char>(out[0]))) out = "pdilc_" + out;
  if (out.size() > kMaxNameLength) out.resize(kMaxNameLength);
  return out;
}

std::vector<ExportedFile> render_export(const TunedConfig& config, const std::string& source,
                                        const ExportOptions& o, std::vector<std::string>* notes) {
  o.validate();
  const ExportedController c = make_exported_controller(config, o.units, source);
  // The trajectory the config names, when it can be rebuilt (a CSV file may have moved): a
  // PDILC table whose travel or rests do not fit it is refused.
  std::optional<Trajectory> tr;
  std::string tr_error;
  try {
    tr = tuned_config_trajectory(config);
  } catch (const Error& e) {
    tr_error = e.what();
  }
  if (tr && c.position_indexed()) {
    try {
      require_config_fits(config, *tr);
    } catch (const Error& e) {
      fail(source, ": ", e.what());
    }
  }
  const std::string& n = o.name;
  const std::string u = c.position_unit();
  std::vector<ExportedFile> files;
  if (has(o.formats, ExportFormat::json))
    files.push_back({n + ".json",
                     "neutral JSON document (" + std::string(kExportSchema) + " v" +
                         std::to_string(kExportSchemaVersion) + ")",
                     export_json_text(c)});
  if (has(o.formats, ExportFormat::linuxcnc)) {
    validate_for_linuxcnc(c, source);
    files.push_back(
        {n + ".ini", "LinuxCNC INI fragment ([EMCMOT], [JOINT_0], [JOINT_1])", linuxcnc_ini(c, n)});
    files.push_back({n + ".hal", "LinuxCNC HAL file (pid.0 = x, pid.1 = y, learned feedforward)",
                     linuxcnc_hal(c, n)});
    files.push_back({std::string(linuxcnc::kFfComponent) + ".comp",
                     "HAL component source: the learned feedforward (halcompile --install)",
                     linuxcnc_ff_comp(c, n)});
    files.push_back({linuxcnc::table_file(n),
                     "table file: the learned feedforward, loaded into pdilc_ff by pdilc_ff_load",
                     linuxcnc_table_file(c)});
    files.push_back({std::string(linuxcnc::kLoader) + ".c",
                     "userspace HAL component source: the table loader (halcompile --install "
                     "--userspace)",
                     linuxcnc_loader_source(c)});
    const Stage plant = o.true_stage ? with_true_plants(config, *o.true_stage).stage : config.stage;
    for (auto& f : linuxcnc_check_files(plant, c, n, tr, tr_error, notes))
      files.push_back(std::move(f));
  }
  if (has(o.formats, ExportFormat::c))
    files.push_back({n + ".h", "C99 header: gains, tables, lookup functions", c_header(c, n)});
  if (has(o.formats, ExportFormat::csv)) {
    files.push_back({n + "_ff.csv", "CSV: feedforward tables", feedforward_csv(c)});
    files.push_back({n + "_gains.csv", "CSV: gains", gains_csv(c)});
  }
  return files;
}

std::vector<std::string> write_export(const std::vector<ExportedFile>& files,
                                      const std::string& out_dir) {
  make_directories(out_dir);
  std::error_code ec;
  require(fs::is_directory(out_dir, ec), out_dir, ": not a directory");
  // Stage everything first: a failure leaves the output directory as it was. The staging
  // directory is a registered temporary (removed on a signal, or by the next run after a kill).
  const fs::path staging = make_temporary_path((fs::path(out_dir) / "export").string());
  const auto remove_staging = [&] { remove_temporary(staging.string()); };
  std::vector<std::string> paths;
  try {
    fs::create_directory(staging, ec);
    require(!ec, out_dir, ": cannot write into the output directory: ", ec.message());
    for (const auto& f : files) {
      const fs::path target = fs::path(out_dir) / f.file_name;
      require(!fs::is_directory(target, ec), target.string(),
              ": is a directory: expected a file name");
      const fs::path staged = staging / f.file_name;
      fs::create_directories(staged.parent_path(), ec);
      require(!ec, staged.parent_path().string(), ": cannot create directory: ", ec.message());
      write_file_atomic(staged.string(), f.content);
      if (f.executable) {
        fs::permissions(staged,
                        fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                        fs::perm_options::add, ec);
        require(!ec, staged.string(), ": cannot make it executable: ", ec.message());
      }
    }
    for (const auto& f : files) {
      const fs::path target = fs::path(out_dir) / f.file_name;
      fs::create_directories(target.parent_path(), ec);  // sim/: made only now
      require(!ec, target.parent_path().string(), ": cannot create directory: ", ec.message());
      fs::rename(staging / f.file_name, target, ec);
      require(!ec, target.string(), ": cannot move the exported file into place: ", ec.message());
      paths.push_back(target.string());
    }
  } catch (...) {
    remove_staging();
    throw;
  }
  remove_staging();
  return paths;
}

std::string ExportReport::summary() const {
  std::ostringstream os;
  os << "exported " << config_path << ":\n";
  for (std::size_t i = 0; i < paths.size(); ++i)
    os << "  " << paths[i] << "  (" << descriptions[i] << ")\n";
  for (const auto& n : notes) os << "note: " << n << "\n";
  return os.str();
}

ExportReport export_tuned_config(const std::string& config_path, ExportOptions o) {
  if (o.name.empty()) o.name = default_export_name(config_path);
  o.validate();  // option errors before reading the config
  const TunedConfig config = load_tuned_config(config_path);
  // The check `simulate --config` makes: a controller whose loop is unstable is not exported
  // (ts_s = 1.0 for 1e-3, a units mistake, leaves every field valid but the loop unstable).
  for (int a = 0; a < 2; ++a)
    require_stable_loop(config.stage.axis(a), config.stage.ts_s,
                        config_path + ": " + Stage::axis_name(a));
  ExportReport r;
  const auto files = render_export(config, fs::path(config_path).filename().string(), o, &r.notes);
  r.config_path = config_path;
  r.paths = write_export(files, o.out_dir);
  for (const auto& f : files) r.descriptions.push_back(f.description);
  return r;
}

}  // namespace pdilc
