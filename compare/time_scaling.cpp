#include "pdilc/compare/time_scaling.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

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

double profile_factor(const std::vector<double>& profile, double path) {
  require(profile.size() >= 2, "override profile of ", profile.size(),
          " values: expected at least two");
  if (!(path > 0.0)) return profile.front();
  if (path >= 1.0) return profile.back();
  const double pos = path * static_cast<double>(profile.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(std::floor(pos)), profile.size() - 2);
  const double w = pos - static_cast<double>(i);
  // Equal neighbours give profile[i] exactly (w times zero).
  return profile[i] + w * (profile[i + 1] - profile[i]);
}

std::vector<double> feed_override_warp(const Trajectory& tr, const std::vector<double>& profile,
                                       int master) {
  require(profile.size() >= 2, "override profile of ", profile.size(),
          " values: expected at least two");
  for (double f : profile)
    require(std::isfinite(f) && f > 0.0, "override factor ", f, ": expected > 0");
  require(tr.size() >= 1, "override: empty trajectory");
  const std::vector<double>& xm = master == 0 ? tr.x : tr.y;
  const double start = xm.front(), travel = xm.back() - xm.front();
  const double last = static_cast<double>(tr.size() - 1);
  const double f1 = profile.front();
  std::vector<double> s;
  s.reserve(static_cast<std::size_t>(last / *std::min_element(profile.begin(), profile.end())) + 2);
  // s[k] = k F1 + drift: the drift is exactly 0 wherever F = F1 (the first rest, a constant
  // profile), so that the constant override is k F1 as a product, not a rounded running sum.
  double drift = 0.0;
  for (std::size_t k = 0;; ++k) {
    const double sk = static_cast<double>(k) * f1 + drift;
    const double path = travel != 0.0 ? (value_at_fraction(xm, sk) - start) / travel : 0.0;
    const double f = profile_factor(profile, path);
    // The tolerance keeps the last sample of an exact multiple (rounding of k F).
    if (sk > last + 1e-9 * f) break;
    s.push_back(sk);
    drift += f - f1;
  }
  return s;
}

Trajectory warp_trajectory(const Trajectory& tr, const std::vector<double>& warp,
                           const std::string& what) {
  require(!warp.empty(), "warp_trajectory: an empty warp");
  const std::size_t n = warp.size();
  Trajectory out = tr;
  out.t.resize(n);
  out.x.resize(n);
  out.y.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double s = warp[k];
    out.t[k] = static_cast<double>(k) * tr.ts_s;
    out.x[k] = value_at_fraction(tr.x, s);
    // A sample of the original keeps its y; between samples y = f(x) on the analytic contour.
    const bool on_sample = s == std::floor(s) && s < static_cast<double>(tr.size());
    if (on_sample || !tr.shape)
      out.y[k] = value_at_fraction(tr.y, s);
    else
      out.y[k] = tr.shape->eval(out.x[k]).f;
  }
  if (!what.empty()) out.description = tr.description + "; " + what;
  return out;
}

Trajectory override_trajectory(const Trajectory& tr, const std::vector<double>& profile, int master,
                               std::vector<double>* warp) {
  const bool constant =
      std::all_of(profile.begin(), profile.end(), [&](double f) { return f == profile.front(); });
  std::string what;
  if (!constant) {
    what = "feed override";
    for (std::size_t i = 0; i < profile.size(); ++i)
      what += (i ? ":" : " ") + significant(profile[i]);
    what += " over the path";
  } else if (profile.front() != 1.0) {
    what = "at " + significant(profile.front()) + " x the speed";
  }
  std::vector<double> s = feed_override_warp(tr, profile, master);
  Trajectory out = warp_trajectory(tr, s, what);
  if (warp) *warp = std::move(s);
  return out;
}

Trajectory scale_trajectory_time(const Trajectory& tr, double factor) {
  return override_trajectory(tr, {factor, factor});
}

const char* to_string(TimeTablePlay play) {
  return play == TimeTablePlay::played ? "played" : "resampled";
}

Tables transfer_tables(const LearningSetup& from, const LearningSetup& to, const Tables& learned,
                       const std::vector<double>& warp, TimeTablePlay play) {
  require(from.controller == to.controller, "transfer_tables: different controllers");
  Tables out;
  for (int a = 0; a < 2; ++a) {
    const std::vector<double>& l = learned[a];
    require(l.size() == from.table_size() && !l.empty(), "transfer_tables: axis ", a, " table of ",
            l.size(), " entries, expected ", from.table_size());
    if (time_indexed(from.controller)) {
      require(warp.size() == to.table_size(), "transfer_tables: a warp of ", warp.size(),
              " samples for a table of ", to.table_size());
      out[a].resize(to.table_size());
      for (std::size_t k = 0; k < out[a].size(); ++k)
        out[a][k] = play == TimeTablePlay::played ? l[std::min(k, l.size() - 1)]
                                                  : value_at_fraction(l, warp[k]);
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
