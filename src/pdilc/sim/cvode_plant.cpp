#include "pdilc/sim/cvode_plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "pdilc/base/error.hpp"
#include "pdilc/plants/transfer_function.hpp"
#include "pdilc/sim/detail/sundials_handles.hpp"
#include "pdilc/sim/loop.hpp"

namespace pdilc {

void CvodeOptions::validate() const {
  require(std::isfinite(rtol) && rtol >= 0.0 && rtol < 1.0, "cvode.rtol = ", rtol,
          ": expected a relative tolerance 0 <= rtol < 1");
  require(std::isfinite(atol) && atol > 0.0, "cvode.atol = ", atol,
          ": expected an absolute tolerance > 0 [state units]");
  require(max_steps >= 1, "cvode.max_steps = ", max_steps,
          ": expected >= 1 internal steps per sample");
  require(max_frame_degree >= 0 && max_frame_degree <= kMaxFrameDegree,
          "cvode.max_frame_degree = ", max_frame_degree, ": expected an integer in [0, ",
          kMaxFrameDegree, "]");
}

namespace {

using namespace sundials;  // NOLINT: the handles and checks of this file

constexpr int kContinueMaxErrTestFails = 50;

// One axis' continuous plant in the controllable canonical realisation of to_state_space(),
// stepped sample by sample for run_loop (pdilc/sim/loop.hpp's Plant concept).
//
// Method: BDF with a dense Newton solver and the analytic Jacobian. The plants have 2-6 states,
// so a dense LU per sample costs next to nothing, and Newton stays efficient when the problem is
// stiff: tanh friction with a small smoothing velocity has a Jacobian entry coulomb /
// smoothing_velocity, and identified plants can have poles far above 1/Ts, where Adams with
// fixed-point iteration would have to cut its step to converge. In the local frame below CVODE
// mostly takes one order-1 step per sample, where BDF1 and Adams-Moulton-1 are the same formula,
// so Adams' high orders buy nothing here (prototype: Adams + fixed point 0.74 µs, BDF + Newton
// 1.0 µs a sample on the paper's plants; docs/integrators.md).
//
// Stepping (docs/integrators.md, "Stepping"): at a sample instant only the held input changes,
// and it makes dx/dt jump. A multistep method cannot keep its history across that kink: kept
// (CVodeSetStopTime only), the history fails the error test 5-6 times a sample (20 steps,
// 18-20 µs a sample, and CV_ERR_FAILURE within 62 samples at CVODE's default of 7 failures);
// re-initialised on x (CVodeReInit), CVODE restarts at order 1 with h ~ 3e-6 s (15-17 steps,
// 11-13 µs). Both waste work on the smooth part of the motion, which is known in advance:
// within a sample u is held and x(t_k + tau) has the Taylor expansion
//   x_k + tau f + tau^2/2 J f + ...,   f = f(x_k), J = df/dx(x_k)   (exact for a linear plant).
// So every sample CVODE is re-initialised at tau = 0 on the deviation z(tau) = x(t_k + tau) -
// p(tau) from that polynomial p (degree q <= max_frame_degree, cut where the series stops
// converging), with z(0) = 0 and
//   dz/dtau = f(p(tau) + z) - p'(tau),
// an ODE exactly equivalent to the plant's. Its solution is tiny and smooth, so one order-1 step
// of h = Ts usually passes the error test; when it does not (friction curvature), CVODE simply
// takes more steps (measured: 1 step and ~1.2 µs a sample on the paper's linear plants, 1.7
// steps and ~1.7 µs with friction and saturation). The error weights are those of x = p + z,
// so the tolerances mean what they mean for the plain formulation. With q = 0 this is the plain
// per-sample CVodeReInit. Restarting at tau = 0 each sample also keeps the stop time at Ts
// (tout == tstop in CV_NORMAL, the pattern of the stop-time bug fixed in SUNDIALS 6.6.1) on a
// fresh problem: nothing carries over from one sample to the next but x.
class CvodeAxisPlant {
 public:
  CvodeAxisPlant(const AxisModel& axis, double ts_s, const CvodeOptions& opt,
                 detail::CvodeStepping stepping)
      : ts_(ts_s), opt_(opt), stepping_(stepping) {
    const ContinuousStateSpace ss = to_state_space(axis.plant);
    n_ = ss.order();
    const auto un = static_cast<std::size_t>(n_);
    A_.resize(un * un);
    B_.resize(un);
    C_.resize(un);
    CA_.assign(un, 0.0);
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < n_; ++j) A_[idx(i, j)] = ss.A(i, j);
      B_[static_cast<std::size_t>(i)] = ss.B(i);
      C_[static_cast<std::size_t>(i)] = ss.C(i);
    }
    const Eigen::RowVectorXd ca = ss.C * ss.A;
    for (int j = 0; j < n_; ++j) CA_[static_cast<std::size_t>(j)] = ca(j);
    D_ = ss.D;
    u_limit_ = axis.u_limit ? *axis.u_limit : std::numeric_limits<double>::infinity();
    friction_ = axis.friction;
    has_friction_ = friction_.active();
    x_.assign(un, 0.0);
    xs_.assign(un, 0.0);
    fs_.assign(un, 0.0);
    frame_.assign(un * (CvodeOptions::kMaxFrameDegree + 1), 0.0);

