#include "pdilc/learning/learning_step.hpp"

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
  if (pdilc_)
    for (auto& g : err_grid_) g.resize(setup_.grid_points);
  if (pdilc_) {
    require(setup_.master_ref_positions.size() == n, "learning step: the PDILC setup was resolved ",
            "for ", setup_.master_ref_positions.size(), " samples, the trajectory has ", n);
    master_applied_.resize(n);
    master_entries_.resize(n);
    const PositionTable view = setup_.table_view(nullptr);
    for (std::size_t k = 0; k < n; ++k)
      master_entries_[k] = view.entry(k, setup_.master_ref_positions[k]);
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
  // Master: its table looked up at its reference position; slave: its table looked up at the
  // master position measured at each sample (causal), inside the trial.
  const int master = setup_.master, slave = 1 - master;
  if (tables) {
    const double* table = (*tables)[master].data();
    for (std::size_t k = 0; k < master_applied_.size(); ++k)
      master_applied_[k] = table[master_entries_[k]];
  }
  runner_.run_position(master, tables ? master_applied_.data() : nullptr,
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
  // PDILC: the PD-type law per part of each table (learning_setup.hpp).
  const LearningSetup& s = setup_;
  const std::size_t n = runner_.size(), M = s.grid_points, before = s.rest_before;
  const int master = s.master;
  for (int a = 0; a < 2; ++a) {
    const AxisTrace& at = a == 0 ? trace.x : trace.y;
    std::vector<double>& g = err_grid_[a];
    if (a == master) {
      // Master error at the passages of its reference (its table is indexed by x_d).
      sample_at_crossings(s.master_ref_crossings, at.seen_e().data(), g.data());
    } else {
      // Slave error in the position domain: the contour at the node minus the slave output at
      // the moment the measured master passes the node (from the master's last sample at rest).
      const AxisTrace& tm = master == 0 ? trace.x : trace.y;
      find_crossings(s.grid, tm.seen_y().data(), n, slave_crossings_, before > 0 ? before - 1 : 0);
      sample_at_crossings(slave_crossings_, at.seen_y().data(), g.data());
      for (std::size_t i = 0; i < M; ++i) g[i] = s.slave_ref_nodes[i] - g[i];
    }
    const double* l = tables[a].data();
    next[a].resize(tables[a].size());
    double* out = next[a].data();
    const double* e = at.seen_e().data();  // time errors, for the rests
    if (s.ends == PdilcEnds::pinned) {
      position_learning_update(l, g.data(), M, s.lead, s.coeffs[a], s.q, out);
      continue;
    }
    // The hybrid table: the rest before the move learns in time (from the errors up to those
    // at the start of the move), the cells in position, the rest after it in time.
    segment_learning_update(l, e, before, n, s.lead, s.time_coeffs[a], s.q_before, out);
    learning_update(l + before, g.data(), M, s.lead, s.coeffs[a], s.q, out + before);
    if (s.rest_after > 0) {
      const std::size_t ke = s.rest_after_start();
      learning_update(l + before + M, e + ke, s.rest_after, s.lead, s.time_coeffs[a], s.q_after,
                      out + before + M);
    }
  }
}

void LearningStep::apply(const Tables& tables, Tables& next, TrialTrace& trace, ContourMode contour,
                         int trial) {
  run_trial(&tables, trace, contour, trial);
  update(tables, trace, next);
}

}  // namespace pdilc
