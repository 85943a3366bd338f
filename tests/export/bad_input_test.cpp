// Bad input to `pdilc export`, each with its message: a file that is not a tuned config, a
// missing file, tampered configs (a table of the wrong length, NaN), bad options, an output
// directory that cannot be written; and a failed export leaves no file behind (no half-written
// one, no temporary, and an older export's files untouched).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <set>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/export/export_files.hpp"
#include "tests/cli_runner.hpp"
#include "tests/export/export_test_support.hpp"

using namespace pdilc;
using Catch::Contains;
using pdilc::test::files_in;
using pdilc::test::q;
namespace fs = std::filesystem;

namespace {

// The config's TOML with `from` (first occurrence after `after`) replaced by `to`.
std::string tampered(const TunedConfig& c, const std::string& after, const std::string& from,
                     const std::string& to) {
  std::string t = tuned_config_to_toml(c);
  const auto a = t.find(after);
  REQUIRE(a != std::string::npos);
  const auto p = t.find(from, a);
  REQUIRE(p != std::string::npos);
  t.replace(p, from.size(), to);
  return t;
}

// ":LINE:" of the first line of `text` that starts with `key`.
std::string line_of(const std::string& text, const std::string& key) {
  const auto p = text.find("\n" + key);
  REQUIRE(p != std::string::npos);
  return ":" + std::to_string(std::count(text.begin(), text.begin() + p + 1, '\n') + 1) + ":";
}

ExportOptions options(const std::string& dir) {
  ExportOptions o;
  o.out_dir = dir;
  o.name = "t";
  return o;
}

}  // namespace

TEST_CASE("export refuses a file that is not a tuned config", "[export][bad]") {
  const std::string stage = std::string(PDILC_SOURCE_DIR) + "/plants/paper_stage.toml";
  const std::string dir = test::export_scratch("bad_kind");
  REQUIRE_THROWS_WITH(
      export_tuned_config(stage, options(dir)),
      Contains(
          "paper_stage.toml: not a pdilc tuned config (expected kind = \"pdilc-tuned-config\""));
  const auto r = test::run_cli("export " + q(stage) + " --out " + q(dir + "/out"));
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("pdilc: ") && Contains("paper_stage.toml: not a pdilc tuned config"));
  CHECK(files_in(dir).empty());  // not even the output directory
}

TEST_CASE("export refuses a missing config file", "[export][bad]") {
  const std::string dir = test::export_scratch("bad_missing");
  const auto r = test::run_cli("export " + q(dir + "/nowhere.toml") + " --out " + q(dir + "/out"));
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("nowhere.toml: cannot open file"));
  CHECK(files_in(dir).empty());
}

TEST_CASE("export refuses tampered configs, naming file, line and field", "[export][bad]") {
  const std::string dir = test::export_scratch("bad_tampered");
  const TunedConfig& td = test::learned_config(ControllerKind::tdilc, Architecture::parallel);
  const TunedConfig& pd = test::learned_config(ControllerKind::pdilc, Architecture::parallel);
  struct Case {
    std::string label, text, message;
  };
  const std::string td_text = tuned_config_to_toml(td), pd_text = tuned_config_to_toml(pd);
  const std::vector<Case> cases = {
      {"TDILC table one sample short", tampered(td, "\nx = [", "0.0, ", ""),
       line_of(td_text, "samples = ") +
           " feedforward.samples: samples = 6107 but feedforward.x has 6106 entries"},
      {"PDILC table one node long", tampered(pd, "\ny = [", "[", "[0.5, "),
       "feedforward.nodes: nodes = " + std::to_string(pd.feedforward[1].size()) +
           " but feedforward.y has " + std::to_string(pd.feedforward[1].size() + 1) + " entries"},
      {"NaN in a table", tampered(pd, "\ny = [", "[", "[nan, "),
       line_of(pd_text, "y = [") + " feedforward.y[0]: expected a finite number"},
      {"inf in a gain", tampered(td, "[stage.x.feedback]", "kp = 3.0", "kp = inf"),
       "expected a finite number"},
      {"wrong sample time of a table",
       tampered(td, "[feedforward]", "ts_s = 0.001", "ts_s = 0.002"),
       "feedforward.ts_s: the table's sample time differs from the stage's ts_s"},
      {"unknown version", tampered(td, "version = ", "1", "7"),
       line_of(td_text, "version = ") + " version: expected 1, got 7"},
  };
  for (const Case& c : cases) {
    INFO(c.label);
    const std::string path = dir + "/tampered.toml";
    test::write_text(path, c.text);
    const auto r = test::run_cli("export " + q(path) + " --out " + q(dir + "/out"));
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Contains("pdilc: ") && Contains("tampered.toml"));
    if (!c.message.empty()) CHECK_THAT(r.err, Contains(c.message));
    CHECK(!fs::exists(dir + "/out"));
  }
  // The uniform grid's step in [feedforward] must agree with [learning] dx_um.
  std::string t = tuned_config_to_toml(
      test::learned_config(ControllerKind::pdilc, Architecture::parallel, PdilcIndex::measured));
  const auto p = t.find("dx_um = ", t.find("[feedforward]"));
  REQUIRE(p != std::string::npos);
  t.insert(p + 8, "2");  // 2.x µm instead of the learned grid's 0.03 µm
  test::write_text(dir + "/dx.toml", t);
  REQUIRE_THROWS_WITH(
      load_tuned_config(dir + "/dx.toml"),
      Contains("dx.toml:") &&
          Contains("feedforward.dx_um: the table's grid step differs from learning.dx_um"));
}

