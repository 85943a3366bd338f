// The exact gradient of the learning limit's contour RMS against central finite differences of
// the limit itself (each difference point solved afresh: a new loop, a new setup, a new Q), and
// the directly solved limit against the learning limit the tuner iterates to.
#include "pdilc/analysis/limit_gradient.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <string>

#include "pdilc/analysis/convergence.hpp"
#include "pdilc/analysis/krylov.hpp"
#include "pdilc/analysis/lifted_operator.hpp"
#include "pdilc/analysis/sensitivity_gradient.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;

namespace {

struct Point {
  ControllerKind controller = ControllerKind::tdilc;
  Architecture arch = Architecture::parallel;
  int lead = 1;
  PidGains fb[2], learn[2];
  double forget = 1.0, cutoff_hz = 0.0;
};

QFilterSpec q_of(const Point& p) {
  QFilterSpec q;
  q.forgetting = p.forget;
  if (p.cutoff_hz > 0.0) {
    q.kind = QFilterSpec::Kind::lowpass;
    q.cutoff_hz = p.cutoff_hz;
  } else if (p.forget < 1.0) {
    q.kind = QFilterSpec::Kind::forgetting;
  }
  return q;
}

Stage stage_of(const Point& p) {
  Stage st = builtin_paper_stage();
  for (int a = 0; a < 2; ++a) st.axis(a).feedback = p.fb[a];
  return st;
}

LearningSettings settings_of(const Point& p) {
  LearningSettings s;
  s.controller = p.controller;
  s.architecture = p.arch;
  s.lead = p.lead;
  s.q = q_of(p);
  s.gains_x = p.learn[0];
  s.gains_y = p.learn[1];
  return s;
}

LearningStep step_of(const Point& p, const Trajectory& tr) {
  const Stage st = stage_of(p);
  return LearningStep(TrialRunner(st, tr, Integrator::exact),
                      resolve_learning(st, tr, settings_of(p)));
}

// The solves to 1e-11 (reached on the short triangle), below the default 1e-10, so that the
// differences of J are not limited by them.
LimitGradientOptions tight() {
  LimitGradientOptions o;
  o.tolerance = 1e-11;
  return o;
}

LimitGradient gradient_at(const Point& p, const LimitGradientOptions& o = tight()) {
  LearningStep step = step_of(p, test::short_triangle(builtin_paper_stage()));
  return limit_gradient(step, o);
}

// The parameters a gradient covers, as references into a point, with the analytic partial.
struct Parameter {
  std::string name;
  std::function<double&(Point&)> value;
  std::function<double(const LimitPartials&)> partial;
};

std::vector<Parameter> parameters(bool lowpass, bool forget) {
  std::vector<Parameter> v;
  for (int a = 0; a < 2; ++a) {
    const std::string ax = Stage::axis_name(a);
    v.push_back({"fb." + ax + ".kp", [a](Point& p) -> double& { return p.fb[a].kp; },
                 [a](const LimitPartials& d) { return d.feedback[a].kp; }});
    v.push_back({"fb." + ax + ".ki", [a](Point& p) -> double& { return p.fb[a].ki; },
                 [a](const LimitPartials& d) { return d.feedback[a].ki; }});
    v.push_back({"fb." + ax + ".kd", [a](Point& p) -> double& { return p.fb[a].kd; },
                 [a](const LimitPartials& d) { return d.feedback[a].kd; }});
    v.push_back({"learn." + ax + ".kp", [a](Point& p) -> double& { return p.learn[a].kp; },
                 [a](const LimitPartials& d) { return d.learning[a].kp; }});
    v.push_back({"learn." + ax + ".ki", [a](Point& p) -> double& { return p.learn[a].ki; },
                 [a](const LimitPartials& d) { return d.learning[a].ki; }});
    v.push_back({"learn." + ax + ".kd", [a](Point& p) -> double& { return p.learn[a].kd; },
                 [a](const LimitPartials& d) { return d.learning[a].kd; }});
  }
  if (lowpass)
    v.push_back({"q.cutoff_hz", [](Point& p) -> double& { return p.cutoff_hz; },
                 [](const LimitPartials& d) { return d.cutoff_hz; }});
  // The forgetting factor: alone, or the DC gain of the low-pass (Q = f Q1); below 1, so that
  // both sides of the difference are valid filters.
  if (!lowpass || forget)
    v.push_back({"q.forget", [](Point& p) -> double& { return p.forget; },
                 [](const LimitPartials& d) { return d.forgetting; }});
  return v;
}

double largest_partial(const std::vector<Parameter>& params, const LimitPartials& d) {
  double largest = 0.0;
  for (const auto& par : params) largest = std::max(largest, std::abs(par.partial(d)));
  return largest;
}

// Every partial against a Richardson-extrapolated central difference (truncation O(h^4); the
// limit is solved to 1e-11, so rounding stays ~1e-7 of the partial).
void check_gradient(const Point& p0) {
  const LimitGradient g = gradient_at(p0);
  INFO(g.message << " (" << g.applications << " applications)");
  REQUIRE(g.solved);
  REQUIRE(g.rms_contour > 0.0);
  const auto params = parameters(p0.cutoff_hz > 0.0, p0.forget < 1.0);
  const double largest = largest_partial(params, g.gradient);
  REQUIRE(largest > 0.0);
  for (const auto& par : params) {
    Point p = p0;
    const double x = par.value(p);
    REQUIRE(x != 0.0);
    const auto central = [&](double h) {
      par.value(p) = x + h;
      const double jp = gradient_at(p).objective;
      par.value(p) = x - h;
      const double jm = gradient_at(p).objective;
      return (jp - jm) / (2.0 * h);
    };
    // Richardson-extrapolated: truncation O(h^4), so that the difference is not what limits
    // the comparison where J varies fast (a forgetting factor near 1).
    // The step moves J by ~1e-4 of itself (a step by the parameter's magnitude would be 1e-8
    // for a learning kd of 1e-4 and drown the difference in the solves' rounding), at most 1 %
    // of the parameter.
    const double an = par.partial(g.gradient);
    const double h =
        std::min(1e-4 * g.objective / std::max(std::abs(an), 1e-300), 1e-2 * std::abs(x));
    const double fd = (4.0 * central(0.5 * h) - central(h)) / 3.0;
    INFO(par.name << ": analytic " << an << ", central difference " << fd
                  << ", J = " << g.objective);
    // Relative 1e-5 of the partial itself, or of the largest one for partials that nearly vanish
    // (their own difference is then dominated by the rounding of J).
    CHECK(std::abs(an - fd) <= 1e-5 * std::max(std::abs(fd), 1e-3 * largest));
  }
}

Point paper_point(ControllerKind c) {
  const Stage& st = builtin_paper_stage();
  Point p;
  p.controller = c;
  for (int a = 0; a < 2; ++a) {
    p.fb[a] = st.axis(a).feedback;
    p.learn[a] = st.axis(a).learning;
    p.learn[a].kd = 2e-4;  // nonzero: its partial is checked by a relative step
  }
  return p;
}

}  // namespace

