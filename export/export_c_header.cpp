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

// PDILC's hybrid table and its lookup (PositionTable, position_grid.hpp), in C. Everything the
// lookup compares is in µm, as pdilc has it: a position p [unit] is multiplied by UM_PER_UNIT
// first, so that with the same position the C code takes pdilc's branches bit for bit.
std::string pdilc_table_block(const ExportedController& c, const std::string& name,
                              bool tables_as_data) {
  const std::string N = upper_case(name);
  const std::string P = N + "_FF_";
  const std::string u = c.position_unit();
  const bool samples = c.sample_grid();
  const std::size_t rb = c.rest_before, ra = c.rest_after, m = c.grid_um.nodes;
  std::ostringstream os;
  os << "/* The table of each axis, ENTRIES = REST_BEFORE + NODES + REST_AFTER entries in this "
        "order:\n"
     << " * REST_BEFORE entries by the sample count k since the trial started (until the "
        "commanded\n"
     << " * master leaves its start), NODES entries by the master's position, REST_AFTER "
        "entries by the\n"
     << " * sample count since the commanded master arrived at its end (the last one held). "
        "*/\n"
     << "#define " << P << "REST_BEFORE " << rb << "\n"
     << "#define " << P << "NODES " << m << "\n"
     << "#define " << P << "REST_AFTER " << ra << "\n"
     << "#define " << P << "ENTRIES " << c.table_size << "\n"
     << "/* 1: the sample grid (NODES positions in " << name
     << "_ff_nodes_um, linear interpolation between\n"
     << " * neighbours, exactly the node's value on a node); 0: the uniform grid, node i at X0 + "
        "i DX, a\n"
     << " * zero-order hold per cell [x_i, x_i + DX). */\n"
     << "#define " << P << "SAMPLE_GRID " << (samples ? 1 : 0) << "\n"
     << "/* The grid as pdilc has it [um] (used by the lookup) and in " << u << " (for reference)"
     << (samples ? "; the sample grid: its first node and mean spacing" : "") << ". */\n"
     << "#define " << P << "X0_UM " << lit(c.grid_um.x0, "grid x0") << "\n"
     << "#define " << P << "DX_UM " << lit(c.grid_um.dx, "grid dx") << "\n"
     << "#define " << P << "X0 " << lit(c.x0, "grid x0") << "\n"
     << "#define " << P << "DX " << lit(c.dx, "grid dx") << "\n"
     << "/* The arrival rule [um]: the commanded master has left its start at the first sample k "
        ">= 1\n"
     << " * with |x_cmd - MASTER_START_UM| > REST_TOL_UM, and has arrived at the first later "
        "sample with\n"
     << " * |x_cmd - MASTER_END_UM| <= REST_TOL_UM (1e-9 of the travel); in " << u
     << ": MASTER_START, MASTER_END. */\n"
     << "#define " << P << "MASTER_START_UM " << lit(c.master_start_um, "master start") << "\n"
     << "#define " << P << "MASTER_END_UM " << lit(c.master_end_um, "master end") << "\n"
     << "#define " << P << "REST_TOL_UM " << lit(c.rest_tol_um, "rest tolerance") << "\n"
     << "#define " << P << "MASTER_START " << lit(c.master_start, "master start") << "\n"
     << "#define " << P << "MASTER_END " << lit(c.master_end, "master end") << "\n"
     << "/* 1: the slave's table is looked up at the master's commanded position; 0: at its "
        "measured\n"
     << " * position. The master's table is always looked up at its commanded position. */\n"
     << "#define " << P << "SLAVE_AT_COMMANDED " << (c.index == PdilcIndex::commanded ? 1 : 0)
     << "\n\n";
  if (samples)
    write_array(os, name + "_ff_nodes_um", P + "NODES", c.grid_um.positions, "grid nodes");
  if (!tables_as_data)
    for (const ExportedAxis& a : c.axis)
      write_array(os, name + "_ff_" + a.name, P + "ENTRIES", a.feedforward,
                  "feedforward." + a.name);
  os << "\n/* Node cell of master position p [" << u
     << "]: pdilc's PositionGrid::cell on the um grid, the last node <= p\n"
     << " * clamped to [0, NODES-1]. */\n"
     << "static inline size_t " << name << "_ff_cell(double p) {\n"
     << "  const double x = p * " << N << "_UM_PER_UNIT;\n";
  if (samples)
    os << "  size_t lo = 1, hi = " << P << "NODES; /* the first node > x, by bisection */\n"
       << "  if (!(x > " << name << "_ff_nodes_um[0])) return 0; /* below the grid (or NaN) */\n"
       << "  while (lo < hi) {\n"
       << "    const size_t mid = lo + (hi - lo) / 2;\n"
       << "    if (x < " << name << "_ff_nodes_um[mid])\n"
       << "      hi = mid;\n"
       << "    else\n"
       << "      lo = mid + 1;\n"
       << "  }\n"
       << "  return lo - 1;\n"
       << "}\n";
  else
    os << "  const double c = floor((x - " << P << "X0_UM) / " << P << "DX_UM + 1e-9);\n"
       << "  if (!(c > 0.0)) return 0; /* below the grid (or NaN) */\n"
       << "  if (c >= (double)(" << P << "NODES - 1)) return " << P << "NODES - 1; /* above */\n"
       << "  return (size_t)c;\n"
       << "}\n";
  os << "\n/* Table entry at sample k of a trial (k = 0: the first sample) with the lookup "
        "position p ["
     << u << "];\n"
     << " * k_start, k_end: the samples at which the commanded master left its start and "
        "arrived at its\n"
     << " * end (-1: not yet). pdilc's PositionTable::entry. */\n"
     << "static inline size_t " << name
     << "_ff_entry(long k, long k_start, long k_end, double p) {\n"
     << "  if (k < 0) k = 0;\n";
  if (rb > 0)
    os << "  if (k_start < 0 || k < k_start) return (size_t)(k < " << P << "REST_BEFORE ? k : " << P
       << "REST_BEFORE - 1);\n";
  else
    os << "  (void)k_start; /* no rest before: the nodes from the first sample */\n";
  if (ra > 0)
    os << "  if (k_end >= 0 && k >= k_end) {\n"
       << "    const long j = k - k_end;\n"
       << "    return " << P << "REST_BEFORE + " << P << "NODES + (size_t)(j < " << P
       << "REST_AFTER ? j : " << P << "REST_AFTER - 1);\n"
       << "  }\n";
  else
    os << "  (void)k_end; /* no rest after: the nodes to the end */\n";
  os << "  return " << (rb > 0 ? P + "REST_BEFORE + " : std::string()) << name
     << "_ff_cell(p);\n}\n";
  os << "\n/* The value of `table` at sample k (pdilc's PositionTable::at)"
     << (samples ? ": on the nodes, linear\n * interpolation between the node of the cell and "
                   "the next one, exactly the node's value on a node."
                 : ": a zero-order hold per cell.")
     << " */\n"
     << "static inline double " << name
     << "_ff_value(const double *table, long k, long k_start, long k_end, double p) {\n"
     << "  const size_t i = " << name << "_ff_entry(k, k_start, k_end, p);\n";
  if (samples) {
    os << "  size_t c;\n  double x, w;\n";
    if (rb > 0) os << "  if (i < " << P << "REST_BEFORE) return table[i];\n";
    os << "  if (i >= " << P << "REST_BEFORE + " << P << "NODES) return table[i];\n"
       << "  c = i - " << P << "REST_BEFORE;\n"
       << "  if (c + 1 >= " << P << "NODES) return table[i];\n"
       << "  x = p * " << N << "_UM_PER_UNIT;\n"
       << "  w = (x - " << name << "_ff_nodes_um[c]) / (" << name << "_ff_nodes_um[c + 1] - "
       << name << "_ff_nodes_um[c]);\n"
       << "  w = w > 0.0 ? (w < 1.0 ? w : 1.0) : 0.0;\n"
       << "  return w == 0.0 ? table[i] : (1.0 - w) * table[i] + w * table[i + 1];\n";
  } else {
    os << "  return table[i];\n";
  }
  os << "}\n";
  os << "\n/* One trial of the controller: the sample count k and the samples at which the "
        "commanded\n"
     << " * master left its start and arrived at its end (-1: not yet). */\n"
     << "struct " << name << "_ff_trial {\n  long k, k_start, k_end;\n};\n\n"
     << "/* Before the first sample of a trial (the servo period the learned move starts in). */\n"
     << "static inline void " << name << "_ff_trial_begin(struct " << name << "_ff_trial *t) {\n"
     << "  t->k = -1;\n  t->k_start = -1;\n  t->k_end = -1;\n}\n\n"
     << "/* Once per servo period, before the lookups: the next sample, with the master's "
        "commanded\n"
     << " * position x_cmd [" << u << "]; applies the arrival rule. */\n"
     << "static inline void " << name << "_ff_trial_step(struct " << name
     << "_ff_trial *t, double x_cmd) {\n"
     << "  const double x = x_cmd * " << N << "_UM_PER_UNIT;\n"
     << "  ++t->k;\n";
  if (rb > 0)
    os << "  if (t->k_start < 0) {\n"
       << "    if (t->k >= 1 && fabs(x - " << P << "MASTER_START_UM) > " << P
       << "REST_TOL_UM) t->k_start = t->k;\n"
       << "    return;\n  }\n";
  else
    os << "  if (t->k_start < 0) {\n    t->k_start = t->k; /* no rest before */\n    return;\n  "
          "}\n";
  if (ra > 0)
    os << "  if (t->k_end < 0 && fabs(x - " << P << "MASTER_END_UM) <= " << P
       << "REST_TOL_UM) t->k_end = t->k;\n";
  else
    os << "  (void)x; /* no rest after */\n";
  os << "}\n";
  if (tables_as_data) return os.str();
  for (const ExportedAxis& a : c.axis)
    os << "\n/* Learned feedforward of axis " << a.name << " [" << c.feedforward_unit()
       << "] in the trial's current sample, p [" << u << "] = the\n * " << c.lookup_position_text(a)
       << ". */\n"
       << "static inline double " << name << "_ff_" << a.name << "_at(const struct " << name
       << "_ff_trial *t, double p) {\n"
       << "  return " << name << "_ff_value(" << name << "_ff_" << a.name
       << ", t->k, t->k_start, t->k_end, p);\n}\n";
  return os.str();
}

}  // namespace

