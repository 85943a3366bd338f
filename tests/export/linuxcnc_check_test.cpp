// The closed-loop check: the exported controller (LinuxCNC's pid, the exported pdilc_ff
// component, the exported HAL file) runs one trial in LinuxCNC's halrun against the simulated
// stage pdilc_plant, and its sampler record must equal pdilc's simulation of the same trial
// sample by sample within 1e-9 relative: on the demo's tuned PDILC config, and on a TDILC config
// (serial architecture, a delayed axis) through the CLI. A deliberately wrong pid setting must
// make the check fail. Without HAL: the trial pdilc compares with is the tuned run's own last
// trial, and the record reader and the comparison catch what they should.
#include "pdilc/export/linuxcnc_check.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/export/export_files.hpp"
#include "pdilc/export/linuxcnc_names.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "tests/cli_runner.hpp"
#include "tests/export/export_test_support.hpp"
#include "tests/export/hal_test_support.hpp"

using namespace pdilc;
using Catch::Contains;
using pdilc::test::q;
namespace fs = std::filesystem;

namespace {

// A record in halsampler -t's format (%f of every value times 2^100) of the given signals.
std::string record_text(const std::vector<double> pos[2], const std::vector<double> u[2]) {
  std::string text;
  char buf[512];
  const double s = std::ldexp(1.0, linuxcnc::kRecordScaleExponent);
  for (std::size_t k = 0; k < pos[0].size(); ++k) {
    std::snprintf(buf, sizeof buf, "%zu %f %f %f %f \n", k, pos[0][k] * s, pos[1][k] * s,
                  u[0][k] * s, u[1][k] * s);
    text += buf;
  }
  return text;
}

// Whether each check component is installed in LinuxCNC's module directory (to see that a check
// leaves the directory as it found it). Under the HAL lock: a session of another test (ctest -j)
// has its own modules installed while it runs.
std::vector<bool> installed_components(const std::string& scratch) {
  const test::HalLock lock;
  const std::string dir = test::linuxcnc_module_dir(scratch);
  return {fs::exists(dir + "/" + linuxcnc::kFfComponent + ".so"),
          fs::exists(dir + "/" + linuxcnc::kPlantComponent + ".so")};
}

void export_linuxcnc(const TunedConfig& c, const std::string& dir, const std::string& name) {
  ExportOptions o;
  o.formats = {ExportFormat::linuxcnc};
  o.out_dir = dir;
  o.name = name;
  write_export(render_export(c, "tuned.toml", o), dir);
}

// `pdilc export CFG --check-linuxcnc --json` into `out`: it must pass, with LinuxCNC's RMS
// values equal to pdilc's and `samples` servo periods; returns the check's document.
nlohmann::json check_through_cli(const std::string& cfg, const std::string& out,
                                 std::size_t samples) {
  test::RtapiReaper reaper;
  const auto r = test::run_cli("export " + q(cfg) + " --format linuxcnc --out " + q(out) +
                               " --check-linuxcnc --json --reset-hal");
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["samples"].get<std::size_t>() == samples);
  CHECK(j["max_rel_diff"].get<double>() <= 1e-9);
  CHECK(j["passed"].get<bool>());
  for (const char* k : {"rms_x", "rms_y", "rms_contour"}) {
    INFO(k);
    CHECK(j["hal"][k].get<double>() == Approx(j["pdilc"][k].get<double>()).epsilon(1e-9));
  }
  return j;
}

}  // namespace

