#include "pdilc/learning/learning_step.hpp"

#include <algorithm>

#include "pdilc/base/error.hpp"
#include "pdilc/learning/learning_laws.hpp"

namespace pdilc {

PdTypeLaw::PdTypeLaw(const LearningSetup& setup) : lead_(setup.lead), q_(setup.q) {
  coeffs_[0] = setup.coeffs[0];
  coeffs_[1] = setup.coeffs[1];
}

void PdTypeLaw::update(int axis, const double* l, const double* e, std::size_t n,
                       double* next) const {
  learning_update(l, e, n, lead_, coeffs_[axis], q_, next);
}

void LearningLaw::update_axes(const Tables& l, const std::array<const double*, 2>& e,
                              Tables& next) const {
  for (int a = 0; a < 2; ++a) update(a, l[a].data(), e[a], l[a].size(), next[a].data());
}

LearningStep::LearningStep(const TrialRunner& runner, const LearningSetup& setup,
                           std::shared_ptr<const LearningLaw> law)
    : runner_(runner), setup_(setup), law_(std::move(law)) {
  require(setup_.controller != ControllerKind::fb,
          "learning step: controller fb has no learning iteration: expected tdilc, pdilc or "
          "ccilc");
  pdilc_ = setup_.controller == ControllerKind::pdilc;
  const std::size_t n = runner_.size();
  require(pdilc_ || setup_.grid_points == n, "learning setup was resolved for ", setup_.grid_points,
          " samples, the trajectory has ", n);
  require(!law_ || !pdilc_, "learning step: the learning law ", law_ ? law_->name() : "",
          " applies to time-indexed tables (TDILC), not to PDILC's position tables");
  if (!law_) law_ = make_learning_law(runner_, setup_);
  if (pdilc_) {
    require(setup_.master_ref_positions.size() == n, "learning step: the PDILC setup was resolved ",
            "for ", setup_.master_ref_positions.size(), " samples, the trajectory has ", n);
    for (auto& g : err_grid_) g.resize(setup_.grid_points);
    for (auto& e : err_seq_) e.resize(setup_.table_size());
    for (auto& l : applied_) l.resize(n);
    // The entry (and, on the sample grid, the interpolation weight) that the commanded master
    // position reads at each sample: the same in every trial.
    ref_entry_.resize(n);
    ref_weight_.resize(n);
    const PositionTable view = setup_.table_view(nullptr);
    const std::size_t before = setup_.rest_before, M = setup_.grid_points;
    for (std::size_t k = 0; k < n; ++k) {
      const double x = setup_.master_ref_positions[k];
      ref_entry_[k] = view.entry(k, x);
      const bool node = ref_entry_[k] >= before && ref_entry_[k] < before + M;
      ref_weight_[k] = node ? setup_.grid.weight(ref_entry_[k] - before, x) : 0.0;
    }
  }
}

void LearningStep::lookup_at_reference(const double* table, double* out) const {
  for (std::size_t k = 0; k < ref_entry_.size(); ++k) {
    const std::size_t i = ref_entry_[k];
    const double w = ref_weight_[k];
    out[k] = w == 0.0 ? table[i] : (1.0 - w) * table[i] + w * table[i + 1];
  }
}

std::size_t LearningStep::table_size(int) const { return setup_.table_size(); }

Tables LearningStep::zero_tables() const {
  return {std::vector<double>(table_size(0), 0.0), std::vector<double>(table_size(1), 0.0)};
}

void LearningStep::run_trial(const Tables* tables, TrialTrace& trace, ContourMode contour,
                             int trial) {
  if (tables)
    for (int a = 0; a < 2; ++a)
      require((*tables)[a].size() == table_size(a), "learning step: table ", Stage::axis_name(a),
              " has ", (*tables)[a].size(), " entries: expected ", table_size(a));
  if (!pdilc_) {
    runner_.run(tables ? (*tables)[0].data() : nullptr, tables ? (*tables)[1].data() : nullptr,
                setup_.architecture, trace, contour, trial);
    return;
  }
  const int master = setup_.master, slave = 1 - master;
  if (setup_.index == PdilcIndex::commanded) {
    // Both tables looked up at the master's commanded position: known before the trial, so the
    // trial is the time-indexed one with these signals.
    if (tables)
      for (int a = 0; a < 2; ++a) lookup_at_reference((*tables)[a].data(), applied_[a].data());
    runner_.run(tables ? applied_[0].data() : nullptr, tables ? applied_[1].data() : nullptr,
                setup_.architecture, trace, contour, trial);
    return;
  }
  // Master: its table looked up at its reference position; slave: its table looked up at the
  // master position measured at each sample (causal), inside the trial.
  if (tables) lookup_at_reference((*tables)[master].data(), applied_[master].data());
  runner_.run_position(master, tables ? applied_[master].data() : nullptr,
                       setup_.table_view(tables ? (*tables)[slave].data() : nullptr),
                       setup_.architecture, trace, contour, trial);
}

void LearningStep::update(const Tables& tables, const TrialTrace& trace, Tables& next) {
  if (!pdilc_) {
    std::array<const double*, 2> e{};
    for (int a = 0; a < 2; ++a) {
      e[a] = (a == 0 ? trace.x : trace.y).seen_e().data();
      next[a].resize(tables[a].size());
    }
    law_->update_axes(tables, e, next);
    return;
  }
  // PDILC: the PD-type law on each table (learning_setup.hpp).
  const LearningSetup& s = setup_;
  const std::size_t n = runner_.size(), M = s.grid_points, before = s.rest_before;
  const int master = s.master;
  for (int a = 0; a < 2; ++a) {
    const AxisTrace& at = a == 0 ? trace.x : trace.y;
    std::vector<double>& g = err_grid_[a];
    if (a == master || s.index == PdilcIndex::commanded) {
      // The error where the commanded master passes the nodes (the tables are indexed by x_d).
      sample_at_crossings(s.master_ref_crossings, at.seen_e().data(), g.data());
    } else {
      // Slave error in the position domain: the contour at the node minus the slave output at
      // the moment the measured master passes the node (from the first sample of the move).
      const AxisTrace& tm = master == 0 ? trace.x : trace.y;
      find_crossings(s.grid, tm.seen_y().data(), n, slave_crossings_, std::min(s.k_move, n - 1));
      sample_at_crossings(slave_crossings_, at.seen_y().data(), g.data());
      for (std::size_t i = 0; i < M; ++i) g[i] = s.slave_ref_nodes[i] - g[i];
    }
    const double* l = tables[a].data();
    next[a].resize(tables[a].size());
    double* out = next[a].data();
    if (s.ends == PdilcEnds::pinned) {
      position_learning_update(l, g.data(), M, s.lead, s.coeffs[a], s.q, out);
      continue;
    }
    // The hybrid table as one sequence: the rest before the move its time errors, the nodes
    // their position-domain errors, the rest after it its time errors; one stencil and one Q.
    std::vector<double>& E = err_seq_[a];
    const double* e = at.seen_e().data();
    // (On a carried-over trajectory a rest may be shorter than the table's: its entries past
    // the trial's end take the last error.)
    for (std::size_t j = 0; j < before; ++j) E[j] = e[std::min(j, n - 1)];
    std::copy(g.begin(), g.end(), E.begin() + static_cast<std::ptrdiff_t>(before));
    for (std::size_t j = 0; j < s.rest_after; ++j)
      E[before + M + j] = e[std::min(s.k_arrive + j, n - 1)];
    table_learning_update(l, E.data(), s.table_size(), s.lead, s.time_coeffs[a], s.coeffs[a],
                          before, before + M, s.q, out);
  }
}

void LearningStep::apply(const Tables& tables, Tables& next, TrialTrace& trace, ContourMode contour,
                         int trial) {
  run_trial(&tables, trace, contour, trial);
  update(tables, trace, next);
}

}  // namespace pdilc
