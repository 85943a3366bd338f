#pragma once
// The verdict paragraph of `pdilc compare`, computed from the numbers of an outcome alone: the
// best learner under each condition and by how much, whether the paper's claim (PDILC tracks
// the contour better than TDILC) holds under each condition, and where it does not, what the
// numbers point at (the share of PDILC's error in the rests, its position cell, the coupling);
// then, under the feed overrides, a bullet line each for where PDILC's frozen table wins against
// a time-indexed table played by sample index and resampled with the override.
#include <string>

namespace pdilc {

struct CompareOutcome;

std::string compare_verdict(const CompareOutcome& outcome);

}  // namespace pdilc
