#include "pdilc/export/export_csv.hpp"

#include <sstream>

#include "pdilc/base/number_text.hpp"
#include "pdilc/export/export_header_text.hpp"

namespace pdilc {
namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s;
}

}  // namespace

std::vector<std::string> feedforward_csv_header(const ExportedController& c) {
  if (c.position_indexed())
    return {"entry", "part", "index", std::string("x_") + c.position_unit(), "ff_x", "ff_y"};
  return {"sample", "t_s", "ff_x", "ff_y"};
}

std::string feedforward_csv(const ExportedController& c) {
  const std::string u = c.position_unit();
  std::vector<std::string> head = export_preamble(c, "learned feedforward tables (CSV)");
  if (c.position_indexed()) {
    const std::string m = Stage::axis_name(c.master);
    head.push_back("PDILC's table of the master " + m +
                   ", one row per entry, in the order pdilc "
                   "applies them:");
    head.push_back(
        "  part 0: the rest before, index = sample k since the trial started (until "
        "the commanded master");
    head.push_back(
        "    leaves its start; the last row of the part is held), x = the master's "
        "start;");
    head.push_back(
        std::string("  part 1: the nodes, index = node i, x = its position [") + u + "], " +
        (c.sample_grid()
             ? "linear interpolation between neighbouring nodes (exactly the"
             : "a zero-order hold over [x_i, x_i + dx), dx = " + exact_number(c.dx, "dx") + " " +
                   u + " (" + exact_number(c.grid_um.dx, "dx") + " um); below the first"));
    head.push_back(c.sample_grid()
                       ? "    node's value on a node), below the first node the first, above the "
                         "last the last;"
                       : "    node the first, above the last the last;");
    head.push_back(
        "  part 2: the rest after, index = samples since the commanded master arrived at its "
        "end, x = its end.");
    head.push_back(
        "Arrival rule: left its start at the first sample k >= 1 with |x_cmd - start| "
        "> tolerance, arrived at");
    head.push_back(
        "  the first later sample with |x_cmd - end| <= tolerance. The master's nodes "
        "at its commanded position,");
    head.push_back(std::string("  the slave's at the master's ") +
                   (c.index == PdilcIndex::commanded ? "commanded" : "measured") +
                   " position. Columns ff_x, ff_y [" + c.feedforward_unit() + "].");
    head.push_back("lookup: grid=" + std::string(c.sample_grid() ? "samples" : "uniform") +
                   " rest_before=" + std::to_string(c.rest_before) +
                   " nodes=" + std::to_string(c.grid_um.nodes) +
                   " rest_after=" + std::to_string(c.rest_after) + " slave=" + to_string(c.index) +
                   " x0_um=" + exact_number(c.grid_um.x0, "grid x0") +
                   " dx_um=" + exact_number(c.grid_um.dx, "grid dx") +
                   " master_start_um=" + exact_number(c.master_start_um, "master start") +
                   " master_end_um=" + exact_number(c.master_end_um, "master end") +
                   " tolerance_um=" + exact_number(c.rest_tol_um, "tolerance") +
                   " um_per_unit=" + exact_number(c.um_per_unit, "um_per_unit"));
  } else {
    head.push_back("Columns: sample k; t_s = k Ts [s]; ff_x, ff_y [" + c.feedforward_unit() + "].");
    head.push_back("Row k is applied at sample k; after the last row the last value holds.");
  }
  std::ostringstream os;
  os << comment_block(head, "# ") << join(feedforward_csv_header(c)) << "\n";
  const auto& x = c.axis[0].feedforward;
  const auto& y = c.axis[1].feedforward;
  for (std::size_t i = 0; i < c.table_size; ++i) {
    os << i << ",";
    if (c.position_indexed()) {
      const std::size_t rb = c.rest_before, m = c.grid_um.nodes;
      const int part = i < rb ? 0 : (i < rb + m ? 1 : 2);
      const std::size_t index = part == 0 ? i : (part == 1 ? i - rb : i - rb - m);
      const double pos = part == 0 ? c.master_start : (part == 1 ? c.nodes[index] : c.master_end);
      os << part << "," << index << "," << exact_number(pos, "grid position") << ",";
    } else {
      os << exact_number(c.ts_s * static_cast<double>(i), "time") << ",";
    }
    os << exact_number(x[i], "feedforward.x") << "," << exact_number(y[i], "feedforward.y") << "\n";
  }
  return os.str();
}

std::vector<std::string> gains_csv_header() {
  return {"joint",           "kp",       "ki",       "kd",      "u_limit",
          "learn_kp",        "learn_ki", "learn_kd", "learn_a", "learn_b",
          "spectral_radius", "norm2",    "freq_sup"};
}

std::string gains_csv(const ExportedController& c) {
  std::vector<std::string> head = export_preamble(c, "gains (CSV)");
  head.push_back("One row per joint: 0 = axis x, 1 = axis y.");
  head.push_back("kp [" + c.feedback_gain_unit('p') + "], ki [" + c.feedback_gain_unit('i') +
                 "], kd [" + c.feedback_gain_unit('d') + "]: feedback PID;");
  head.push_back(
      "u_limit [input units] (0: the model has none); learning gains (eq. (17)) learn_kp [" +
      c.learning_gain_unit('p') + "],");
  head.push_back(
      "learn_ki [" + c.learning_gain_unit('i') + "], learn_kd [" + c.learning_gain_unit('d') +
      "], and a, b of eq. (20) learn_a, learn_b [" + c.learning_gain_unit('a') + "] with step " +
      (c.step_is_length() ? "dx = " + exact_number(c.step, "dx") + " " + c.position_unit()
                          : "Ts = " + exact_number(c.step, "ts") + " s") +
      ";");
  head.push_back(
      "certificate: spectral_radius, norm2 (induced 2-norm), freq_sup (sup_w |Q (1 - L H)|).");
  std::ostringstream os;
  os << comment_block(head, "# ") << join(gains_csv_header()) << "\n";
  for (const ExportedAxis& a : c.axis) {
    const std::string k = "axis " + a.name;
    const double values[] = {a.feedback.kp,       a.feedback.ki,
                             a.feedback.kd,       a.u_limit ? *a.u_limit : 0.0,
                             a.learning.kp,       a.learning.ki,
                             a.learning.kd,       a.coeffs.a,
                             a.coeffs.b,          a.certificate.spectral_radius,
                             a.certificate.norm2, a.certificate.freq_sup};
    os << a.joint;
    for (double v : values) os << "," << exact_number(v, k + " gains");
    os << "\n";
  }
  return os.str();
}

}  // namespace pdilc
