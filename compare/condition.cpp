#include "pdilc/compare/condition.hpp"

#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/io/delimited_text.hpp"

namespace pdilc {
namespace {

constexpr const char* kForms =
    "expected nominal, override:F, override-profile:F1:F2[:...], master-friction[:F] or "
    "noise:S:Q";

double number_of(const std::string& text, const std::string& field, const std::string& cond,
                 const std::string& option) {
  const auto v = finite_number_from_text(text);
  require(v.has_value(), option, ": condition '", cond, "': ", field, " '", text,
          "' is not a finite number");
  return *v;
}

std::string shortest(double v) { return exact_number(v, "condition value"); }

}  // namespace

std::string Condition::label() const {
  switch (kind) {
    case ConditionKind::nominal:
      return "nominal";
    case ConditionKind::override_speed:
      return "override:" + shortest(factor);
    case ConditionKind::override_profile: {
      std::string s = "override-profile";
      for (double f : profile) s += ":" + shortest(f);
      return s;
    }
    case ConditionKind::master_friction:
      return friction ? "master-friction:" + shortest(*friction) : "master-friction";
    case ConditionKind::noise:
      return "noise:" + shortest(noise_um) + ":" + shortest(quantization_um);
  }
  return "?";
}

std::vector<double> Condition::feed_profile() const {
  if (kind == ConditionKind::override_speed) return {factor, factor};
  if (kind == ConditionKind::override_profile) return profile;
  return {};
}

Condition parse_condition(const std::string& text, const std::string& option) {
  const std::vector<std::string> parts = split_cells(text, ':');
  const std::string& name = parts.empty() ? text : parts.front();
  Condition c;
  if (name == "nominal") {
    require(parts.size() == 1, option, ": condition '", text, "': nominal takes no value");
    c.kind = ConditionKind::nominal;
  } else if (name == "override") {
    require(parts.size() == 2, option, ": condition '", text,
            "': expected override:F (F: the speed factor, > 0)");
    c.kind = ConditionKind::override_speed;
    c.factor = number_of(parts[1], "F", text, option);
    require(c.factor > 0.0, option, ": condition '", text, "': override factor ", c.factor,
            ": expected F > 0");
  } else if (name == "override-profile") {
    require(parts.size() >= 3, option, ": condition '", text,
            "': expected override-profile:F1:F2[:...] (at least two speed factors, each > 0, "
            "at equally spaced fractions of the path)");
    c.kind = ConditionKind::override_profile;
    for (std::size_t i = 1; i < parts.size(); ++i) {
      const std::string field = "F" + std::to_string(i);
      const double f = number_of(parts[i], field, text, option);
      require(f > 0.0, option, ": condition '", text, "': override factor ", field, " = ", f,
              ": expected > 0");
      c.profile.push_back(f);
    }
  } else if (name == "master-friction") {
    require(parts.size() <= 2, option, ": condition '", text,
            "': expected master-friction or master-friction:F (F: Coulomb friction >= 0 "
            "[input units])");
    c.kind = ConditionKind::master_friction;
    if (parts.size() == 2) {
      c.friction = number_of(parts[1], "F", text, option);
      require(*c.friction >= 0.0, option, ": condition '", text, "': friction ", *c.friction,
              ": expected F >= 0 [input units]");
    }
  } else if (name == "noise") {
    require(parts.size() == 3, option, ": condition '", text,
            "': expected noise:S:Q (S: noise [µm RMS], Q: quantisation [µm], both >= 0)");
    c.kind = ConditionKind::noise;
    c.noise_um = number_of(parts[1], "S", text, option);
    c.quantization_um = number_of(parts[2], "Q", text, option);
    require(c.noise_um >= 0.0, option, ": condition '", text, "': noise S = ", c.noise_um,
            ": expected S >= 0 [µm RMS]");
    require(c.quantization_um >= 0.0, option, ": condition '", text,
            "': quantisation Q = ", c.quantization_um, ": expected Q >= 0 [µm]");
  } else {
    fail(option, ": unknown condition '", text, "': ", kForms);
  }
  return c;
}

std::vector<Condition> parse_conditions(const std::string& list, const std::string& option) {
  std::vector<Condition> out;
  for (const std::string& cell : split_cells(list, ',')) {
    require(!cell.empty(), option, ": an empty condition in '", list, "': ", kForms);
    Condition c = parse_condition(cell, option);
    for (const Condition& o : out)
      require(o.label() != c.label(), option, ": condition '", cell, "' is given twice");
    out.push_back(c);
  }
  require(!out.empty(), option, ": no condition: ", kForms);
  return out;
}

std::vector<Condition> default_conditions() { return parse_conditions(kDefaultConditions); }

}  // namespace pdilc
