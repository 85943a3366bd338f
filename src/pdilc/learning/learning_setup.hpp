#pragma once
// Learning-controller settings (what the user chooses) and their resolution against a stage and
// a trajectory (everything an iteration, and the convergence analysis, needs).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pdilc/geometry/contour_error.hpp"
#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/learning/learning_law.hpp"
#include "pdilc/learning/model_law.hpp"
#include "pdilc/learning/q_filter.hpp"
#include "pdilc/plants/stage.hpp"
#include "pdilc/sim/architecture.hpp"
#include "pdilc/sim/position_grid.hpp"

namespace pdilc {

// fb: feedback only; tdilc: time-indexed learning (PD-type law, eq. (20), or a model-based law);
// pdilc: position-indexed learning (eqs. (16)-(20)); ccilc: time-indexed cross-coupled learning
// (pdilc/learning/cross_coupled.hpp).
enum class ControllerKind { fb, tdilc, pdilc, ccilc };
ControllerKind parse_controller(const std::string& name);  // "fb" | "tdilc" | "pdilc" | "ccilc"
const char* to_string(ControllerKind c);
// The learned signal is indexed by time sample (TDILC, CCILC), not by master position.
inline bool time_indexed(ControllerKind c) {
  return c == ControllerKind::tdilc || c == ControllerKind::ccilc;
}

// What PDILC learns while the master's reference rests at the ends of the trial
// (docs/learning.md): `time`: a time-indexed table for the rest before the master's reference
// moves and for the rest after it has stopped, the position table in between (a hybrid table,
// learned and filtered by Q as one sequence in index order); `pinned`: the position table
// alone, its first and last node pinned to zero (the paper-literal table).
enum class PdilcEnds { time, pinned };
PdilcEnds parse_pdilc_ends(const std::string& name);  // "time" | "pinned"
const char* to_string(PdilcEnds e);

// Where PDILC's slave looks its table up (docs/learning.md). The master always looks its table
// up at its commanded position x_d(k).
//  - commanded: at the master's commanded position x_d(k), on the sample grid (one node per
//    reference sample while the master moves; linear interpolation between nodes under a feed
//    override). At nominal speed the table acts sample by sample: PDILC equals TDILC; under an
//    override it follows the path without knowing the override.
//  - measured: at the master's measured position (the paper's reading, section II.B: the slave
//    as a function of the master's actual position), on the uniform Δx grid with a zero-order
//    hold in position (the paper's eqs. (19)-(20)).
enum class PdilcIndex { commanded, measured };
PdilcIndex parse_pdilc_index(const std::string& name);  // "commanded" | "measured"
const char* to_string(PdilcIndex i);

struct LearningSettings {
  ControllerKind controller = ControllerKind::fb;
  Architecture architecture = Architecture::parallel;
  QFilterSpec q;         // identity by default (the paper's Q is not given)
  int lead = 1;          // m: learn from e(k+m) (eq. (5): m = 1)
  int iterations = 200;  // learning trials after iteration 0 (feedback only)
  // Upper bound of `iterations` (a run of the paper's triangle takes ~0.25 ms an iteration:
  // ~25 s at the bound; longer trajectories take proportionally longer).
  static constexpr int kMaxIterations = 100000;
  // PDILC Δx [µm]: a uniform grid. Default: the sample grid with --index commanded; the
  // master's largest travel per sample on the reference with --index measured (every cell
  // gets >= 1 sample).
  std::optional<double> dx_um;
  int master = 0;                            // PDILC master axis: 0 = x (the paper), 1 = y
  PdilcEnds ends = PdilcEnds::time;          // PDILC: the rests at the ends (docs/learning.md)
  PdilcIndex index = PdilcIndex::commanded;  // PDILC: the slave's lookup (docs/learning.md)
  std::optional<PidGains> gains_x, gains_y;  // learning gains; default: the stage's [axis.learning]
  // TDILC's learning law: pd (eq. (20)) or a model-based reference law (norm-optimal, adjoint),
  // which uses the stage's linear loop as its model and needs lead 1.
  LawSpec law;
  // CCILC: the contour learning gains (a_c, b_c of eq. (C3) by eq. (20) with h = Ts; default:
  // the mean of the two axes' learning gains) and the estimator whose coupling gains form and
  // distribute the contour error (eqs. (C1)-(C2)).
  std::optional<PidGains> gains_contour;
  ContourEstimator coupling = ContourEstimator::koren_circular;
  double divergence_factor = 1e6;  // stop when an RMS error exceeds this x its feedback-only value
  void validate() const;           // throws naming the option
};

// Settings resolved for one stage and trajectory. Immutable; shared by all iterations.
struct LearningSetup {
  ControllerKind controller = ControllerKind::fb;
  Architecture architecture = Architecture::parallel;
  int lead = 1;
  int iterations = 0;
  double divergence_factor = 1e6;
  PidGains gains[2];               // learning gains per axis (0 = x, 1 = y)
  LearningCoefficients coeffs[2];  // a, b of eq. (20) per axis
  QFilter q;                       // designed for the learning grid's sampling rate
  double ts_s = 0.0;               // the stage's sample time Ts [s]
  double step = 0.0;  // Ts [s] (TDILC, CCILC, PDILC on the sample grid) or Δx [µm] (uniform grid)
  std::size_t grid_points = 0;  // N samples (TDILC, CCILC) or M nodes (PDILC)

