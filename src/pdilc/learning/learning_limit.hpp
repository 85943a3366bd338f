#pragma once
// The learning limit: the fixed point l_inf = map(l_inf) of the trial-to-trial map
// (learning_step.hpp) and the trial that applies it, i.e. what a learning controller converges
// to when it converges (eq. (24) in the paper's lifted form, here on the actual map).
//  - Where the map is linear and Q is scalar, with a lifted iteration that is lower-triangular
//    (TDILC on the exact path, Q = none or forget:F, h(1..m-1) = 0), the limit is one causal
//    recursion over the trial (method iir):
//      l(i) (1 - q + q a h(m)) = q [a e0(i+m) + b e0(i+m-1) - (a C A^m + b C A^(m-1)) xi(i)],
//      xi(i+1) = A xi(i) + B l(i),
//    with (A, B, C) the closed loop from learned signal to output and e0 the feedback-only
//    error: the z-domain form l = q L D_H / ((1 - q) D_H + q L N_H) e0, L = a z^m + b z^(m-1),
//    evaluated exactly for the finite trial (its last m entries hold, as the update does).
//  - Otherwise (PDILC, whose slave is coupled to the measured master; a low-pass Q; CVODE
//    plants): Anderson acceleration (anderson.hpp) of the map itself, nothing linearised.
// The limit exists for rho >= 1 too, but the learning never reaches it: `rho` (set by the
// caller from the convergence analysis) decides whether it is reached. The map is of the
// noise-free iteration: a runner with a measurement model is refused.
#include <optional>
#include <string>

#include "pdilc/learning/anderson.hpp"
#include "pdilc/learning/learning_step.hpp"

namespace pdilc {

struct LimitOptions {
  AndersonOptions anderson;
  // Stop when ||map(l) - l|| <= tolerance ||map(l)|| for each axis' table. 1e-6 puts the
  // limit's RMS values within ~2e-4 of a 20 000-iteration run on the paper's stage (docs).
  double tolerance = 1e-6;
  int max_trial_maps = 400;  // applications of the map (one trial each)
  bool allow_iir = true;     // the causal recursion where it applies
  bool keep_trial = true;    // keep the limit's trial trace (LearningLimit::trial)
  void validate() const;     // throws naming the field
};

enum class LimitMethod { iir, anderson };
const char* to_string(LimitMethod m);

struct LearningLimit {
  LimitMethod method = LimitMethod::anderson;
  bool solved = false;    // the residual met the tolerance
  double residual = 0.0;  // ||map(l) - l|| / ||map(l)|| at the returned l (the larger axis')
  int trial_maps = 0;     // trials run (map applications, plus the final trial)
  int restarts = 0;       // Anderson safeguard restarts
  std::string message;    // why it is not solved
  Tables learned;         // l_inf, as the controller applies it
  TrialTrace trial;       // the trial applying l_inf (per-sample contour error; keep_trial)
  double rms_x = 0.0, rms_y = 0.0, rms_contour = 0.0;  // of that trial [µm]
  double u_peak[2] = {0.0, 0.0};                       // its max |u| per axis [input units]
  // Spectral radius of the learning iteration (the larger axis'), from the analysis; unset:
  // not checked.
  std::optional<double> rho;
  // Learning converges to it: solved, and rho < 1.
  bool reached() const { return solved && rho && *rho < 1.0; }
  // "contour 0.1234 µm (x 0.5, y 0.6 µm), residual 1e-10 after 35 trial maps (anderson)", or
  // "not reached (rho = 1.0002)".
  std::string summary() const;
};

// The limit of `step`'s map, from `start` (a neighbouring point's limit: a warm start) or from
// zero tables. Outcomes (not solved within the budget, a trial that diverged) are in the
// result; a runner with a measurement model or mismatched start tables throw pdilc::Error.
LearningLimit converged_limit(LearningStep& step, const LimitOptions& options = {},
                              const Tables* start = nullptr);

// Whether the causal recursion (method iir) applies to this step.
bool limit_has_recursion(const LearningStep& step);

}  // namespace pdilc
