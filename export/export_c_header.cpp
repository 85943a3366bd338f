#include "pdilc/export/export_c_header.hpp"

#include <cctype>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/export/export_header_text.hpp"

namespace pdilc {
namespace {

std::string lit(double v, const std::string& what) { return exact_c_double(v, what); }

void write_array(std::ostringstream& os, const std::string& symbol, const std::string& size_macro,
                 const std::vector<double>& v, const std::string& what) {
  os << "static const double " << symbol << "[" << size_macro << "] = {\n";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i % 4 == 0) os << "    ";
    os << lit(v[i], what) << (i + 1 < v.size() ? "," : "");
    os << ((i % 4 == 3 || i + 1 == v.size()) ? "\n" : " ");
  }
  os << "};\n";
}

}  // namespace

std::string c_feedforward_block(const ExportedController& c, const std::string& name) {
  const std::string N = upper_case(name);
  const std::string u = c.position_unit();
  std::ostringstream os;
  os << "/* Learned feedforward tables [" << c.feedforward_unit() << "]. */\n";
  if (c.position_indexed()) {
    os << "#define " << N << "_FF_NODES " << c.grid_um.nodes << "\n"
       << "/* The grid as pdilc has it [um] (used by the lookup) and in " << u
       << " (for reference). */\n"
       << "#define " << N << "_FF_X0_UM " << lit(c.grid_um.x0, "grid x0") << "\n"
       << "#define " << N << "_FF_DX_UM " << lit(c.grid_um.dx, "grid dx") << "\n"
       << "#define " << N << "_FF_X0 " << lit(c.x0, "grid x0") << "\n"
       << "#define " << N << "_FF_DX " << lit(c.dx, "grid dx") << "\n\n";
    for (const ExportedAxis& a : c.axis)
      write_array(os, name + "_ff_" + a.name, N + "_FF_NODES", a.feedforward,
                  "feedforward." + a.name);
    os << "\n/* Cell of master position p [" << u
       << "]: pdilc's PositionGrid::cell on the um grid. */\n"
       << "static inline size_t " << name << "_ff_cell(double p) {\n"
       << "  const double c = floor((p * " << N << "_UM_PER_UNIT - " << N << "_FF_X0_UM) / " << N
       << "_FF_DX_UM + 1e-9);\n"
       << "  if (!(c > 0.0)) return 0; /* below the grid (or NaN) */\n"
       << "  if (c >= (double)(" << N << "_FF_NODES - 1)) return " << N
       << "_FF_NODES - 1; /* above */\n"
       << "  return (size_t)c;\n"
       << "}\n";
    for (const ExportedAxis& a : c.axis)
      os << "\n/* Learned feedforward of axis " << a.name << " [" << c.feedforward_unit()
         << "] at master position p [" << u << "]: pass the "
         << (a.is_master ? "master's commanded position." : "master's measured position.")
         << " */\n"
         << "static inline double " << name << "_ff_" << a.name << "_at(double p) {\n"
         << "  return " << name << "_ff_" << a.name << "[" << name << "_ff_cell(p)];\n"
         << "}\n";
  } else {
    os << "#define " << N << "_FF_SAMPLES " << c.table_size << "\n\n";
    for (const ExportedAxis& a : c.axis)
      write_array(os, name + "_ff_" + a.name, N + "_FF_SAMPLES", a.feedforward,
                  "feedforward." + a.name);
    os << "\n/* Table index of sample k (t = k Ts): clamped to [0, SAMPLES-1]. */\n"
       << "static inline size_t " << name << "_ff_index(long k) {\n"
       << "  if (k <= 0) return 0;\n"
       << "  if (k >= (long)" << N << "_FF_SAMPLES) return " << N << "_FF_SAMPLES - 1;\n"
       << "  return (size_t)k;\n"
       << "}\n";
    for (const ExportedAxis& a : c.axis)
      os << "\n/* Learned feedforward of axis " << a.name << " [" << c.feedforward_unit()
         << "] at sample k. */\n"
         << "static inline double " << name << "_ff_" << a.name << "_at_sample(long k) {\n"
         << "  return " << name << "_ff_" << a.name << "[" << name << "_ff_index(k)];\n"
         << "}\n";
  }
  return os.str();
}

