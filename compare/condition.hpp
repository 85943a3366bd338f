#pragma once
// The conditions `pdilc compare` evaluates a tuned learning controller under: the learned
// trajectory (nominal), the same contour at another feed rate (override:F), a feed override the
// operator turns during the move (override-profile:F1:F2:...), Coulomb friction on
// the master axis that was absent while learning (master-friction:F), and a noisy, quantised
// encoder (noise:S:Q). Immutable once parsed.
#include <optional>
#include <string>
#include <vector>

namespace pdilc {

enum class ConditionKind { nominal, override_speed, override_profile, master_friction, noise };

struct Condition {
  ConditionKind kind = ConditionKind::nominal;
  double factor = 1.0;  // override:F: speed factor F (> 0); the time axis is scaled by 1/F
  // override-profile:F1:...:Fn: the speed factors (each > 0, n >= 2) at equally spaced
  // fractions of the master's travel, F1 at its start and Fn at its end (time_scaling.hpp).
  std::vector<double> profile;
  // master-friction:F: Coulomb friction [input units] (>= 0); unset: 5 % of the master's peak
  // |u| under feedback only on the nominal trajectory (resolved by the comparison).
  std::optional<double> friction;
  double noise_um = 0.0;         // noise:S:Q: encoder noise S [µm RMS] (>= 0)
  double quantization_um = 0.0;  // and quantisation Q [µm] (>= 0)

  // "nominal", "override:0.8", "override-profile:1:0.7:1.1", "master-friction:0.0123"
  // (unresolved: "master-friction"), "noise:0.01:0.005": the text that parses back to it.
  std::string label() const;
  // override and override-profile: the feed override as a profile over the path (the constant
  // override F is {F, F}); empty for the other conditions.
  std::vector<double> feed_profile() const;
};

// One condition from its text; throws pdilc::Error with one line naming `option` and the
// expected form (unknown condition, a bad number, F <= 0 for an override, a profile of fewer
// than two values, a negative friction, noise or quantisation).
Condition parse_condition(const std::string& text, const std::string& option = "--conditions");
// A comma-separated list (at least one; no duplicates).
std::vector<Condition> parse_conditions(const std::string& list,
                                        const std::string& option = "--conditions");
// nominal, override:0.8, override:1.25, master-friction (5 % of the master's peak |u|),
// noise:0.01:0.005.
std::vector<Condition> default_conditions();
constexpr const char* kDefaultConditions =
    "nominal,override:0.8,override:1.25,master-friction,noise:0.01:0.005";
// The default friction as a fraction of the master's peak |u|.
constexpr double kDefaultFrictionFraction = 0.05;

}  // namespace pdilc
