// `pdilc learn` end to end: a trial in, the next config and the learning log out; a refused
// update exits with its own status and writes no config; bad input is one line and no file.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/export/learning_log.hpp"
#include "pdilc/export/linuxcnc_table.hpp"
#include "pdilc/export/tuned_trial.hpp"
#include "tests/cli_runner.hpp"
#include "tests/export/export_test_support.hpp"

using namespace pdilc;
namespace fs = std::filesystem;

namespace {

std::string record_csv(const TrialTrace& t, double ts) {
  std::string s = "t,x,y\n";
  char buf[160];
  for (std::size_t k = 0; k < t.x.y.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g\n", static_cast<double>(k) * ts, t.x.y[k],
                  t.y.y[k]);
    s += buf;
  }
  return s;
}

std::size_t lines_of(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// The short TDILC config as DIR/tuned.toml and the model's trial of it as DIR/TRIAL.
TunedConfig write_config_and_trial(const std::string& dir, const std::string& trial) {
  const TunedConfig c = test::make_short_tdilc_config(dir + "/tri.csv");
  write_tuned_config(dir + "/tuned.toml", c);
  const Trajectory tr = tuned_config_trajectory(c);
  write_file_atomic(dir + "/" + trial, record_csv(run_tuned_trial(c, tr), tr.ts_s));
  return c;
}

}  // namespace

TEST_CASE("pdilc learn: a trial gives the next config and a log row, --log prints the curve",
          "[learn][cli]") {
  const std::string dir = test::export_scratch("learn_cli");
  const TunedConfig c = write_config_and_trial(dir, "trial1.csv");
  const Trajectory tr = tuned_config_trajectory(c);
  fs::create_directories(dir + "/learn");
  const auto r =
      test::run_cli("learn " + test::q(dir + "/tuned.toml") + " --trial " +
                    test::q(dir + "/trial1.csv") + " --out " + test::q(dir + "/learn/next.toml"));
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(lines_of(r.out) == 1);
  CHECK(r.out.find("trial 1: RMS x ") == 0);
  CHECK(r.out.find("wrote " + dir + "/learn/next.toml") != std::string::npos);
  const TunedConfig next = load_tuned_config(dir + "/learn/next.toml");
  CHECK(next.feedforward_source == "trials");
  CHECK(next.feedforward[0] != c.feedforward[0]);
  const auto log = read_learning_log(dir + "/learn/learning_log.csv");
  REQUIRE(log.size() == 1);
  CHECK(log[0].accepted);
  CHECK(log[0].rms_contour == Approx(c.rms_contour).epsilon(1e-9));

  // The next trial with --json; then the log holds two rows and --log prints both.
  write_file_atomic(dir + "/trial2.csv", record_csv(run_tuned_trial(next, tr), tr.ts_s));
  const auto j = test::run_cli("learn " + test::q(dir + "/learn/next.toml") + " --trial " +
                               test::q(dir + "/trial2.csv") + " --out " +
                               test::q(dir + "/learn/next2.toml") + " --json");
  REQUIRE(j.status == 0);
  CHECK(j.out.find("\"trial\": 2") != std::string::npos);
  CHECK(j.out.find("\"accepted\": true") != std::string::npos);
  const auto l = test::run_cli("learn --log " + test::q(dir + "/learn/learning_log.csv") +
                               " --plot " + test::q(dir + "/curve.svg"));
  INFO(l.err);
  REQUIRE(l.status == 0);
  CHECK(l.out.find("trial  status") == 0);
  CHECK(l.out.find("    1  accepted") != std::string::npos);
  CHECK(l.out.find("    2  accepted") != std::string::npos);
  CHECK(fs::exists(dir + "/curve.svg"));
}

