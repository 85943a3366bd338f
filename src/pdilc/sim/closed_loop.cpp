#include "pdilc/sim/closed_loop.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/sim/frequency_response.hpp"

namespace pdilc {
namespace {

// Fixed-size ZOH stepper: the compiler unrolls the N x N update; this is the hot loop of every
// simulation, learning iteration and tuner evaluation.
template <int N>
struct FixedZoh {
  Eigen::Matrix<double, N, N> Ad;
  Eigen::Matrix<double, N, 1> Bd;
  Eigen::Matrix<double, 1, N> C;
  Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero();
  double D;
  explicit FixedZoh(const DiscreteStateSpace& p) : Ad(p.Ad), Bd(p.Bd), C(p.C), D(p.D) {}
  double output() const { return C * x; }
  double feedthrough() const { return D; }
  void step(double u) { x = Ad * x + Bd * u; }
};

struct DynamicZoh {
  const DiscreteStateSpace& p;
  Eigen::VectorXd x, tmp;
  explicit DynamicZoh(const DiscreteStateSpace& plant)
      : p(plant), x(Eigen::VectorXd::Zero(plant.order())), tmp(plant.order()) {}
  double output() const { return p.C * x; }
  double feedthrough() const { return p.D; }
  void step(double u) {
    tmp.noalias() = p.Ad * x;
    x = tmp + p.Bd * u;
  }
};

template <int N>
void run_fixed(const AxisLoop& l, const double* r, const double* uff, std::size_t n, double* y,
               double* u, const Sensor& sensor) {
  FixedZoh<N> plant(l.plant);
  run_loop(plant, l.coeffs, l.delay_samples, r, uff, n, y, u, sensor);
}

// What the controller of a run measures: its sensor's output, else the true output.
const double* measured_output(const AxisRun& r) { return r.sensor.ym ? r.sensor.ym : r.y; }

// The sample-k coupling of PDILC (PositionCoupling), inlined into the pair loop.
struct Coupler {
  const PositionCoupling& c;
  const double* master;
  inline void operator()(std::size_t k) const {
    const double v = c.table.at(k, master[k]);
    c.learned[k] = v;
    if (c.r_pid) c.r_pid[k] = c.ref[k] + v;
  }
};

template <int NA, int NB>
void run_pair_fixed(const AxisLoop& la, const AxisLoop& lb, const AxisRun& a, const AxisRun& b,
                    std::size_t n, const PositionCoupling* coupling) {
  FixedZoh<NA> pa(la.plant);
  FixedZoh<NB> pb(lb.plant);
  LoopState<FixedZoh<NA>> sa{
      pa, la.coeffs, static_cast<std::size_t>(la.delay_samples), a.r, a.uff, a.y, a.u, a.sensor};
  LoopState<FixedZoh<NB>> sb{
      pb, lb.coeffs, static_cast<std::size_t>(lb.delay_samples), b.r, b.uff, b.y, b.u, b.sensor};
  if (coupling)
    run_loop_coupled(sa, sb, n, Coupler{*coupling, measured_output(a)});
  else
    run_loop_pair(sa, sb, n);
}

template <int NA>
bool run_pair_a(const AxisLoop& la, const AxisLoop& lb, const AxisRun& a, const AxisRun& b,
                std::size_t n, const PositionCoupling* coupling) {
  switch (lb.plant.order()) {
    case 1:
      return run_pair_fixed<NA, 1>(la, lb, a, b, n, coupling), true;
    case 2:
      return run_pair_fixed<NA, 2>(la, lb, a, b, n, coupling), true;
    case 3:
      return run_pair_fixed<NA, 3>(la, lb, a, b, n, coupling), true;
    case 4:
      return run_pair_fixed<NA, 4>(la, lb, a, b, n, coupling), true;
    default:
      return false;
  }
}

}  // namespace

void simulate_exact_pair(const AxisLoop& la, const AxisRun& a, const AxisLoop& lb, const AxisRun& b,
                         std::size_t n, const PositionCoupling* coupling) {
  bool done = false;
  switch (la.plant.order()) {
    case 1:
      done = run_pair_a<1>(la, lb, a, b, n, coupling);
      break;
    case 2:
      done = run_pair_a<2>(la, lb, a, b, n, coupling);
      break;
    case 3:
      done = run_pair_a<3>(la, lb, a, b, n, coupling);
      break;
    case 4:
      done = run_pair_a<4>(la, lb, a, b, n, coupling);
      break;
    default:
      break;
  }
  if (done) return;
  // Higher orders: one axis after the other (the coupling needs only a's finished output).
  simulate_exact(la, a.r, a.uff, n, a.y, a.u, a.sensor);
  if (coupling) {
    const Coupler couple{*coupling, measured_output(a)};
    for (std::size_t k = 0; k < n; ++k) couple(k);
  }
  simulate_exact(lb, b.r, b.uff, n, b.y, b.u, b.sensor);
}

namespace {

// The loop's coefficients of a feedback PID, finite (kd = 1e308 at Ts = 1 ms overflows).
PidCoefficients checked_coefficients(const PidGains& g, double ts_s, const std::string& name) {
  const PidCoefficients c = PidCoefficients::from(g, ts_s);
  if (!std::isfinite(c.ce) || !std::isfinite(c.cs) || !std::isfinite(c.cp))
    fail(name, ".feedback (kp = ", g.kp, ", ki = ", g.ki, ", kd = ", g.kd, ") at Ts = ", ts_s,
         " s gives the PID coefficients Kp + Kd/Ts = ", c.ce, ", Ki Ts = ", c.cs,
         ", -Kd/Ts = ", c.cp, ": expected finite coefficients (smaller gains)");
  return c;
}

}  // namespace

AxisLoop AxisLoop::from_axis(const AxisModel& axis, double ts_s, const std::string& name) {
  axis.validate(name);
  require(axis.is_linear(), name,
          ": the exact (ZOH) integrator is for linear plants; this axis has ",
          axis.u_limit ? "actuator saturation (u_limit)" : "friction", ": use --integrator cvode");
  AxisLoop l;
  l.plant = discretize_zoh(to_state_space(axis.plant), ts_s);
  // Coefficients of very different scales (den = [1e-300, 1, 1]) overflow in the normalised
  // form or the matrix exponential.
  require(l.plant.Ad.allFinite() && l.plant.Bd.allFinite() && l.plant.C.allFinite() &&
              std::isfinite(l.plant.D),
          name, ": the plant's zero-order-hold discretisation at Ts = ", ts_s,
          " s is not finite: expected num and den coefficients of moderate scale");
  l.pid = axis.feedback;
  l.coeffs = checked_coefficients(axis.feedback, ts_s, name);
  l.delay_samples = axis.delay_samples;
  l.name = name;
  return l;
}

AxisLoop AxisLoop::with_pid(const PidGains& g) const {
  AxisLoop l = *this;
  l.pid = g;
  l.coeffs = checked_coefficients(g, plant.ts_s, name);
  return l;
}

void simulate_exact(const AxisLoop& l, const double* r, const double* uff, std::size_t n, double* y,
                    double* u, const Sensor& sensor) {
  switch (l.plant.order()) {
    case 1:
      return run_fixed<1>(l, r, uff, n, y, u, sensor);
    case 2:
      return run_fixed<2>(l, r, uff, n, y, u, sensor);
    case 3:
      return run_fixed<3>(l, r, uff, n, y, u, sensor);
    case 4:
      return run_fixed<4>(l, r, uff, n, y, u, sensor);
    default: {
      DynamicZoh plant(l.plant);
      run_loop(plant, l.coeffs, l.delay_samples, r, uff, n, y, u, sensor);
    }
  }
}

LearnedSignalLoop learned_signal_loop(const AxisLoop& l, Architecture arch) {
  const int n = l.plant.order(), d = l.delay_samples;
  // Without integral action the running sum S feeds nothing back; keeping it would put an
  // unobservable mode on z = 1, where (zI - A) is singular although H(1) is finite.
  const bool integral = l.coeffs.cs != 0.0;
  int idx = n;
  const int iS = integral ? idx++ : -1;
  const int ie = idx++, iu = idx++, ib = idx;
  const int dim = ib + d;
  const bool serial = arch == Architecture::serial;
  // One sample of run_loop (pdilc/sim/loop.hpp) with r = l (serial) or u_ff = l (parallel).
  const auto step = [&](const Eigen::VectorXd& xi, double lin, double& y) {
    Eigen::VectorXd next = Eigen::VectorXd::Zero(dim);
    const Eigen::VectorXd x = xi.head(n);
    y = l.plant.C.dot(x) + l.plant.D * xi(iu);
    const double e = (serial ? lin : 0.0) - y;
    const double S = integral ? xi(iS) + e : 0.0;
    double u = l.coeffs.ce * e + l.coeffs.cs * S + l.coeffs.cp * xi(ie);
    if (!serial) u += lin;
    const double up = d == 0 ? u : xi(ib + d - 1);
    next.head(n) = l.plant.Ad * x + l.plant.Bd * up;
    if (integral) next(iS) = S;
    next(ie) = e;
    next(iu) = up;
    if (d > 0) {
      next(ib) = u;
      for (int i = 1; i < d; ++i) next(ib + i) = xi(ib + i - 1);
    }
    return next;
  };
  LearnedSignalLoop s;
  s.A.resize(dim, dim);
  double y = 0.0;
  for (int j = 0; j < dim; ++j) s.A.col(j) = step(Eigen::VectorXd::Unit(dim, j), 0.0, y);
  s.B = step(Eigen::VectorXd::Zero(dim), 1.0, y);
  s.C = Eigen::RowVectorXd::Zero(dim);
  s.C.head(n) = l.plant.C;
  s.C(iu) = l.plant.D;
  return s;
}

std::complex<double> LearnedSignalLoop::response(double omega) const {
  return FrequencyResponse(A, B, C)(omega);
}

std::vector<double> LearnedSignalLoop::impulse_response(std::size_t n) const {
  std::vector<double> h(n, 0.0);
  Eigen::VectorXd x = B, t(B.size());
  for (std::size_t k = 1; k < n; ++k) {
    h[k] = C.dot(x);
    t.noalias() = A * x;
    x.swap(t);
  }
  return h;
}

double LearnedSignalLoop::spectral_radius() const {
  if (A.rows() == 0) return 0.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

std::vector<std::complex<double>> closed_loop_poles(const AxisLoop& l) {
  // The unforced loop's state transition (the learned-signal entry does not change A).
  const Eigen::MatrixXd A = learned_signal_loop(l, Architecture::parallel).A;
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  std::vector<std::complex<double>> poles;
  for (int i = 0; i < A.rows(); ++i) poles.push_back(es.eigenvalues()(i));
  return poles;
}

StabilityReport check_stability(const AxisLoop& loop) {
  StabilityReport rep;
  rep.poles_z = closed_loop_poles(loop);
  for (const auto& p : rep.poles_z)
    rep.max_pole_modulus = std::max(rep.max_pole_modulus, std::abs(p));
  rep.stable = rep.max_pole_modulus < 1.0;
  return rep;
}

std::string StabilityReport::summary() const {
  std::ostringstream os;
  os.precision(8);
  if (stable) {
    os << "stable (largest closed-loop pole |z| = " << max_pole_modulus << ")";
  } else {
    os << "unstable closed loop: largest pole |z| = " << max_pole_modulus
       << "; poles z = " << format_complex_list(poles_z);
  }
  return os.str();
}

}  // namespace pdilc
