#pragma once
// One axis' feedback loop on the exact path: the ZOH-discretised plant under the PID of
// pdilc/sim/loop.hpp. Immutable; simulations with different references run side by side.
#include <complex>
#include <vector>

#include "pdilc/plants/stage.hpp"
#include "pdilc/plants/zoh.hpp"
#include "pdilc/sim/architecture.hpp"
#include "pdilc/sim/loop.hpp"
#include "pdilc/sim/position_grid.hpp"

namespace pdilc {

struct AxisLoop {
  DiscreteStateSpace plant;
  PidGains pid;
  PidCoefficients coeffs;
  int delay_samples = 0;
  std::string name;  // the axis, for messages

  // Discretises the axis' plant. Throws if the axis is not linear (the exact path cannot
  // integrate saturation or friction: use the CVODE integrator).
  static AxisLoop from_axis(const AxisModel& axis, double ts_s, const std::string& name);
  // Same loop with other feedback gains (the tuner's inner loop: no re-discretisation).
  AxisLoop with_pid(const PidGains& g) const;
};

// Exact simulation of n samples (see run_loop for the arguments).
void simulate_exact(const AxisLoop& loop, const double* r, const double* uff, std::size_t n,
                    double* y, double* u, const Sensor& sensor = {});

// The signals of one axis' run: r and uff in, y and u out (n samples each; uff may be null).
struct AxisRun {
  const double* r;
  const double* uff;
  double* y;
  double* u;
  Sensor sensor{};
};
// PDILC's coupling of a slave to its master within one sample: value = table.at(k, m(k)) with
// m the master's measured output (a's ym, or y without a sensor); the slave's learned signal
// l(k) = value, and in the serial architecture its reference r_pid(k) = ref(k) + value.
struct PositionCoupling {
  PositionTable table;
  double* learned = nullptr;    // receives l(k) (b's uff in the parallel architecture)
  const double* ref = nullptr;  // serial: b's true reference ...
  double* r_pid = nullptr;      // ... and the reference its PID sees (b's r)
};

// Two independent axes in one pass (same results as two simulate_exact calls, faster: the two
// loops' dependency chains overlap). With `coupling`, b's learned signal is looked up from a's
// output sample by sample (same results as simulating a, looking up, then simulating b).
void simulate_exact_pair(const AxisLoop& a_loop, const AxisRun& a, const AxisLoop& b_loop,
                         const AxisRun& b, std::size_t n,
                         const PositionCoupling* coupling = nullptr);

// The closed loop from the learned signal l to the output y as a discrete state space
//   xi(k+1) = A xi(k) + B l(k),  y(k) = C xi(k)   (strictly proper: h(0) = 0)
// over xi = [x; S(k-1); e(k-1); u_p(k-1); u(k-1..k-d)] (S left out without integral action, so
// that no unobservable mode sits on z = 1). Built by probing one step of the loop semantics.
struct LearnedSignalLoop {
  Eigen::MatrixXd A;
  Eigen::VectorXd B;
  Eigen::RowVectorXd C;
  // H(e^{j omega}) = C (e^{j omega} I - A)^{-1} B, omega in rad/sample.
  std::complex<double> response(double omega) const;
  // h(0..n-1): h(k) = C A^{k-1} B, h(0) = 0.
  std::vector<double> impulse_response(std::size_t n) const;
  double spectral_radius() const;  // largest |eigenvalue of A| (closed-loop poles)
};
LearnedSignalLoop learned_signal_loop(const AxisLoop& loop, Architecture architecture);

// Closed-loop discrete-time poles: eigenvalues of the loop's state-transition matrix over the
// state [x; S; e(k-1); u_p(k-1); u(k-1..k-d)].
std::vector<std::complex<double>> closed_loop_poles(const AxisLoop& loop);

struct StabilityReport {
  bool stable = false;
  double max_pole_modulus = 0.0;
  std::vector<std::complex<double>> poles_z;  // discrete poles
  std::string summary() const;                // "stable (max |z| = 0.9991)" or the poles
};
StabilityReport check_stability(const AxisLoop& loop);

}  // namespace pdilc