std::string c_header(const ExportedController& c, const std::string& name) {
  const std::string N = upper_case(name);
  const std::string u = c.position_unit();
  const bool pd = c.position_indexed();
  std::vector<std::string> head = export_preamble(c, "C99 header");
  head.push_back("");
  head.push_back("Feedback PID per axis (pdilc's loop, README \"Loop semantics\"):");
  head.push_back("  u(k) = KP e(k) + KI Ts sum_{i=0..k} e(i) + KD (e(k) - e(k-1))/Ts + ff(k),");
  head.push_back("  e(k) = r(k) - y(k), e(-1) = 0, y(k) sampled before u(k) is applied.");
  if (c.architecture == Architecture::parallel)
    head.push_back("  ff(k) is added to the PID output (parallel architecture).");
  else
    head.push_back(
        "  serial architecture: the PID sees r(k) + ff(k) instead of r(k), so e_pid(k) = r(k) + "
        "ff(k) - y(k).");
  if (pd) {
    const std::string m = Stage::axis_name(c.master);
    head.push_back("Learned feedforward, indexed by the master (" + m + ") position p [" + u +
                   "]:");
    head.push_back("  " + name + "_ff_x_at(p), " + name +
                   "_ff_y_at(p): the table value of the grid cell that holds p,");
    head.push_back("  cell = floor((p*" + N + "_UM_PER_UNIT - " + N + "_FF_X0_UM)/" + N +
                   "_FF_DX_UM + 1e-9) clamped to [0, " + N + "_FF_NODES-1],");
    head.push_back(
        "  a zero-order hold per cell [x_i, x_i + dx), x_i = x0 + i dx: exactly pdilc's lookup "
        "(the grid");
    head.push_back(
        "  is kept in um, as pdilc has it, so the cell is bit-identical to the simulator's).");
    for (const ExportedAxis& a : c.axis)
      head.push_back("  " + name + "_ff_" + a.name + "_at: pass the " +
                     (a.is_master
                          ? "commanded (reference) position of the master " + m + " at sample k."
                          : "measured position of the master " + m + " at sample k."));
  } else {
    head.push_back(
        "Learned feedforward, indexed by time sample k (t = k Ts from the start of the "
        "trajectory):");
    head.push_back("  " + name + "_ff_x_at_sample(k), " + name +
                   "_ff_y_at_sample(k): table[clamp(k, 0, " + N + "_FF_SAMPLES-1)].");
  }
  head.push_back(
      "Plain C99, no allocation, no state: callable from a real-time thread. Link with -lm "
      "(floor).");
  std::ostringstream os;
  os << "/*\n" << comment_block(head, " * ") << " */\n";
  const std::string guard = N + "_PDILC_EXPORT_H";
  os << "#ifndef " << guard << "\n#define " << guard << "\n\n"
     << "#include <math.h>\n#include <stddef.h>\n\n";
  os << "/* Sample time [s] and servo period [ns]. */\n"
     << "#define " << N << "_TS_S " << lit(c.ts_s, "ts_s") << "\n"
     << "#define " << N << "_SERVO_PERIOD_NS " << c.servo_period_ns << "L\n"
     << "/* Position unit of every length below, and um per that unit. */\n"
     << "#define " << N << "_POSITION_UNIT \"" << u << "\"\n"
     << "#define " << N << "_UM_PER_UNIT " << lit(c.um_per_unit, "um_per_unit") << "\n"
     << "#define " << N << "_CONTROLLER \"" << to_string(c.controller) << "\"\n"
     << "/* 1: ff is added to the PID output; 0: ff is added to the position command (serial). */\n"
     << "#define " << N << "_FF_PARALLEL " << (c.architecture == Architecture::parallel ? 1 : 0)
     << "\n"
     << "/* PDILC master axis: 0 = x, 1 = y. */\n"
     << "#define " << N << "_MASTER_AXIS " << c.master << "\n";
  for (const ExportedAxis& a : c.axis) {
    const std::string A = N + "_" + upper_case(a.name);
    const std::string k = "axis " + a.name;
    os << "\n/* Axis " << a.name << " (joint " << a.joint << "): feedback PID, KP ["
       << c.feedback_gain_unit('p') << "], KI [" << c.feedback_gain_unit('i') << "], KD ["
       << c.feedback_gain_unit('d') << "]. */\n"
       << "#define " << A << "_KP " << lit(a.feedback.kp, k + " kp") << "\n"
       << "#define " << A << "_KI " << lit(a.feedback.ki, k + " ki") << "\n"
       << "#define " << A << "_KD " << lit(a.feedback.kd, k + " kd") << "\n"
       << "/* Actuator limit |u| <= U_LIMIT [input units]; HAS_U_LIMIT 0: the model has none. */\n"
       << "#define " << A << "_HAS_U_LIMIT " << (a.u_limit ? 1 : 0) << "\n"
       << "#define " << A << "_U_LIMIT " << lit(a.u_limit ? *a.u_limit : 0.0, k + " u_limit")
       << "\n"
       << "#define " << A << "_DELAY_SAMPLES " << a.delay_samples << "\n"
       << "/* Learning gains (eq. (17)) and a, b of eq. (20): KP [" << c.learning_gain_unit('p')
       << "], KI [" << c.learning_gain_unit('i') << "], KD [" << c.learning_gain_unit('d')
       << "], A, B [" << c.learning_gain_unit('a') << "]. */\n"
       << "#define " << A << "_LEARN_KP " << lit(a.learning.kp, k + " learning kp") << "\n"
       << "#define " << A << "_LEARN_KI " << lit(a.learning.ki, k + " learning ki") << "\n"
       << "#define " << A << "_LEARN_KD " << lit(a.learning.kd, k + " learning kd") << "\n"
       << "#define " << A << "_LEARN_A " << lit(a.coeffs.a, k + " a") << "\n"
       << "#define " << A << "_LEARN_B " << lit(a.coeffs.b, k + " b") << "\n"
       << "/* Convergence certificate: spectral radius, induced 2-norm, sup_w |Q (1 - L H)|. */\n"
       << "#define " << A << "_SPECTRAL_RADIUS "
       << lit(a.certificate.spectral_radius, k + " spectral_radius") << "\n"
       << "#define " << A << "_NORM2 " << lit(a.certificate.norm2, k + " norm2") << "\n"
       << "#define " << A << "_FREQ_SUP " << lit(a.certificate.freq_sup, k + " freq_sup") << "\n";
  }
  os << "\n" << c_feedforward_block(c, name);
  os << "\n#endif /* " << guard << " */\n";
  return os.str();
}

}  // namespace pdilc
