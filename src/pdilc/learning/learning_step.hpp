#pragma once
// The trial-to-trial map of a learning controller: apply each axis' learned table in one trial,
// then compute the next tables from that trial's errors,
//   tables_{j+1} = map(tables_j) = law(tables_j, errors of trial(tables_j)).
// run_learning() repeats it; converged_limit() finds its fixed point. A learning law other than
// eq. (20)'s plugs in through LearningLaw.
//  - TDILC: a table is the time signal (N samples), its errors the time errors.
//  - PDILC (eqs. (16)-(20)): a table over the master-position grid (with its rests learned in
//    time: rest, nodes, rest, one sequence). The master's table is looked up at its reference
//    x_d(k) and learns from its error where the reference passes the nodes; the slave's is
//    looked up at the commanded master position too (--index commanded) and learns the same
//    way, or (--index measured) at the master position measured at sample k (causal) and
//    learns from e_s(x_i) = s_d(x_i) - s where the measured master passes x_i
//    (docs/learning.md).
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "pdilc/learning/learning_setup.hpp"
#include "pdilc/learning/trial.hpp"

namespace pdilc {

// One learned table per axis (0 = x, 1 = y), as the controller applies it.
using Tables = std::array<std::vector<double>, 2>;

// A learning law: the next table of one axis from the table applied in a trial and that trial's
// errors on the same grid (what the controller measured). Immutable; update() is thread-safe.
class LearningLaw {
 public:
  virtual ~LearningLaw() = default;
  virtual std::string name() const = 0;
  // l: the table applied (n entries), e: the errors on its grid (n entries), next: n entries
  // (aliases neither).
  virtual void update(int axis, const double* l, const double* e, std::size_t n,
                      double* next) const = 0;
  // Both axes from one trial: l[a] the table applied, e[a] its errors, next[a] sized like l[a].
  // A law that couples the axes (cross-coupled ILC) overrides it; by default each axis learns
  // alone through update().
  virtual void update_axes(const Tables& l, const std::array<const double*, 2>& e,
                           Tables& next) const;
};

// The PD-type law of eqs. (5), (17)-(20) with the setup's coefficients, lead and Q
// (learning_update()), for a time-indexed table. PDILC's tables (LearningStep) apply the same
// law per part: the time-indexed rests with the coefficients of h = Ts, the position cells with
// those of h = Δx (or, pinned, position_learning_update()).
class PdTypeLaw : public LearningLaw {
 public:
  explicit PdTypeLaw(const LearningSetup& setup);
  std::string name() const override { return "pd-type"; }
  void update(int axis, const double* l, const double* e, std::size_t n,
              double* next) const override;

 private:
  LearningCoefficients coeffs_[2];
  int lead_ = 1;
  QFilter q_;
};

// The map of one setup on one runner (both copied: cheap, the trajectory is shared). A
// workspace: it holds per-trial scratch, so use one per thread. Without `law`, the setup's own:
// make_learning_law() (learning_laws.hpp). A custom law applies to time-indexed setups.
class LearningStep {
 public:
  LearningStep(const TrialRunner& runner, const LearningSetup& setup,
               std::shared_ptr<const LearningLaw> law = nullptr);

  const TrialRunner& runner() const { return runner_; }
  const LearningSetup& setup() const { return setup_; }
  // The law (PDILC: the PD-type law, applied per part of its tables: see update()).
  const LearningLaw& law() const { return *law_; }
  std::size_t table_size(int axis) const;  // entries of each axis' table
  Tables zero_tables() const;              // feedback only

  // One trial applying `tables` (nullptr: feedback only) into `trace` (its storage reused).
  // Throws pdilc::Error when the simulation produced a non-finite value.
  void run_trial(const Tables* tables, TrialTrace& trace,
                 ContourMode contour = ContourMode::per_sample, int trial = 0);
  // The next tables from the trial `trace` that applied `tables`.
  void update(const Tables& tables, const TrialTrace& trace, Tables& next);
  // next = map(tables): run_trial, then update; `trace` receives the trial.
  void apply(const Tables& tables, Tables& next, TrialTrace& trace,
             ContourMode contour = ContourMode::none, int trial = 0);

 private:
  TrialRunner runner_;
  LearningSetup setup_;
  std::shared_ptr<const LearningLaw> law_;
  bool pdilc_ = false;
  // table looked up at the commanded master position (ref_entry_, ref_weight_) into out.
  void lookup_at_reference(const double* table, double* out) const;
  // PDILC scratch: the tables looked up at the commanded master position, the table entry and
  // interpolation weight the master reference reads at each sample (the same in every trial),
  // the slave's crossings of this trial, the errors on the nodes and in table order.
  std::vector<double> applied_[2];
  std::vector<std::size_t> ref_entry_;
  std::vector<double> ref_weight_;
  Crossings slave_crossings_;
  std::vector<double> err_grid_[2], err_seq_[2];
};

}  // namespace pdilc
