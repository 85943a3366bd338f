#pragma once
// A tuned configuration: what `pdilc tune` writes and `pdilc export` reads. One self-contained
// TOML file: the stage with its tuned feedback and learning gains, the learning settings, the
// scenario it was tuned on, the learned feedforward tables (the learning limit's where learning
// reaches one, else the tuned run's last iteration), and the numbers that certify it.
#include <optional>
#include <string>
#include <vector>

#include "pdilc/learning/learning_run.hpp"
#include "pdilc/learning/learning_setup.hpp"
#include "pdilc/learning/learning_step.hpp"
#include "pdilc/plants/stage.hpp"

namespace pdilc {

struct AxisCertificate {
  double spectral_radius = 0.0;  // ρ of eq. (23)
  double norm2 = 0.0;            // induced 2-norm σ̄ of the learning iteration
  double freq_sup = 0.0;         // sup_w |Q (1 - L H)|
};

struct TunedConfig {
  static constexpr const char* kKind = "pdilc-tuned-config";
  static constexpr int kVersion = 1;  // learning.ends and the rests: absent = pinned, none

  std::string created;                  // UTC time stamp
  std::string trajectory = "triangle";  // built-in name or CSV path the config was tuned on
  std::string trajectory_description;
  std::string integrator = "exact";
  Stage stage;  // tuned [x|y.feedback] and [x|y.learning]
  // controller, architecture, Q, lead, Δx, master, iterations; CCILC: gains_contour (always
  // set in a config) and coupling
  LearningSettings learning;
  // Learned feedforward applied in the tuned run's last iteration [input units, or µm of
  // reference offset for the serial architecture]: TDILC time-indexed from t = 0 at stage.ts_s;
  // PDILC indexed by the nodes of `grid`, zero-order hold per cell.
  // PDILC with its rests learned in time (learning.ends = time): the first rest_before entries
  // act at samples 0 .. rest_before - 1, the next grid.nodes are the position cells, the last
  // rest_after act at the trajectory's last rest_after samples (PositionTable).
  std::vector<double> feedforward[2];
  // Where the tables come from: "limit" (the learning limit l_inf = map(l_inf), what the tuned
  // gains converge to), "iterations" (the last of `learning.iterations` trials) or "trials"
  // (learned from trials measured on the machine: `pdilc learn`).
  std::string feedforward_source = "iterations";
  PositionGrid grid;  // PDILC only
  std::size_t rest_before = 0, rest_after = 0;
  // PDILC: the master reference's start and end positions [µm] on the trajectory the config
  // was tuned on. A controller finds the rests by them (find_rests, learning_setup.hpp): the
  // rest before lasts until the commanded master leaves its start, the rest after begins when
  // it arrives at its end.
  double master_start_um = 0.0, master_end_um = 0.0;
  // The tables as the trial looks them up, for a trajectory of `samples` samples.
  PositionTable table_view(int axis, std::size_t samples) const;
  // The tables on another trajectory of the same path (a feed override), as a controller that
  // finds the rests on the master's commanded reference `master_ref` [µm] applies them.
  PositionTable table_view(int axis, const std::vector<double>& master_ref) const;
  // Outcomes of the tuned run on the scenario [µm].
  double rms_x = 0.0, rms_y = 0.0, rms_contour = 0.0;
  double baseline_rms_contour = 0.0;  // the paper's gains on the same scenario and budget
  // Per axis: each axis' own learning (for CCILC with the coupling removed: context only).
  AxisCertificate certificate[2];
  // CCILC: the joint lifted iteration of both axes and the coupling (coupled_convergence.hpp),
  // the one that certifies what runs. Absent for the other controllers.
  std::optional<AxisCertificate> coupled_certificate;
  std::string notes;

  // Throws pdilc::Error naming the field on any inconsistency (sizes, non-finite values, ...).
  void validate() const;
};

std::string tuned_config_to_toml(const TunedConfig& c);
// Atomic: a tuned config is never written half.
void write_tuned_config(const std::string& path, const TunedConfig& c);
// Throws "FILE: not a pdilc tuned config ..." for any other TOML document (a stage file, say),
// and FILE:LINE: field: ... for a malformed one.
TunedConfig load_tuned_config(const std::string& path);
TunedConfig parse_tuned_config(const std::string& text, const std::string& name);

// The config of a finished learning run (the tuner's result, or any run).
TunedConfig make_tuned_config(const Stage& stage, const Trajectory& trajectory,
                              const LearningSettings& settings, const LearningSetup& setup,
                              const LearningRun& run);
// The same config carrying the learning limit's tables and the RMS values of the trial that
// applies them (source "limit"); `limit` must be solved, with tables of the config's sizes.
void use_limit_tables(TunedConfig& config, const Tables& learned, double rms_x, double rms_y,
                      double rms_contour);

}  // namespace pdilc