namespace {

// The three points of each learner: the paper's gains with a low-pass; stiffer gains with a
// forgetting factor (leads 2 and 1); the serial architecture with a low-pass of DC gain 0.98
// (leads 1 and 3).
Point stiff_point(ControllerKind c, int lead) {
  Point p = paper_point(c);
  p.fb[0] = {12.0, 20.0, 0.4}, p.fb[1] = {9.0, 6.0, 0.3};
  p.learn[0] = {0.8, 0.2, 3e-4}, p.learn[1] = {0.6, 0.1, -2e-4};
  p.forget = 0.985;
  p.lead = lead;
  return p;
}

Point serial_point(ControllerKind c, int lead) {
  Point p = paper_point(c);
  p.arch = Architecture::serial;
  p.lead = lead;
  p.fb[0] = {6.0, 4.0, 0.6}, p.fb[1] = {5.0, 3.0, 0.5};
  p.learn[0] = {0.9, 0.3, 1e-4}, p.learn[1] = {0.7, 0.2, 1e-4};
  p.cutoff_hz = 12.0;
  p.forget = 0.98;  // a low-pass with DC gain below 1
  return p;
}

}  // namespace

TEST_CASE("limit gradient: TDILC against central differences at three points",
          "[gradient][analysis]") {
  Point p = paper_point(ControllerKind::tdilc);
  p.cutoff_hz = 5.0;
  SECTION("paper gains, a 5 Hz low-pass") { check_gradient(p); }
  SECTION("stiffer feedback, a forgetting factor, lead 2") {
    check_gradient(stiff_point(ControllerKind::tdilc, 2));
  }
  SECTION("serial architecture, a 12 Hz low-pass") {
    check_gradient(serial_point(ControllerKind::tdilc, 1));
  }
}

