#pragma once
// The closed-loop check (`pdilc export ... --check-linuxcnc`, docs/export.md): the exported
// controller runs one trial in LinuxCNC's own HAL (sim/run.sh: LinuxCNC's pid, the pdilc_ff
// component, the simulated stage pdilc_plant, streamer and sampler in halrun), and the record is
// compared sample by sample with pdilc's simulation of the same trial (run_tuned_trial).
//
// The comparison: for each of six signals (position, tracking error and plant input of each
// axis) the largest difference over the trial divided by the signal's peak |value| in pdilc's
// trial; max_rel_diff is the largest of the six. The arithmetic is the same in both (the same
// ZOH matrices, the same PID form, the same lookup), so only rounding may differ: the check
// passes at max_rel_diff <= 1e-9. A failed check is an outcome (passed() false), not an error.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "pdilc/export/machine_units.hpp"
#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/tuning/tuned_config.hpp"

namespace pdilc {

// sim/hal_record.txt: halsampler -t lines "k pos_x pos_y u_x u_y", every value times
// 2^linuxcnc::kRecordScaleExponent, k = 0, 1, ... in order.
struct HalRecord {
  std::vector<double> pos[2];  // positions [machine unit]
  std::vector<double> u[2];    // plant inputs [input units]
  std::size_t size() const { return pos[0].size(); }
};
// Throws "FILE:LINE: ..." on a malformed line, a sample out of order, a non-finite value, or a
// record of another length than `samples`.
HalRecord read_hal_record(const std::string& path, std::size_t samples);

struct SignalComparison {
  std::string name;           // "position x", "error y", "output x", ...
  double max_abs_diff = 0.0;  // max_k |hal(k) - pdilc(k)| [µm or input units]
  double peak = 0.0;          // max_k |pdilc(k)|
  double rel_diff = 0.0;      // max_abs_diff / peak (0 when both are 0; 1 when only pdilc's is)
  std::size_t worst_sample = 0;
};

struct LinuxcncCheck {
  static constexpr double kTolerance = 1e-9;
  std::size_t samples = 0;
  std::int64_t servo_period_ns = 0;
  // RMS x, RMS y, exact contour RMS [µm]: of the HAL trial and of pdilc's.
  double hal_rms[3] = {0, 0, 0};
  double pdilc_rms[3] = {0, 0, 0};
  std::vector<SignalComparison> signals;
  double max_rel_diff = 0.0;
  std::vector<std::string> notes;  // what the comparison left out (a sensor model, ...)

  bool passed() const { return max_rel_diff <= kTolerance; }
  std::string summary() const;
  // {"hal":{"rms_x","rms_y","rms_contour"},"pdilc":{...},"max_rel_diff","samples", ...}
  nlohmann::json to_json() const;
};

// The comparison of a record (positions in the unit with `um_per_unit` µm) with pdilc's trial.
LinuxcncCheck compare_hal_record(const TunedConfig& c, const Trajectory& trajectory,
                                 const HalRecord& record, double um_per_unit);

struct LinuxcncCheckOptions {
  bool reset_hal = false;  // run.sh --reset: stop a HAL session left behind first
};

// Runs OUT_DIR/sim/run.sh (written by the linuxcnc export of `c` into out_dir) and compares its
// record. Throws, naming the script and its own one-line reason, when the HAL trial could not
// run (no LinuxCNC, not root, HAL busy, halcompile failing, ...).
LinuxcncCheck check_linuxcnc(const TunedConfig& c, const std::string& out_dir, MachineUnits units,
                             const LinuxcncCheckOptions& options = {});

}  // namespace pdilc
