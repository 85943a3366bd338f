#pragma once
// The tuner's decision variables: each named parameter is free within bounds (searched on a
// linear or logarithmic scale) or fixed at a value. The search runs in the unit cube over the
// free parameters, so every variable is equally scaled for NLopt.
//
// Names: fb.x.kp fb.x.ki fb.x.kd fb.y.kp fb.y.ki fb.y.kd (feedback PID),
//        learn.x.kp learn.x.ki learn.x.kd learn.y.kp learn.y.ki learn.y.kd (learning gains),
//        q.forget (forgetting factor), q.cutoff_hz (low-pass cutoff; 0 = no low-pass),
//        dx (PDILC Δx [µm]; 0 = default),
//        learn.c.kp learn.c.ki learn.c.kd (CCILC's contour learning gains; CCILC only).
// Enumerated settings (architecture, lead) are searched outside the continuous search.
#include <string>
#include <vector>

#include "pdilc/plants/stage.hpp"
#include "pdilc/tuning/tune_candidate.hpp"

namespace pdilc {

enum class Scale { linear, log };

struct ParameterDef {
  std::string name;
  bool free = false;
  double lower = 0.0, upper = 0.0;  // bounds when free
  Scale scale = Scale::linear;
  double value = 0.0;  // value when fixed
};

class ParameterSpace {
 public:
  // Defaults for tuning `controller` on `stage` (step: the learning grid step h, Ts for TDILC or
  // Δx for PDILC): the feedback PID and the learning kp, kd free
  // (learning ki fixed at the stage's value), the forgetting factor and a low-pass cutoff free,
  // Δx fixed at its default. Bounds in docs/tuning.md.
  static ParameterSpace defaults(const Stage& stage, ControllerKind controller, double step);

  // "name=lo:hi" (free), "name=lo:hi:log", or "name=value" (fixed). Throws naming the option on
  // an unknown name, lower > upper, a log scale over non-positive bounds, or a bad number.
  void apply(const std::string& assignment, const std::string& option);
  void set_free(const std::string& name, double lower, double upper, Scale scale);
  void set_fixed(const std::string& name, double value);

  // Throws naming the option when a parameter's bounds leave its physical range: q.forget (Q's
  // DC gain, with or without a low-pass) outside (0, 1].
  void check_free_parameters() const;
  std::size_t dimension() const;  // number of free parameters
  std::vector<std::string> free_names() const;
  const std::vector<ParameterDef>& parameters() const { return params_; }
  const ParameterDef& get(const std::string& name) const;

  // Maps a point of the unit cube [0,1]^dimension to a candidate (enumerated settings from
  // `base`), and back (clamped into the cube).
  TuneCandidate decode(const std::vector<double>& unit, const TuneCandidate& base) const;
  std::vector<double> encode(const TuneCandidate& c) const;
  std::string describe() const;  // one line per parameter

 private:
  ParameterDef& find(const std::string& name, const std::string& option);
  std::vector<ParameterDef> params_;
};

// Reads/writes a named parameter of a candidate.
double candidate_value(const TuneCandidate& c, const std::string& name);
void set_candidate_value(TuneCandidate& c, const std::string& name, double v);

}  // namespace pdilc
