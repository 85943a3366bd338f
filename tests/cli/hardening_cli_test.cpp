// The pdilc executable as a careful user and an attacker use it: write errors on stdout,
// runaway iteration counts, progress on a terminal, messages of one line whatever the input
// holds, overflowing gains, the small numbers of the reports.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "../cli_runner.hpp"

using namespace pdilc;
using Catch::Contains;

namespace {

void bad(const std::string& args, const std::string& text) {
  const auto r = test::run_cli(args);
  INFO(args << " -> " << r.err);
  REQUIRE(r.status == 1);
  REQUIRE_THAT(r.err, Catch::StartsWith("pdilc: ") && Contains(text));
  REQUIRE(r.err.find('\n') == r.err.size() - 1);  // one line
}

// Exit status and stderr of a shell command line around the pdilc binary (`PDILC` in `line`).
test::CliResult shell(std::string line) {
  const std::string bin = PDILC_CLI_PATH;
  for (auto p = line.find("PDILC"); p != std::string::npos; p = line.find("PDILC", p + 1))
    line.replace(p, 5, bin);
  const std::string err =
      std::string(PDILC_BINARY_DIR) + "/shell_test_" + std::to_string(::getpid()) + ".err";
  const int raw = std::system(("(" + line + ") 2>" + err).c_str());
  test::CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.err = test::slurp(err);
  std::remove(err.c_str());
  return r;
}

}  // namespace

TEST_CASE("a write error on stdout is an error", "[cli][bad-input]") {
  // Used to exit 0.
  const auto full = shell("PDILC simulate --json > /dev/full");
  CHECK(full.status == 1);
  CHECK(full.err == "pdilc: cannot write to standard output: No space left on device\n");
  const auto table = shell("PDILC simulate --controller tdilc --iterations 2 > /dev/full");
  CHECK(table.status == 1);
  CHECK_THAT(table.err, Contains("cannot write to standard output"));
  // A pipe closed early (SIGPIPE would end the process without a word): 3000 iterations of
  // JSON do not fit in the pipe's buffer, so the write fails once `head` has gone.
  const auto pipe = shell(
      "bash -c 'PDILC simulate --controller tdilc --q forget:0.99 --iterations 3000 --json | "
      "head -c 1 >/dev/null; exit ${PIPESTATUS[0]}'");
  CHECK(pipe.status == 1);
  CHECK(pipe.err == "pdilc: cannot write to standard output: Broken pipe\n");
}

TEST_CASE("the number of learning iterations has an upper bound", "[cli][bad-input]") {
  // Used to run until killed, printing nothing.
  bad("simulate --controller pdilc --q forget:0.99 --iterations 1000000000",
      "--iterations 1000000000: expected at most 100000 learning iterations");
  bad("reproduce --iterations 1000000 --no-figures",
      "--iterations 1000000: expected at most 100000 learning iterations");
  bad("tune --iterations 200000 --no-report", "--iterations 200000: expected 1..100000");
  bad("tune --long-run 200000 --no-report", "--long-run 200000: expected -1");
  bad("tune --local bfgs --no-report", "--local bfgs: expected mma, slsqp or cobyla");
}

TEST_CASE("long runs show their progress on a terminal, and only there", "[cli]") {
  // `script` gives the command a terminal (util-linux, part of every Debian).
  const std::string args = " simulate --controller tdilc --q forget:0.99 --iterations 12000";
  const std::string log =
      std::string(PDILC_BINARY_DIR) + "/progress_" + std::to_string(::getpid()) + ".log";
  const int raw = std::system(
      ("script -qec '" + std::string(PDILC_CLI_PATH) + args + "' " + log + " >/dev/null 2>&1")
          .c_str());
  REQUIRE(WIFEXITED(raw));
  CHECK(WEXITSTATUS(raw) == 0);
  const std::string shown = test::slurp(log);
  std::remove(log.c_str());
  CHECK_THAT(shown, Contains("\rsimulate: iteration ") && Contains(" of 12000, RMS contour "));
  // Without a terminal (a pipe, a file): nothing on stderr.
  const auto r = test::run_cli(args);
  CHECK(r.status == 0);
  CHECK(r.err.empty());
}

TEST_CASE("messages stay on one line whatever the input holds", "[cli][bad-input]") {
  // A newline and an escape sequence inside an option value, quoted back by the message.
  bad("simulate --controller tdilc --q \"$(printf 'forget:\\n\\033[2J')\"",
      "--q forget:\\n\\x1B[2J: ");
  // A NUL byte and invalid UTF-8 in a stage file.
  const std::string dir = test::scratch_dir("one_line");
  test::write_text(dir + "/nul.toml", std::string("ts_s = 0.001\n# a\0b\n", 19));
  bad("simulate --stage " + dir + "/nul.toml",
      "nul.toml:2: byte 4 of the line (offset 16): not "
      "UTF-8: NUL byte (0x00)");
  test::write_text(dir + "/r.toml", "'\xE5'");
  bad("simulate --stage " + dir + "/r.toml",
      "r.toml:1: byte 2 of the line (offset 1): not UTF-8: byte 0xE5 starts a 3-byte sequence "
      "but 0x27 follows");
  bad("simulate --trajectory " + dir + "/", dir + "/: is a directory: expected a file");
  bad("tune --scenario " + dir + " --no-report", dir + ": is a directory: expected a file");
}

