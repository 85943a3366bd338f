#include "pdilc/learning/learning_step.hpp"

#include "pdilc/base/error.hpp"
#include "pdilc/learning/learning_laws.hpp"

namespace pdilc {

PdTypeLaw::PdTypeLaw(const LearningSetup& setup)
    : lead_(setup.lead), q_(setup.q), pin_ends_(setup.controller == ControllerKind::pdilc) {
  coeffs_[0] = setup.coeffs[0];
  coeffs_[1] = setup.coeffs[1];
}

void PdTypeLaw::update(int axis, const double* l, const double* e, std::size_t n,
                       double* next) const {
  if (pin_ends_)
    position_learning_update(l, e, n, lead_, coeffs_[axis], q_, next);
  else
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
    master_cells_.resize(n);
    for (std::size_t k = 0; k < n; ++k)
      master_cells_[k] = setup_.grid.cell(setup_.master_ref_positions[k]);
  }
}

std::size_t LearningStep::table_size(int) const { return setup_.grid_points; }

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
      master_applied_[k] = table[master_cells_[k]];
  }
  runner_.run_position(master, tables ? master_applied_.data() : nullptr, setup_.grid,
                       tables ? (*tables)[slave].data() : nullptr, setup_.architecture, trace,
                       contour, trial);
}

void LearningStep::update(const Tables& tables, const TrialTrace& trace, Tables& next) {
  const std::size_t n = runner_.size(), M = setup_.grid_points;
  const int master = setup_.master;
  std::array<const double*, 2> e{};
  for (int a = 0; a < 2; ++a) {
    const AxisTrace& at = a == 0 ? trace.x : trace.y;
    e[a] = at.seen_e().data();
    if (pdilc_ && a == master) {
      // Master error at the passages of its reference (its table is indexed by x_d).
      sample_at_crossings(setup_.master_ref_crossings, at.seen_e().data(), err_grid_[a].data());
      e[a] = err_grid_[a].data();
    } else if (pdilc_) {
      // Slave error in the position domain: the contour at the node minus the slave output at
      // the moment the measured master passes the node.
      const AxisTrace& tm = master == 0 ? trace.x : trace.y;
      std::vector<double>& g = err_grid_[a];
      find_crossings(setup_.grid, tm.seen_y().data(), n, slave_crossings_);
      sample_at_crossings(slave_crossings_, at.seen_y().data(), g.data());
      for (std::size_t i = 0; i < M; ++i) g[i] = setup_.slave_ref_nodes[i] - g[i];
      e[a] = g.data();
    }
    next[a].resize(M);
  }
  law_->update_axes(tables, e, next);
}

void LearningStep::apply(const Tables& tables, Tables& next, TrialTrace& trace, ContourMode contour,
                         int trial) {
  run_trial(&tables, trace, contour, trial);
  update(tables, trace, next);
}

}  // namespace pdilc
