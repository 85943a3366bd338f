#pragma once
// The long paths of the scaling benchmark (docs/performance.md, "Scaling with the trial length"):
// a smooth-step master x (rest, ramp, cruise, ramp, rest) and a sine slave y = H sin(2 pi x / W),
// at one cruise speed for every duration, so that a longer trial is the same motion with more
// periods of the sine and only N changes. bench/make_long_path.py writes the same path as a CSV
// for the CLI (`pdilc analyze --trajectory FILE.csv`).
#include <cmath>
#include <memory>
#include <sstream>

#include "pdilc/base/constants.hpp"
#include "pdilc/geometry/contour_shape.hpp"
#include "pdilc/geometry/trajectory.hpp"

namespace pdilc::bench {

class SineShape final : public GraphShape {
 public:
  SineShape(double length_um, double height_um, double wavelength_um)
      : length_(length_um), height_(height_um), k_(2.0 * kPi / wavelength_um) {}
  GraphPoint eval(double x) const override {
    return {height_ * std::sin(k_ * x), height_ * k_ * std::cos(k_ * x),
            -height_ * k_ * k_ * std::sin(k_ * x)};
  }
  double x_begin() const override { return 0.0; }
  double x_end() const override { return length_; }
  std::string describe() const override {
    std::ostringstream os;
    os << "sine of " << height_ << " um over " << length_ << " um";
    return os.str();
  }

 private:
  double length_, height_, k_;  // [µm], [µm], [rad/µm]
};

// `seconds` of trajectory at ts_s (6 s at 1 kHz: 6001 samples): 0.5 s rests, 0.5 s ramps,
// 40 µm/s cruise, y = 50 sin(2 pi x / 90 µm).
inline Trajectory long_path(double seconds, double ts_s) {
  MotionProfile m;
  m.dwell_s = 0.5;
  m.accel_time_s = 0.5;
  m.speed_um_s = 40.0;
  m.length_um = m.speed_um_s * (seconds - 2.0 * m.dwell_s - m.accel_time_s);
  return make_graph_trajectory("long path", std::make_shared<SineShape>(m.length_um, 50.0, 90.0), m,
                               ts_s);
}

}  // namespace pdilc::bench
