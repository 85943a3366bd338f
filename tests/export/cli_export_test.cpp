// `pdilc export` end to end: the built binary on real config files; exit status, stdout, stderr,
// and the files it leaves (or does not leave) behind.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "pdilc/base/atomic_file.hpp"
#include "tests/cli_runner.hpp"
#include "tests/export/export_test_support.hpp"

using namespace pdilc;
using Catch::Contains;
using pdilc::test::files_in;
using pdilc::test::q;
namespace fs = std::filesystem;

TEST_CASE("pdilc export writes every format with units and sample time in each file",
          "[export][cli]") {
  const auto kind = GENERATE(ControllerKind::tdilc, ControllerKind::pdilc);
  const std::string dir = test::export_scratch(std::string("cli_") + to_string(kind));
  const std::string cfg = dir + "/tuned_" + to_string(kind) + ".toml";
  write_tuned_config(cfg, test::learned_config(kind, Architecture::parallel));
  const std::string out = dir + "/out";
  const auto r = test::run_cli("export " + q(cfg) + " --format all --out " + q(out));
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::string n = std::string("tuned_") + to_string(kind);
  std::set<std::string> expected = {n + ".json",
                                    n + ".ini",
                                    n + ".hal",
                                    "pdilc_ff.comp",
                                    n + ".table",
                                    "pdilc_ff_load.c",
                                    "sim/pdilc_plant.comp",
                                    "sim/reference.stream",
                                    "sim/session.hal",
                                    "sim/trial.hal",
                                    "sim/learn.hal",
                                    "sim/trial.sh",
                                    "sim/learn_trials.sh",
                                    "sim/run.sh",
                                    "sim/learn.sh",
                                    n + ".h",
                                    n + "_ff.csv",
                                    n + "_gains.csv"};
  std::set<std::string> found = files_in(out);
  CHECK(found.erase("sim") == 1);  // the folder itself
  CHECK(found == expected);
  CHECK((fs::status(out + "/sim/run.sh").permissions() & fs::perms::owner_exec) != fs::perms::none);
  for (const auto& f : expected) {
    INFO(f);
    CHECK_THAT(r.out, Contains(f));
    const std::string text = read_file(out + "/" + f);
    if (f.size() > 5 && f.substr(f.size() - 5) == ".json") {
      const auto j = nlohmann::json::parse(text);
      CHECK(j["units"]["position"] == "mm");
      CHECK(j["sample_time_s"].get<double>() == 0.001);
      continue;
    }
    // Every other file says its units, the conversion and its sample time in its comments.
    CHECK_THAT(text, Contains("Units: position [mm] (pdilc works in um: 1 mm = 1000 um"));
    CHECK_THAT(text, Contains("Sample time: Ts = 0.001 s"));
    CHECK_THAT(text, Contains("parallel: the learned feedforward is added to the PID output"));
    // ASCII only: LinuxCNC's parsers, C compilers and spreadsheets all read it.
    const auto non_ascii = std::count_if(text.begin(), text.end(), [](char ch) {
      const auto b = static_cast<unsigned char>(ch);
      return b != '\n' && (b < 0x20 || b >= 0x7f);
    });
    CHECK(non_ascii == 0);
  }
}

TEST_CASE("pdilc export is deterministic: the same config gives the same bytes", "[export][cli]") {
  const std::string dir = test::export_scratch("cli_determinism");
  const std::string cfg = dir + "/tuned.toml";
  write_tuned_config(cfg, test::learned_config(ControllerKind::tdilc, Architecture::serial));
  REQUIRE(test::run_cli("export " + q(cfg) + " --out " + q(dir + "/a") + " --machine-units inch")
              .status == 0);
  REQUIRE(test::run_cli("export " + q(cfg) + " --out " + q(dir + "/b") + " --machine-units inch")
              .status == 0);
  const auto fa = files_in(dir + "/a");
  REQUIRE(fa == files_in(dir + "/b"));
  REQUIRE(fa.size() == 19);  // 18 files and the folder sim/

  for (const auto& f : fa) {
    INFO(f);
    if (fs::is_directory(dir + "/a/" + f)) continue;
    CHECK(read_file(dir + "/a/" + f) == read_file(dir + "/b/" + f));
  }
  // The config's own time stamp is the only one.
  CHECK_THAT(read_file(dir + "/a/tuned.hal"), Contains("created 2024-01-02T03:04:05Z"));
}
