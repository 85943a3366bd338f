#include "pdilc/geometry/trajectory.hpp"

#include <cmath>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/io/csv.hpp"

namespace pdilc {

void MotionProfile::validate(const std::string& where) const {
  require(std::isfinite(length_um) && length_um > 0.0, where, ".length_um = ", length_um,
          ": expected > 0");
  require(std::isfinite(speed_um_s) && speed_um_s > 0.0, where, ".speed_um_s = ", speed_um_s,
          ": expected > 0");
  require(std::isfinite(accel_time_s) && accel_time_s > 0.0, where,
          ".accel_time_s = ", accel_time_s, ": expected > 0");
  require(std::isfinite(dwell_s) && dwell_s >= 0.0, where, ".dwell_s = ", dwell_s,
          ": expected >= 0");
  require(speed_um_s * accel_time_s <= length_um, where,
          ": the two ramps cover speed*accel_time = ", speed_um_s * accel_time_s,
          " µm, more than length_um = ", length_um, ": expected a lower speed or a shorter ramp");
}

double MotionProfile::duration_s() const {
  const double cruise = (length_um - speed_um_s * accel_time_s) / speed_um_s;
  return 2.0 * dwell_s + 2.0 * accel_time_s + cruise;
}

void MotionProfile::eval(double t, double& x, double& v, double& a) const {
  const double V = speed_um_s, Ta = accel_time_s;
  const double ramp = 0.5 * V * Ta;  // distance covered by one ramp
  const double cruise = (length_um - V * Ta) / V;
  // Ramp up from rest: v = V (3s^2 - 2s^3), x = V Ta (s^3 - s^4/2), s = tau/Ta.
  const auto up = [&](double tau, double& xx, double& vv, double& aa) {
    const double s = tau / Ta;
    xx = V * Ta * (s * s * s - 0.5 * s * s * s * s);
    vv = V * (3.0 * s * s - 2.0 * s * s * s);
    aa = V * (6.0 * s - 6.0 * s * s) / Ta;
  };
  double tau = t - dwell_s;
  if (tau <= 0.0) {
    x = 0.0, v = 0.0, a = 0.0;
  } else if (tau < Ta) {
    up(tau, x, v, a);
  } else if (tau < Ta + cruise) {
    x = ramp + V * (tau - Ta), v = V, a = 0.0;
  } else if (tau < 2.0 * Ta + cruise) {
    // Mirror image of the ramp up, measured back from the end of the move.
    up(2.0 * Ta + cruise - tau, x, v, a);
    x = length_um - x;
    a = -a;
  } else {
    x = length_um, v = 0.0, a = 0.0;
  }
}

// Calibrated by examples/calibrate_trajectories.cpp against the paper's feedback-only rows
// (Table II for the triangle, Table IV for the parabola), with 0.2 s ramps and 0.1 s of rest at
// each end; values rounded to four significant digits (docs/trajectories.md).
TriangleSpec default_triangle_spec() {
  TriangleSpec s;
  s.motion.length_um = 172.1;
  s.motion.speed_um_s = 30.16;
  s.motion.accel_time_s = 0.2;
  s.motion.dwell_s = 0.1;
  s.height_um = 81.22;
  s.round_um = 8.6;  // 5% of the length
  return s;
}

ParabolaSpec default_parabola_spec() {
  ParabolaSpec s;
  s.motion.length_um = 153.5;
  s.motion.speed_um_s = 43.39;
  s.motion.accel_time_s = 0.2;
  s.motion.dwell_s = 0.1;
  s.height_um = 106.8;
  return s;
}

Trajectory make_graph_trajectory(const std::string& name, std::shared_ptr<const GraphShape> shape,
                                 const MotionProfile& motion, double ts_s) {
  require(std::isfinite(ts_s) && ts_s > 0.0, "ts_s = ", ts_s, ": expected a sample period > 0 [s]");
  motion.validate(name + ".motion");
  Trajectory tr;
  tr.name = name;
  tr.ts_s = ts_s;
  tr.shape = shape;
  std::ostringstream what;
  what << name << " at ts_s = " << ts_s << " s (" << motion.duration_s() << " s long)";
  const std::size_t n = require_size(std::floor(motion.duration_s() / ts_s + 1e-9) + 1.0,
                                     kMaxTrialSamples, kBytesPerTrialSample, what.str(), "samples");
  tr.t.resize(n), tr.x.resize(n), tr.y.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    double x, v, a;
    tr.t[k] = static_cast<double>(k) * ts_s;
    motion.eval(tr.t[k], x, v, a);
    tr.x[k] = x;
    tr.y[k] = shape->eval(x).f;
  }
  std::ostringstream os;
  os << shape->describe() << "; master: " << motion.length_um << " µm at " << motion.speed_um_s
     << " µm/s cruise, " << motion.accel_time_s << " s smooth ramps, " << motion.dwell_s
     << " s rest at each end; " << n << " samples (" << tr.t.back() << " s)";
  tr.description = os.str();
  return tr;
}

Trajectory make_triangle(double ts_s, const TriangleSpec& s) {
  return make_graph_trajectory(
      "triangle", make_triangle_shape(s.motion.length_um, s.height_um, s.round_um), s.motion, ts_s);
}

Trajectory make_parabola(double ts_s, const ParabolaSpec& s) {
  return make_graph_trajectory("parabola", make_parabola_shape(s.motion.length_um, s.height_um),
                               s.motion, ts_s);
}

Trajectory load_trajectory_csv(const std::string& path, double ts_s) {
  return parse_trajectory_csv(read_file(path), path, ts_s);
}

Trajectory parse_trajectory_csv(const std::string& text, const std::string& path, double ts_s) {
  const auto csv = parse_numeric_csv(text, path, {"t", "x", "y"});
  require_size(static_cast<double>(csv.rows()), kMaxTrialSamples, kBytesPerTrialSample, path,
               "samples");
  require_uniform_time(csv, path, ts_s, 10);
  for (std::size_t j = 1; j < 3; ++j)
    for (std::size_t i = 0; i < csv.rows(); ++i)
      if (!(std::abs(csv.columns[j][i]) <= kMaxPositionUm))
        fail(path, ":", csv.lines[i], ": column ", csv.names[j], ": ", csv.columns[j][i],
             " µm: expected a position within +-", kMaxPositionUm,
             " µm (1 km; positions are in µm)");
  Trajectory tr;
  tr.name = path;
  tr.ts_s = ts_s;
  tr.t = csv.columns[0];
  tr.x = csv.columns[1];
  tr.y = csv.columns[2];
  // The contour is the polyline through the samples: it needs at least one segment.
  bool moves = false;
  for (std::size_t i = 1; i < tr.size() && !moves; ++i)
    moves = tr.x[i] != tr.x[0] || tr.y[i] != tr.y[0];
  require(moves, path, ": the trajectory never moves: expected a contour of non-zero length");
  std::ostringstream os;
  os << "CSV trajectory " << path << ": " << tr.size() << " samples (" << tr.t.back() - tr.t.front()
     << " s), contour = polyline through the samples";
  tr.description = os.str();
  return tr;
}

Trajectory make_trajectory(const std::string& name, double ts_s) {
  if (name == "triangle") return make_triangle(ts_s);
  if (name == "parabola") return make_parabola(ts_s);
  return load_trajectory_csv(name, ts_s);
}

}  // namespace pdilc
