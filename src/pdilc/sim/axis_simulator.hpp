#pragma once
// One axis' closed loop on the chosen integrator: the exact ZOH path (linear plants) or SUNDIALS
// CVODE (any plant, including saturation and friction). Immutable after construction; run() is
// const and thread-safe, so the tuner can run many trials at once.
#include <optional>
#include <string>

#include "pdilc/plants/stage.hpp"
#include "pdilc/sim/closed_loop.hpp"
#include "pdilc/sim/cvode_plant.hpp"

namespace pdilc {

enum class Integrator { exact, cvode };
Integrator parse_integrator(const std::string& name);  // "exact" | "cvode"
const char* to_string(Integrator i);

// The stability check of every simulation, for callers that do not simulate (export): throws
// pdilc::Error "NAME: feedback PID (kp = ..., ki = ..., kd = ...) gives an unstable closed loop:
// ...: choose other feedback gains" unless the (linearised) closed loop of `axis` at `ts_s` is
// stable. AxisSimulator's constructor runs the same check.
void require_stable_loop(const AxisModel& axis, double ts_s, const std::string& name);

class AxisSimulator {
 public:
  // Throws pdilc::Error if the axis is invalid, if the exact path is asked for a nonlinear
  // axis, or if the (linearised) closed loop is unstable: the message names the axis and
  // lists the closed-loop poles.
  AxisSimulator(const AxisModel& axis, double ts_s, Integrator integrator, const std::string& name,
                const CvodeOptions& cvode = {});

  // The same axis under other feedback gains, without re-discretising the plant (the tuner's
  // inner loop). Throws like the constructor if that closed loop is unstable.
  AxisSimulator with_feedback(const PidGains& gains) const;

  // r: what the PID sees [µm]; uff: added to the PID output (nullptr: none); y, u: n samples.
  // sensor: the encoder model (pdilc/sim/loop.hpp); default: the controller sees y.
  void run(const double* r, const double* uff, std::size_t n, double* y, double* u,
           const Sensor& sensor = {}) const;

  const AxisModel& axis() const { return axis_; }
  const AxisLoop& linear_loop() const { return loop_; }  // the ZOH loop (linear part)
  Integrator integrator() const { return integrator_; }
  double ts_s() const { return ts_s_; }
  const std::string& name() const { return name_; }

 private:
  AxisModel axis_;
  AxisLoop loop_;
  Integrator integrator_;
  double ts_s_;
  std::string name_;
  CvodeOptions cvode_;
};

}  // namespace pdilc
