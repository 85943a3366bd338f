#pragma once
// The PID-type learning update shared by TDILC and PDILC (eqs. (5), (17)-(20)):
//   v(i) = l_j(i) + a e_j(i + m) + b e_j(i + m - 1),   i = 0 .. M-1-m
//   v(i) = v(M-1-m),                                    i > M-1-m  (the last m hold)
//   l_{j+1} = Q v
// with a = Kp + h Ki/2 + Kd/h, b = h Ki/2 - Kd/h (eq. (20)), where the step h is Ts for TDILC
// (time samples) and Δx for PDILC (position grid nodes); m is the lead (eq. (5)'s e(k+1): m=1).
#include <cstddef>
#include <vector>

#include "pdilc/learning/q_filter.hpp"
#include "pdilc/plants/pid.hpp"

namespace pdilc {

struct LearningCoefficients {
  double a = 0.0, b = 0.0;
  // eq. (20): step = Ts [s] (TDILC) or Δx [µm] (PDILC).
  static LearningCoefficients from(const PidGains& g, double step) {
    return {g.kp + step * g.ki / 2.0 + g.kd / step, step * g.ki / 2.0 - g.kd / step};
  }
};

// One update over M = n grid points: l (current learned signal), e (errors on the same grid),
// out (next learned signal; may alias neither l nor e). Throws unless 1 <= lead < n.
// With e2 and c2 (cross-coupled learning's contour term, pdilc/learning/cross_coupled.hpp) the
// stencil adds c2.a e2(i + m) + c2.b e2(i + m - 1).
void learning_update(const double* l, const double* e, std::size_t n, int lead,
                     const LearningCoefficients& c, const QFilter& q, double* out,
                     const double* e2 = nullptr, const LearningCoefficients* c2 = nullptr);

// The same update on a table whose entries [inner_begin, inner_end) learn with the
// coefficients `inner` and the others with `outer`, as one sequence in index order: PDILC's
// hybrid table (its rests learned in time with h = Ts, its nodes with h = Δx), whose stencil
// reaches across the joins and which one Q filters whole, so that the table is smooth where
// the rests meet the move. e holds the errors of the n entries in the same order.
// learning_update() is the case inner = outer. Throws unless 1 <= lead < n.
void table_learning_update(const double* l, const double* e, std::size_t n, int lead,
                           const LearningCoefficients& outer, const LearningCoefficients& inner,
                           std::size_t inner_begin, std::size_t inner_end, const QFilter& q,
                           double* out);

// PDILC's update of a position-indexed table: learning_update, then the first and the last
// node pinned to zero. Under the zero-order-hold lookup their cells hold the rests at both ends
// of the move: the first node's value would be applied from t = 0, before the master moves (a
// derivative kick and a move at rest), the last node's for the whole final rest (in the serial
// architecture a standing position offset), and the position-domain errors, taken where the
// master passes the nodes, never see those rests (docs/learning.md).
void position_learning_update(const double* l, const double* e, std::size_t n, int lead,
                              const LearningCoefficients& c, const QFilter& q, double* out);

}  // namespace pdilc
