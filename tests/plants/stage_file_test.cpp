// Stage files: the built-in paper stage, round trips, and every bad-input case with its message.
#include "pdilc/plants/stage_file.hpp"

#include <catch2/catch.hpp>

using namespace pdilc;

namespace {
const std::string kGood = R"(ts_s = 0.001
[x]
num = [5.291]
den = [1.0, 5.795, 5.564]
[x.feedback]
kp = 3.0
[y]
num = [-0.0631, 2.132]
den = [1.0, 2.76, 2.127]
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  REQUIRE(pos != std::string::npos);
  text.replace(pos, from.size(), to);
  return text;
}
}  // namespace

TEST_CASE("the built-in stage is the paper's eq. (25) and Table 1", "[stage]") {
  const Stage& s = builtin_paper_stage();
  CHECK(s.ts_s == 0.001);
  CHECK(s.x.plant.num == std::vector<double>{6.878e-5, -0.1402, 5.291});
  CHECK(s.x.plant.den == std::vector<double>{1.0, 5.795, 5.564});
  CHECK(s.y.plant.num == std::vector<double>{-0.0631, 2.132});
  CHECK(s.y.plant.den == std::vector<double>{1.0, 2.76, 2.127});
  CHECK(s.x.feedback == PidGains{3, 1, 1});
  CHECK(s.y.feedback == PidGains{3, 2, 1});
  CHECK(s.x.learning == PidGains{0.3, 0.1, 0});
  CHECK(s.y.learning == PidGains{0.2, 0.05, 0});
  CHECK(s.x.is_linear());
  // The same file on disk loads to the same stage (the built-in is compiled from it).
  const Stage f = load_stage_file(std::string(PDILC_SOURCE_DIR) + "/plants/paper_stage.toml");
  CHECK(f.x.plant.num == s.x.plant.num);
  CHECK(f.y.feedback == s.y.feedback);
}

TEST_CASE("stage files round-trip through stage_to_toml", "[stage]") {
  Stage s = builtin_paper_stage();
  s.x.u_limit = 7.5;
  s.y.friction.coulomb = 0.25;
  s.y.delay_samples = 3;
  const Stage r = parse_stage_toml(stage_to_toml(s), "roundtrip.toml");
  CHECK(r.x.plant.num == s.x.plant.num);
  CHECK(r.x.u_limit.value() == 7.5);
  CHECK(r.y.friction.coulomb == 0.25);
  CHECK(r.y.delay_samples == 3);
  CHECK(r.y.learning == s.y.learning);
}

TEST_CASE("stage file errors name the file, the line and the field", "[stage][bad-input]") {
  REQUIRE_NOTHROW(parse_stage_toml(kGood, "good.toml"));
  SECTION("unknown key") {
    REQUIRE_THROWS_WITH(
        parse_stage_toml(replaced(kGood, "kp = 3.0", "kq = 3.0"), "s.toml"),
        Catch::Contains("s.toml:6: x.feedback.kq: unknown key (expected one of: kp, ki, kd)"));
  }
  SECTION("wrong type") {
    REQUIRE_THROWS_WITH(parse_stage_toml(replaced(kGood, "kp = 3.0", "kp = \"three\""), "s.toml"),
                        Catch::Contains("s.toml:6: x.feedback.kp: expected a number, got string"));
    REQUIRE_THROWS_WITH(
        parse_stage_toml(replaced(kGood, "num = [5.291]", "num = [5.291, \"a\"]"), "s.toml"),
        Catch::Contains("s.toml:3: x.num[1]: expected a number"));
  }
  SECTION("improper transfer function") {
    REQUIRE_THROWS_WITH(
        parse_stage_toml(replaced(kGood, "num = [5.291]", "num = [1.0, 0.0, 0.0, 1.0]"), "s.toml"),
        Catch::Contains("s.toml:3: x.num has degree 3") &&
            Catch::Contains("improper transfer function"));
  }
  SECTION("Ts <= 0") {
    REQUIRE_THROWS_WITH(
        parse_stage_toml(replaced(kGood, "ts_s = 0.001", "ts_s = 0.0"), "s.toml"),
        Catch::Contains("s.toml:1: ts_s: expected a sample period > 0 [s], got 0.0"));
    REQUIRE_THROWS_WITH(
        parse_stage_toml(replaced(kGood, "ts_s = 0.001", "ts_s = -1e-3"), "s.toml"),
        Catch::Contains("s.toml:1: ts_s:") && Catch::Contains("expected a sample period > 0"));
  }
  SECTION("missing table and missing file") {
    REQUIRE_THROWS_WITH(parse_stage_toml("ts_s = 0.001\n[x]\nnum=[1.0]\nden=[1.0,1.0]\n", "s.toml"),
                        Catch::Contains("s.toml") && Catch::Contains("missing table [y]"));
    REQUIRE_THROWS_WITH(load_stage_file("/nonexistent/stage.toml"),
                        Catch::Contains("/nonexistent/stage.toml: cannot open file"));
  }
  SECTION("TOML syntax error") {
    REQUIRE_THROWS_WITH(
        parse_stage_toml("ts_s = 0.001\n[x\n", "s.toml"),
        Catch::Contains("s.toml:2: column ") && Catch::Contains(": TOML syntax error"));
  }
  SECTION("nonsense values") {
    REQUIRE_THROWS_WITH(
        parse_stage_toml(replaced(kGood, "[x.feedback]", "u_limit = -1.0\n[x.feedback]"), "s.toml"),
        Catch::Contains("x.u_limit: expected > 0"));
    REQUIRE_THROWS_WITH(
        parse_stage_toml(replaced(kGood, "[x.feedback]", "delay_s = 0.0015\n[x.feedback]"),
                         "s.toml"),
        Catch::Contains(
            "x.delay_s: expected a whole number of samples >= 0 (ts_s = 0.001), got 0.0015 s"));
    REQUIRE_THROWS_WITH(
        parse_stage_toml(replaced(kGood, "den = [1.0, 5.795, 5.564]", "den = [0.0, 5.795, 5.564]"),
                         "s.toml"),
        Catch::Contains("leading denominator coefficient must be non-zero"));
  }
}
