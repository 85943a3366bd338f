#include "pdilc/learning/learning_setup.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pdilc/base/enum_names.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/learning/detail/position_setup.hpp"

namespace pdilc {

namespace {
constexpr EnumName<ControllerKind> kControllerNames[] = {{ControllerKind::fb, "fb"},
                                                         {ControllerKind::tdilc, "tdilc"},
                                                         {ControllerKind::pdilc, "pdilc"},
                                                         {ControllerKind::ccilc, "ccilc"}};
constexpr EnumName<PdilcEnds> kEndsNames[] = {{PdilcEnds::time, "time"},
                                              {PdilcEnds::pinned, "pinned"}};
constexpr EnumName<PdilcIndex> kIndexNames[] = {{PdilcIndex::commanded, "commanded"},
                                                {PdilcIndex::measured, "measured"}};
}  // namespace

PdilcEnds parse_pdilc_ends(const std::string& name) {
  return enum_from_name(kEndsNames, name, "--ends");
}

const char* to_string(PdilcEnds e) { return enum_name(kEndsNames, e); }

PdilcIndex parse_pdilc_index(const std::string& name) {
  return enum_from_name(kIndexNames, name, "--index");
}

const char* to_string(PdilcIndex i) { return enum_name(kIndexNames, i); }

PositionTable LearningSetup::table_view(const double* table) const {
  PositionTable v{&grid, table, k_move, PositionTable::kNever, rest_before, rest_after};
  if (rest_after > 0) v.k_end = k_arrive;
  return v;
}

double LearningSetup::grid_rate_hz() const {
  if (controller != ControllerKind::pdilc || grid.sample_grid()) return 1.0 / ts_s;
  return nominal_speed_um_s / grid.dx;
}

ControllerKind parse_controller(const std::string& name) {
  return enum_from_name(kControllerNames, name, "--controller");
}

const char* to_string(ControllerKind c) { return enum_name(kControllerNames, c); }

void LearningSettings::validate() const {
  if (controller == ControllerKind::fb) return;
  require(iterations > 0, "--iterations ", iterations, ": expected at least 1 learning iteration");
  require(iterations <= kMaxIterations, "--iterations ", iterations, ": expected at most ",
          kMaxIterations, " learning iterations");
  require(lead >= 1, "--lead ", lead,
          ": expected >= 1 (learning from e(k+m), m >= 1; m = 0 cannot "
          "converge on a strictly proper loop)");
  require(master == 0 || master == 1, "--master: expected x or y");
  if (dx_um)
    require(std::isfinite(*dx_um) && *dx_um > 0.0, "--dx ", *dx_um,
            ": expected a position sampling distance > 0 [µm]");
  require(std::isfinite(divergence_factor) && divergence_factor > 1.0, "divergence factor ",
          divergence_factor, ": expected > 1");
  if (gains_x) gains_x->validate("learning gains x");
  if (gains_y) gains_y->validate("learning gains y");
  law.validate();
  if (law.model_based()) {
    require(controller == ControllerKind::tdilc, "--law ", law.to_string(),
            ": a model-based law is a time-domain law: expected --controller tdilc (not ",
            to_string(controller), ")");
    require(lead == 1, "--lead ", lead, ": the ", to_string(law.kind),
            " law uses the whole loop model (every delay is in it): expected --lead 1");
  }
  if (gains_contour) {
    require(controller == ControllerKind::ccilc,
            "--learn-contour: only --controller ccilc has "
            "contour learning gains (not ",
            to_string(controller), ")");
    gains_contour->validate("contour learning gains");
  }
  if (q.kind == QFilterSpec::Kind::forgetting)
    require(q.forgetting > 0.0 && q.forgetting <= 1.0, "--q forget:", q.forgetting,
            ": expected 0 < F <= 1");
  if (q.kind == QFilterSpec::Kind::lowpass)
    require(q.forgetting > 0.0 && q.forgetting <= 1.0, "--q ", q.to_string(),
            ": DC gain (forgetting factor) ", q.forgetting,
            ": expected 0 < F <= 1 (lowpass:ORDER:HZ:F)");
}

LearningSetup resolve_learning(const Stage& stage, const Trajectory& tr,
                               const LearningSettings& s) {
  s.validate();
  LearningSetup L;
  L.controller = s.controller;
  L.architecture = s.architecture;
  L.lead = s.lead;
  L.iterations = s.controller == ControllerKind::fb ? 0 : s.iterations;
  L.divergence_factor = s.divergence_factor;
  L.ts_s = stage.ts_s;
  L.gains[0] = s.gains_x ? *s.gains_x : stage.x.learning;
  L.gains[1] = s.gains_y ? *s.gains_y : stage.y.learning;
  L.master = s.master;
  const std::size_t n = tr.size();
  if (s.controller == ControllerKind::fb) return L;

  L.law = s.law;
  L.coupling = s.coupling;
  if (time_indexed(s.controller)) {
    L.step = stage.ts_s;
    L.grid_points = n;
    s.q.validate(1.0 / stage.ts_s);
    L.q = QFilter(s.q, 1.0 / stage.ts_s, n);
  } else {
    resolve_position_domain(stage, tr, s, L);
  }
  require(static_cast<std::size_t>(s.lead) < L.grid_points, "--lead ", s.lead,
          ": longer than the trajectory (", L.grid_points,
          s.controller == ControllerKind::pdilc ? " grid nodes)" : " samples)");
  for (int a = 0; a < 2; ++a) {
    L.coeffs[a] = LearningCoefficients::from(L.gains[a], L.step);
    L.time_coeffs[a] = LearningCoefficients::from(L.gains[a], stage.ts_s);
    // eq. (20) divides Kd by the step: a huge Kd or a tiny step overflows.
    if (!std::isfinite(L.coeffs[a].a) || !std::isfinite(L.coeffs[a].b)) {
      const PidGains& g = L.gains[a];
      const std::string source = (a == 0 ? s.gains_x : s.gains_y)
                                     ? std::string(a == 0 ? "--learn-x" : "--learn-y")
                                     : std::string("[") + Stage::axis_name(a) + ".learning]";
      fail(source, " kp = ", g.kp, ", ki = ", g.ki, ", kd = ", g.kd,
           " with the learning step h = ", L.step,
           s.controller == ControllerKind::pdilc && !L.grid.sample_grid() ? " µm (dx)" : " s (Ts)",
           " gives a = ", L.coeffs[a].a, ", b = ", L.coeffs[a].b,
           " (eq. (20)): expected finite learning coefficients (smaller gains or a larger step)");
    }
  }
  if (s.controller == ControllerKind::ccilc) {
    const PidGains& gx = L.gains[0];
    const PidGains& gy = L.gains[1];
    L.contour_gains = s.gains_contour ? *s.gains_contour
                                      : PidGains{0.5 * (gx.kp + gy.kp), 0.5 * (gx.ki + gy.ki),
                                                 0.5 * (gx.kd + gy.kd)};
    L.contour_coeffs = LearningCoefficients::from(L.contour_gains, L.step);
    const PidGains& g = L.contour_gains;
    require(std::isfinite(L.contour_coeffs.a) && std::isfinite(L.contour_coeffs.b),
            s.gains_contour ? "--learn-contour" : "the contour learning gains (the axes' mean)",
            " kp = ", g.kp, ", ki = ", g.ki, ", kd = ", g.kd,
            " with the learning step h = ", L.step, " s (Ts) give a_c = ", L.contour_coeffs.a,
            ", b_c = ", L.contour_coeffs.b,
            " (eq. (20)): expected finite learning coefficients (smaller gains)");
  }
  resolve_model_laws(stage, L.grid_points, L);
  return L;
}

void resolve_model_laws(const Stage& stage, std::size_t samples, LearningSetup& L) {
  for (auto& m : L.model_law) m.reset();
  if (!L.law.model_based()) return;
  for (int a = 0; a < 2; ++a) {
    AxisModel axis = stage.axis(a);
    axis.u_limit.reset();
    axis.friction = Friction{};
    const AxisLoop loop = AxisLoop::from_axis(axis, stage.ts_s, Stage::axis_name(a));
    L.model_law[a] = make_model_law(L.law, a, LoopModel(loop, L.architecture, samples));
  }
}

std::string LearningSetup::describe() const {
  std::ostringstream os;
  os.precision(6);
  os << to_string(controller);
  if (controller == ControllerKind::fb) return os.str();
  os << ", " << to_string(architecture) << " architecture";
  if (model_law[0]) {
    os << ", Q = " << q.spec().to_string();
    for (int a = 0; a < 2; ++a)
      os << "; " << (a == 0 ? "x" : "y") << ": " << model_law[a]->describe();
    return os.str();
  }
  os << ", lead m = " << lead << ", Q = " << q.spec().to_string();
  if (controller == ControllerKind::pdilc) {
    os << ", master " << (master == 0 ? "x" : "y") << ", index " << to_string(index) << ", ";
    if (grid.sample_grid())
      os << "the sample grid (" << grid_points << " nodes)";
    else
      os << "dx = " << step << " µm (" << grid_points << " nodes)";
    os << ", ends " << to_string(ends);
    if (ends == PdilcEnds::time)
      os << " (" << rest_before << " samples before, " << rest_after << " after)";
  }
  for (int a = 0; a < 2; ++a)
    os << "; " << (a == 0 ? "x" : "y") << ": Kp " << gains[a].kp << " Ki " << gains[a].ki << " Kd "
       << gains[a].kd << " -> a = " << coeffs[a].a << ", b = " << coeffs[a].b;
  if (controller == ControllerKind::ccilc)
    os << "; contour (" << to_string(coupling) << " coupling gains): Kp " << contour_gains.kp
       << " Ki " << contour_gains.ki << " Kd " << contour_gains.kd << " -> a = " << contour_coeffs.a
       << ", b = " << contour_coeffs.b;
  return os.str();
}

}  // namespace pdilc
