// Hostile input to the pdilc executable, each case named by its finding: what used to crash,
// hang, print several lines or blame the wrong thing now ends with exit status 1 and one line
// "pdilc: ..." naming the file, line, column or option and what was expected.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <string>

#include "../cli_runner.hpp"

using namespace pdilc;
using Catch::Contains;
using Catch::StartsWith;

namespace {

test::CliResult bad(const std::string& args, const std::string& text) {
  const auto r = test::run_cli(args);
  INFO(args.substr(0, 200) << " -> " << r.err.substr(0, 400));
  CHECK(r.status == 1);
  CHECK_THAT(r.err, StartsWith("pdilc: ") && Contains(text));
  CHECK(r.err.find('\n') == r.err.size() - 1);  // one line
  return r;
}

std::string paper_stage() {
  return test::slurp(std::string(PDILC_SOURCE_DIR) + "/plants/paper_stage.toml");
}

std::string deep(int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += "[\n";
  for (int i = 0; i < n; ++i) s += "]\n";
  return s;
}

// A trajectory CSV of 20 samples at 1 ms, `cell` in column x of line 5.
std::string trajectory_with(const std::string& cell) {
  std::string s = "t,x,y\n";
  for (int k = 0; k < 20; ++k)
    s += std::to_string(k * 1e-3) + "," + (k == 3 ? cell : std::to_string(k * 0.5)) + "," +
         std::to_string(k * 0.25) + "\n";
  return s;
}

}  // namespace

TEST_CASE("F1: TOML nested 10 000 to 200 000 deep is refused, not a stack overflow",
          "[cli][bad-input]") {
  // Used to end in SIGSEGV (exit 139).
  const std::string dir = test::scratch_dir("f1_deep");
  const std::string stage = paper_stage() + "\nextra = ";
  for (int n : {10000, 200000}) {
    test::write_text(dir + "/d.toml", stage + deep(n));
    bad("simulate --stage " + dir + "/d.toml",
        "d.toml:" + std::to_string(std::count(stage.begin(), stage.end(), '\n') + 33) +
            ": column 1: arrays and inline tables nested 33 deep: deeper than the 32 levels a "
            "TOML document may have");
  }
  test::write_text(dir + "/s.toml", "[tune]\nleads = " + deep(10000));
  bad("tune --scenario " + dir + "/s.toml --no-report",
      "s.toml:34: column 1: arrays and inline tables nested 33 deep");
}

TEST_CASE("F2: a log beyond the sample limit is refused while it is read", "[cli][bad-input]") {
  // 3 M rows used to be read whole and fitted, printing nothing for minutes.
  const std::string dir = test::scratch_dir("f2_log");
  std::string log = "t,u,y\n";
  log.reserve(6 + 6 * 3'000'000);
  for (int k = 0; k < 3'000'000; ++k) log += "0,0,0\n";
  test::write_text(dir + "/big.csv", log);
  bad("identify " + dir + "/big.csv --num-order 0 --den-order 1",
      "big.csv:2000002: sample 2000001: more than the 2000000 samples a log may have");
}

TEST_CASE("F3: command-line parse errors are one line, exit status 1, naming the option",
          "[cli][bad-input]") {
  // Used to be two lines without "pdilc: ", exit 104, 106 or 109.
  bad("simulate --iterations abc",
      "--iterations \"abc\": expected an integer (INT) (see pdilc simulate --help)");
  bad("simulate --iterations 99999999999999999999",
      "--iterations \"99999999999999999999\": expected an integer");
  bad("tune --seed -1", "--seed \"-1\": expected a non-negative integer");
  bad("simulate --dx 1.5.5", "--dx \"1.5.5\": expected a number");
  bad("frobnicate", "\"frobnicate\": unknown subcommand (expected one of: simulate, demo, ");
  bad("", "expected a subcommand (one of: simulate, demo, ");
  bad("simulate --frobnicate", "--frobnicate (see pdilc simulate --help)");
  bad("export", "config is required (see pdilc export --help)");
  bad("simulate --stage", "--stage");
  // A long or hostile argument stays short and on one line.
  const auto r = bad("simulate --iterations " + std::string(5000, '7'), "--iterations \"777");
  CHECK(r.err.size() < 200);
  bad("tune --q-order \"$(printf 'x\\033[2J')\" --no-report",
      "--q-order \"x\\x1B[2J\": expected an integer (INT)");
  // --help and --version still print and succeed.
  for (const char* ok : {"--help", "simulate --help", "--version"}) {
    const auto h = test::run_cli(ok);
    INFO(ok);
    CHECK(h.status == 0);
    CHECK_FALSE(h.out.empty());
    CHECK(h.err.empty());
  }
}