TEST_CASE("the trial the check compares with is the tuned run's own last trial",
          "[export][linuxcnc]") {
  // The config's results are those of the tuned run's last trial, which applied its tables: the
  // same trial run again from the config alone must give them.
  const std::vector<std::pair<std::string, const TunedConfig*>> cases = {
      {"TDILC parallel", &test::learned_config(ControllerKind::tdilc, Architecture::parallel)},
      {"TDILC serial", &test::learned_config(ControllerKind::tdilc, Architecture::serial)},
      {"PDILC parallel", &test::learned_config(ControllerKind::pdilc, Architecture::parallel)},
      {"the demo's PDILC", &test::demo_tuned_config()}};
  for (const auto& [label, c] : cases) {
    INFO(label);
    const TrialTrace t = run_tuned_trial(*c, tuned_config_trajectory(*c));
    CHECK(t.rms_x == Approx(c->rms_x).epsilon(1e-12));
    CHECK(t.rms_y == Approx(c->rms_y).epsilon(1e-12));
    CHECK(t.rms_contour == Approx(c->rms_contour).epsilon(1e-12));
  }
  // And the demo's config is the demo's: its tune reported this contour RMS (README: 0.184 µm).
  CHECK(test::demo_tuned_config().rms_contour == Approx(0.18449261742627304).epsilon(1e-9));
}

TEST_CASE("the HAL record is read exactly and compared sample by sample", "[export][linuxcnc]") {
  const std::string dir = test::export_scratch("hal_record");
  const TunedConfig& c = test::learned_config(ControllerKind::pdilc, Architecture::parallel);
  const Trajectory tr = tuned_config_trajectory(c);
  const TrialTrace t = run_tuned_trial(c, tr);
  const std::size_t n = tr.size();
  std::vector<double> pos[2], u[2];
  for (int a = 0; a < 2; ++a) {
    const AxisTrace& at = a == 0 ? t.x : t.y;
    for (std::size_t k = 0; k < n; ++k) pos[a].push_back(at.y[k] / 1000.0);  // [mm]
    u[a] = at.u;
  }
  const std::string path = dir + "/hal_record.txt";
  write_file_atomic(path, record_text(pos, u));
  const HalRecord rec = read_hal_record(path, n);
  REQUIRE(rec.size() == n);
  for (std::size_t k = 0; k < n; k += 97) {  // %f of value * 2^100 reads back bit for bit
    CHECK(rec.pos[1][k] == pos[1][k]);
    CHECK(rec.u[0][k] == u[0][k]);
  }
  LinuxcncCheck chk = compare_hal_record(c, tr, rec, 1000.0);
  CHECK(chk.samples == n);
  CHECK(chk.signals.size() == 6);
  CHECK(chk.max_rel_diff < 1e-15);  // only the mm -> um rounding
  CHECK(chk.passed());
  CHECK(chk.hal_rms[2] == Approx(c.rms_contour).epsilon(1e-12));
  // One sample of one signal off by 2e-9 of its peak: found, named, and the check fails.
  const std::size_t bad = 1234;
  double peak = 0.0;
  for (double v : u[1]) peak = std::max(peak, std::abs(v));
  u[1][bad] += 2e-9 * peak;
  write_file_atomic(path, record_text(pos, u));
  chk = compare_hal_record(c, tr, read_hal_record(path, n), 1000.0);
  CHECK(chk.max_rel_diff == Approx(2e-9).epsilon(1e-3));
  CHECK_FALSE(chk.passed());
  CHECK(chk.signals[5].name == "output y");
  CHECK(chk.signals[5].worst_sample == bad);
  CHECK_THAT(chk.summary(), Contains("output y: 2e-09 (sample 1234)") && Contains("FAILED"));
  const auto j = chk.to_json();
  CHECK(j["max_rel_diff"].get<double>() == chk.max_rel_diff);
  CHECK(j["samples"].get<std::size_t>() == n);
  CHECK(j["hal"]["rms_contour"].get<double>() == chk.hal_rms[2]);
  CHECK(j["pdilc"]["rms_x"].get<double>() == chk.pdilc_rms[0]);

  // A record that is not one whole trial is refused, naming file and line.
  const std::string text = record_text(pos, u);
  const auto cut = text.find('\n', text.find('\n') + 1) + 1;  // after two lines
  struct Case {
    std::string label, text, message;
  };
  for (const Case& bc : std::vector<Case>{
           {"short", text.substr(0, cut),
            "hal_record.txt: 2 samples: expected " + std::to_string(n)},
           {"a lost period", text.substr(0, cut) + "3 0 0 0 0\n",
            "hal_record.txt:3: sample 3: expected 2 (the sampler lost or reordered periods)"},
           {"not numbers", "0 1 2 three 4\n", "hal_record.txt:1: expected \"k pos_x pos_y"},
           {"nan", "0 1 nan 0 0\n", "hal_record.txt:1: column 3: not finite"}}) {
    INFO(bc.label);
    write_file_atomic(path, bc.text);
    CHECK_THROWS_WITH(read_hal_record(path, n), Contains(bc.message));
  }
}

