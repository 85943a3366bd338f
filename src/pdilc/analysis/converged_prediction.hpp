#pragma once
// eq. (24): where the learning iteration of both axes goes. It is the learning limit
// (pdilc/learning/learning_limit.hpp: the fixed point of the actual trial map, nothing
// linearised), with the analysis' verdict on whether learning reaches it (rho < 1 on both
// axes), and per axis the feedback-only error e0 beside the converged error e_inf.
#include <string>
#include <vector>

#include "pdilc/analysis/convergence.hpp"
#include "pdilc/learning/learning_limit.hpp"

namespace pdilc {

struct AxisPrediction {
  std::vector<double> learned_time;          // l_inf as applied at each sample (N)
  std::vector<double> error0;                // feedback-only error e0 (N) [µm]
  std::vector<double> error;                 // e_inf of the trial applying l_inf (N) [µm]
  double rms_error0 = 0.0, rms_error = 0.0;  // [µm]
};

struct ConvergedPrediction {
  LearningLimit limit;  // tables, trial, residual, reached
  AxisPrediction axes[2];
  bool solved() const { return limit.solved; }
  std::string summary(int axis) const;  // "eq. (24): RMS error 19.3 µm (feedback only) -> ..."
};

// runner: the stage's loops (noise-free); setup resolved for its trajectory. `report` (the
// convergence analysis of the same setup) sets whether the limit is reached; without it the
// limit is computed but not marked reached.
ConvergedPrediction predict_converged(const TrialRunner& runner, const LearningSetup& setup,
                                      const ConvergenceReport* report = nullptr,
                                      const LimitOptions& options = {});

// The larger axis' spectral radius of a report, or its bound where rho is not reliable (then
// sigma (1 + accuracy) bounds it): what decides whether a limit is reached.
double reachability_rho(const ConvergenceReport& report);

}  // namespace pdilc