TEST_CASE("sizes that would exhaust memory are refused, naming the value", "[cli][bad-input]") {
  const std::string dir = test::scratch_dir("sizes");
  std::string stage = test::slurp(std::string(PDILC_SOURCE_DIR) + "/plants/paper_stage.toml");
  stage.replace(stage.find("ts_s = 0.001"), 12, "ts_s = 1e-9");
  test::write_text(dir + "/ts.toml", stage);
  // These used to end in "internal error: std::bad_alloc", exit 3.
  bad("simulate --stage " + dir + "/ts.toml",
      "triangle at ts_s = 1e-09 s (6.10623 s long): 6106233422 samples would need 3.36 TB of "
      "memory; the limit is 2000000 samples (1.1 GB)");
  bad("simulate --controller pdilc --dx 1e-9",
      "position grid of dx = 1e-09 µm over the master's travel of 172.1 µm: 172100000000 nodes "
      "would need 13.8 TB of memory; the limit is 2000000 nodes (160 MB)");
  bad("analyze --samples 100000000",
      "--samples: 100000000 samples would need 19 GB of memory; the limit is 2000000 samples");
  bad("tune --global-points 100000000 --no-report",
      "--global-points 100000000: expected 1..1000000");
}

TEST_CASE("overflowing gains are refused, naming the input", "[cli][bad-input]") {
  const std::string dir = test::scratch_dir("gains");
  std::string stage = test::slurp(std::string(PDILC_SOURCE_DIR) + "/plants/paper_stage.toml");
  const auto y = stage.find("[y.learning]");
  stage.replace(stage.find("kd = 0.0", y), 8, "kd = 1e308");
  test::write_text(dir + "/kd.toml", stage);
  // Used to exit 0 with a = inf, b = -inf in the JSON; then refused without the file's line.
  bad("simulate --stage " + dir + "/kd.toml --controller pdilc --iterations 2 --json",
      "kd.toml:52: y.learning.kd: 1e+308: expected a gain within +-1e+12");
  // Gains within the file's limit can still overflow eq. (20)'s coefficients at a small step.
  bad("simulate --controller tdilc --learn-x 0,0,1e306 --iterations 2",
      "--learn-x kp = 0, ki = 0, kd = 1e+306 with the learning step h = 0.001 s (Ts) gives a = "
      "inf");
  std::string fb = test::slurp(std::string(PDILC_SOURCE_DIR) + "/plants/paper_stage.toml");
  fb.replace(fb.find("kd = 1.0"), 8, "kd = 1e308");
  test::write_text(dir + "/fb.toml", fb);
  bad("simulate --stage " + dir + "/fb.toml",
      "fb.toml:22: x.feedback.kd: 1e+308: expected a gain within +-1e+12");
}

TEST_CASE("the small numbers: evaluations, divergence digits, a diverged run's convergence",
          "[cli]") {
  // --max-evals 3 used to report 4 evaluations (two threads passed the budget check at once).
  for (const char* threads : {"1", "2"}) {
    const auto r = test::run_cli(std::string("tune --max-evals 3 --long-run 0 --no-report --json "
                                             "--threads ") +
                                 threads);
    REQUIRE(r.status == 0);
    CHECK(nlohmann::json::parse(r.out)["evaluations"] == 3);
  }
  // PDILC with the paper's gains diverges (h(1) < 0): the excess over 1 is printed, not
  // "= 1 > 1", and a diverged run has no iterations to converge.
  const auto d = test::run_cli(
      "simulate --controller pdilc --ends pinned --index measured --iterations 3000 --json");
  REQUIRE(d.status == 4);
  const auto j = nlohmann::json::parse(d.out);
  CHECK(j["status"] == "diverged");
  CHECK(j["iterations_to_converge"].is_null());
  const std::string m = j["message"];
  CHECK_THAT(m, Contains("axis x: h(1) = -6.877e-05 gives |q(1 - a h(m) - b h(m-1))| = 1.0000207"));
  // The reason on stderr too, one line (it used to be only inside the JSON).
  CHECK(d.err == "pdilc: simulate: " + m + "\n");
  CHECK_FALSE(m.find("= 1 > 1") != std::string::npos);
  // A completed run reports its number.
  const auto c = test::run_cli("simulate --controller tdilc --iterations 5 --q forget:0.9 --json");
  REQUIRE(c.status == 0);
  CHECK(nlohmann::json::parse(c.out)["iterations_to_converge"].is_number_integer());
}
