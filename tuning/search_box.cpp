#include "pdilc/tuning/search_box.hpp"

#include <cmath>
#include <sstream>

#include "pdilc/analysis/sensitivity.hpp"
#include "pdilc/base/constants.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/sim/architecture.hpp"

namespace pdilc {

BoxScales box_scales(const Stage& stage) {
  BoxScales s;
  for (int a = 0; a < 2; ++a) {
    AxisModel lin = stage.axis(a);
    lin.u_limit.reset();
    lin.friction = Friction{};
    lin.measurement = Measurement{};
    PidGains g = lin.feedback;
    if (!(g.kp > 0.0)) g.kp = 1.0;
    AxisLoop loop = AxisLoop::from_axis(lin, stage.ts_s, Stage::axis_name(a)).with_pid(g);
    // Crossover of |G C| = 1 on a log grid: the loop's bandwidth [rad/s].
    const double ts = stage.ts_s;
    double wc = 0.0;
    const int n = 400;
    for (int i = 0; i <= n; ++i) {
      const double w = 1e-4 * std::pow(kPi / 1e-4, static_cast<double>(i) / n);
      if (std::abs(plant_response(loop, w) * pid_response(loop, w)) >= 1.0) wc = w / ts;
    }
    s.crossover_rad_s[a] = wc;
    const double wref = wc > 0.0 ? wc : 10.0;  // [rad/s]: a fallback without a crossover
    if (!(g.ki > 0.0)) g.ki = 0.1 * g.kp * wref;
    if (!(g.kd > 0.0)) g.kd = g.kp / wref;
    s.feedback[a] = g;
    // The learning scale, over both architectures (the larger bound: either may be searched).
    loop = loop.with_pid(g);
    if (!check_stability(loop).stable) continue;
    double bound = 0.0;
    for (Architecture arch : {Architecture::parallel, Architecture::serial}) {
      const LearnedSignalLoop h = learned_signal_loop(loop, arch);
      double peak = 0.0;
      for (int i = 0; i <= n; ++i)
        peak = std::max(peak, std::abs(h.response(1e-4 * std::pow(kPi / 1e-4, double(i) / n))));
      if (peak > 0.0) bound = std::max(bound, 2.0 / peak);
    }
    if (bound > 0.0 && std::isfinite(bound)) s.learning[a] = std::max(2.0, bound);
  }
  return s;
}

std::string BoundContact::summary() const {
  std::ostringstream os;
  os.precision(4);
  os << name << " = " << value << " at its " << (upper ? "upper" : "lower") << " bound " << bound;
  if (!reason.empty()) os << " (" << reason << ")";
  return os.str();
}

std::vector<BoundContact> at_bounds(const ParameterSpace& space, const TuneCandidate& c,
                                    double tolerance) {
  std::vector<BoundContact> out;
  const std::vector<double> u = space.encode(c);
  std::size_t i = 0;
  for (const auto& p : space.parameters()) {
    if (!p.free) continue;
    const double x = u[i++];
    if (p.upper <= p.lower) continue;
    if (x <= tolerance) out.push_back({p.name, false, candidate_value(c, p.name), p.lower, ""});
    if (x >= 1.0 - tolerance)
      out.push_back({p.name, true, candidate_value(c, p.name), p.upper, ""});
  }
  return out;
}

bool physical_bound(const BoundContact& c) { return c.upper && c.name == "q.forget"; }

double widen_bound(ParameterSpace& space, const BoundContact& contact, double factor) {
  require(factor > 1.0, "widen_bound: factor ", factor, ": expected > 1");
  const ParameterDef p = space.get(contact.name);
  require(p.free, "widen_bound: ", contact.name, " is fixed");
  double lo = p.lower, hi = p.upper;
  if (p.scale == Scale::log) {
    (contact.upper ? hi : lo) = contact.upper ? hi * factor : lo / factor;
  } else {
    const double width = (hi - lo) * (factor - 1.0);
    (contact.upper ? hi : lo) += contact.upper ? width : -width;
    // Q's DC gain stays a gain: widened towards 0, never onto it.
    if (contact.name == "q.forget" && !contact.upper) lo = std::max(lo, 0.01);
  }
  space.set_free(contact.name, lo, hi, p.scale);
  return contact.upper ? hi : lo;
}

}  // namespace pdilc
