#pragma once
// The search box: its default derived from the stage, and what the search's answer says of it
// afterwards (which parameters ended on a bound, and widening a bound that limited the optimum).
#include <string>
#include <vector>

#include "pdilc/tuning/parameter_space.hpp"

namespace pdilc {

// The stage's scales the default box is built on: per axis the starting PID (the stage's gains;
// a zero ki or kd from kp and the loop's crossover), and the learning gain that puts the
// learning law's loop gain |a H| at 2 where |H| peaks (a larger one cannot converge
// monotonically on an LTI loop: |1 - a H| > 1 there).
struct BoxScales {
  PidGains feedback[2];
  double learning[2] = {2.0, 2.0};     // |learn.kp| bound
  double crossover_rad_s[2] = {0, 0};  // of the starting loop (0: not found)
};
BoxScales box_scales(const Stage& stage);

// A free parameter that ended within `tolerance` (in its unit-cube coordinate) of a bound.
struct BoundContact {
  std::string name;
  bool upper = false;  // the upper bound (else the lower)
  double value = 0.0, bound = 0.0;
  // What stops the optimum there (a constraint beyond the bound, the objective rising, or a
  // physical limit such as q.forget = 1), once the tuner has probed it; empty: not probed.
  std::string reason;
  std::string summary() const;  // "fb.y.kp = 59.9 at its upper bound 60"
};
std::vector<BoundContact> at_bounds(const ParameterSpace& space, const TuneCandidate& c,
                                    double tolerance = 0.01);

// Widens the contacted bound: a log scale by `factor`, a linear one by `factor` - 1 times its
// width (a lower bound of a log scale stays > 0). Returns the new bound.
double widen_bound(ParameterSpace& space, const BoundContact& contact, double factor);

// The bounds that are limits of the controller, not of the search (q.forget's upper bound 1:
// a Q that amplifies): never widened.
bool physical_bound(const BoundContact& contact);

}  // namespace pdilc