std::string c_feedforward_block(const ExportedController& c, const std::string& name,
                                bool tables_as_data) {
  const std::string N = upper_case(name);
  const std::string u = c.position_unit();
  std::ostringstream os;
  os << "/* Learned feedforward tables [" << c.feedforward_unit() << "]. */\n";
  if (c.position_indexed()) {
    os << pdilc_table_block(c, name, tables_as_data);
  } else {
    os << "#define " << N << "_FF_SAMPLES " << c.table_size << "\n\n";
    if (!tables_as_data)
      for (const ExportedAxis& a : c.axis)
        write_array(os, name + "_ff_" + a.name, N + "_FF_SAMPLES", a.feedforward,
                    "feedforward." + a.name);
    os << "\n/* Table index of sample k (t = k Ts): clamped to [0, SAMPLES-1]. */\n"
       << "static inline size_t " << name << "_ff_index(long k) {\n"
       << "  if (k <= 0) return 0;\n"
       << "  if (k >= (long)" << N << "_FF_SAMPLES) return " << N << "_FF_SAMPLES - 1;\n"
       << "  return (size_t)k;\n"
       << "}\n";
    if (tables_as_data) return os.str();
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
    head.push_back("Learned feedforward, PDILC's table of the master (" + m + ") [" + u +
                   "], per axis " + std::to_string(c.rest_before) + " + " +
                   std::to_string(c.grid_um.nodes) + " + " + std::to_string(c.rest_after) +
                   " entries:");
    head.push_back("  the rest before (by the sample count since the trial started, until the");
    head.push_back("  commanded master leaves its start), the nodes (by the master's position: " +
                   std::string(c.sample_grid() ? "the sample grid, linear interpolation"
                                               : "a zero-order hold per cell") +
                   "),");
    head.push_back("  the rest after (by the sample count since the commanded master arrived at");
    head.push_back(
        "  its end). Exactly pdilc's PositionTable, the grid kept in um as pdilc has it.");
    head.push_back("Use: struct " + name + "_ff_trial t; " + name +
                   "_ff_trial_begin(&t) when the learned move starts; then");
    head.push_back("  once per servo period " + name + "_ff_trial_step(&t, x_cmd) and");
    for (const ExportedAxis& a : c.axis)
      head.push_back("  " + name + "_ff_" + a.name + "_at(&t, p), p = the " +
                     c.lookup_position_text(a) + ",");
    head.push_back("  all positions [" + u + "]. " + name +
                   "_ff_value(table, k, k_start, k_end, p) is the same lookup, stateless.");
  } else {
    head.push_back(
        "Learned feedforward, indexed by time sample k (t = k Ts from the start of the "
        "trajectory):");
    head.push_back("  " + name + "_ff_x_at_sample(k), " + name +
                   "_ff_y_at_sample(k): table[clamp(k, 0, " + N + "_FF_SAMPLES-1)].");
  }
  head.push_back(
      "Plain C99, no allocation, no hidden state: callable from a real-time thread. Link with "
      "-lm (floor, fabs).");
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
  if (c.contour_learning) {
    // CCILC: how the table was learned (the controller plays it) and what certifies it.
    const std::string C = N + "_CONTOUR";
    const PidGains& g = *c.contour_learning;
    os << "\n/* CCILC contour learning term of eq. (C3), coupling gains \"" << c.coupling
       << "\": KP, KI, KD, A, B in the axes' learning units. The joint iteration of both axes "
          "and the coupling certifies it (spectral radius, induced 2-norm, frozen-direction "
          "bound); the per-axis certificates above have the coupling removed. */\n"
       << "#define " << C << "_LEARN_KP " << lit(g.kp, "contour learning kp") << "\n"
       << "#define " << C << "_LEARN_KI " << lit(g.ki, "contour learning ki") << "\n"
       << "#define " << C << "_LEARN_KD " << lit(g.kd, "contour learning kd") << "\n"
       << "#define " << C << "_LEARN_A " << lit(c.contour_coeffs.a, "contour a") << "\n"
       << "#define " << C << "_LEARN_B " << lit(c.contour_coeffs.b, "contour b") << "\n";
    if (c.coupled_certificate)
      os << "#define " << N << "_COUPLED_SPECTRAL_RADIUS "
         << lit(c.coupled_certificate->spectral_radius, "coupled spectral_radius") << "\n"
         << "#define " << N << "_COUPLED_NORM2 "
         << lit(c.coupled_certificate->norm2, "coupled norm2") << "\n"
         << "#define " << N << "_COUPLED_FREQ_SUP "
         << lit(c.coupled_certificate->freq_sup, "coupled freq_sup") << "\n";
  }
  os << "\n" << c_feedforward_block(c, name);
  os << "\n#endif /* " << guard << " */\n";
  return os.str();
}

}  // namespace pdilc
