#pragma once
// Reference trajectories: the paper's triangle and parabola (x is the master and moves
// monotonically, y = f(x)), or any CSV "t,x,y" sampled at the stage's Ts.
#include <memory>
#include <string>
#include <vector>

#include "pdilc/geometry/contour_shape.hpp"

namespace pdilc {

struct Trajectory {
  std::string name;         // "triangle", "parabola", or the CSV path
  std::string description;  // dimensions and timing, for reports
  double ts_s = 1e-3;       // sample period [s]
  std::vector<double> t;    // [s]
  std::vector<double> x;    // master reference [µm]
  std::vector<double> y;    // slave reference [µm]
  // Analytic contour y = f(x) of the built-in trajectories; null for a CSV trajectory, whose
  // contour is the polyline through its samples.
  std::shared_ptr<const GraphShape> shape;
  std::size_t size() const { return t.size(); }
};

// Rest-to-rest master motion over `length_um`: dwell, a velocity ramp 0 -> speed over
// accel_time_s shaped by the cubic smooth step 3s^2 - 2s^3 (so acceleration is continuous and
// zero at both ends of the ramp), cruise, the mirror-image ramp down, dwell.
struct MotionProfile {
  double length_um = 2000.0;  // master travel [µm]
  double speed_um_s = 200.0;  // cruise speed [µm/s]
  double accel_time_s = 1.0;  // duration of each velocity ramp [s]
  double dwell_s = 0.5;       // rest before and after the move [s]
  void validate(const std::string& where) const;
  double duration_s() const;  // whole trajectory [s]
  // Position, velocity and acceleration at time t [µm, µm/s, µm/s^2].
  void eval(double t, double& x, double& v, double& a) const;
};

// The built-in scenarios' dimensions (docs/trajectories.md explains how they were calibrated
// against the paper's feedback-only rows).
struct TriangleSpec {
  MotionProfile motion;
  double height_um = 1000.0;  // apex height above the ends [µm]
  double round_um = 50.0;     // apex rounded over |x - L/2| < round_um [µm]
};
struct ParabolaSpec {
  MotionProfile motion;
  double height_um = 1000.0;  // vertex height [µm]
};
TriangleSpec default_triangle_spec();
ParabolaSpec default_parabola_spec();

Trajectory make_triangle(double ts_s, const TriangleSpec& spec = default_triangle_spec());
Trajectory make_parabola(double ts_s, const ParabolaSpec& spec = default_parabola_spec());
// Samples y = f(x(t)) of a graph shape along a master profile.
Trajectory make_graph_trajectory(const std::string& name, std::shared_ptr<const GraphShape> shape,
                                 const MotionProfile& motion, double ts_s);

// The largest position a trajectory may hold [µm]: 1 km, beyond the travel of any stage. The
// loop's errors, their squares summed over a trial and the learning updates must stay finite:
// at 1e308 µm they overflow (reported as a divergence, or a Q filter's failure, with no line).
constexpr double kMaxPositionUm = 1e9;

// Reads "t,x,y" (s, µm, µm), uniform at ts_s, at least 10 rows, every |x|, |y| <= kMaxPositionUm;
// errors name file, line and column.
Trajectory load_trajectory_csv(const std::string& path, double ts_s);
// The same from the file's text; `path` names it in messages.
Trajectory parse_trajectory_csv(const std::string& text, const std::string& path, double ts_s);
// "triangle", "parabola", or a CSV path.
Trajectory make_trajectory(const std::string& name_or_path, double ts_s);

}  // namespace pdilc
