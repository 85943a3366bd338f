#pragma once
// The converged objective and its exact gradient in the search's coordinates: the unit cube of
// the free parameters (parameter_space.hpp), log-scaled ones in log. The physical partials are
// the learning limit's (pdilc/analysis/limit_gradient.hpp); here they are chained through each
// free parameter's scale, theta = lo + u (hi - lo) or theta = lo (hi / lo)^u:
//   dJ/du = dJ/dtheta (hi - lo),   or   dJ/du = dJ/dtheta theta ln(hi / lo).
// Of the nominal plant only (with --robust the objective is a worst case over plants, whose
// gradient switches between them: the local search then keeps COBYLA).
#include <string>
#include <vector>

#include "pdilc/analysis/limit_gradient.hpp"
#include "pdilc/tuning/evaluator.hpp"
#include "pdilc/tuning/parameter_space.hpp"

namespace pdilc {

struct ObjectiveGradient {
  double objective = 0.0;        // J at the point [µm]
  std::vector<double> gradient;  // dJ/du, one per free parameter (ParameterSpace order)
  LimitGradient limit;           // the limit and its physical partials
  // With u_peak: d max|u| / du of each axis (the limit trial's peak sample held).
  std::vector<double> u_peak_gradient[2];
};

// Physical partials d(.)/dtheta chained to the unit cube at the decoded candidate `c`: one per
// free parameter (ParameterSpace order).
std::vector<double> unit_gradient(const ParameterSpace& space, const TuneCandidate& c,
                                  const LimitPartials& physical);

// Whether the gradient exists for this scenario (converged objective, TDILC or PDILC with the
// commanded index, no Δx among the free parameters); if not, why not in `why`.
bool objective_gradient_applies(const TuneSettings& settings, const ParameterSpace& space,
                                std::string* why = nullptr);

// At the unit-cube point `unit` (enumerated settings from `base`); u_peak: also the peak |u|
// gradients (one more adjoint solve per axis). Throws pdilc::Error where
// objective_gradient_applies() is false.
ObjectiveGradient objective_gradient(const Evaluator& evaluator, const ParameterSpace& space,
                                     const std::vector<double>& unit, const TuneCandidate& base,
                                     bool u_peak = false);

}  // namespace pdilc