TEST_CASE("limit gradient: PDILC (commanded index) against central differences at three points",
          "[gradient][analysis]") {
  Point p = paper_point(ControllerKind::pdilc);
  p.cutoff_hz = 5.0;
  SECTION("paper gains, a 5 Hz low-pass") { check_gradient(p); }
  SECTION("stiffer feedback, a forgetting factor") {
    check_gradient(stiff_point(ControllerKind::pdilc, 1));
  }
  SECTION("serial architecture, lead 3, a 12 Hz low-pass") {
    check_gradient(serial_point(ControllerKind::pdilc, 3));
  }
}

TEST_CASE("limit gradient: the directly solved limit is the learning limit",
          "[gradient][analysis]") {
  for (ControllerKind c : {ControllerKind::tdilc, ControllerKind::pdilc}) {
    Point p = paper_point(c);
    p.cutoff_hz = 5.0;
    const LimitGradient g = gradient_at(p);
    Stage st = builtin_paper_stage();
    const Trajectory tr = test::short_triangle(st);
    LearningSettings s;
    s.controller = c;
    s.q = q_of(p);
    s.gains_x = p.learn[0];
    s.gains_y = p.learn[1];
    LearningStep step(TrialRunner(st, tr, Integrator::exact), resolve_learning(st, tr, s));
    LimitOptions lo;
    lo.tolerance = 1e-9;
    lo.max_trial_maps = 2000;
    const LearningLimit lim = converged_limit(step, lo);
    REQUIRE(lim.solved);
    CHECK(g.rms_contour == Approx(lim.rms_contour).epsilon(1e-6));
    CHECK(g.rms_x == Approx(lim.rms_x).epsilon(1e-6));
    // The table is a fixed point of the map.
    Tables next;
    TrialTrace t;
    step.apply(g.learned, next, t);
    for (int a = 0; a < 2; ++a)
      for (std::size_t i = 0; i < next[a].size(); ++i)
        REQUIRE(next[a][i] == Approx(g.learned[a][i]).margin(1e-10));
  }
}

TEST_CASE("limit gradient: refused where the map is not the PD-type linear map",
          "[gradient][analysis]") {
  Stage st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  LearningSettings s;
  s.controller = ControllerKind::pdilc;
  s.index = PdilcIndex::measured;
  LearningStep step(TrialRunner(st, tr, Integrator::exact), resolve_learning(st, tr, s));
  CHECK_THROWS_WITH(limit_gradient(step),
                    Catch::Contains("limit gradient: PDILC with --index measured"));
  CHECK_THROWS_WITH(norm2_gradient(step, 0, {}),
                    Catch::Contains("2-norm gradient: PDILC with --index measured"));
  s.controller = ControllerKind::ccilc;
  LearningStep cc(TrialRunner(st, tr, Integrator::exact), resolve_learning(st, tr, s));
  CHECK_THROWS_WITH(limit_gradient(cc),
                    "limit gradient: only TDILC and PDILC have the exact limit gradient");
  s.controller = ControllerKind::tdilc;
  LearningStep td(TrialRunner(st, tr, Integrator::exact), resolve_learning(st, tr, s));
  CHECK_THROWS_WITH(norm2_gradient(td, 2, {}), "2-norm gradient: axis 2: expected 0 (x) or 1 (y)");
  CHECK_THROWS_WITH(
      norm2_gradient(td, 0, {1.0, 2.0}),
      Catch::Contains("2-norm gradient: the singular vector has 2 entries: expected"));
}

