#pragma once
// A tuned config converted once into the units a controller loads: the single place where pdilc's
// µm-based numbers become machine-unit numbers, shared by every export format (JSON, LinuxCNC,
// C header, CSV), so that the formats cannot disagree.
//
// Conversion, with f = µm per machine unit (1000 for mm) and time in seconds throughout:
//  - feedback PID (u = Kp e + Ki Ts sum e + Kd (e(k) - e(k-1))/Ts, README "Loop semantics"): the
//    output units are unchanged and e_unit = e_um / f, so Kp, Ki, Kd are multiplied by f.
//  - learned feedforward l: parallel architecture (added to the PID output): output units,
//    unchanged; serial (added to the position command): a position, divided by f.
//  - learning law v(i) = l(i) + a e(i+m) + b e(i+m-1) (eq. (20)): a, b [l units / position unit]
//    scale by f * s, with s = 1 (parallel) or 1/f (serial). Their learning gains scale so that
//    a = Kp + h Ki/2 + Kd/h still holds in the new units: TDILC (h = Ts [s]) all three by f*s;
//    PDILC on the uniform grid (h = Δx, a length) Kp by f*s, Ki by f^2*s, Kd by s; PDILC on
//    the sample grid learns with h = Ts, as TDILC.
//  - positions (grid x0, Δx, RMS errors) are divided by f.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pdilc/export/machine_units.hpp"
#include "pdilc/tuning/tuned_config.hpp"

namespace pdilc {

struct ExportedAxis {
  std::string name;               // "x" | "y"
  int joint = 0;                  // LinuxCNC joint number (0 = x, 1 = y)
  bool is_master = false;         // PDILC master axis (x unless learning.master = y)
  PidGains feedback;              // [out/unit], [out/(unit s)], [out s/unit]
  PidGains feedback_native;       // as in the config [out/µm], [out/(µm s)], [out s/µm]
  std::optional<double> u_limit;  // actuator limit |u| <= u_limit [out] (unchanged)
  int delay_samples = 0;
  PidGains learning;            // learning gains in export units (see the file comment)
  LearningCoefficients coeffs;  // a, b of eq. (20) in export units
  PidGains learning_native;     // as in the config (pdilc units)
  LearningCoefficients coeffs_native;
  std::vector<double> feedforward;  // learned table in export units
  AxisCertificate certificate;
  double rms_error = 0.0;  // tuned run's RMS tracking error [unit]
};

struct ExportedController {
  // Provenance: copied from the config (its own time stamp, never the export's).
  std::string source;  // the config's file name as given to the exporter
  std::string created, notes;
  std::string stage_name, stage_description;
  std::string trajectory, trajectory_description, integrator;

  MachineUnits units = MachineUnits::mm;
  double um_per_unit = 1000.0;
  double ts_s = 1e-3;                 // sample period [s]
  std::int64_t servo_period_ns = 0;   // Ts rounded to whole ns (LinuxCNC SERVO_PERIOD)
  bool servo_period_rounded = false;  // Ts is not a whole number of ns

  ControllerKind controller = ControllerKind::tdilc;
  Architecture architecture = Architecture::parallel;
  QFilterSpec q;
  int lead = 1;
  int iterations = 0;
  int master = 0;  // 0 = x, 1 = y (PDILC)

  // Learning grid step h: Ts [s] (TDILC) or Δx [unit] (PDILC; the sample grid: Ts [s]).
  double step = 0.0;
  PositionGrid grid_um;       // PDILC grid exactly as the config (and the simulator) has it [µm]
  double x0 = 0.0, dx = 0.0;  // the same grid in export units [unit] (sample grid: mean spacing)
  std::vector<double> nodes;  // PDILC: every node's position [unit] (both grids)
  std::size_t table_size = 0;

  // PDILC's hybrid table, per axis [rest_before | grid_um.nodes | rest_after] (PositionTable,
  // position_grid.hpp): the rest before acts by the sample count since the trial started until
  // the commanded master leaves its start, the rest after by the sample count since the
  // commanded master arrived at its end, the nodes in between at the lookup position.
  PdilcEnds ends = PdilcEnds::pinned;
  PdilcIndex index = PdilcIndex::measured;  // where the slave looks its table up
  std::size_t rest_before = 0, rest_after = 0;
  // The arrival rule (find_rests, learning_setup.hpp): the commanded master has left its start
  // at the first sample k >= 1 with |x_cmd - master_start| > rest_tol, and has arrived at the
  // first later sample with |x_cmd - master_end| <= rest_tol. In µm as pdilc has them (the
  // controllers compare x_cmd [unit] * um_per_unit with these), and in export units.
  double master_start_um = 0.0, master_end_um = 0.0, rest_tol_um = 0.0;
  double master_start = 0.0, master_end = 0.0, rest_tol = 0.0;

  ExportedAxis axis[2];
  // CCILC: the contour learning gains and a_c, b_c of eq. (C3) (export units, scaled as the
  // axes' time-indexed gains), the estimator of the coupling gains, and the certificate of the
  // joint iteration. They document how the table was learned: the controller plays it.
  std::optional<PidGains> contour_learning;
  LearningCoefficients contour_coeffs;
  std::string coupling;
  std::optional<AxisCertificate> coupled_certificate;
  double rms_contour = 0.0, baseline_rms_contour = 0.0;  // [unit]

  bool position_indexed() const { return controller == ControllerKind::pdilc; }
  // The learning step h is the uniform grid's Δx (a length), not Ts.
  bool step_is_length() const { return position_indexed() && !grid_um.sample_grid(); }
  bool sample_grid() const { return position_indexed() && grid_um.sample_grid(); }
  const char* position_unit() const { return to_string(units); }
  // Unit of the feedforward tables: "input units" (parallel) or the position unit (serial).
  std::string feedforward_unit() const;
  // Units of the learning gains kp, ki, kd and of a, b, as text ("input units/mm", "1", ...).
  std::string learning_gain_unit(char which) const;  // 'p', 'i', 'd' or 'a' (a and b)
  std::string feedback_gain_unit(char which) const;  // 'p', 'i', 'd'
  // PDILC: axis `a`'s table is looked up at the master's commanded position (the master
  // always; the slave with index commanded), else at its measured position.
  bool at_commanded(const ExportedAxis& a) const {
    return a.is_master || index == PdilcIndex::commanded;
  }
  // "commanded" | "measured" position of the master, in words, for axis `a`.
  std::string lookup_position_text(const ExportedAxis& a) const;
  // One line: where the learned signal enters the loop.
  std::string feedforward_entry() const;
};

// Validates the config again (it may have been built in memory) and converts it. `source` names
// the config in every exported file.
ExportedController make_exported_controller(const TunedConfig& config, MachineUnits units,
                                            const std::string& source);

}  // namespace pdilc
