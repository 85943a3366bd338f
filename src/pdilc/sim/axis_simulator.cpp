#include "pdilc/sim/axis_simulator.hpp"

#include <cmath>

#include "pdilc/base/enum_names.hpp"

namespace pdilc {

namespace {
constexpr EnumName<Integrator> kIntegratorNames[] = {{Integrator::exact, "exact"},
                                                     {Integrator::cvode, "cvode"}};
}  // namespace

Integrator parse_integrator(const std::string& name) {
  return enum_from_name(kIntegratorNames, name, "--integrator");
}

const char* to_string(Integrator i) { return enum_name(kIntegratorNames, i); }

namespace {
// The linear part of an axis (saturation and friction removed), for stability and analysis.
AxisModel linear_part(AxisModel a) {
  a.u_limit.reset();
  a.friction = Friction{};
  return a;
}

void require_stable(const AxisLoop& loop, const PidGains& g, const std::string& name) {
  const auto stab = check_stability(loop);
  require(stab.stable, name, ": feedback PID (kp = ", g.kp, ", ki = ", g.ki, ", kd = ", g.kd,
          ") gives an ", stab.summary(), ": choose other feedback gains");
}
}  // namespace

void require_stable_loop(const AxisModel& axis, double ts_s, const std::string& name) {
  axis.validate(name);
  require_stable(AxisLoop::from_axis(linear_part(axis), ts_s, name), axis.feedback, name);
}

AxisSimulator::AxisSimulator(const AxisModel& axis, double ts_s, Integrator integrator,
                             const std::string& name, const CvodeOptions& cvode)
    : axis_(axis), integrator_(integrator), ts_s_(ts_s), name_(name), cvode_(cvode) {
  axis.validate(name);
  if (integrator == Integrator::exact) {
    loop_ = AxisLoop::from_axis(axis, ts_s, name);
  } else {
    cvode.validate();
    loop_ = AxisLoop::from_axis(linear_part(axis), ts_s, name);
  }
  require_stable(loop_, axis.feedback, name);
}

AxisSimulator AxisSimulator::with_feedback(const PidGains& g) const {
  AxisSimulator s = *this;
  s.axis_.feedback = g;
  s.loop_ = loop_.with_pid(g);
  require_stable(s.loop_, g, name_);
  return s;
}

void AxisSimulator::run(const double* r, const double* uff, std::size_t n, double* y, double* u,
                        const Sensor& sensor) const {
  if (integrator_ == Integrator::exact)
    simulate_exact(loop_, r, uff, n, y, u, sensor);
  else
    simulate_cvode(axis_, ts_s_, r, uff, n, y, u, cvode_, sensor);
}

}  // namespace pdilc
