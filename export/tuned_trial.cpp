#include "pdilc/export/tuned_trial.hpp"

#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/learning/master_rests.hpp"
#include "pdilc/sim/position_grid.hpp"

namespace pdilc {

Trajectory tuned_config_trajectory(const TunedConfig& c) {
  return make_trajectory(c.trajectory, c.stage.ts_s);
}

void require_config_fits(const TunedConfig& c, const Trajectory& tr) {
  const std::size_t n = tr.size();
  if (time_indexed(c.learning.controller)) {
    require(c.feedforward[0].size() == n,
            "tuned config: feedforward.samples = ", c.feedforward[0].size(), " but the trajectory ",
            tr.name, " has ", n, " samples: expected the same");
    return;
  }
  const int m = c.learning.master;
  const char* mn = m == 0 ? "x" : "y";
  const std::vector<double>& xm = m == 0 ? tr.x : tr.y;
  require(n >= 2, "tuned config: the trajectory ", tr.name, " has ", n, " samples");
  const double tol = rest_tolerance_um(c.master_start_um, c.master_end_um);
  require(std::abs(xm.front() - c.master_start_um) <= tol,
          "tuned config: feedforward.master_start_um = ", c.master_start_um, " but the master ", mn,
          " of the trajectory ", tr.name, " starts at ", xm.front(), " µm: expected its start");
  require(std::abs(xm.back() - c.master_end_um) <= tol,
          "tuned config: feedforward.master_end_um = ", c.master_end_um, " but the master ", mn,
          " of the trajectory ", tr.name, " ends at ", xm.back(), " µm: expected its end");
  if (c.learning.ends == PdilcEnds::pinned) return;
  std::size_t ks = 0, ke = 0;
  find_rests(xm, ks, ke);
  require(c.rest_before == ks, "tuned config: feedforward.rest_before = ", c.rest_before,
          " but the master ", mn, " of the trajectory ", tr.name, " (", n,
          " samples) leaves its start at sample ", ks, ": expected rest_before = ", ks);
  // A final rest no longer than the lead is not learned in time (resolve_learning).
  const std::size_t after = n - ke > static_cast<std::size_t>(c.learning.lead) ? n - ke : 0;
  require(c.rest_after == after, "tuned config: feedforward.rest_after = ", c.rest_after,
          " but the master ", mn, " of the trajectory ", tr.name, " (", n,
          " samples) rests at its end for the last ", n - ke,
          " samples: expected rest_after = ", after);
}

TunedConfig with_true_plants(const TunedConfig& c, const Stage& t) {
  require(std::abs(t.ts_s - c.stage.ts_s) <= 1e-12 * c.stage.ts_s, "true stage ", t.name,
          ": ts_s = ", t.ts_s, " s but the config's stage has ", c.stage.ts_s,
          " s: expected the same sample time");
  TunedConfig out = c;
  out.stage.name = t.name;
  out.stage.description = t.description + " (with the gains of the config's " + c.stage.name + ")";
  for (int a = 0; a < 2; ++a) {
    AxisModel& m = out.stage.axis(a);
    const AxisModel& p = t.axis(a);
    m.plant = p.plant;
    m.delay_samples = p.delay_samples;
    m.u_limit = p.u_limit;
    m.friction = p.friction;
    m.measurement = p.measurement;
  }
  out.stage.validate();
  return out;
}

TrialTrace run_tuned_trial(const TunedConfig& c, const Trajectory& tr) {
  c.validate();
  Stage stage = c.stage;
  for (int a = 0; a < 2; ++a) stage.axis(a).measurement = Measurement{};
  const TrialRunner runner(stage, tr, Integrator::exact);
  const std::size_t n = tr.size();
  TrialTrace trace;
  const Architecture arch = c.learning.architecture;
  // CCILC plays its learned tables as TDILC does: the coupling acts in learning, not in a trial.
  if (time_indexed(c.learning.controller)) {
    require(c.feedforward[0].size() == n, "tuned config: the time-indexed tables have ",
            c.feedforward[0].size(), " samples, the trajectory ", tr.name, " has ", n);
    runner.run(c.feedforward[0].data(), c.feedforward[1].data(), arch, trace);
    return trace;
  }
  // PDILC, as run_learning applies the tables: the master's at its reference (known before the
  // trial), the slave's there too (--index commanded) or at the master's measured position at
  // each sample (--index measured).
  const int m = c.learning.master;
  require_config_fits(c, tr);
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
