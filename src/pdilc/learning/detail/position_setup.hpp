#pragma once
// Private to the learning layer: PDILC's part of resolve_learning() (position_setup.cpp).
#include "pdilc/learning/learning_setup.hpp"

namespace pdilc {

// Fills L's grid, rests, passages, slave contour and Q for a PDILC controller; throws for a
// master that reverses (or rests mid-path with --index measured), a slave off the grid's
// contour, or a Q cutoff at or above the grid's Nyquist rate.
void resolve_position_domain(const Stage& stage, const Trajectory& tr, const LearningSettings& s,
                             LearningSetup& L);

}  // namespace pdilc
