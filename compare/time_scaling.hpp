#pragma once
// A feed-rate override: the same contour run at F times the speed it was learned at. The
// trajectory's time axis is scaled by 1/F (sample k of the new trajectory is the old one at the
// fractional sample k F), its geometry unchanged; a learned table follows the way the controller
// indexes it: a time-indexed table (TDILC, CCILC) is resampled onto the scaled time axis, what a
// controller with a feed-rate override does with it, while PDILC's table is indexed by the
// master's position (its rests by the sample count since the trial started and since the
// master arrived) and is used as it is, on its setup carried over (carry_over()).
#include <cstddef>
#include <vector>

#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/learning/learning_step.hpp"

namespace pdilc {

// v at the fractional index s >= 0: linear between v[floor(s)] and the next sample, v[i]
// exactly at an integer s, and the last sample beyond the end. v must not be empty.
double value_at_fraction(const std::vector<double>& v, double s);

// out[k] = value_at_fraction(v, k * factor), k < n_out.
std::vector<double> resample_time(const std::vector<double>& v, double factor, std::size_t n_out);

// Samples of a trajectory of n samples at `factor` x its speed: floor((n - 1) / factor) + 1.
std::size_t scaled_length(std::size_t n, double factor);

// The trajectory at `factor` x its speed (factor > 0): x and t resampled, y = f(x) on a
// built-in contour (the polyline through the samples otherwise, which linear interpolation
// stays on). factor = 1 reproduces every sample exactly.
Trajectory scale_trajectory_time(const Trajectory& trajectory, double factor);

// The tables `learned` (of setup `from`) as the controller of setup `to` (the same controller
// resolved on the trajectory at `factor` x the speed) applies them: time-indexed tables
// resampled; PDILC's tables copied (`to` must be `from` carried over: throws otherwise).
Tables transfer_tables(const LearningSetup& from, const LearningSetup& to, const Tables& learned,
                       double factor);

}  // namespace pdilc