TEST_CASE("pdilc learn: a refused update exits 5, writes no config, and logs the trial",
          "[learn][cli]") {
  const std::string dir = test::export_scratch("learn_cli_refused");
  write_config_and_trial(dir, "trial.csv");
  const auto r = test::run_cli("learn " + test::q(dir + "/tuned.toml") + " --trial " +
                               test::q(dir + "/trial.csv") + " --out " +
                               test::q(dir + "/next.toml") + " --max-effort 0.001");
  CHECK(r.status == 5);
  CHECK(r.out.empty());
  CHECK(lines_of(r.err) == 1);
  CHECK(r.err.find("pdilc: learn: refused: trial 1 (") == 0);
  CHECK(r.err.find(dir + "/next.toml not written, keep the table applied") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/next.toml"));
  const auto log = read_learning_log(dir + "/learning_log.csv");
  REQUIRE(log.size() == 1);
  CHECK_FALSE(log[0].accepted);
  const auto h = test::run_cli("learn --help");
  CHECK(h.out.find("5 the update was refused") != std::string::npos);
}

TEST_CASE("pdilc learn: bad input is one line, exit 1, and nothing written", "[learn][cli]") {
  const std::string dir = test::export_scratch("learn_cli_bad");
  const TunedConfig c = test::make_short_tdilc_config(dir + "/tri.csv");
  write_tuned_config(dir + "/tuned.toml", c);
  write_file_atomic(dir + "/trial.csv", "t,x,y\n0,0,0\n0.001,0,0\n");
  const auto r =
      test::run_cli("learn " + test::q(dir + "/tuned.toml") + " --trial " +
                    test::q(dir + "/trial.csv") + " --out " + test::q(dir + "/next.toml"));
  CHECK(r.status == 1);
  CHECK(lines_of(r.err) == 1);
  CHECK(r.err.find("pdilc: " + dir + "/trial.csv: 2 samples: expected ") == 0);
  CHECK_FALSE(fs::exists(dir + "/next.toml"));
  CHECK_FALSE(fs::exists(dir + "/learning_log.csv"));
  const auto n = test::run_cli("learn " + test::q(dir + "/tuned.toml") + " --out " +
                               test::q(dir + "/next.toml"));
  CHECK(n.status == 1);
  CHECK(n.err == "pdilc: learn: expected --trial RECORD (or --reset)\n");
  // A config whose tables do not fit its trajectory: the config's file is named.
  TunedConfig shorter = c;
  shorter.feedforward[0].pop_back();
  shorter.feedforward[1].pop_back();
  write_tuned_config(dir + "/shorter.toml", shorter);
  const auto s =
      test::run_cli("learn " + test::q(dir + "/shorter.toml") + " --trial " +
                    test::q(dir + "/trial.csv") + " --out " + test::q(dir + "/next.toml"));
  CHECK(s.status == 1);
  CHECK(s.err.find("pdilc: " + dir + "/shorter.toml: tuned config: feedforward.samples = ") == 0);
  CHECK(lines_of(s.err) == 1);
  CHECK_FALSE(fs::exists(dir + "/next.toml"));
  const auto reset = test::run_cli("learn " + test::q(dir + "/tuned.toml") + " --reset --out " +
                                   test::q(dir + "/zero.toml"));
  REQUIRE(reset.status == 0);
  CHECK(load_tuned_config(dir + "/zero.toml").feedforward[0] ==
        std::vector<double>(c.feedforward[0].size(), 0.0));
}

TEST_CASE("pdilc learn --table writes NEXT's tables as pdilc_ff's table file only with NEXT",
          "[learn][cli]") {
  const std::string dir = test::export_scratch("learn_cli_table");
  write_config_and_trial(dir, "trial1.csv");
  const auto r =
      test::run_cli("learn " + test::q(dir + "/tuned.toml") + " --trial " +
                    test::q(dir + "/trial1.csv") + " --out " + test::q(dir + "/next.toml") +
                    " --table " + test::q(dir + "/next.table") + " --machine-units inch");
  INFO(r.err);
  REQUIRE(r.status == 0);
  // The very file the export of NEXT writes (the same renderer, the same units), so that the
  // component exported from CONFIG takes it: NEXT's layout is CONFIG's.
  const TunedConfig next = load_tuned_config(dir + "/next.toml");
  const ExportedController x =
      make_exported_controller(next, MachineUnits::inch, dir + "/next.toml");
  CHECK(read_file(dir + "/next.table") == linuxcnc_table_file(x));
  CHECK(linuxcnc_table_layout(x) ==
        linuxcnc_table_layout(make_exported_controller(load_tuned_config(dir + "/tuned.toml"),
                                                       MachineUnits::inch, "tuned.toml")));
  // --reset writes zero tables.
  REQUIRE(test::run_cli("learn " + test::q(dir + "/tuned.toml") + " --reset --out " +
                        test::q(dir + "/zero.toml") + " --table " + test::q(dir + "/zero.table"))
              .status == 0);
  CHECK(read_file(dir + "/zero.table").find("\n0 0\n") != std::string::npos);
  // LinuxCNC takes no um: neither file is written, one line says why.
  const auto um =
      test::run_cli("learn " + test::q(dir + "/tuned.toml") + " --trial " +
                    test::q(dir + "/trial1.csv") + " --out " + test::q(dir + "/um.toml") +
                    " --table " + test::q(dir + "/um.table") + " --machine-units um");
  CHECK(um.status == 1);
  CHECK(lines_of(um.err) == 1);
  CHECK_THAT(um.err, Catch::Matchers::Contains(
                         "pdilc: --machine-units um: LinuxCNC works in machine units mm or inch"));
  CHECK_FALSE(fs::exists(dir + "/um.toml"));
  CHECK_FALSE(fs::exists(dir + "/um.table"));
  // --table belongs to an update, not to --log.
  const auto log = test::run_cli("learn --log " + test::q(dir + "/learning_log.csv") + " --table " +
                                 test::q(dir + "/log.table"));
  CHECK(log.status == 1);
  CHECK(log.err ==
        "pdilc: --log: expected alone (with --plot), not with a config, --trial, --out, --table "
        "or --reset\n");
  CHECK_FALSE(fs::exists(dir + "/log.table"));
}