TEST_CASE("export refuses an in-memory config with NaN before writing anything", "[export][bad]") {
  const std::string dir = test::export_scratch("bad_nan_memory");
  TunedConfig c = test::learned_config(ControllerKind::tdilc, Architecture::serial);
  c.feedforward[1][17] = std::nan("");
  REQUIRE_THROWS_WITH(render_export(c, "mem.toml", options(dir)),
                      Contains("feedforward.y[17] is not finite"));
  c = test::learned_config(ControllerKind::tdilc, Architecture::serial);
  c.feedforward[0].pop_back();
  REQUIRE_THROWS_WITH(render_export(c, "mem.toml", options(dir)),
                      Contains("feedforward.x has 6106 entries and feedforward.y 6107"));
  CHECK(files_in(dir).empty());
}

TEST_CASE("export refuses bad options, naming the option", "[export][bad]") {
  const std::string dir = test::export_scratch("bad_options");
  const std::string cfg = dir + "/tuned.toml";
  write_tuned_config(cfg, test::learned_config(ControllerKind::tdilc, Architecture::parallel));
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {"--format xml", "--format \"xml\": expected json, linuxcnc, c, csv or all"},
           {"--format json,", "--format \"json,\": expected json, linuxcnc, c, csv or all"},
           {"--machine-units cm", "--machine-units cm: expected mm, um or inch"},
           {"--name 9lives", "--name \"9lives\": expected a C identifier"},
           {"--name my-stage", "--name \"my-stage\": expected a C identifier"},
           {"--name " + std::string(40, 'a'), "characters: expected at most 32"},
       }) {
    INFO(c.args);
    const auto r = test::run_cli("export " + q(cfg) + " --out " + q(dir + "/out") + " " + c.args);
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Contains(c.message));
    CHECK(!fs::exists(dir + "/out"));
  }
  CHECK_THROWS_WITH(parse_export_formats("json,pdf"), Contains("--format \"pdf\""));
  CHECK(parse_export_formats("c,json,c").size() == 2);
  CHECK(parse_export_formats("all").size() == 4);
  // Without --out, CLI11 itself refuses, reported as any bad input.
  const auto r = test::run_cli("export " + q(cfg));
  CHECK(r.status == 1);
  CHECK(r.err == "pdilc: --out is required (see pdilc export --help)\n");
}

TEST_CASE("export to a directory that cannot be written leaves no file behind", "[export][bad]") {
  const std::string dir = test::export_scratch("bad_out");
  const std::string cfg = dir + "/tuned.toml";
  write_tuned_config(cfg, test::learned_config(ControllerKind::pdilc, Architecture::parallel));
  SECTION("the output directory lies under a regular file") {
    // (A permission test would not do: the tests may run as root.)
    test::write_text(dir + "/plain_file", "not a directory\n");
    const auto r = test::run_cli("export " + q(cfg) + " --out " + q(dir + "/plain_file/out"));
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Contains("plain_file/out: cannot create directory"));
    CHECK(files_in(dir) == std::set<std::string>{"tuned.toml", "plain_file"});
  }
  SECTION("a failure after some files were rendered and staged writes none of them") {
    // The C header's target is taken by a directory: the JSON, INI and HAL files are staged
    // before the header fails, and must not appear; an older export's file stays as it was.
    const std::string out = dir + "/out";
    fs::create_directories(out + "/t.h");
    test::write_text(out + "/t.json", "old export\n");
    const auto r = test::run_cli("export " + q(cfg) + " --out " + q(out) + " --name t");
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Contains("t.h: is a directory: expected a file name"));
    CHECK(files_in(out) ==
          std::set<std::string>{"t.h", "t.json"});  // no staging directory, no .tmp
    CHECK(read_file(out + "/t.json") == "old export\n");
  }
}

