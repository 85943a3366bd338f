#pragma once
// Cross-coupled ILC (CCILC; Barton and Alleyne, "A cross-coupled iterative learning control
// design for precision motion control", IEEE TCST 16(6), 2008): per-axis learning plus a learning
// term on the estimated contour error, distributed to the axes by the coupling gains
// (docs/learning.md, "Cross-coupled ILC", equations (C1)-(C4)):
//   (C1) eps_j(k) = g_x(k) e_x,j(k) + g_y(k) e_y,j(k)       estimated contour error
//        (g_x, g_y) = (-C_x, C_y): Koren's gains (-sin theta, cos theta) on straight segments
//        (eq. (11)), Koren and Lo's circular form on curves (eq. (12)), or the normal n of the
//        error-vector method (eq. (14)) (ContourReference::coupling_gains)
//   (C2) c_a,j(k) = g_a(k) eps_j(k)                          axis a's share of it (a = x, y)
//   (C3) v_a(i) = l_a,j(i) + a_a e_a,j(i+m) + b_a e_a,j(i+m-1)
//                          + a_c c_a,j(i+m) + b_c c_a,j(i+m-1),   i = 0 .. N-1-m
//        (a_a, b_a: axis a's learning gains, a_c, b_c: the contour learning gains, both by
//        eq. (20) with h = Ts; the last m samples hold, as in learning_law.hpp)
//   (C4) l_a,j+1 = Q v_a
// With a_c = b_c = 0 this is TDILC exactly (the same arithmetic: adding 0 changes no bit).
#include <cstddef>

#include "pdilc/geometry/contour_error.hpp"
#include "pdilc/learning/learning_law.hpp"

namespace pdilc {

// (C1)-(C2): eps and each axis' share c_x, c_y from the axis errors ex, ey (n samples, n = the
// reference's size). `eps` may be null.
void contour_shares(const ContourReference& reference, ContourEstimator estimator, const double* ex,
                    const double* ey, double* cx, double* cy, double* eps = nullptr);

// (C3)-(C4) for one axis: l, e, c (its share) in, out the next learned signal (may alias none).
void cross_coupled_update(const double* l, const double* e, const double* c, std::size_t n,
                          int lead, const LearningCoefficients& axis,
                          const LearningCoefficients& contour, const QFilter& q, double* out);

}  // namespace pdilc
