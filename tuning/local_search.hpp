#pragma once
// The gradient-based local phase of the search (--local mma, the default, or slsqp): NLopt's
// MMA (or SLSQP) in the unit cube
// of the free parameters, with the converged objective's exact gradient
// (objective_gradient.hpp) and the constraints' gradients:
//  - Ms of each feedback loop: exact (sensitivity_gradient.hpp, the peak frequency held);
//  - peak |u| where an effort bound is set: exact (the limit trial's peak sample held);
//  - the monotonic constraint: sigma's exact gradient u^T dG v at its top singular pair
//    (limit_gradient.hpp, norm2_gradient; the vector from one Lanczos run at the point, charged
//    one evaluation per axis), taken only where it is near active (g > -kNearActive);
//  - rho of eq. (23) (with --require rho, or near active) and an unstable loop's pole radius: a
//    central difference of those constraints alone, from an evaluator whose objective is one
//    trial (at:1: the constraints are the same, the limit is not solved).
// Sequential inside one run: a seed reproduces a search. The limit is solved directly by
// limit_gradient() (no iteration to warm-start).
#include <functional>
#include <string>
#include <vector>

#include "pdilc/tuning/evaluation_pool.hpp"
#include "pdilc/tuning/evaluator.hpp"
#include "pdilc/tuning/parameter_space.hpp"

namespace nlopt {
class opt;
}

namespace pdilc {

// Runs `opt` from `x` (updated in place). A forced stop (the budget) or NLopt's roundoff limit
// ends a local run normally; any other NLopt error is returned as "local search: <what>",
// else "". Both local methods (this file's and COBYLA in search.cpp) end through it.
std::string run_nlopt(nlopt::opt& opt, std::vector<double>& x);

// What one local run costs, in evaluations of --max-evals: an evaluation with the objective's
// gradient (the limit, its adjoint solves, the Ms gradients) costs kGradientCost (measured in
// docs/tuning.md), each probe of the central difference one.
constexpr long kGradientCost = 3;

struct LocalSearchHooks {
  // The search's evaluation at a unit point (recorded as the search's: best, counts); false:
  // no budget left (nothing evaluated).
  std::function<bool(const std::vector<double>&, Evaluation*)> evaluate;
  // Takes one more evaluation out of the budget; false: none left.
  std::function<bool()> reserve;
  // Where the central difference's probes run, all of one gradient as one batch (null: one
  // after the other on the calling thread).
  EvaluationPool* pool = nullptr;
};

// Whether the gradient local search applies (else COBYLA, and why not in `why`): the converged
// objective of TDILC or PDILC with the commanded index, nominal plant, no measurement noise, no
// --max-transient.
bool gradient_local_applies(const Evaluator& evaluator, const ParameterSpace& space,
                            const TuneCandidate& base, std::string* why = nullptr);

// From the unit point x, with the enumerated settings of `base`, at most `budget` evaluations.
// Errors inside a gradient are not thrown: the first one is returned (empty: none).
std::string gradient_local_search(const Evaluator& evaluator, const ParameterSpace& space,
                                  const TuneCandidate& base, std::vector<double> x, long budget,
                                  const LocalSearchHooks& hooks);

}  // namespace pdilc
