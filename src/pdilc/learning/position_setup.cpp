// PDILC's part of resolve_learning (learning_setup.hpp): the master's rests, the grid (uniform
// or the sample grid), the passages of the reference, the checks of the master's shape, Q at
// the grid's rate; and carry_over() of a learned setup to another trajectory of the path.
#include "pdilc/learning/detail/position_setup.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/learning/master_rests.hpp"

namespace pdilc {

double rest_tolerance_um(double start_um, double end_um) {
  return 1e-9 * std::max(1.0, std::abs(end_um - start_um));
}

void find_rests(const std::vector<double>& xm, std::size_t& ks, std::size_t& ke) {
  const std::size_t n = xm.size();
  const double rest_tol = rest_tolerance_um(xm.front(), xm.back());
  ks = 1;
  while (ks < n && std::abs(xm[ks] - xm.front()) <= rest_tol) ++ks;
  ke = n - 1;
  while (ke > ks && std::abs(xm[ke - 1] - xm.back()) <= rest_tol) --ke;
}

namespace {

std::string span(const Trajectory& tr, std::size_t k0, std::size_t k1) {
  std::ostringstream os;
  os.precision(6);
  os << "from t = " << tr.t[k0] << " s to t = " << tr.t[k1] << " s";
  return os.str();
}

// PDILC needs the slave to be a function of a master that moves forward (section II.B).
void require_monotonic_master(const Trajectory& tr, int master) {
  const auto& xm = master == 0 ? tr.x : tr.y;
  const char* mname = master == 0 ? "x" : "y";
  const char* other = master == 0 ? "y" : "x";
  const std::size_t n = tr.size();
  const double travel = xm.back() - xm.front();
  require(travel > 0.0, "PDILC: the master ", mname, " ends at ", xm.back(),
          " µm, not beyond its start ", xm.front(),
          " µm: PDILC needs a master that moves forward; choose --master ", other,
          " or use --controller tdilc");
  const double tol = 1e-9 * std::max(1.0, std::abs(travel));
  for (std::size_t k = 1; k < n; ++k) {
    if (xm[k] < xm[k - 1] - tol) {
      std::size_t k1 = k;
      while (k1 + 1 < n && xm[k1 + 1] < xm[k1] - tol) ++k1;
      fail("PDILC: the master ", mname, " reverses ", span(tr, k - 1, k1), " (it moves back by ",
           xm[k - 1] - xm[k1],
           " µm): PDILC needs a master that moves monotonically; choose --master ", other,
           " or use --controller tdilc");
    }
  }
}

// --index measured: the measured master's position does not tell the samples of a mid-path
// rest apart (the master stands while the trial goes on), so the paper's position-indexed
// slave needs a master that keeps moving between its end rests.
void require_moving_master(const Trajectory& tr, int master, std::size_t ks, std::size_t ke) {
  const auto& xm = master == 0 ? tr.x : tr.y;
  const double tol = 1e-12 * std::max(1.0, std::abs(xm.back() - xm.front()));
  for (std::size_t k = ks + 1; k < ke; ++k) {
    if (xm[k] > xm[k - 1] + tol) continue;
    std::size_t k1 = k;
    while (k1 + 1 < ke && !(xm[k1 + 1] > xm[k1] + tol)) ++k1;
    fail("--index measured: the master ", master == 0 ? "x" : "y", " rests mid-path ",
         span(tr, k - 1, k1), " at ", xm[k - 1],
         " µm: the slave looked up at the measured master position needs a master that keeps "
         "moving between its end rests; use --index commanded or --controller tdilc");
  }
}

// The sample grid of --index commanded: the strictly increasing reference positions of the
// master from sample `first` to `last` (inclusive); a sample that does not advance the master
// (a mid-path rest) adds no node.
PositionGrid sample_grid(const std::vector<double>& xm, std::size_t first, std::size_t last) {
  std::vector<double> nodes;
  nodes.reserve(last - first + 1);
  for (std::size_t k = first; k <= last; ++k)
    if (nodes.empty() || xm[k] > nodes.back()) nodes.push_back(xm[k]);
  return PositionGrid::from_nodes(std::move(nodes));
}

// Crawl check: between nodes the slave reference must follow the contour that the nodes
// describe (linear between neighbours, and up to the master's end point past the last node);
// where it does not, the slave moves while the master is (nearly) still, and a
// position-indexed table cannot represent it.
void require_slave_on_grid(const Trajectory& tr, const LearningSettings& s,
                           const LearningSetup& L) {
  const auto& xm = s.master == 0 ? tr.x : tr.y;
  const auto& ys = s.master == 0 ? tr.y : tr.x;
  const std::size_t n = tr.size();
  const double yrange =
      *std::max_element(ys.begin(), ys.end()) - *std::min_element(ys.begin(), ys.end());
  const double tol = 1e-3 + 1e-4 * yrange;  // [µm]
  const auto contour_at = [&](double x) {
    const std::size_t c = L.grid.cell(x);
    const double x0 = L.grid.node(c), y0 = L.slave_ref_nodes[c];
    const double x1 = c + 1 < L.grid.nodes ? L.grid.node(c + 1) : xm.back();
    const double y1 = c + 1 < L.grid.nodes ? L.slave_ref_nodes[c + 1] : ys.back();
    return x1 > x0 ? y0 + (y1 - y0) * (x - x0) / (x1 - x0) : y0;
  };
  for (std::size_t k = 0; k < n; ++k) {
    double off = std::abs(ys[k] - contour_at(xm[k]));
    if (off <= tol) continue;
    std::size_t k1 = k;
    while (k1 + 1 < n && std::abs(ys[k1 + 1] - contour_at(xm[k1 + 1])) > tol) {
      ++k1;
      off = std::max(off, std::abs(ys[k1] - contour_at(xm[k1])));
    }
    const char* mname = s.master == 0 ? "x" : "y";
    const char* sname = s.master == 0 ? "y" : "x";
    std::ostringstream grid;
    if (L.grid.sample_grid())
      grid << "the sample grid";
    else
      grid << "dx = " << L.grid.dx << " µm";
    fail("PDILC: ", span(tr, k, k1), " the slave ", sname, " moves up to ", off,
         " µm off the contour the grid describes while the master ", mname, " advances only ",
         xm[k1] - xm[k], " µm (", grid.str(), "): ", sname, " is not a function of ", mname,
         " there; choose --master ", sname, L.grid.sample_grid() ? "" : ", a smaller --dx",
         " or --controller tdilc");
  }
}

void resolve_position_domain_impl(const Stage& stage, const Trajectory& tr,
                                  const LearningSettings& s, LearningSetup& L) {
  const std::size_t n = tr.size();
  const auto& xm = s.master == 0 ? tr.x : tr.y;
  const auto& ys = s.master == 0 ? tr.y : tr.x;
  require_monotonic_master(tr, s.master);
  double max_step = 0.0;
  for (std::size_t k = 1; k < n; ++k) max_step = std::max(max_step, xm[k] - xm[k - 1]);
  std::size_t ks = 0, ke = 0;
  find_rests(xm, ks, ke);
  if (s.index == PdilcIndex::measured) require_moving_master(tr, s.master, ks, ke);
  L.ends = s.ends;
  L.index = s.index;
  L.nominal_speed_um_s = max_step / stage.ts_s;
  L.master_ref_positions = xm;
  if (s.ends == PdilcEnds::time) {
    // A final rest no longer than the lead has no error to learn from: the last cell covers it.
    L.rest_before = ks;
    L.rest_after = n - ke > static_cast<std::size_t>(s.lead) ? n - ke : 0;
    L.k_move = ks;
    L.k_arrive = L.rest_after > 0 ? ke : n;
  } else {
    L.k_move = 0, L.k_arrive = n;
  }
  const bool samples = !s.dx_um && s.index == PdilcIndex::commanded;
  if (samples) {
    // One node per moving reference sample; with the rests learned in time the nodes are the
    // samples between them (the last rest's first sample is the master's end), pinned they
    // reach from the start to the end position, which the rests look up.
    const std::size_t first = s.ends == PdilcEnds::time ? ks : ks - 1;
    const std::size_t last = L.rest_after > 0 ? ke - 1 : ke;
    L.grid = sample_grid(xm, first, std::min(last, n - 1));
    L.step = stage.ts_s;  // one node per sample: the learning coefficients of h = Ts
  } else {
    const double dx = s.dx_um ? *s.dx_um : max_step;
    L.grid = PositionGrid::covering(xm.front(), xm.back(), dx);
    L.step = dx;
  }
  L.grid_points = L.grid.nodes;
  // The position cells act from the sample the master leaves its start: the passages are
  // searched from there, so that the table's sequence (rest, nodes, rest) is the sequence of
  // the samples it acts at.
  L.master_ref_crossings = find_crossings(L.grid, xm.data(), n, L.k_move);
  // The slave's contour at the nodes: its reference at the master reference's passages.
  L.slave_ref_nodes.resize(L.grid.nodes);
  sample_at_crossings(L.master_ref_crossings, ys.data(), L.slave_ref_nodes.data());
  require_slave_on_grid(tr, s, L);
  const double rate = L.grid_rate_hz();
  try {
    s.q.validate(rate);
  } catch (const Error& e) {
    fail(e.what(), " (PDILC: the grid's rate at the nominal master speed ", L.nominal_speed_um_s,
         " µm/s is ", rate, " nodes/s)");
  }
  L.q = QFilter(s.q, rate, L.table_size());
}

}  // namespace

void resolve_position_domain(const Stage& stage, const Trajectory& tr, const LearningSettings& s,
                             LearningSetup& L) {
  resolve_position_domain_impl(stage, tr, s, L);
}

LearningSetup carry_over(const LearningSetup& learned, const Trajectory& tr) {
  require(learned.controller == ControllerKind::pdilc,
          "carry_over: a position-indexed (PDILC) setup is carried over; a time-indexed table is "
          "resampled instead");
  LearningSetup L = learned;
  const auto& xm = L.master == 0 ? tr.x : tr.y;
  const std::size_t n = tr.size();
  const auto& old = learned.master_ref_positions;
  const double tol = 1e-9 * std::max(1.0, std::abs(old.back() - old.front()));
  require(n >= 2 && std::abs(xm.front() - old.front()) <= tol &&
              std::abs(xm.back() - old.back()) <= tol,
          "carry_over: the master of ", tr.name, " travels from ", xm.front(), " to ", xm.back(),
          " µm, the table was learned on a travel from ", old.front(), " to ", old.back(),
          " µm: expected the same path");
  require_monotonic_master(tr, L.master);
  std::size_t ks = 0, ke = 0;
  find_rests(xm, ks, ke);
  L.master_ref_positions = xm;
  if (L.ends == PdilcEnds::time) {
    L.k_move = ks;
    L.k_arrive = L.rest_after > 0 ? ke : n;
  } else {
    L.k_move = 0, L.k_arrive = n;
  }
  require(n > static_cast<std::size_t>(L.lead) + 1, "carry_over: ", tr.name, " has ", n,
          " samples: expected more than the lead");
  L.master_ref_crossings = find_crossings(L.grid, xm.data(), n, std::min(L.k_move, n - 1));
  L.model_law[0].reset(), L.model_law[1].reset();
  return L;
}

}  // namespace pdilc