TEST_CASE("export refuses what LinuxCNC cannot run, in one line each", "[export][bad]") {
  const std::string dir = test::export_scratch("bad_linuxcnc");
  const std::string cfg = dir + "/tuned.toml";
  write_tuned_config(cfg, test::learned_config(ControllerKind::tdilc, Architecture::parallel));
  SECTION("machine units other than mm or inch") {
    const auto r =
        test::run_cli("export " + q(cfg) + " --out " + q(dir + "/out") + " --machine-units um");
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Contains("pdilc: --machine-units um: LinuxCNC works in machine units mm or "
                               "inch ([TRAJ]LINEAR_UNITS), and so do its pid gains and the "
                               "component pdilc_ff.comp"));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(!fs::exists(dir + "/out"));
    // The other formats work in um.
    CHECK(test::run_cli("export " + q(cfg) + " --out " + q(dir + "/um") +
                        " --format json,c,csv --machine-units um")
              .status == 0);
  }
  SECTION("a sample time that is not a whole number of nanoseconds") {
    TunedConfig c = test::learned_config(ControllerKind::tdilc, Architecture::parallel);
    c.stage.ts_s = 0.0010000005;
    const std::string odd = dir + "/odd.toml";
    write_tuned_config(odd, c);
    const auto r = test::run_cli("export " + q(odd) + " --out " + q(dir + "/out"));
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Contains("pdilc: odd.toml: stage.ts_s = 0.0010000005 s is not a whole "
                               "number of nanoseconds: LinuxCNC's servo period "
                               "([EMCMOT]SERVO_PERIOD) is"));
    CHECK(!fs::exists(dir + "/out"));
    // Whole nanoseconds, as 0.001 s is, pass: 0.000125 s (8 kHz) too.
    c.stage.ts_s = 0.000125;
    CHECK_NOTHROW(make_exported_controller(c, MachineUnits::mm, "t.toml"));
    CHECK_FALSE(make_exported_controller(c, MachineUnits::mm, "t.toml").servo_period_rounded);
  }
  SECTION("a table too long for a HAL component") {
    TunedConfig c = test::learned_config(ControllerKind::tdilc, Architecture::parallel);
    for (auto& t : c.feedforward) t.resize(16385, 0.25);
    ExportOptions o = options(dir + "/out");
    o.formats = {ExportFormat::linuxcnc};
    REQUIRE_THROWS_WITH(
        render_export(c, "long.toml", o),
        Contains("long.toml: feedforward: 16385 entries per axis: pdilc_ff.comp holds at most "
                 "16384 (two tables per axis in HAL's shared memory, which LinuxCNC 2.9 sizes at "
                 "1 MiB for the whole machine): use a coarser grid step or a shorter trajectory"));
    // The other formats have no such limit.
    o.formats = {ExportFormat::csv};
    CHECK(render_export(c, "long.toml", o).size() == 2);
  }
}

TEST_CASE("F7: export refuses a config whose loop is unstable, as simulate --config does",
          "[export][bad-input]") {
  const std::string dir = test::export_scratch("bad_unstable");
  std::string t =
      tuned_config_to_toml(test::learned_config(ControllerKind::tdilc, Architecture::parallel));
  // ts_s = 1.0 for 0.001 s, a units mistake: every field is valid, the loop is unstable. It used
  // to be exported with exit status 0.
  std::size_t edits = 0;
  for (auto p = t.find("ts_s = 0.001"); p != std::string::npos; p = t.find("ts_s = 0.001", p))
    t.replace(p, 12, "ts_s = 1.0"), ++edits;
  REQUIRE(edits >= 1);
  const std::string path = dir + "/units.toml";
  test::write_text(path, t);
  const auto r = test::run_cli("export " + q(path) + " --out " + q(dir + "/out"));
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::StartsWith("pdilc: " + path + ": x: feedback PID (kp = ") &&
                        Contains("unstable closed loop") &&
                        Contains(": choose other feedback gains\n"));
  CHECK(r.err.find('\n') == r.err.size() - 1);
  CHECK(!fs::exists(dir + "/out"));
  const auto s = test::run_cli("simulate --config " + q(path) + " --iterations 1");
  CHECK(s.status == 1);
  CHECK_THAT(s.err, Contains(": feedback PID (kp = 3") && Contains("unstable closed loop"));
}

