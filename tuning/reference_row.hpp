#pragma once
// One reference row of the tune report: a model-based learning law (norm-optimal or adjoint
// ILC) at its learning limit on the tuned point's loop, and its settings. The computation is in
// reference_laws.hpp.
#include <string>

#include "pdilc/learning/learning_setup.hpp"

namespace pdilc {

struct ReferenceSettings {
  // norm-optimal weight w [µm^2 per input unit^2]: with |H| ~ 0.25 on the paper's stage a trial
  // removes all but w / (|H|^2 + w) ~ 2 % of the error at mid frequencies: near-inverse learning.
  double weight = 1e-3;
  // adjoint step as a fraction of 2/||P||^2 (0 < fraction < 1): 0.5 is gamma = 1/||P||^2, the
  // step that removes the error at the frequency of ||P|| in one trial.
  double step_fraction = 0.5;
  void validate() const;  // throws naming the field
};

struct ReferenceRow {
  std::string law;       // "norm-optimal, w = 0.001" (the spec as described per axis)
  LawSpec spec;          // the law as run (gamma per axis for the adjoint)
  bool reached = false;  // the limit exists, learning reaches it, and the solve met 1e-10
  std::string note;      // why not reached (empty when reached)
  double rms_x = 0.0, rms_y = 0.0, rms_contour = 0.0;  // the trial applying l_inf [µm]
  // ||map(l_inf) - l_inf|| / ||l_inf|| on the scenario's own runner (its integrator): how much
  // one more trial would still change the limit (0 to rounding on the exact path).
  double map_residual = 0.0;
  double sigma[2] = {0.0, 0.0};  // each axis' induced 2-norm of the iteration
};

}  // namespace pdilc
