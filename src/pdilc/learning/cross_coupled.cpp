#include "pdilc/learning/cross_coupled.hpp"

#include <vector>

namespace pdilc {

void contour_shares(const ContourReference& ref, ContourEstimator est, const double* ex,
                    const double* ey, double* cx, double* cy, double* eps) {
  const std::size_t n = ref.size();
  // The gains land in cx, cy first; each is then scaled by eps in place.
  ref.coupling_gains(est, ex, ey, cx, cy);
  for (std::size_t k = 0; k < n; ++k) {
    const double v = cx[k] * ex[k] + cy[k] * ey[k];
    if (eps) eps[k] = v;
    cx[k] *= v;
    cy[k] *= v;
  }
}

void cross_coupled_update(const double* l, const double* e, const double* c, std::size_t n,
                          int lead, const LearningCoefficients& axis,
                          const LearningCoefficients& contour, const QFilter& q, double* out) {
  learning_update(l, e, n, lead, axis, q, out, c, &contour);
}

}  // namespace pdilc