namespace {

// The config's TOML with the value of `key` in [feedforward] set to `value` ("" removes the line).
std::string with_feedforward_value(const std::string& text, const std::string& key,
                                   const std::string& value) {
  std::string t = text;
  const auto p = t.find("\n" + key + " = ", t.find("[feedforward]"));
  REQUIRE(p != std::string::npos);
  const auto eol = t.find('\n', p + 1);
  t.replace(p + 1, eol - p - 1, value.empty() ? std::string() : key + " = " + value);
  if (value.empty()) t.erase(p + 1, 1);
  return t;
}

long feedforward_integer(const std::string& text, const std::string& key) {
  const auto p = text.find("\n" + key + " = ", text.find("[feedforward]"));
  REQUIRE(p != std::string::npos);
  return std::stol(text.substr(p + key.size() + 4));
}

}  // namespace

TEST_CASE("export refuses a bad hybrid PDILC table in one line naming the field", "[export][bad]") {
  const std::string dir = test::export_scratch("bad_hybrid");
  // The uniform grid (index measured) and the sample grid (index commanded), rests in time.
  const TunedConfig& uni =
      test::learned_config(ControllerKind::pdilc, Architecture::parallel, PdilcIndex::measured);
  const TunedConfig& smp = test::learned_config(ControllerKind::pdilc, Architecture::parallel);
  const std::string u = tuned_config_to_toml(uni), s = tuned_config_to_toml(smp);
  const long rb = feedforward_integer(u, "rest_before"), ra = feedforward_integer(u, "rest_after");
  const long nodes = feedforward_integer(u, "nodes");
  REQUIRE(rb == static_cast<long>(uni.rest_before));
  REQUIRE(rb > 0);
  REQUIRE(ra > 0);
  // Rest counts that add up to the tables' length but not to the trajectory's rests: one more
  // time-indexed entry and one node less.
  const auto shifted = [&](const std::string& key, long value) {
    return with_feedforward_value(with_feedforward_value(u, key, std::to_string(value)), "nodes",
                                  std::to_string(nodes - 1));
  };
  // The sample grid's nodes, the second one moved below the first.
  std::string unsorted = s;
  {
    const auto p = unsorted.find("\nnodes_um = [");
    REQUIRE(p != std::string::npos);
    const auto c1 = unsorted.find(',', p), c2 = unsorted.find(',', c1 + 1);
    unsorted.replace(c1 + 1, c2 - c1 - 1, " -5.0");
  }
  struct Case {
    std::string label, text, message;
  };
  const std::vector<Case> cases = {
      {"one more entry in the rest before", shifted("rest_before", rb + 1),
       "tuned.toml: tuned config: feedforward.rest_before = " + std::to_string(rb + 1) +
           " but the master x of the trajectory triangle (6107 samples) leaves its start at "
           "sample " +
           std::to_string(rb) + ": expected rest_before = " + std::to_string(rb)},
      {"one more entry in the rest after", shifted("rest_after", ra + 1),
       "tuned.toml: tuned config: feedforward.rest_after = " + std::to_string(ra + 1) +
           " but the master x of the trajectory triangle (6107 samples) rests at its end for the "
           "last " +
           std::to_string(ra) + " samples: expected rest_after = " + std::to_string(ra)},
      {"nodes not increasing", unsorted,
       "feedforward.nodes_um: sample grid: node 1 = -5 µm is not beyond node 0"},
      {"no end position", with_feedforward_value(u, "master_end_um", ""),
       "feedforward.master_end_um: expected the master's end position [µm] with learning.ends = "
       "\"time\": the rests act by it"},
      {"an end position the trajectory does not have",
       with_feedforward_value(u, "master_end_um", "12345.5"),
       "tuned.toml: tuned config: feedforward.master_end_um = 12345.5 but the master x of the "
       "trajectory triangle ends at"},
  };
  for (const Case& c : cases) {
    INFO(c.label);
    const std::string path = dir + "/tuned.toml";
    test::write_text(path, c.text);
    const auto r = test::run_cli("export " + q(path) + " --out " + q(dir + "/out"));
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Contains("pdilc: ") && Contains(c.message));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(!fs::exists(dir + "/out"));
  }
  // The hybrid tables themselves export (the refusal of tables with rests is gone).
  for (const std::string& text : {u, s}) {
    test::write_text(dir + "/good.toml", text);
    const auto r = test::run_cli("export " + q(dir + "/good.toml") + " --out " + q(dir + "/ok"));
    INFO(r.err);
    CHECK(r.status == 0);
  }
}
