#pragma once
// Where PDILC's rests begin and end on a master reference: the one rule the learning setup, the
// tuned config and the exported controllers share (docs/learning.md, docs/export.md).
#include <cstddef>
#include <vector>

namespace pdilc {

// The rests of a master reference xm [µm] (at least 2 samples), the rule by which PDILC's rests
// act: ks = the first sample after 0 at which xm is more than rest_tolerance_um() away from its
// start xm[0] (the master leaves its start), ke = the first sample after ks from which on xm
// stays within that tolerance of its end xm[n-1] (it has arrived for good; n - 1 if only the
// last sample is there). For a master that moves monotonically (as PDILC's must), ke is the
// first sample after ks within the tolerance of the end: a controller detects it causally.
void find_rests(const std::vector<double>& xm, std::size_t& ks, std::size_t& ke);
// 1e-9 of the travel, at least 1e-9 µm [µm]: a numerically constant reference.
double rest_tolerance_um(double start_um, double end_um);

}  // namespace pdilc