TEST_CASE("F4, F6: a NUL byte and a 100 000-digit cell in a trajectory, quoted on one line",
          "[cli][bad-input]") {
  const std::string dir = test::scratch_dir("f4_cells");
  test::write_text(dir + "/nul.csv", trajectory_with(std::string("0.0\0"
                                                                 "03",
                                                                 6)));
  bad("simulate --trajectory " + dir + "/nul.csv",
      "nul.csv:5: column x: \"0.0\\x0003\" is not a number");
  test::write_text(dir + "/long.csv", trajectory_with(std::string(100000, '9')));
  const auto r = bad("simulate --trajectory " + dir + "/long.csv",
                     "long.csv:5: column x: \"9999999999999999999999999999999999999999...\" "
                     "(100000 bytes): expected a finite number");
  CHECK(r.err.size() < 200 + dir.size());
}

TEST_CASE("F8: hexadecimal positions are refused", "[cli][bad-input]") {
  const std::string dir = test::scratch_dir("f8_hex");
  test::write_text(dir + "/hex.csv", trajectory_with("0x1f"));
  bad("simulate --trajectory " + dir + "/hex.csv",
      "hex.csv:5: column x: \"0x1f\" is not a decimal number");
}

TEST_CASE("F9: a FIFO without a writer is refused at once, standard input is read",
          "[cli][bad-input]") {
  const std::string dir = test::scratch_dir("f9_fifo");
  const std::string fifo = dir + "/p.csv";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // Used to block forever: `timeout` ends a hang with status 124, which fails the check.
  for (const std::string& args :
       {"simulate --trajectory " + fifo, "simulate --stage " + fifo, "identify " + fifo}) {
    const std::string err = dir + "/err.txt";
    const int raw = std::system(
        ("timeout 20 " + std::string(PDILC_CLI_PATH) + " " + args + " 2>" + err).c_str());
    INFO(args);
    CHECK(WIFEXITED(raw));
    CHECK(WEXITSTATUS(raw) == 1);
    CHECK(test::slurp(err) == "pdilc: " + fifo +
                                  ": is a FIFO (named pipe): expected a regular file (or - for "
                                  "standard input)\n");
  }
  test::write_text(dir + "/t.csv", trajectory_with("1.5"));
  const auto r = test::run_cli("simulate --trajectory - --iterations 1 < " + dir + "/t.csv");
  INFO(r.err);
  CHECK(r.status == 0);
}

TEST_CASE("F10: demo checks its options before any work, by its own names", "[cli][bad-input]") {
  const std::string dir = test::scratch_dir("f10_demo");
  const auto start = std::chrono::steady_clock::now();
  // Used to print 704 bytes of report, then fail.
  auto r = bad("demo --iterations -1 --out " + dir + "/r",
               "--iterations -1: expected 1..100000 learning iterations");
  CHECK(r.out.empty());
  // Used to fail after 4 s naming --max-time, an option demo does not have.
  r = bad("demo --tune-max-time nan --out " + dir + "/r",
          "--tune-max-time nan: expected a time budget > 0 [s]");
  CHECK(r.out.empty());
  bad("demo --compare-max-time 0 --out " + dir + "/r", "--compare-max-time 0: expected");
  bad("demo --tune-max-evals 0 --out " + dir + "/r", "--tune-max-evals 0: expected >= 1");
  bad("demo --compare-max-evals -5 --out " + dir + "/r", "--compare-max-evals -5: expected >= 1");
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(20));
  CHECK_FALSE(std::filesystem::exists(dir + "/r"));
}

TEST_CASE("F11: overflowing positions in a trajectory are refused at their line",
          "[cli][bad-input]") {
  const std::string dir = test::scratch_dir("f11_big");
  std::string big = "t,x,y\n";
  for (int k = 0; k < 20; ++k)
    big += std::to_string(k * 1e-3) + "," + (k % 2 ? "1e308" : "-1e308") + ",1e308\n";
  test::write_text(dir + "/big.csv", big);
  // Used to be reported as a Q filter nobody asked for, or a divergence.
  bad("simulate --trajectory " + dir + "/big.csv --controller pdilc",
      "big.csv:2: column x: -1e+308 µm: expected a position within +-1000000000 µm");
}

TEST_CASE("reproduce --threads: refused outside 1..64, as every subcommand does",
          "[cli][bad-input]") {
  bad("reproduce --threads 0 --no-figures", "--threads 0: expected 1..64");
  bad("reproduce --threads 1000000 --no-figures", "--threads 1000000: expected 1..64");
  bad("tune --threads 1000000 --no-report", "--threads 1000000: expected 1..64");
}
