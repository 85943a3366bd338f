#include "pdilc/compare/time_scaling.hpp"

#include <cmath>

#include "pdilc/base/error.hpp"
#include "pdilc/base/text_format.hpp"

namespace pdilc {

double value_at_fraction(const std::vector<double>& v, double s) {
  require(!v.empty(), "value_at_fraction: empty signal");
  if (!(s > 0.0)) return v.front();
  const double fl = std::floor(s);
  const auto i = static_cast<std::size_t>(fl);
  if (i + 1 >= v.size()) return v.back();
  const double w = s - fl;
  if (w == 0.0) return v[i];
  return v[i] + w * (v[i + 1] - v[i]);
}

std::vector<double> resample_time(const std::vector<double>& v, double factor, std::size_t n_out) {
  std::vector<double> out(n_out);
  for (std::size_t k = 0; k < n_out; ++k)
    out[k] = value_at_fraction(v, static_cast<double>(k) * factor);
  return out;
}

std::size_t scaled_length(std::size_t n, double factor) {
  require(std::isfinite(factor) && factor > 0.0, "override factor ", factor, ": expected > 0");
  require(n >= 1, "override: empty trajectory");
  // The tolerance keeps the last sample of an exact multiple (rounding of (n - 1) / factor).
  return static_cast<std::size_t>(std::floor(static_cast<double>(n - 1) / factor + 1e-9)) + 1;
}

Trajectory scale_trajectory_time(const Trajectory& tr, double factor) {
  const std::size_t n = scaled_length(tr.size(), factor);
  Trajectory out = tr;
  out.t.resize(n);
  out.x = resample_time(tr.x, factor, n);
  out.y.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double s = static_cast<double>(k) * factor;
    out.t[k] = static_cast<double>(k) * tr.ts_s;
    // A sample of the original keeps its y; between samples y = f(x) on the analytic contour.
    const bool on_sample = s == std::floor(s) && s < static_cast<double>(tr.size());
    if (on_sample || !tr.shape)
      out.y[k] = value_at_fraction(tr.y, s);
    else
      out.y[k] = tr.shape->eval(out.x[k]).f;
  }
  if (factor != 1.0)
    out.description = tr.description + "; at " + significant(factor) + " x the speed";
  return out;
}

Tables transfer_tables(const LearningSetup& from, const LearningSetup& to, const Tables& learned,
                       double factor) {
  require(from.controller == to.controller, "transfer_tables: different controllers");
  Tables out;
  for (int a = 0; a < 2; ++a) {
    const std::vector<double>& l = learned[a];
    require(l.size() == from.table_size(), "transfer_tables: axis ", a, " table of ", l.size(),
            " entries, expected ", from.table_size());
    if (time_indexed(from.controller)) {
      out[a] = resample_time(l, factor, to.table_size());
      continue;
    }
    // PDILC: the table is indexed by the path (its nodes) and by the sample count in its
    // rests (carry_over()): applied as it is.
    require(from.grid.nodes == to.grid.nodes && from.grid.dx == to.grid.dx &&
                from.grid.x0 == to.grid.x0 && from.grid.positions == to.grid.positions &&
                from.table_size() == to.table_size(),
            "transfer_tables: the position grid differs (", from.grid.nodes, " nodes of ",
            from.grid.dx, " µm from ", from.grid.x0, " against ", to.grid.nodes, " of ", to.grid.dx,
            " from ", to.grid.x0, "): expected the setup carried over (carry_over)");
    out[a] = l;
  }
  return out;
}

}  // namespace pdilc
