#pragma once
// The position domain of PDILC (eqs. (16)-(20)): a uniform grid of master positions
// x_i = x0 + i dx, i = 0 .. nodes-1, spaced by the position sampling distance dx (Δx).
//
// Two maps connect it with the time samples of a trial (docs/learning.md):
//  - lookup (Φ): the learned signal at sample k is the table value of the grid cell that holds
//    the master position at that sample, u(k) = table[floor((x(k) - x0)/dx)] (clamped to the
//    grid): a zero-order hold in position, as in position-domain control, where the master is
//    sampled equidistantly and the control is held between position samples. It is causal: it
//    needs only x(k), measured at sample k.
//  - crossings (Ψ): a time signal s "at the moment the master passes x_i", linearly
//    interpolated between the two samples that bracket the first passage,
//    s(x_i) = (1 - w) s(k_lo) + w s(k_hi).
// With a master that advances exactly dx per sample and starts on x0, both maps are the
// identity and PDILC reduces to the time-domain law, eq. (20).
//
// The sample grid (`positions` non-empty): nodes at the master reference's own positions
// x_d(k) while it moves, one node per reference sample, looked up with linear interpolation
// between the two nodes around the position. Looked up at the commanded position, each sample
// of the reference lands exactly on its node (weight 0), so at nominal speed the table is the
// time-indexed table sample by sample; under a feed override the reference passes the same
// positions at other times, and the table follows the path (docs/learning.md).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pdilc {

struct PositionGrid {
  double x0 = 0.0;        // first node [µm]
  double dx = 1.0;        // position sampling distance Δx [µm], > 0 (uniform grid)
  std::size_t nodes = 0;  // number of nodes
  // The sample grid: the nodes themselves [µm], strictly increasing (empty: uniform grid).
  std::vector<double> positions;

  // Nodes from x_begin to the last node <= x_end (at least 2). Throws unless dx > 0, finite,
  // and dx <= x_end - x_begin ("longer than the contour").
  static PositionGrid covering(double x_begin, double x_end, double dx);
  // The sample grid on the given nodes (at least 2, finite, strictly increasing; throws
  // naming the first offending node).
  static PositionGrid from_nodes(std::vector<double> nodes_um);
  bool sample_grid() const { return !positions.empty(); }
  double node(std::size_t i) const {
    return positions.empty() ? x0 + dx * static_cast<double>(i) : positions[i];
  }
  // Cell index of position x: the last node <= x, clamped to [0, nodes-1] (uniform grid:
  // floor((x - x0)/dx)). Inline: PDILC looks it up once per sample inside the simulation loop.
  std::size_t cell(double x) const {
    if (!positions.empty()) {
      if (!(x > positions.front())) return 0;  // also catches NaN
      const auto it = std::upper_bound(positions.begin(), positions.end(), x);
      return static_cast<std::size_t>(it - positions.begin()) - 1;
    }
    // The small tolerance keeps a master that sits exactly on a node (to rounding) in that
    // node's cell, so that a master advancing exactly dx per sample uses node k at sample k.
    const double c = std::floor((x - x0) / dx + 1e-9);
    if (!(c > 0.0)) return 0;  // also catches NaN
    const auto i = static_cast<std::size_t>(c);
    return i < nodes ? i : nodes - 1;
  }
  // Sample grid: the weight of node c + 1 at position x in cell c (linear interpolation,
  // in [0, 1]; exactly 0 on node c). Uniform grid: 0 (a zero-order hold in position).
  double weight(std::size_t c, double x) const {
    if (positions.empty() || c + 1 >= nodes) return 0.0;
    const double w = (x - positions[c]) / (positions[c + 1] - positions[c]);
    return w > 0.0 ? (w < 1.0 ? w : 1.0) : 0.0;
  }
};

// A learned table over the grid whose ends may be indexed by time (PDILC's rests): the first
// `rest_before` entries act by the sample count since the trial started, at samples
// 0 .. k_start - 1 (before the master's reference moves), the next grid.nodes entries are the
// position cells, looked up at the master's position, and the last `rest_after` entries act by
// the sample count since the master's reference arrived at its end (sample k_end). At the
// trajectory the table was learned on, k_start = rest_before and k_end = N - rest_after; on a
// trajectory whose rests are longer (a feed override) the last entry of a rest is held.
// rest_before = 0, k_start = 0 and k_end = never: the plain position table.
struct PositionTable {
  static constexpr std::size_t kNever = static_cast<std::size_t>(-1);
  const PositionGrid* grid = nullptr;
  const double* table = nullptr;  // nullptr: no table
  std::size_t k_start = 0, k_end = kNever;
  std::size_t rest_before = 0, rest_after = 0;  // time-indexed entries at each end
  // The entry that acts at sample k with the master at `master` [µm] (sample grid: the lower
  // of the two nodes interpolated).
  std::size_t entry(std::size_t k, double master) const {
    if (k < k_start) return k < rest_before ? k : rest_before - 1;
    if (k >= k_end && rest_after > 0) {
      const std::size_t j = k - k_end;
      return rest_before + grid->nodes + (j < rest_after ? j : rest_after - 1);
    }
    return rest_before + grid->cell(master);
  }
  double at(std::size_t k, double master) const {
    const std::size_t i = entry(k, master);
    if (!grid->sample_grid() || i < rest_before || i >= rest_before + grid->nodes) return table[i];
    const double w = grid->weight(i - rest_before, master);
    return w == 0.0 ? table[i] : (1.0 - w) * table[i] + w * table[i + 1];
  }
};

// Φ: out[k] = table.at(k, master[k]) for k < n.
void lookup_position_table(const PositionTable& table, const double* master, std::size_t n,
                           double* out);
// The plain position table: out[k] = table[grid.cell(master[k])].
void lookup_position_table(const PositionGrid& grid, const double* table, const double* master,
                           std::size_t n, double* out);

struct Crossings {
  std::vector<std::uint32_t> k_lo, k_hi;  // bracketing samples of each node's first passage
  std::vector<double> w;                  // s(x_i) = (1 - w) s(k_lo) + w s(k_hi)
  std::size_t unreached = 0;              // nodes the master never reached (use the last sample)
};

// Ψ: first passage of each node by `master` (n samples) from sample `first` on. A node at or
// below master[first] is passed at sample `first`; a node never reached takes the last sample
// and counts as unreached.
Crossings find_crossings(const PositionGrid& grid, const double* master, std::size_t n,
                         std::size_t first = 0);
// The same into `out`, reusing its storage (the learning loop, once per trial).
void find_crossings(const PositionGrid& grid, const double* master, std::size_t n, Crossings& out,
                    std::size_t first = 0);
// out[i] = s at the passage of node i.
void sample_at_crossings(const Crossings& c, const double* signal, double* out);

}  // namespace pdilc
