#pragma once
// The exact gradient of the learning limit's contour RMS (the tuner's converged objective) with
// respect to the feedback PID, the learning gains and the Q filter of a PD-type setup (TDILC, or
// PDILC with --index commanded: each axis' map is then linear in its table).
//
// Per axis the limit is the fixed point v = F(v, theta) = G v + c of the lifted iteration
// (lifted_operator.hpp), w = Q E v the table, y = y(w, theta) the trial that applies it, and
// the objective J = contour_rms(y_x, y_y) (+ weight_axes (rms_x + rms_y)). Then
//   dJ/dtheta = g . dy/dtheta|_w + lambda . dF/dtheta|_v (+ g . P Phi dQ/dtheta E v),
//   g = dJ/dy,  (I - G)^T lambda = (P Phi Q E)^T g        (one adjoint solve per axis),
// whatever the number of parameters. The partial derivatives are exact:
//  - feedback: the loop is linear, so the trial's output sensitivity to the PID coefficients
//    u = ce e(k) + cs S(k) + cp e(k-1) is the loop from feedforward to output (P, parallel)
//    driven by e, S and e(k-1) of the PID's own error: dy/dce = P e and so on. The adjoint
//    folds the g- and lambda-terms into psi = g - Psi^T A^T lambda, so dJ/dce = (P^T psi) . e.
//  - learning gains: F is linear in a and b of eq. (20) (dF(i)/da = e_g(i + m)), and
//    a = kp + h ki / 2 + kd / h, b = h ki / 2 - kd / h (PDILC's rests: h = Ts, its nodes h = Δx).
//  - forgetting factor: Q = f I, dQ/df = I; with a low-pass Q = f Q1, dQ/df = Q1 (the low-pass
//    of unit DC gain).
//  - low-pass cutoff: the only partial that is not closed-form: the action of the designed
//    filter on the fixed table, dQ/dfc E v, by a Richardson-extrapolated central difference of
//    the filter alone (truncation O(delta^4) at delta = 1e-3 fc: ~1e-12 relative).
// dJ/dy: the exact contour error's gradient at each sample is the unit normal to the contour at
// the nearest point (envelope theorem); it is taken by a central difference of the per-sample
// signed distance (step 1e-6 µm: exact on straight pieces, ~(step / (R - d))^2 on an arc of
// radius R at distance d; rounding ~1e-16 x coordinates / step).
#include <string>

#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/learning/learning_step.hpp"
#include "pdilc/plants/pid.hpp"

namespace pdilc {

struct LimitGradientOptions {
  double weight_axes = 0.0;  // J = contour RMS + weight_axes (rms_x + rms_y)
  // Relative residual of the forward and adjoint solves: 1e-10 is reached in ~130 applications
  // at 6000 samples (bench_gradient); 1e-11 there is below the rounding floor of (I - G) x.
  double tolerance = 1e-10;
  int max_applications = 4000;         // of G per solve
  double contour_step_um = 1e-6;       // central difference of the signed contour distance
  double cutoff_relative_step = 1e-3;  // of the Q cutoff's Richardson difference
  // Also the gradients of each axis' peak |u| of the limit's trial (at its sample: one more
  // adjoint solve per axis).
  bool u_peak = false;
};

// dJ/dtheta in the physical units of each parameter.
struct LimitPartials {
  PidGains feedback[2];     // dJ/dkp, dJ/dki, dJ/dkd of each axis' feedback PID
  PidGains learning[2];     // dJ/dkp, dJ/dki, dJ/dkd of each axis' learning gains
  double forgetting = 0.0;  // dJ/df
  double cutoff_hz = 0.0;   // dJ/dfc [per Hz] (0 without a low-pass)
};

struct LimitGradient {
  bool solved = false;                                 // both solves met the tolerance
  std::string message;                                 // why not
  double objective = 0.0;                              // J at the limit [µm]
  double rms_x = 0.0, rms_y = 0.0, rms_contour = 0.0;  // of the limit's trial [µm]
  double u_peak[2] = {0.0, 0.0};                       // its max |u| per axis
  double residual = 0.0;  // the larger relative residual of the four solves
  int applications = 0;   // of G and G^T in total
  Tables learned;         // the limit's tables
  TrialTrace trial;       // the trial applying them (per-sample contour error)
  LimitPartials gradient;
  // With options.u_peak: d max|u| / dtheta of each axis at its peak sample (the gradient of
  // |u(k*)| with k* held: the peak's envelope where it is a single sample).
  LimitPartials u_peak_gradient[2];
  std::size_t u_peak_sample[2] = {0, 0};
};

// The gradient of a singular value sigma = ||G v|| of one axis' lifted iteration at its right
// singular vector v (the 2-norm at the top one, e.g. from Lanczos on G^T G): where sigma is
// simple, dsigma = u^T dG v with u = G v / sigma, and dG v is the derivative of G's trial (zero
// reference, learned signal Phi Q E v) by the same closed-form partials.
struct Norm2Gradient {
  double sigma = 0.0;  // ||G v|| / ||v||
  LimitPartials gradient;
};
Norm2Gradient norm2_gradient(LearningStep& step, int axis, const std::vector<double>& right,
                             const LimitGradientOptions& options = {});

// Whether limit_gradient() applies to this step (and if not, why not in `why`).
bool limit_gradient_applies(const LearningStep& step, std::string* why = nullptr);

// The limit of `step` (solved directly, not by iteration) and the gradient of its objective.
// Throws pdilc::Error where limit_gradient_applies() is false.
LimitGradient limit_gradient(LearningStep& step, const LimitGradientOptions& options = {});

}  // namespace pdilc
