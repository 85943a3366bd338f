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
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pdilc {

struct PositionGrid {
  double x0 = 0.0;        // first node [µm]
  double dx = 1.0;        // position sampling distance Δx [µm], > 0
  std::size_t nodes = 0;  // number of nodes

  // Nodes from x_begin to the last node <= x_end (at least 2). Throws unless dx > 0, finite,
  // and dx <= x_end - x_begin ("longer than the contour").
  static PositionGrid covering(double x_begin, double x_end, double dx);
  double node(std::size_t i) const { return x0 + dx * static_cast<double>(i); }
  // Cell index of position x: floor((x - x0)/dx) clamped to [0, nodes-1].
  // Inline: PDILC looks it up once per sample inside the simulation loop.
  std::size_t cell(double x) const {
    // The small tolerance keeps a master that sits exactly on a node (to rounding) in that
    // node's cell, so that a master advancing exactly dx per sample uses node k at sample k.
    const double c = std::floor((x - x0) / dx + 1e-9);
    if (!(c > 0.0)) return 0;  // also catches NaN
    const auto i = static_cast<std::size_t>(c);
    return i < nodes ? i : nodes - 1;
  }
};

// A learned table over the grid whose ends may be indexed by time (PDILC's rests): entries
// [0, k_start) act at samples 0 .. k_start - 1 (before the master's reference moves), the next
// grid.nodes entries are the position cells, looked up at the master's position, and the
// entries after them act at samples k_end, k_end + 1, ... (after the master's reference has
// stopped). k_start = 0 and k_end = never: the plain position table.
struct PositionTable {
  static constexpr std::size_t kNever = static_cast<std::size_t>(-1);
  const PositionGrid* grid = nullptr;
  const double* table = nullptr;  // nullptr: no table
  std::size_t k_start = 0, k_end = kNever;
  // The entry that acts at sample k with the master at `master` [µm].
  std::size_t entry(std::size_t k, double master) const {
    if (k < k_start) return k;
    if (k >= k_end) return k_start + grid->nodes + (k - k_end);
    return k_start + grid->cell(master);
  }
  double at(std::size_t k, double master) const { return table[entry(k, master)]; }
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