TEST_CASE("the demo's tuned PDILC controller in LinuxCNC's HAL is pdilc's, sample by sample",
          "[export][linuxcnc][halrun]") {
  test::require_linuxcnc();
  const std::string dir = test::export_scratch("hal_check_demo");
  const TunedConfig& c = test::demo_tuned_config();
  export_linuxcnc(c, dir, "demo");
  for (const char* f :
       {"pdilc_ff.comp", "demo.table", "pdilc_ff_load.c", "sim/pdilc_plant.comp", "sim/session.hal",
        "sim/trial.hal", "sim/trial.sh", "sim/run.sh", "sim/reference.stream"})
    CHECK(fs::exists(dir + "/" + f));
  const auto before = installed_components(dir);
  LinuxcncCheck chk;
  {
    test::RtapiReaper reaper;
    LinuxcncCheckOptions o;
    o.reset_hal = true;  // a session a crashed test left behind
    chk = check_linuxcnc(c, dir, MachineUnits::mm, o);
  }
  INFO(chk.summary());
  CHECK(chk.samples == 6107);
  CHECK(chk.max_rel_diff <= 1e-9);
  CHECK(chk.passed());
  for (int i = 0; i < 3; ++i) CHECK(chk.hal_rms[i] == Approx(chk.pdilc_rms[i]).epsilon(1e-9));
  CHECK(chk.pdilc_rms[2] == Approx(c.rms_contour).epsilon(1e-12));
  // The learned feedforward was on: without it the contour RMS would be the feedback-only one.
  CHECK(chk.hal_rms[2] < 0.5 * c.baseline_rms_contour);
  CHECK(installed_components(dir) == before);  // the module directory as it was
  CHECK(test::live_rtapi_processes() == 0);
}

TEST_CASE("a TDILC controller passes the check through the CLI, a wrong pid setting fails it",
          "[export][linuxcnc][halrun]") {
  test::require_linuxcnc();
  const std::string dir = test::export_scratch("hal_check_tdilc");
  const TunedConfig c = test::make_short_tdilc_config(dir + "/short_triangle.csv");
  const std::string cfg = dir + "/short.toml";
  write_tuned_config(cfg, c);
  const std::string out = dir + "/out";
  {
    const auto j = check_through_cli(cfg, out, c.feedforward[0].size());
    CHECK(j["pdilc"]["rms_y"].get<double>() == Approx(c.rms_y).epsilon(1e-12));
  }
  // The same check with pid.0 comparing against the previous period's command (LinuxCNC's
  // default, not pdilc's loop) must see the difference.
  const std::string hal = out + "/short.hal";
  write_file_atomic(hal, read_file(hal) + "setp pid.0.error-previous-target 1\n");
  LinuxcncCheck chk;
  {
    test::RtapiReaper reaper;
    LinuxcncCheckOptions o;
    o.reset_hal = true;
    chk = check_linuxcnc(c, out, MachineUnits::mm, o);
  }
  INFO(chk.summary());
  CHECK_FALSE(chk.passed());
  CHECK(chk.max_rel_diff > 1e-4);
  CHECK(chk.signals[2].name == "output x");
  CHECK(chk.signals[2].rel_diff > 1e-4);
  CHECK(chk.signals[5].rel_diff <= 1e-9);  // axis y's own loop is untouched
}