  // TDILC with a model-based law: the law of each axis on its loop model (the stage's linear
  // loop under its feedback gains; a setup for other feedback gains needs resolve_model_laws).
  LawSpec law;
  std::shared_ptr<const ModelLaw> model_law[2];

  // CCILC only.
  PidGains contour_gains;
  LearningCoefficients contour_coeffs;  // a_c, b_c of eq. (C3)
  ContourEstimator coupling = ContourEstimator::koren_circular;

  // PDILC only.
  int master = 0;
  PdilcEnds ends = PdilcEnds::time;
  PdilcIndex index = PdilcIndex::commanded;
  // The hybrid table (ends = time): `rest_before` time-indexed entries for samples
  // 0 .. rest_before - 1 (until the master's reference moves), the M position nodes, then
  // `rest_after` entries for the last samples (since it stopped). Both 0 when pinned. The
  // whole table is one sequence in index order: the learning stencil reaches across the joins
  // and one Q (`q`, at the grid's rate, of table_size() entries) filters it whole.
  std::size_t rest_before = 0, rest_after = 0;
  // On this trajectory: the sample where the master's reference leaves its start and the first
  // sample at its end for good. The rests' entries act by the sample count since the trial
  // started and since k_arrive; on the trajectory the table was learned on k_move =
  // rest_before and k_arrive = N - rest_after (carry_over() moves them for another one).
  std::size_t k_move = 0, k_arrive = 0;
  LearningCoefficients time_coeffs[2];  // eq. (20) with h = Ts, for the time-indexed entries
  PositionGrid grid;
  double nominal_speed_um_s = 0.0;           // cruise (largest) master reference speed
  std::vector<double> slave_ref_nodes;       // slave's contour y_d(x_i) at the nodes [µm]
  Crossings master_ref_crossings;            // Ψ of the master reference (fixed)
  std::vector<double> master_ref_positions;  // the master reference x_d(k) (for Φ)
  // The grid's rate at the nominal master speed [nodes/s]: what Q's cutoff refers to.
  double grid_rate_hz() const;

  // Entries of each axis' learned table: N (TDILC), rest_before + M + rest_after (PDILC).
  std::size_t table_size() const { return rest_before + grid_points + rest_after; }
  // The first sample of the final rest (PDILC: k_arrive).
  std::size_t rest_after_start() const { return k_arrive; }
  // A PDILC table as the trial looks it up.
  PositionTable table_view(const double* table) const;
  std::string describe() const;  // one line for reports
};

// Throws on bad settings for this trajectory: iterations <= 0, a lead not shorter than the
// trajectory, a Q cutoff at or above Nyquist, dx <= 0 or longer than the contour, and for
// PDILC a master that reverses, or crawls while the slave still moves (naming the time span).
LearningSetup resolve_learning(const Stage& stage, const Trajectory& trajectory,
                               const LearningSettings& settings);

// A PDILC setup carried over to another trajectory of the same contour (the same path at
// another speed: a feed override): the same table layout, grid, Q and coefficients, so that a
// table learned with `learned` is applied as it is, looked up on the new reference (its rests
// by the sample count since the trial started and since the master arrived at its end, its
// nodes at the master's position) and learned from the new trial's errors. Throws unless the
// trajectory's master covers the same travel (naming both).
LearningSetup carry_over(const LearningSetup& learned, const Trajectory& trajectory);

// (Re)builds setup.model_law for `samples` samples on the linear part of the stage's axes (its
// saturation and friction dropped: the model of a model-based law is linear). Nothing for the
// PD-type law. Throws for an adjoint step outside (0, 2/||P||^2), naming the axis and the bound.
void resolve_model_laws(const Stage& stage, std::size_t samples, LearningSetup& setup);

}  // namespace pdilc
