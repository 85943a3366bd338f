#pragma once
// What `pdilc tune` optimises and under which constraints, and its search budget.
#include <cstddef>
#include <string>
#include <vector>

#include "pdilc/learning/learning_setup.hpp"
#include "pdilc/sim/architecture.hpp"
#include "pdilc/tuning/tune_objective.hpp"

namespace pdilc {

// Which convergence the tuned point must have: rho < 1 only (eq. (23): learning converges,
// with whatever transient), or monotonic convergence too (sigma < 1: the learned signal's
// distance to its limit shrinks every trial). docs/tuning.md says why monotonic is the default.
enum class Requirement { monotonic, rho };
const char* to_string(Requirement r);
Requirement parse_requirement(const std::string& text);  // throws naming --require

// The local phase's method: MMA or SLSQP with the exact gradients (local_search.hpp), or the
// derivative-free COBYLA (also the fallback wherever the gradient does not exist).
enum class LocalMethod { mma, slsqp, cobyla };
const char* to_string(LocalMethod m);
LocalMethod parse_local_method(const std::string& text);  // throws naming --local

struct TuneSettings {
  ControllerKind controller = ControllerKind::pdilc;
  // What is minimised (tune_objective.hpp): the learning limit's contour RMS by default.
  TuneObjective objective;
  // J: the iterations of at:J / mean:J; with the converged objective, the budget at which the
  // report also shows the value (and the paper's gains' value) after J iterations.
  int iterations = 100;
  // After the search, the tuned and the paper's gains run this many iterations (-1: 10 J for
  // at:J and mean:J, none for converged; 0: not at all) to show what happens beyond the budget
  // J, which those objectives do not see: with sigma close to 1 the learning is still moving at
  // J, and the contour error can rise again. The converged objective needs no long run: its
  // verification run learns until settled.
  int long_run_iterations = -1;
  int long_run_length() const {
    if (long_run_iterations >= 0) return long_run_iterations;
    return objective.kind == ObjectiveKind::converged ? 0 : 10 * iterations;
  }
  // Objective = RMS contour + weight_axes (RMS x + RMS y), of the limit (converged) or after J
  // iterations (at:J, mean:J: averaged over 1..J), + weight_speed mean_j RMS contour(j) (at:J,
  // mean:J only).
  double weight_axes = 0.0;
  double weight_speed = 0.0;
  // Constraints, each with a margin.
  double ms_max = 2.0;      // sensitivity peak of each feedback loop: Ms <= ms_max
  double rho_margin = 0.0;  // eq. (23): rho <= 1 - rho_margin
  // Monotonic convergence (docs/convergence.md, section 12): sigma (or the Toeplitz frequency
  // bound) <= 1 - margin, or else (trials of more than monotonic_band_above samples) sigma < 1
  // and the frequency bound over [monotonic_band_hz, Nyquist], the band learning must shrink
  // away from DC, <= 1 - margin. With integral action the bound is 1 at DC for any Q of unit DC
  // gain and sigma tends to it as the trial grows, so the margin on sigma alone fails on a long
  // enough trial whatever the gains; the band's bound does not depend on N.
  // monotonic_band_hz = 0: the margin on sigma alone.
  double monotonic_margin = 0.01;
  double monotonic_band_hz = 0.1;  // [Hz] (PDILC: at the nominal master speed)
  // The band applies to trials of more samples than this (the analysis' long-trial threshold,
  // AnalysisOptions::rho_arnoldi_dimension): shorter ones keep the margin on sigma alone, which
  // the loops measured meet (sigma 0.989 / 0.990 at 6 001 samples), and the built-in triangle's
  // tune stays what it was (with the band: 0.0896 instead of 0.0570 µm, a different search path).
  std::size_t monotonic_band_above = 20000;
  double u_margin = 0.0;                             // max |u| <= (1 - u_margin) u_bound
  Requirement requirement = Requirement::monotonic;  // rho: the monotonic constraint is not applied
  // With F > 0: the worst trial's contour RMS on the way to the limit <= F x the first trial's
  // (the feedback-only trial), from a learning run of each evaluated point (costly: optional).
  double max_transient = 0.0;
  // Measurement noise per axis for the converged objective [µm] where the stage has none: the
  // identified residual standard deviation of an axis file (tune_scenario.cpp); 0: none.
  double objective_noise_um[2] = {0.0, 0.0};
  // After the search, a bound the optimum touches without a constraint explaining it is widened
  // by expand_factor (log scale; a linear range by its width) and the search continues from
  // there, at most expand_rounds times (parameter_space.hpp, tune.cpp).
  bool expand_box = true;
  int expand_rounds = 3;
  double expand_factor = 10.0;
  // Control effort: "auto" bounds each axis' peak |u| by its u_limit where the stage has one,
  // else by u_auto_factor x the peak of the paper's gains on the same scenario (so that a tuned
  // controller does not buy accuracy with effort the stage never saw); "none"; or a number
  // [input units] for both axes.
  std::string u_max = "auto";
  double u_auto_factor = 2.0;
  double u_bound[2] = {0.0, 0.0};  // resolved by run_tune (0: unbounded)
  // Enumerated settings, searched around the continuous search.
  std::vector<Architecture> architectures{Architecture::parallel, Architecture::serial};
  // The leads m: a non-minimum-phase loop can learn better from an error several samples ahead.
  std::vector<int> leads{1, 2, 3, 5, 8, 12, 20, 30, 50};
  int q_order = 2;  // Butterworth order when a low-pass cutoff is set
  // PDILC's table: its rests and its slave's lookup (learning_setup.hpp).
  PdilcEnds ends = PdilcEnds::time;
  PdilcIndex index = PdilcIndex::commanded;
  // Search.
  unsigned seed = 1;        // fixes the low-distribution shift: same seed, same result
  int global_points = 384;  // low-discrepancy points per architecture (the lead is a coordinate)
  // Half-width of the global points' box around the start, in unit-cube coordinates (0.5 with
  // the start at the centre: the whole box).
  double global_radius = 0.2;
  // Local refinements from the best global points: as many as threads, each with a large share
  // of the budget (measured: 2 starts beat 4 and 8 at 1200 evaluations, docs/tuning.md).
  int local_starts = 2;
  LocalMethod local = LocalMethod::mma;  // the best measured (docs/tuning.md)
  long max_evals = 1200;     // all evaluations, global and local (~15 s on 2 free cores)
  double max_time_s = 60.0;  // wall-clock budget [s]
  int threads = 2;           // objective evaluations in parallel
  // Robust option: worst case over the nominal plant and `robust_plants` perturbed plants.
  bool robust = false;
  int robust_plants = 6;
  double robust_sigma = 1.0;  // perturbation size in identified standard deviations

  void validate() const;  // throws naming the option
};

}  // namespace pdilc