    ctx_ = make_context();
    z_.reset(check_ptr(N_VNew_Serial(n_, ctx_.get()), "N_VNew_Serial"));
    N_VConst(0.0, z_.get());
    mem_.reset(check_ptr(CVodeCreate(CV_BDF, ctx_.get()), "CVodeCreate"));
    void* mem = mem_.get();
    check(CVodeSetErrHandlerFn(mem, &CvodeAxisPlant::error_cb, this), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem, &CvodeAxisPlant::rhs_cb, 0.0, z_.get()), "CVodeInit");
    check(CVodeSetUserData(mem, this), "CVodeSetUserData");
    check(CVodeWFtolerances(mem, &CvodeAxisPlant::weights_cb), "CVodeWFtolerances");
    check(CVodeSetMaxNumSteps(mem, opt.max_steps), "CVodeSetMaxNumSteps");
    A_dense_.reset(check_ptr(SUNDenseMatrix(n_, n_, ctx_.get()), "SUNDenseMatrix"));
    solver_.reset(
        check_ptr(SUNLinSol_Dense(z_.get(), A_dense_.get(), ctx_.get()), "SUNLinSol_Dense"));
    check(CVodeSetLinearSolver(mem, solver_.get(), A_dense_.get()), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(mem, &CvodeAxisPlant::jacobian_cb), "CVodeSetJacFn");
    // Carrying the history across the kinks fails the error test many times in a row where the
    // input jumps; with CVODE's default limit of 7 a step ends with CV_ERR_FAILURE.
    if (stepping_ == detail::CvodeStepping::kStopTimeContinue)
      check(CVodeSetMaxErrTestFails(mem, kContinueMaxErrTestFails), "CVodeSetMaxErrTestFails");
  }
  // Counts CVODE's work into *stats from now on (nullptr: not counted).
  void count_into(detail::CvodeStats* stats) { stats_ = stats; }

  CvodeAxisPlant(const CvodeAxisPlant&) = delete;  // CVODE holds `this` as user data
  CvodeAxisPlant& operator=(const CvodeAxisPlant&) = delete;

  // y(k) = C x_k + D u_plant(t_k^-): the feedthrough of what the plant receives, so the loop's
  // own D u_p(k-1) term is switched off (feedthrough() = 0). For a linear axis this is the same
  // number run_loop computes on the exact path.
  double output() const { return y_; }
  double feedthrough() const { return 0.0; }

  // Advances one sample [k Ts, (k+1) Ts) with u_p held [input units].
  void step(double u_p) {
    if (!std::isfinite(u_p))
      fail("sample ", k_, ": plant input u_p = ", u_p, ": expected a finite number");
    u_sat_ = std::clamp(u_p, -u_limit_, u_limit_);
    problem_.clear();
    message_.clear();
    void* mem = mem_.get();
    const bool restart = stepping_ == detail::CvodeStepping::kRestartInFrame;
    // Restarting: CVODE time is tau in [0, Ts] of this sample. Continuing: it is absolute time,
    // z is x itself (the frame stays p = 0) and the history runs on across the kink.
    const double t_end = restart ? ts_ : static_cast<double>(k_ + 1) * ts_;
    if (restart) {
      build_frame();
      N_VConst(0.0, z_.get());
      check(CVodeReInit(mem, 0.0, z_.get()), "CVodeReInit");
      // With a converging frame the whole sample is usually one step; without one, CVODE's own
      // initial-step estimate is better than a step that would fail.
      check(CVodeSetInitStep(mem, q_ >= 2 ? ts_ : 0.0), "CVodeSetInitStep");
    }
    check(CVodeSetStopTime(mem, t_end), "CVodeSetStopTime");
    realtype t_reached = 0.0;
    const int flag = CVode(mem, t_end, z_.get(), &t_reached, CV_NORMAL);
    if (flag < 0 || t_reached != t_end) {
      std::string what =
          flag < 0 ? "CVODE failed with " + flag_name(flag) + " (" + std::to_string(flag) + ")"
                   : "CVODE returned at t = " + std::to_string(t_reached) +
                         " s instead of the end of the sample";
      if (!message_.empty()) what += "; CVODE: " + message_;
      if (!problem_.empty()) what += "; " + problem_;
      fail("sample ", k_, " (t = ", static_cast<double>(k_) * ts_, " s, u_p = ", u_p, "): ", what);
    }
    if (stats_) add_stats(restart);
    const double* z = N_VGetArrayPointer(z_.get());
    frame_at(restart ? ts_ : 0.0, xs_.data(), nullptr);
    for (int i = 0; i < n_; ++i)
      x_[static_cast<std::size_t>(i)] = xs_[static_cast<std::size_t>(i)] + z[i];
    ++k_;
    y_ = dot(C_.data(), x_.data()) + D_ * plant_input(x_.data());
  }

 private:
  // CVODE's counters restart with CVodeReInit: per sample when restarting, cumulative otherwise.
  void add_stats(bool restart) {
    long steps = 0, rhs = 0, etf = 0, nni = 0;
    void* mem = mem_.get();
    CVodeGetNumSteps(mem, &steps);
    CVodeGetNumRhsEvals(mem, &rhs);
    CVodeGetNumErrTestFails(mem, &etf);
    CVodeGetNumNonlinSolvIters(mem, &nni);
    detail::CvodeStats& s = *stats_;
    if (restart) {
      s.steps += steps;
      s.rhs_evals += rhs;
      s.error_test_failures += etf;
      s.nonlinear_iterations += nni;
    } else {
      s = {steps, rhs, etf, nni};
    }
  }

  std::size_t idx(int i, int j) const { return static_cast<std::size_t>(i * n_ + j); }
  double dot(const double* a, const double* b) const {
    double s = 0.0;
    for (int i = 0; i < n_; ++i) s += a[i] * b[i];
    return s;
  }

  static ContextPtr make_context() {
    SUNContext ctx = nullptr;
    const int flag = SUNContext_Create(nullptr, &ctx);  // SUNDIALS 6: the comm argument is a void*
    if (flag != 0 || !ctx) fail("CVODE: SUNContext_Create failed with flag ", flag);
    return ContextPtr(ctx);
  }

  // u_plant = sat(u_p) - coulomb tanh(v / v_s) - viscous v, v = C A x (plants/stage.hpp).
  double plant_input(const double* x) const {
    if (!has_friction_) return u_sat_;
    const double v = dot(CA_.data(), x);
    return u_sat_ - friction_.coulomb * std::tanh(v / friction_.smoothing_velocity) -
           friction_.viscous * v;
  }
  // d u_plant / d v.
  double plant_input_slope(const double* x) const {
    if (!has_friction_) return 0.0;
    const double th = std::tanh(dot(CA_.data(), x) / friction_.smoothing_velocity);
    return -friction_.coulomb / friction_.smoothing_velocity * (1.0 - th * th) - friction_.viscous;
  }
  // f = A x + B u_plant(x).
  void plant_rhs(const double* x, double* f) const {
    const double up = plant_input(x);
    for (int i = 0; i < n_; ++i)
      f[i] = dot(&A_[idx(i, 0)], x) + B_[static_cast<std::size_t>(i)] * up;
  }

  // Frame coefficients c_j (j = 0..q, n values each): p(tau) = sum_j c_j tau^j with
  // c_0 = x_k, c_j = J^(j-1) f / j!. The series is cut before the first term that is not at
  // most half the previous one (at tau = Ts): a stiff mode makes the terms grow, and a frame
  // that z would have to cancel costs precision. q = 1 alone does not help (the order-1 error
  // depends on x''), so a series that fails at its second term gives q = 0.
  void build_frame() {
    const auto un = static_cast<std::size_t>(n_);
    std::copy(x_.begin(), x_.end(), frame_.begin());
    q_ = 0;
    if (opt_.max_frame_degree == 0) return;
    std::vector<double>& term = fs_;
    plant_rhs(x_.data(), term.data());
    const double slope = plant_input_slope(x_.data());
    double factorial = 1.0, ts_pow = 1.0, prev_size = 0.0;
    int q = 0;
    for (int j = 1; j <= opt_.max_frame_degree; ++j) {
      factorial *= j;
      ts_pow *= ts_;
      double size = 0.0;
      bool finite = true;
      for (std::size_t i = 0; i < un; ++i) {
        finite = finite && std::isfinite(term[i]);
        size = std::max(size, std::abs(term[i]));
      }
      size *= ts_pow / factorial;
      if (!finite || (j >= 2 && !(size <= 0.5 * prev_size))) break;
      for (std::size_t i = 0; i < un; ++i)
        frame_[static_cast<std::size_t>(j) * un + i] = term[i] / factorial;
      q = j;
      prev_size = size;
      // term <- J term with J = A + B slope C A (the friction's linearisation).
      const double cav = slope * dot(CA_.data(), term.data());
      for (int i = 0; i < n_; ++i)
        xs_[static_cast<std::size_t>(i)] =
            dot(&A_[idx(i, 0)], term.data()) + B_[static_cast<std::size_t>(i)] * cav;
      std::swap_ranges(xs_.begin(), xs_.end(), term.begin());
    }
    q_ = q == 1 && opt_.max_frame_degree > 1 ? 0 : q;
  }

  // p(tau) and (if dp) p'(tau), by Horner.
  void frame_at(double tau, double* p, double* dp) const {
    const auto un = static_cast<std::size_t>(n_);
    for (std::size_t i = 0; i < un; ++i) {
      double a = frame_[static_cast<std::size_t>(q_) * un + i], b = 0.0;
      for (int j = q_ - 1; j >= 0; --j) {
        b = b * tau + a;  // derivative of the partial polynomial, before a absorbs c_j
        a = a * tau + frame_[static_cast<std::size_t>(j) * un + i];
      }
      p[i] = a;
      if (dp) dp[i] = b;
    }
  }

  // dz/dtau = f(p(tau) + z) - p'(tau).
  int rhs(double tau, const double* z, double* zdot) {
    double* x = xs_.data();
    double* dp = fs_.data();
    frame_at(tau, x, dp);
    for (int i = 0; i < n_; ++i) x[i] += z[i];
    plant_rhs(x, zdot);
    bool finite = true;
    for (int i = 0; i < n_; ++i) {
      zdot[i] -= dp[i];
      finite = finite && std::isfinite(zdot[i]);
    }
    if (!finite) {
      problem_ = "the plant's right-hand side is not finite at tau = " + std::to_string(tau) + " s";
      return 1;  // recoverable: CVODE retries with a smaller step, then fails with a flag
    }
    return 0;
  }

  // J = A + B (d u_plant / dv) C A at x = p(tau) + z.
  void jacobian(double tau, const double* z, SUNMatrix J) {
    double* x = xs_.data();
    frame_at(tau, x, nullptr);
    for (int i = 0; i < n_; ++i) x[i] += z[i];
    const double slope = plant_input_slope(x);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j)
        SM_ELEMENT_D(J, i, j) = A_[idx(i, j)] + B_[static_cast<std::size_t>(i)] * slope *
                                                    CA_[static_cast<std::size_t>(j)];
  }

  // Error weights of the state x = p + z: 1 / (rtol |x_i| + atol), as CVodeSStolerances would
  // give when integrating x itself.
  void weights(const double* z, double* w) {
    realtype tau = 0.0;
    CVodeGetCurrentTime(mem_.get(), &tau);
    double* x = xs_.data();
    frame_at(tau, x, nullptr);
    for (int i = 0; i < n_; ++i) w[i] = 1.0 / (opt_.rtol * std::abs(x[i] + z[i]) + opt_.atol);
  }

  // ---- C callbacks: no C++ exception may cross them ------------------------------------------
  static int rhs_cb(realtype t, N_Vector z, N_Vector zdot, void* self) noexcept {
    auto* p = static_cast<CvodeAxisPlant*>(self);
    try {
      return p->rhs(t, N_VGetArrayPointer(z), N_VGetArrayPointer(zdot));
    } catch (...) {
      p->problem_ = "exception in the right-hand side";
      return -1;
    }
  }
  static int jacobian_cb(realtype t, N_Vector z, N_Vector, SUNMatrix J, void* self, N_Vector,
                         N_Vector, N_Vector) noexcept {
    auto* p = static_cast<CvodeAxisPlant*>(self);
    try {
      p->jacobian(t, N_VGetArrayPointer(z), J);
      return 0;
    } catch (...) {
      p->problem_ = "exception in the Jacobian";
      return -1;
    }
  }
  static int weights_cb(N_Vector z, N_Vector w, void* self) noexcept {
    auto* p = static_cast<CvodeAxisPlant*>(self);
    try {
      p->weights(N_VGetArrayPointer(z), N_VGetArrayPointer(w));
      return 0;
    } catch (...) {
      p->problem_ = "exception in the error weights";
      return -1;
    }
  }
  // CVODE reports errors and warnings here instead of printing them; the last one goes into
  // the exception message if the sample fails.
  static void error_cb(int, const char*, const char* function, char* msg, void* self) noexcept {
    auto* p = static_cast<CvodeAxisPlant*>(self);
    try {
      p->message_ = std::string(function ? function : "") + ": " + (msg ? msg : "");
    } catch (...) {
    }
  }

  // Model (fixed for the simulation).
  int n_ = 0;
  std::vector<double> A_, B_, C_, CA_;  // A row-major n x n
  double D_ = 0.0;
  double u_limit_ = 0.0;
  Friction friction_;
  bool has_friction_ = false;
  double ts_;
  CvodeOptions opt_;
  detail::CvodeStepping stepping_;

  // Run state.
  std::size_t k_ = 0;
  std::vector<double> x_;      // x_k
  std::vector<double> frame_;  // c_0..c_q, n each
  int q_ = 0;
  std::vector<double> xs_, fs_;  // scratch for the callbacks
  double u_sat_ = 0.0;           // sat(u_p) held over the current sample
  double y_ = 0.0;               // C x_k + D u_plant(t_k^-)
  std::string problem_, message_;
  detail::CvodeStats* stats_ = nullptr;

  // SUNDIALS objects, destroyed in reverse order: the CVODE memory first (it refers to the
  // solver, matrix and vector), the context last.
  ContextPtr ctx_;
  VectorPtr z_;
  MatrixPtr A_dense_;
  SolverPtr solver_;
  CvodeMemPtr mem_;
};

}  // namespace