TEST_CASE("sensitivity peak gradient: against central differences of the swept peak",
          "[gradient][analysis]") {
  for (const PidGains& pid :
       {PidGains{3.0, 1.0, 1.0}, PidGains{12.0, 20.0, 0.4}, PidGains{40.0, 60.0, 2.0}}) {
    for (int axis = 0; axis < 2; ++axis) {
      const Stage& st = builtin_paper_stage();
      const AxisLoop loop =
          AxisLoop::from_axis(st.axis(axis), st.ts_s, Stage::axis_name(axis)).with_pid(pid);
      const SensitivityPeak peak = sensitivity_peak(loop);
      const PidGains d = sensitivity_peak_gradient(loop, peak);
      const double an[3] = {d.kp, d.ki, d.kd};
      for (int i = 0; i < 3; ++i) {
        const auto ms = [&](double h) {
          PidGains g = pid;
          (i == 0 ? g.kp : i == 1 ? g.ki : g.kd) += h;
          return sensitivity_peak(loop.with_pid(g)).ms;
        };
        const double x = i == 0 ? pid.kp : i == 1 ? pid.ki : pid.kd, h = 1e-4 * x;
        const double fd = (ms(h) - ms(-h)) / (2.0 * h);
        INFO("axis " << axis << " gain " << i << ": analytic " << an[i] << ", difference " << fd
                     << ", Ms " << peak.ms);
        // The golden-section refinement of the peak is good to ~1e-8 in Ms: 1e-5 relative of a
        // partial, or of the largest one.
        const double big = std::max({std::abs(an[0]), std::abs(an[1]), std::abs(an[2])});
        CHECK(std::abs(an[i] - fd) <= 1e-5 * std::max(std::abs(fd), 1e-2 * big));
      }
    }
  }
}

TEST_CASE("limit gradient: peak |u| against central differences", "[gradient][analysis]") {
  LimitGradientOptions o = tight();
  o.u_peak = true;
  for (const Point& p0 :
       {stiff_point(ControllerKind::tdilc, 2), serial_point(ControllerKind::pdilc, 3)}) {
    const LimitGradient g = gradient_at(p0, o);
    REQUIRE(g.solved);
    for (int a = 0; a < 2; ++a) {
      const auto params = parameters(p0.cutoff_hz > 0.0, p0.forget < 1.0);
      const double largest = largest_partial(params, g.u_peak_gradient[a]);
      REQUIRE(largest > 0.0);
      for (const auto& par : params) {
        Point p = p0;
        const double x = par.value(p), an = par.partial(g.u_peak_gradient[a]);
        // |u| at the peak's sample k* (the max over samples switches samples under larger
        // steps): a step that moves it by 1e-4 of itself, at most 1 % of the parameter.
        const std::size_t k = g.u_peak_sample[a];
        const auto u_at = [&](const Point& q) {
          const LimitGradient r = gradient_at(q);
          return std::abs((a == 0 ? r.trial.x : r.trial.y).u[k]);
        };
        const double h =
            std::min(1e-4 * g.u_peak[a] / std::max(std::abs(an), 1e-300), 1e-2 * std::abs(x));
        const auto central = [&](double step) {
          par.value(p) = x + step;
          const double up = u_at(p);
          par.value(p) = x - step;
          return (up - u_at(p)) / (2.0 * step);
        };
        const double fd = (4.0 * central(0.5 * h) - central(h)) / 3.0;
        INFO("axis " << a << " (sample " << g.u_peak_sample[a] << ", |u| " << g.u_peak[a]
                     << ", step " << h << "), " << par.name << ": analytic " << an
                     << ", central difference " << fd);
        CHECK(std::abs(an - fd) <= 1e-5 * std::max(std::abs(fd), 1e-3 * largest));
      }
    }
  }
}

