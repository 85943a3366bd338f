#pragma once
// Trajectories shared by the benchmarks.
#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/plants/stage.hpp"

namespace pdilc::bench {

// A triangle of exactly 6000 samples (the goals' size): the built-in one, shortened.
inline Trajectory triangle_6000(const Stage& st) {
  TriangleSpec s = default_triangle_spec();
  s.motion.length_um = 172.1 * (5999.0 - 200.0 - 400.0) / (6106.0 - 200.0 - 400.0);
  return make_triangle(st.ts_s, s);
}

}  // namespace pdilc::bench
