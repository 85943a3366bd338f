// The conditions of `pdilc compare`: their texts, defaults and the one-line bad-input errors;
// the learner list.
#include "pdilc/compare/condition.hpp"

#include <catch2/catch.hpp>

#include "pdilc/base/error.hpp"
#include "pdilc/compare/comparison.hpp"

using namespace pdilc;

TEST_CASE("conditions parse to their kinds and print back as the same text", "[compare]") {
  const std::vector<Condition> d = default_conditions();
  REQUIRE(d.size() == 5);
  CHECK(d[0].kind == ConditionKind::nominal);
  CHECK(d[1].kind == ConditionKind::override_speed);
  CHECK(d[1].factor == 0.8);
  CHECK(d[2].factor == 1.25);
  CHECK(d[3].kind == ConditionKind::master_friction);
  CHECK_FALSE(d[3].friction.has_value());  // resolved from the master's peak |u|
  CHECK(d[4].noise_um == 0.01);
  CHECK(d[4].quantization_um == 0.005);
  for (const std::string text : {"nominal", "override:0.8", "override:1.25", "master-friction",
                                 "master-friction:0.02", "noise:0.01:0.005", "noise:0:0"}) {
    INFO(text);
    CHECK(parse_condition(text).label() == text);
  }
  CHECK(*parse_condition("master-friction:0").friction == 0.0);  // allowed: F >= 0
  // A feed override turned during the move: its values in order, printed back as given.
  const Condition p = parse_condition("override-profile:1:0.7:1.1");
  CHECK(p.kind == ConditionKind::override_profile);
  CHECK(p.profile == std::vector<double>{1.0, 0.7, 1.1});
  CHECK(p.feed_profile() == p.profile);
  CHECK(p.label() == "override-profile:1:0.7:1.1");
  CHECK(parse_condition("override-profile:0.8:0.8").label() == "override-profile:0.8:0.8");
  // The constant override is the profile of its factor repeated; the others have none.
  CHECK(parse_condition("override:1.25").feed_profile() == std::vector<double>{1.25, 1.25});
  CHECK(parse_condition("nominal").feed_profile().empty());
  CHECK(parse_condition("noise:0.01:0").feed_profile().empty());
}

TEST_CASE("bad conditions and learners are one-line errors naming what was expected", "[compare]") {
  struct Bad {
    const char* text;
    const char* message;
  };
  const Bad bad[] = {
      {"fast",
       "--conditions: unknown condition 'fast': expected nominal, override:F, "
       "override-profile:F1:F2[:...], master-friction[:F] or noise:S:Q"},
      {"override:0", "override factor 0: expected F > 0"},
      {"override:-1.5", "override factor -1.5: expected F > 0"},
      {"override", "expected override:F"},
      {"override:abc", "F 'abc' is not a finite number"},
      {"override:inf", "F 'inf' is not a finite number"},
      {"override-profile:1",
       "--conditions: condition 'override-profile:1': expected "
       "override-profile:F1:F2[:...] (at least two speed factors, each > 0"},
      {"override-profile", "expected override-profile:F1:F2[:...] (at least two speed factors"},
      {"override-profile:1:0",
       "--conditions: condition 'override-profile:1:0': override factor F2 = 0: expected > 0"},
      {"override-profile:1:0.7:-1.1", "override factor F3 = -1.1: expected > 0"},
      {"override-profile:abc:1", "F1 'abc' is not a finite number"},
      {"override-profile:1:nan", "F2 'nan' is not a finite number"},
      {"override-profile:1::2", "F2 '' is not a finite number"},
      {"master-friction:-0.1", "friction -0.1: expected F >= 0 [input units]"},
      {"noise:-0.01:0", "noise S = -0.01: expected S >= 0 [µm RMS]"},
      {"noise:0.01:-0.005", "quantisation Q = -0.005: expected Q >= 0 [µm]"},
      {"noise:0.01", "expected noise:S:Q"},
      {"nominal:2", "nominal takes no value"},
      {"nominal,nominal", "condition 'nominal' is given twice"},
      {"nominal,,override:2", "an empty condition"},
  };
  for (const Bad& b : bad) {
    INFO(b.text);
    try {
      parse_conditions(b.text);
      FAIL("accepted");
    } catch (const Error& e) {
      const std::string m = e.what();
      CHECK_THAT(m, Catch::Contains(b.message));
      CHECK(m.find('\n') == std::string::npos);
    }
  }
  CHECK_THROWS_WITH(parse_learners("tdilc,ilc"),
                    Catch::Contains("--learners: unknown learner 'ilc': expected tdilc, pdilc "
                                    "or ccilc"));
  CHECK_THROWS_WITH(parse_learners("fb"), Catch::Contains("fb has nothing to learn"));
  CHECK_THROWS_WITH(parse_learners("pdilc,pdilc"), Catch::Contains("'pdilc' is given twice"));
  const auto all = parse_learners("tdilc,pdilc,ccilc");
  REQUIRE(all.size() == 3);
  CHECK(all[2] == ControllerKind::ccilc);
}
