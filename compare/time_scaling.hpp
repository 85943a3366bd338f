#pragma once
// A feed override: the same contour run at another speed, constant (override:F) or turned by
// the operator during the move (override-profile:F1:...:Fn). Both are one time warp: sample k of
// the overridden trajectory is the nominal one at the fractional sample s[k], with s advanced by
// the override F per sample (s[k+1] = s[k] + F(s[k]); a constant F gives s[k] = k F exactly),
// its geometry unchanged. A learned table follows the way its controller indexes it: a
// time-indexed table (TDILC, CCILC) is either played by sample index as learned (the controller
// does not know the override) or resampled with the warp (the best a time-indexed table can
// do); PDILC's table is indexed by the master's position (its rests by the sample count since
// the trial started and since the master arrived) and is used as it is, on its setup carried
// over (carry_over()).
#include <cstddef>
#include <string>
#include <vector>

#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/learning/learning_step.hpp"

namespace pdilc {

// v at the fractional index s >= 0: linear between v[floor(s)] and the next sample, v[i]
// exactly at an integer s, and the last sample beyond the end. v must not be empty.
double value_at_fraction(const std::vector<double>& v, double s);

// The override of a profile (n >= 2 values, each > 0 and finite) at the fraction `path` of the
// master's travel: piecewise linear through profile[i] at i / (n - 1), clamped to [0, 1]; a
// profile of equal values is that value exactly.
double profile_factor(const std::vector<double>& profile, double path);

// The warp of `nominal` under the override profile: s[0] = 0, s[k+1] = s[k] + F(s[k]), F the
// profile at the fraction of the master's travel (axis `master` of the nominal reference) at
// s[k], while s[k] <= N - 1 (the last sample of the nominal trajectory, to 1e-9 F). The rests
// before and after the motion run at F1 and Fn. Computed as s[k] = k F1 + sum_j (F(s[j]) - F1),
// so that a constant profile F is k F bit for bit (floor((N - 1) / F) + 1 samples).
std::vector<double> feed_override_warp(const Trajectory& nominal,
                                       const std::vector<double>& profile, int master = 0);

// The trajectory at the warp's fractional samples: t[k] = k Ts, x and y interpolated, y = f(x)
// on a built-in contour (the polyline through the samples otherwise, which linear interpolation
// stays on), a sample of the nominal one kept as it is. `what` is appended to the description.
Trajectory warp_trajectory(const Trajectory& nominal, const std::vector<double>& warp,
                           const std::string& what);

// The trajectory under the override profile (feed_override_warp, then warp_trajectory; the
// warp into `*warp` if given).
Trajectory override_trajectory(const Trajectory& nominal, const std::vector<double>& profile,
                               int master = 0, std::vector<double>* warp = nullptr);

// The trajectory at `factor` x its speed (factor > 0): the profile {factor, factor}.
// factor = 1 reproduces every sample exactly.
Trajectory scale_trajectory_time(const Trajectory& trajectory, double factor);

// How a time-indexed controller applies its learned table on an overridden trajectory.
enum class TimeTablePlay {
  resampled,  // entry s[k] (interpolated) at sample k: it knows the override profile
  played      // entry min(k, N - 1) at sample k: it does not (the last entry held)
};
const char* to_string(TimeTablePlay play);

// The tables `learned` (of setup `from`) as the controller of setup `to` (the same controller
// resolved on the overridden trajectory, whose warp is `warp`) applies them: time-indexed
// tables resampled or played (`play`; `warp` of to.table_size() entries); PDILC's tables copied
// (`to` must be `from` carried over: throws otherwise; `play` does not apply).
Tables transfer_tables(const LearningSetup& from, const LearningSetup& to, const Tables& learned,
                       const std::vector<double>& warp,
                       TimeTablePlay play = TimeTablePlay::resampled);

}  // namespace pdilc
