#pragma once
// What measurement noise leaves in the error once learning has converged: the stationary
// response of the trial-to-trial map to a noise that is new in every trial.
//
// Per axis, on the LTI equivalent of one trial (long trials: the lifted matrices are Toeplitz
// away from the ends), with the measured output ym = y + n and n white with variance s^2 per
// sample (the encoder's quantum q adds q^2/12, the usual uniform-rounding model):
//   true error       e_j  = e0 - H l_j + T n_j
//   measured error   em_j = e_j - n_j = e0 - H l_j - S n_j
//   update (eq. (19)) l_{j+1} = Q (l_j + L em_j)
// so the learned signal's deviation d_j = l_j - l_inf obeys d_{j+1} = Q(1 - LH) d_j - QLS n_j
// and, n_j being independent of d_j, the stationary spectrum of the true error is
//   Phi_e(w) = s^2 ( |T|^2 + |H|^2 |Q L S|^2 / (1 - |Q (1 - L H)|^2) ),
// S = 1/(1 + G C), T = 1 - S, H the loop from learned signal to output (closed_loop.hpp), L the
// law's symbol (frequency_bound.hpp), Q the filter's response. Its mean over (0, pi) is the
// variance per sample. The first term is the feedback loop's own noise, which no learning
// removes; the second is what the learning feeds through from earlier trials.
//
// The expected converged RMS is then sqrt(limit^2 + variance): the limit's deterministic
// error and the noise are uncorrelated. For the contour error the variances are weighted by
// the path's direction (the contour error is, to first order, the error's component normal to
// the path).
#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/learning/learning_setup.hpp"
#include "pdilc/plants/stage.hpp"
#include "pdilc/sim/closed_loop.hpp"

namespace pdilc {

struct NoiseResponse {
  double sigma_um = 0.0;      // effective noise per sample [µm] (noise and quantisation)
  double feedback_um2 = 0.0;  // variance of the trial's own noise through T [µm^2]
  double learning_um2 = 0.0;  // variance fed through the learning from earlier trials [µm^2]
  bool bounded = true;        // false: |Q(1 - LH)| >= 1 at a frequency away from DC, where
                              // the noise's response grows without bound in a long trial
  double variance_um2() const { return feedback_um2 + learning_um2; }
};

// Effective per-sample noise of a measurement model: sqrt(noise^2 + quantum^2 / 12) [µm].
double effective_noise_um(const Measurement& m);

// The stationary noise response of one axis' learning iteration (`axis` 0 = x, 1 = y) for the
// setup's law (PD-type a, b, lead m and Q; the grid of the time samples), by the midpoint rule
// on `points` frequencies. sigma_um = 0 gives zeros. Model-based laws and CCILC's coupling term
// are not in the formula: for them it is the PD-type law of the axis' own gains.
NoiseResponse noise_response(const AxisLoop& loop, const LearningSetup& setup, int axis,
                             double sigma_um, int points = 4096);

// The path's direction weights (wx, wy), wx + wy = 1: the mean over the samples of the squared
// components of the unit normal, so that the contour error's noise variance is
// wx var_x + wy var_y. Where the reference rests, the nearest moving sample's direction.
struct ContourNoiseWeights {
  double wx = 0.5, wy = 0.5;
};
ContourNoiseWeights contour_noise_weights(const Trajectory& trajectory);

}  // namespace pdilc
