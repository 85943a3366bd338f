#pragma once
// A trial measured on the machine, as `pdilc learn` reads it: the positions of both axes at
// every servo period of one trial, and optionally the commanded positions the motion planner
// produced. Two formats:
//  - the HAL record the export's recording writes (sim/hal_record.txt, read_hal_record():
//    halsampler -t lines "k pos_x pos_y u_x u_y", each value times 2^100), positions in the
//    export's machine unit;
//  - a CSV "t,x,y" or "t,x,y,x_ref,y_ref" [s, µm] at the config's sample time.
// Either way the trial must have the config's trajectory's length; every problem is one line
// naming the file, the line (or sample) and what was expected.
#include <cstddef>
#include <string>
#include <vector>

#include "pdilc/geometry/trajectory.hpp"

namespace pdilc {

struct MeasuredTrial {
  std::string path;
  std::vector<double> y[2];    // measured positions x, y [µm], sample k at t = k Ts
  std::vector<double> ref[2];  // commanded positions [µm] (empty: the record has none)
  std::vector<int> lines;      // file line of each sample (for messages)
  bool has_reference() const { return !ref[0].empty(); }
  std::size_t size() const { return y[0].size(); }
};

// Reads RECORD for a trial of `trajectory` (its length and sample time): the HAL record (the
// first non-comment line does not start with "t") with positions in the unit of `um_per_unit`
// µm, else the CSV.
MeasuredTrial read_measured_trial(const std::string& path, const Trajectory& trajectory,
                                  double um_per_unit);

// Throws unless the record's commanded positions follow `trajectory` within `tolerance_um`,
// naming the largest deviation, its axis and its sample and line. Nothing for a record without
// them.
void require_reference_matches(const MeasuredTrial& m, const Trajectory& trajectory,
                               double tolerance_um);

// The deviation that check allows by default [µm]: 1e-6 of the larger axis travel of the
// trajectory, at least 1 nm (a planner's rounding, not a different path).
double default_reference_tolerance_um(const Trajectory& trajectory);

}  // namespace pdilc
