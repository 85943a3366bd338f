#include "pdilc/export/exported_controller.hpp"

#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/learning/master_rests.hpp"

namespace pdilc {
namespace {

// v * f^n for small integer n: repeated multiplication or division by f, so that with f = 1
// (--machine-units um) every value is bit-identical to the config's.
double scaled(double v, double f, int n) {
  for (; n > 0; --n) v *= f;
  for (; n < 0; ++n) v /= f;
  return v;
}

}  // namespace

std::string ExportedController::feedforward_unit() const {
  return architecture == Architecture::parallel ? "input units" : position_unit();
}

std::string ExportedController::feedback_gain_unit(char which) const {
  const std::string u = position_unit();
  switch (which) {
    case 'p':
      return "input units/" + u;
    case 'i':
      return "input units/(" + u + " s)";
    default:
      return "input units s/" + u;
  }
}

std::string ExportedController::learning_gain_unit(char which) const {
  const std::string u = position_unit();
  const bool par = architecture == Architecture::parallel;
  // l [L] = a [L/unit] e [unit]; L = input units (parallel) or unit (serial).
  if (which == 'p' || which == 'a') return par ? "input units/" + u : "1";
  if (!step_is_length()) {  // h = Ts [s]
    if (which == 'i') return par ? "input units/(" + u + " s)" : "1/s";
    return par ? "input units s/" + u : "s";
  }
  // PDILC, h = Δx [unit]: Ki h has the units of Kp, Kd / h too.
  if (which == 'i') return par ? "input units/" + u + "^2" : "1/" + u;
  return par ? "input units" : u;
}

std::string ExportedController::lookup_position_text(const ExportedAxis& a) const {
  const std::string m = Stage::axis_name(master);
  return at_commanded(a) ? "commanded position of the master " + m + " (its motor-pos-cmd)"
                         : "measured position of the master " + m + " (its feedback)";
}

std::string ExportedController::feedforward_entry() const {
  return architecture == Architecture::parallel
             ? "parallel: the learned feedforward is added to the PID output, u = PID(e) + l"
             : "serial: the learned feedforward is added to the position command the PID sees, "
               "r_pid = r + l (the error is still measured against r)";
}

ExportedController make_exported_controller(const TunedConfig& c, MachineUnits units,
                                            const std::string& source) {
  c.validate();
  ExportedController x;
  x.source = source;
  x.created = c.created;
  x.notes = c.notes;
  x.stage_name = c.stage.name;
  x.stage_description = c.stage.description;
  x.trajectory = c.trajectory;
  x.trajectory_description = c.trajectory_description;
  x.integrator = c.integrator;
  x.units = units;
  const double f = um_per_unit(units);
  x.um_per_unit = f;
  x.ts_s = c.stage.ts_s;
  const double ns = c.stage.ts_s * 1e9;
  x.servo_period_ns = static_cast<std::int64_t>(std::llround(ns));
  require(x.servo_period_ns >= 1, "stage.ts_s = ", c.stage.ts_s, " s: expected at least 1 ns");
  // Whole ns up to the rounding of ts_s * 1e9 itself (a few ulps): 0.001 s is 1000000 ns.
  x.servo_period_rounded = std::abs(ns - static_cast<double>(x.servo_period_ns)) > 1e-12 * ns;
  x.controller = c.learning.controller;
  x.architecture = c.learning.architecture;
  x.q = c.learning.q;
  x.lead = c.learning.lead;
  x.iterations = c.learning.iterations;
  x.master = c.learning.master;
  x.table_size = c.feedforward[0].size();
  const bool pd = x.position_indexed();
  const int s = x.architecture == Architecture::parallel ? 0 : -1;  // exponent of f in l's scale
  if (pd) {
    x.grid_um = c.grid;
    x.x0 = scaled(c.grid.x0, f, -1);
    x.dx = scaled(c.grid.dx, f, -1);
    x.nodes.resize(c.grid.nodes);
    for (std::size_t i = 0; i < c.grid.nodes; ++i) x.nodes[i] = scaled(c.grid.node(i), f, -1);
    // The sample grid learns with h = Ts (one node per reference sample), the uniform one
    // with h = Δx (resolve_learning).
    x.step = c.grid.sample_grid() ? c.stage.ts_s : x.dx;
    x.ends = c.learning.ends;
    x.index = c.learning.index;
    x.rest_before = c.rest_before;
    x.rest_after = c.rest_after;
    x.master_start_um = c.master_start_um;
    x.master_end_um = c.master_end_um;
    x.rest_tol_um = rest_tolerance_um(c.master_start_um, c.master_end_um);
    x.master_start = scaled(c.master_start_um, f, -1);
    x.master_end = scaled(c.master_end_um, f, -1);
    x.rest_tol = scaled(x.rest_tol_um, f, -1);
  } else {
    x.step = c.stage.ts_s;
  }
  const bool h_is_length = pd && !c.grid.sample_grid();
  const double native_step = h_is_length ? c.grid.dx : c.stage.ts_s;
  const double rms[2] = {c.rms_x, c.rms_y};
  for (int a = 0; a < 2; ++a) {
    const AxisModel& m = c.stage.axis(a);
    ExportedAxis& e = x.axis[a];
    e.name = Stage::axis_name(a);
    e.joint = a;
    e.is_master = pd && a == x.master;
    e.feedback = {scaled(m.feedback.kp, f, 1), scaled(m.feedback.ki, f, 1),
                  scaled(m.feedback.kd, f, 1)};
    e.feedback_native = m.feedback;
    e.u_limit = m.u_limit;
    e.delay_samples = m.delay_samples;
    e.learning_native = m.learning;
    e.coeffs_native = LearningCoefficients::from(m.learning, native_step);
    if (h_is_length)
      e.learning = {scaled(m.learning.kp, f, 1 + s), scaled(m.learning.ki, f, 2 + s),
                    scaled(m.learning.kd, f, s)};
    else
      e.learning = {scaled(m.learning.kp, f, 1 + s), scaled(m.learning.ki, f, 1 + s),
                    scaled(m.learning.kd, f, 1 + s)};
    e.coeffs = {scaled(e.coeffs_native.a, f, 1 + s), scaled(e.coeffs_native.b, f, 1 + s)};
    e.feedforward.resize(c.feedforward[a].size());
    for (std::size_t i = 0; i < e.feedforward.size(); ++i)
      e.feedforward[i] = scaled(c.feedforward[a][i], f, s);
    e.certificate = c.certificate[a];
    e.rms_error = scaled(rms[a], f, -1);
  }
  if (c.learning.controller == ControllerKind::ccilc) {
    const PidGains& g = *c.learning.gains_contour;  // validate(): a ccilc config has them
    const LearningCoefficients k = LearningCoefficients::from(g, c.stage.ts_s);
    x.contour_learning =
        PidGains{scaled(g.kp, f, 1 + s), scaled(g.ki, f, 1 + s), scaled(g.kd, f, 1 + s)};
    x.contour_coeffs = {scaled(k.a, f, 1 + s), scaled(k.b, f, 1 + s)};
    x.coupling = to_string(c.learning.coupling);
    x.coupled_certificate = c.coupled_certificate;
  }
  x.rms_contour = scaled(c.rms_contour, f, -1);
  x.baseline_rms_contour = scaled(c.baseline_rms_contour, f, -1);
  return x;
}

}  // namespace pdilc