TEST_CASE("a stage the exact simulation cannot represent gets no check, and the export says why",
          "[export][linuxcnc]") {
  TunedConfig c = test::learned_config(ControllerKind::tdilc, Architecture::parallel);
  c.stage.y.u_limit = 7.5;
  ExportOptions o;
  o.formats = {ExportFormat::linuxcnc};
  o.out_dir = test::export_scratch("hal_nonlinear");
  o.name = "t";
  std::vector<std::string> notes;
  const auto files = render_export(c, "t.toml", o, &notes);
  REQUIRE(files.size() == 5);  // t.ini, t.hal, pdilc_ff.comp, t.table, pdilc_ff_load.c
  CHECK(files[2].file_name == "pdilc_ff.comp");
  CHECK(files[3].file_name == "t.table");
  CHECK(files[4].file_name == "pdilc_ff_load.c");
  REQUIRE(notes.size() == 1);
  CHECK_THAT(notes[0], Contains("sim/ (the closed-loop check) not written: axis y has actuator "
                                "saturation or friction"));
  // And --check-linuxcnc on such an export says there is no check to run.
  write_export(files, o.out_dir);
  CHECK_THROWS_WITH(check_linuxcnc(c, o.out_dir, MachineUnits::mm),
                    Contains("sim/run.sh: cannot open file"));
  // Nor without the trajectory the config was tuned on (a CSV file moved away since).
  c.stage.y.u_limit.reset();
  c.trajectory = o.out_dir + "/moved_away.csv";
  notes.clear();
  CHECK(render_export(c, "t.toml", o, &notes).size() == 5);
  REQUIRE(notes.size() == 1);
  CHECK_THAT(notes[0], Contains("not written: the trajectory the config was tuned on cannot be "
                                "rebuilt: ") &&
                           Contains("moved_away.csv: cannot open file"));
}

TEST_CASE("PDILC's hybrid table in LinuxCNC's HAL is pdilc's, on both grids and index kinds",
          "[export][linuxcnc][halrun]") {
  // Short trajectories (1.6 s of servo periods each): the rests in time on the sample grid at
  // the commanded master position (the default), and on the uniform grid at the measured one.
  test::require_linuxcnc();
  for (PdilcIndex index : {PdilcIndex::commanded, PdilcIndex::measured}) {
    INFO("index " << to_string(index));
    const std::string dir =
        test::export_scratch(std::string("hal_check_pdilc_") + to_string(index));
    const TunedConfig c = test::make_short_pdilc_config(dir + "/short_triangle.csv", index);
    REQUIRE(c.rest_before > 0);
    REQUIRE(c.rest_after > 0);
    REQUIRE(c.grid.sample_grid() == (index == PdilcIndex::commanded));
    const std::string cfg = dir + "/short.toml";
    write_tuned_config(cfg, c);
    const std::string out = dir + "/out";
    {
      const auto j = check_through_cli(cfg, out, tuned_config_trajectory(c).size());
      // pdilc's side is the tuned run's own last trial, and the learned feedforward was on:
      // the contour RMS is not the feedback-only trial's (iteration 0 of the run).
      CHECK(j["pdilc"]["rms_contour"].get<double>() == Approx(c.rms_contour).epsilon(1e-12));
      CHECK(std::abs(j["hal"]["rms_contour"].get<double>() - c.baseline_rms_contour) >
            0.01 * c.baseline_rms_contour);
    }
    CHECK(test::live_rtapi_processes() == 0);
    if (index != PdilcIndex::commanded) continue;
    // The same export with an end position the commanded master never reaches: the component
    // never sees the arrival, keeps looking the last node up instead of the rest after's
    // entries, and the check must see it.
    const std::string comp = out + "/pdilc_ff.comp";
    std::string text = read_file(comp);
    const std::string key = "#define SHORT_FF_MASTER_END_UM ";
    const auto p = text.find(key);
    REQUIRE(p != std::string::npos);
    text.replace(p + key.size(), text.find('\n', p) - p - key.size(), "1e9");
    write_file_atomic(comp, text);
    LinuxcncCheck bad;
    {
      test::RtapiReaper reaper;
      LinuxcncCheckOptions o;
      o.reset_hal = true;
      bad = check_linuxcnc(c, out, MachineUnits::mm, o);
    }
    INFO(bad.summary());
    CHECK_FALSE(bad.passed());
    CHECK(bad.max_rel_diff > 1e-6);
  }
}