void simulate_cvode(const AxisModel& axis, double ts_s, const double* r, const double* uff,
                    std::size_t n, double* y, double* u, const CvodeOptions& opt,
                    const Sensor& sensor) {
  detail::simulate_cvode_with(detail::CvodeStepping::kRestartInFrame, axis, ts_s, r, uff, n, y, u,
                              opt, nullptr, sensor);
}

void detail::simulate_cvode_with(CvodeStepping stepping, const AxisModel& axis, double ts_s,
                                 const double* r, const double* uff, std::size_t n, double* y,
                                 double* u, const CvodeOptions& opt, CvodeStats* stats,
                                 const Sensor& sensor) {
  opt.validate();
  axis.validate("axis");
  require(std::isfinite(ts_s) && ts_s > 0.0, "ts_s = ", ts_s, ": expected a sample period > 0 [s]");
  if (n == 0) return;
  require(r && y && u, "simulate_cvode: r, y and u must point to n = ", n, " samples");
  if (stats) *stats = {};
  CvodeAxisPlant plant(axis, ts_s, opt, stepping);
  plant.count_into(stats);
  run_loop(plant, PidCoefficients::from(axis.feedback, ts_s), axis.delay_samples, r, uff, n, y, u,
           sensor);
}

}  // namespace pdilc
