#pragma once
// One evaluation of the tuner's objective and constraints at a candidate: the feedback loops'
// stability and sensitivity peaks, the learning iteration's convergence analysis (eq. (23),
// the 2-norm, the frequency-domain bound), and the objective's run on the scenario: the learning
// limit (where rho < 1), or J learning iterations. Every
// value is finite: an unstable or diverging point gets a large finite penalty, so nothing but
// numbers ever reaches NLopt. Immutable; evaluate() is thread-safe.
#include <string>
#include <vector>

#include "pdilc/analysis/noise_response.hpp"
#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/sim/closed_loop.hpp"
#include "pdilc/tuning/tune_candidate.hpp"
#include "pdilc/tuning/tune_settings.hpp"

namespace pdilc {

struct ConstraintValues {
  bool stable[2] = {false, false};
  double pole_radius[2] = {0, 0};
  double ms[2] = {0, 0};         // sensitivity peaks
  double rho[2] = {0, 0};        // spectral radii (eq. (23))
  double monotonic[2] = {0, 0};  // sigma, or min(sigma, freq_sup) where G is Toeplitz
  double norm2[2] = {0, 0}, freq_sup[2] = {0, 0};
  double u_peak[2] = {0, 0};  // max |u| over the last trial [input units]
  // With --max-transient: the worst trial's contour RMS over the first trial's on the way to the
  // limit (0: not computed).
  double transient = 0.0;
  static constexpr std::size_t kCount = 9;  // entries of g
  // g_i <= 0 for every i means feasible; names() labels them.
  std::vector<double> g;
  static std::vector<std::string> names();
  bool feasible() const;
  double violation() const;   // sum of positive parts
  std::string worst() const;  // "y monotonic convergence: 1.0003 > 0.99"
};

struct Evaluation {
  TuneCandidate candidate;
  double objective = 0.0;  // finite always
  ConstraintValues constraints;
  // The objective's run on the nominal plant [µm]: the learning limit (converged), or after J
  // iterations (at:J, mean:J).
  double rms_x = 0.0, rms_y = 0.0, rms_contour = 0.0;
  // Converged objective with measurement noise in the scenario (noise_response.hpp): the
  // contour noise that learning from noisy trials leaves (the noise floor) and the expected
  // converged contour RMS, sqrt(rms_contour^2 + noise_contour^2) [µm]. Zero without noise.
  double noise_contour = 0.0, expected_contour = 0.0;
  bool limit_reached = false;  // converged: the limit was found and learning reaches it
  int trial_maps = 0;          // converged: trials the limit took (all plants)
  bool simulated = false;      // false: rejected before simulation (unstable loop)
  bool diverged = false;       // the run diverged, or (converged) the limit was not found
  double seconds = 0.0;
  bool feasible() const { return constraints.feasible(); }
  bool better_than(const Evaluation& o) const;  // feasible first, then objective / violation
};

class Evaluator {
 public:
  // plants: the nominal stage first, then (robust option) perturbed copies; all share gains.
  Evaluator(std::vector<Stage> plants, const Trajectory& trajectory, const TuneSettings& settings);
  Evaluation evaluate(const TuneCandidate& c) const;
  // The full learning run of a candidate on the nominal plant (reports, configs); iterations > 0:
  // that many instead of the settings' J.
  LearningRun run(const TuneCandidate& c, LearningSetup* setup_out = nullptr, int iterations = 0,
                  const RunOptions& options = {}) const;
  // The learning limit of a candidate on the nominal plant (noise-free), marked reached when
  // rho < 1 (rho: the candidate's spectral radius, or its bound, from evaluate()).
  LearningLimit limit(const TuneCandidate& c, double rho) const;
  LearningSettings learning_settings(const TuneCandidate& c) const;
  Stage stage_with(const TuneCandidate& c, std::size_t plant = 0) const;
  const Trajectory& trajectory() const { return trajectory_; }
  std::size_t plant_count() const { return plants_.size(); }
  const TuneSettings& settings() const { return settings_; }
  double penalty() const { return penalty_; }

 private:
  std::vector<Stage> plants_;
  std::vector<AxisLoop> loops_[2];  // per plant, the linear loop with the stage's gains
  Trajectory trajectory_;
  TuneSettings settings_;
  double penalty_ = 1e4;         // [µm]: larger than any objective a stable run gives
  ContourNoiseWeights weights_;  // the path's direction weights of the axes' noise
  // The worst trial's contour RMS over the first's, learning until within 1 % of the limit (at
  // most kTransientIterations trials).
  static constexpr int kTransientIterations = 3000;
  double transient_ratio(const TuneCandidate& c, std::size_t plant, const LearningSetup& setup,
                         double limit_rms) const;
};

}  // namespace pdilc