TEST_CASE("2-norm gradient: dsigma = u^T dG v against differences of a dense SVD",
          "[gradient][analysis]") {
  // A trial short enough (~300 samples) for G as a dense matrix and its exact SVD.
  Stage st = builtin_paper_stage();
  TriangleSpec ts = default_triangle_spec();
  ts.motion.length_um = 4.0, ts.motion.speed_um_s = 30.0, ts.motion.accel_time_s = 0.03;
  ts.motion.dwell_s = 0.02, ts.height_um = 2.0, ts.round_um = 0.5;
  const Trajectory tr = make_triangle(st.ts_s, ts);
  REQUIRE(tr.size() < 500);
  const auto sigma_at = [&](const Point& p, int axis, Eigen::VectorXd* right) {
    const Stage s = stage_of(p);
    const LearningSetup setup = resolve_learning(s, tr, settings_of(p));
    LiftedIteration it(AxisLoop::from_axis(s.axis(axis), s.ts_s, Stage::axis_name(axis)), setup,
                       axis, tr.size());
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense_iteration_matrix(it), Eigen::ComputeThinV);
    if (right) *right = svd.matrixV().col(0);
    return svd.singularValues()(0);
  };
  for (const Point& p0 :
       {stiff_point(ControllerKind::tdilc, 2), serial_point(ControllerKind::pdilc, 1)}) {
    for (int axis = 0; axis < 2; ++axis) {
      Eigen::VectorXd v;
      const double sigma = sigma_at(p0, axis, &v);
      LearningStep step = step_of(p0, tr);
      const Norm2Gradient g =
          norm2_gradient(step, axis, std::vector<double>(v.data(), v.data() + v.size()));
      CHECK(g.sigma == Approx(sigma).epsilon(1e-12));
      const auto params = parameters(p0.cutoff_hz > 0.0, p0.forget < 1.0);
      const double largest = largest_partial(params, g.gradient);
      REQUIRE(largest > 0.0);
      for (const auto& par : params) {
        Point p = p0;
        const double x = par.value(p), an = par.partial(g.gradient);
        const double h =
            std::min(1e-5 * sigma / std::max(std::abs(an), 1e-300), 1e-2 * std::abs(x));
        const auto central = [&](double step_size) {
          par.value(p) = x + step_size;
          const double sp = sigma_at(p, axis, nullptr);
          par.value(p) = x - step_size;
          return (sp - sigma_at(p, axis, nullptr)) / (2.0 * step_size);
        };
        const double fd = (4.0 * central(0.5 * h) - central(h)) / 3.0;
        INFO("axis " << axis << ", " << par.name << ": analytic " << an << ", difference " << fd
                     << ", sigma " << sigma);
        CHECK(std::abs(an - fd) <= 1e-5 * std::max(std::abs(fd), 1e-3 * largest));
      }
    }
  }
}

TEST_CASE("the analysis keeps sigma's singular vector, and its gradient is sigma's difference",
          "[gradient][analysis]") {
  // What the tuner's local search does for the monotonic constraint: analyze_axis with
  // keep_norm2_vector, then norm2_gradient at that vector; checked against central differences
  // of the analysis' own sigma (Lanczos, tight tolerance) in each learning gain and a feedback
  // gain, on a trial long enough for Lanczos (not the dense SVD).
  const Stage st0 = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st0);
  const Point p0 = stiff_point(ControllerKind::tdilc, 2);
  const auto analyse = [&](const Point& p, int axis) {
    const Stage s = stage_of(p);
    AnalysisOptions ao;
    ao.spectral_radius = false;
    ao.keep_norm2_vector = true;
    ao.norm2_tolerance = 1e-12;
    ao.norm2_max_applications = 3000;
    ao.dense_always = 0;
    return analyze_axis(AxisLoop::from_axis(s.axis(axis), s.ts_s, Stage::axis_name(axis)),
                        resolve_learning(s, tr, settings_of(p)), axis, tr.size(), ao);
  };
  for (int axis = 0; axis < 2; ++axis) {
    const AxisConvergence c = analyse(p0, axis);
    REQUIRE(c.norm2_right.size() == c.dimension);
    double n2 = 0.0;
    for (double v : c.norm2_right) n2 += v * v;
    CHECK(n2 == Approx(1.0).epsilon(1e-9));
    LearningStep step = step_of(p0, tr);
    const Norm2Gradient g = norm2_gradient(step, axis, c.norm2_right);
    CHECK(g.sigma == Approx(c.norm2).epsilon(1e-9));
    for (const auto& par : parameters(p0.cutoff_hz > 0.0, p0.forget < 1.0)) {
      if (par.name.find(axis == 0 ? ".x." : ".y.") == std::string::npos) continue;
      Point p = p0;
      const double x = par.value(p), an = par.partial(g.gradient);
      const double h = 1e-4 * std::max(std::abs(x), 1e-3);
      par.value(p) = x + h;
      const double up = analyse(p, axis).norm2;
      par.value(p) = x - h;
      const double fd = (up - analyse(p, axis).norm2) / (2.0 * h);
      INFO("axis " << axis << ", " << par.name << ": analytic " << an << ", difference " << fd);
      CHECK(std::abs(an - fd) <= 1e-4 * std::max(std::abs(fd), 1e-3 * std::abs(an)) + 1e-9);
    }
  }
}
