#include "pdilc/export/tuned_trial.hpp"

#include "pdilc/base/error.hpp"
#include "pdilc/sim/position_grid.hpp"

namespace pdilc {

Trajectory tuned_config_trajectory(const TunedConfig& c) {
  return make_trajectory(c.trajectory, c.stage.ts_s);
}

TrialTrace run_tuned_trial(const TunedConfig& c, const Trajectory& tr) {
  c.validate();
  Stage stage = c.stage;
  for (int a = 0; a < 2; ++a) stage.axis(a).measurement = Measurement{};
  const TrialRunner runner(stage, tr, Integrator::exact);
  const std::size_t n = tr.size();
  TrialTrace trace;
  const Architecture arch = c.learning.architecture;
  if (c.learning.controller == ControllerKind::tdilc) {
    require(c.feedforward[0].size() == n, "tuned config: the time-indexed tables have ",
            c.feedforward[0].size(), " samples, the trajectory ", tr.name, " has ", n);
    runner.run(c.feedforward[0].data(), c.feedforward[1].data(), arch, trace);
    return trace;
  }
  // PDILC, as run_learning applies the tables: the master's at its reference (known before the
  // trial), the slave's there too (--index commanded) or at the master's measured position at
  // each sample (--index measured).
  const int m = c.learning.master;
  require(c.rest_before + c.rest_after < n, "tuned config: the time-indexed rests (", c.rest_before,
          " + ", c.rest_after, " samples) do not fit the trajectory ", tr.name, " of ", n,
          " samples");
  const std::vector<double>& ref_m = m == 0 ? tr.x : tr.y;
  std::vector<double> master_l(n);
  lookup_position_table(c.table_view(m, n), ref_m.data(), n, master_l.data());
  if (c.learning.index == PdilcIndex::commanded) {
    // The slave's table at the commanded master position too: both known before the trial.
    std::vector<double> slave_l(n);
    lookup_position_table(c.table_view(1 - m, n), ref_m.data(), n, slave_l.data());
    runner.run(m == 0 ? master_l.data() : slave_l.data(), m == 0 ? slave_l.data() : master_l.data(),
               arch, trace);
    return trace;
  }
  runner.run_position(m, master_l.data(), c.table_view(1 - m, n), arch, trace);
  return trace;
}

}  // namespace pdilc
