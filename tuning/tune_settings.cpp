#include "pdilc/tuning/tune_settings.hpp"

#include <cmath>
#include <cstdlib>

#include "pdilc/base/enum_names.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/size_limits.hpp"

namespace pdilc {

namespace {
constexpr EnumName<Requirement> kRequirementNames[] = {{Requirement::monotonic, "monotonic"},
                                                       {Requirement::rho, "rho"}};
constexpr EnumName<LocalMethod> kLocalNames[] = {
    {LocalMethod::mma, "mma"}, {LocalMethod::slsqp, "slsqp"}, {LocalMethod::cobyla, "cobyla"}};
}  // namespace

const char* to_string(LocalMethod m) { return enum_name(kLocalNames, m); }

LocalMethod parse_local_method(const std::string& text) {
  return enum_from_name(kLocalNames, text, "--local");
}

const char* to_string(Requirement r) { return enum_name(kRequirementNames, r); }

Requirement parse_requirement(const std::string& text) {
  return enum_from_name(kRequirementNames, text, "--require");
}

void TuneSettings::validate() const {
  require(controller != ControllerKind::fb,
          "tune: --controller fb has nothing to learn: expected tdilc or pdilc");
  require(iterations >= 1 && iterations <= LearningSettings::kMaxIterations, "--iterations ",
          iterations, ": expected 1..", LearningSettings::kMaxIterations);
  require(long_run_iterations >= -1 && long_run_iterations <= LearningSettings::kMaxIterations,
          "--long-run ", long_run_iterations,
          ": expected -1 (10 x --iterations), 0 (none) or a number of iterations up to ",
          LearningSettings::kMaxIterations);
  require(std::isfinite(weight_axes) && weight_axes >= 0.0, "--weight-axes ", weight_axes,
          ": expected >= 0");
  require(std::isfinite(weight_speed) && weight_speed >= 0.0, "--weight-speed ", weight_speed,
          ": expected >= 0");
  require(std::isfinite(ms_max) && ms_max > 1.0, "--ms-max ", ms_max,
          ": expected > 1 (|S| >= 1 somewhere for any loop)");
  for (double m : {rho_margin, monotonic_margin, u_margin})
    require(std::isfinite(m) && m >= 0.0 && m < 1.0, "constraint margin ", m,
            ": expected 0 <= margin < 1");
  require(std::isfinite(monotonic_band_hz) && monotonic_band_hz >= 0.0, "--monotonic-band ",
          monotonic_band_hz, ": expected >= 0 Hz (0: the margin on sigma alone)");
  require(!architectures.empty(), "--architectures: expected at least one of parallel, serial");
  require(!leads.empty(), "--leads: expected at least one lead");
  for (int m : leads) require(m >= 1, "--leads: lead ", m, ": expected >= 1");
  require(q_order >= 1 && q_order <= 8, "--q-order ", q_order, ": expected 1..8");
  // Upper bounds: the global points are held in memory, the perturbed plants copied.
  require(global_points >= 1 && global_points <= 1000000, "--global-points ", global_points,
          ": expected 1..1000000");
  require(std::isfinite(global_radius) && global_radius > 0.0 && global_radius <= 1.0,
          "--global-radius ", global_radius, ": expected 0 < radius <= 1 (unit-cube coordinates)");
  require(local_starts >= 0, "--local-starts ", local_starts, ": expected >= 0");
  require(max_evals >= 1, "--max-evals ", max_evals, ": expected >= 1");
  require(std::isfinite(max_time_s) && max_time_s > 0.0, "--max-time ", max_time_s,
          ": expected > 0 [s]");
  require_thread_count(threads);
  require(u_max == "auto" || u_max == "none" || std::strtod(u_max.c_str(), nullptr) > 0.0,
          "--u-max ", u_max, ": expected auto, none or a bound > 0 [input units]");
  require(std::isfinite(u_auto_factor) && u_auto_factor > 0.0, "--u-auto-factor ", u_auto_factor,
          ": expected > 0");
  require(std::isfinite(max_transient) && (max_transient == 0.0 || max_transient >= 1.0),
          "--max-transient ", max_transient,
          ": expected 0 (none) or a factor >= 1 (worst trial <= F x the first trial)");
  // Library settings without a command-line option: the message names the field.
  require(expand_rounds >= 0 && expand_rounds <= 20, "TuneSettings::expand_rounds ", expand_rounds,
          ": expected 0..20");
  require(std::isfinite(expand_factor) && expand_factor > 1.0, "TuneSettings::expand_factor ",
          expand_factor, ": expected > 1");
  for (double n : objective_noise_um)
    require(std::isfinite(n) && n >= 0.0, "objective noise ", n, ": expected >= 0 [µm]");
  require(robust_plants >= 1 && robust_plants <= 1000, "--robust-plants ", robust_plants,
          ": expected 1..1000");
  require(std::isfinite(robust_sigma) && robust_sigma > 0.0, "--robust-sigma ", robust_sigma,
          ": expected > 0");
}

}  // namespace pdilc
