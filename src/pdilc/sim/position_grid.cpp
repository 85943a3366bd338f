#include "pdilc/sim/position_grid.hpp"

#include <cmath>
#include <sstream>

#include "pdilc/base/error.hpp"
#include "pdilc/base/size_limits.hpp"

namespace pdilc {

PositionGrid PositionGrid::covering(double x_begin, double x_end, double dx) {
  require(std::isfinite(dx) && dx > 0.0, "dx = ", dx,
          " µm: expected a position sampling distance > 0");
  require(std::isfinite(x_begin) && std::isfinite(x_end) && x_end > x_begin,
          "position grid: the master travels from ", x_begin, " to ", x_end,
          " µm: expected a forward move");
  require(dx <= x_end - x_begin, "dx = ", dx, " µm is longer than the master's travel (",
          x_end - x_begin, " µm): expected dx <= travel");
  PositionGrid g;
  g.x0 = x_begin;
  g.dx = dx;
  std::ostringstream what;
  what << "position grid of dx = " << dx << " µm over the master's travel of " << x_end - x_begin
       << " µm";
  g.nodes = require_size(std::floor((x_end - x_begin) / dx + 1e-9) + 1.0, kMaxGridNodes,
                         kBytesPerGridNode, what.str(), "nodes");
  return g;
}

PositionGrid PositionGrid::from_nodes(std::vector<double> nodes_um) {
  require(nodes_um.size() >= 2, "sample grid: ", nodes_um.size(), " nodes: expected at least 2");
  require_size(static_cast<double>(nodes_um.size()), kMaxGridNodes, kBytesPerGridNode,
               "sample grid", "nodes");
  for (std::size_t i = 0; i < nodes_um.size(); ++i) {
    require(std::isfinite(nodes_um[i]), "sample grid: node ", i, " = ", nodes_um[i],
            " µm: expected a finite position");
    require(i == 0 || nodes_um[i] > nodes_um[i - 1], "sample grid: node ", i, " = ", nodes_um[i],
            " µm is not beyond node ", i - 1, " = ", nodes_um[i - 1],
            " µm: expected strictly increasing positions");
  }
  PositionGrid g;
  g.x0 = nodes_um.front();
  g.dx = (nodes_um.back() - nodes_um.front()) / static_cast<double>(nodes_um.size() - 1);
  g.nodes = nodes_um.size();
  g.positions = std::move(nodes_um);
  return g;
}

void lookup_position_table(const PositionTable& table, const double* master, std::size_t n,
                           double* out) {
  for (std::size_t k = 0; k < n; ++k) out[k] = table.at(k, master[k]);
}

void lookup_position_table(const PositionGrid& grid, const double* table, const double* master,
                           std::size_t n, double* out) {
  for (std::size_t k = 0; k < n; ++k) out[k] = table[grid.cell(master[k])];
}

Crossings find_crossings(const PositionGrid& grid, const double* master, std::size_t n,
                         std::size_t first) {
  Crossings c;
  find_crossings(grid, master, n, c, first);
  return c;
}

void find_crossings(const PositionGrid& grid, const double* master, std::size_t n, Crossings& c,
                    std::size_t first) {
  require(n >= 1 && first < n, "find_crossings: expected at least one sample from sample ", first,
          " (got ", n, ")");
  c.k_lo.resize(grid.nodes), c.k_hi.resize(grid.nodes), c.w.resize(grid.nodes);
  std::size_t i = 0;
  // The uniform grid's nodes are computed (x0 + i dx): a tolerance keeps a master that sits on
  // a node to rounding on it. The sample grid's nodes are the reference's own samples: exact.
  const double tol = grid.sample_grid() ? 0.0 : 1e-9 * grid.dx;
  const auto k0 = static_cast<std::uint32_t>(first);
  // Nodes already passed at the first sample.
  while (i < grid.nodes && grid.node(i) <= master[first] + tol) {
    c.k_lo[i] = c.k_hi[i] = k0, c.w[i] = 1.0;
    ++i;
  }
  double running_max = master[first];
  for (std::size_t k = first + 1; k < n && i < grid.nodes; ++k) {
    // First passage: only a new maximum of the master can pass a node. Every node left is
    // above the running maximum, and master[k-1] <= running maximum, so [k-1, k] brackets it.
    if (master[k] <= running_max) continue;
    running_max = master[k];
    const double xlo = master[k - 1];
    while (i < grid.nodes && grid.node(i) <= master[k] + tol) {
      c.k_lo[i] = static_cast<std::uint32_t>(k - 1);
      c.k_hi[i] = static_cast<std::uint32_t>(k);
      c.w[i] = std::min(1.0, std::max(0.0, (grid.node(i) - xlo) / (master[k] - xlo)));
      ++i;
    }
  }
  c.unreached = grid.nodes - i;
  for (; i < grid.nodes; ++i) {
    c.k_lo[i] = c.k_hi[i] = static_cast<std::uint32_t>(n - 1);
    c.w[i] = 1.0;
  }
}

void sample_at_crossings(const Crossings& c, const double* s, double* out) {
  const std::size_t m = c.w.size();
  for (std::size_t i = 0; i < m; ++i)
    out[i] = (1.0 - c.w[i]) * s[c.k_lo[i]] + c.w[i] * s[c.k_hi[i]];
}

}  // namespace pdilc
