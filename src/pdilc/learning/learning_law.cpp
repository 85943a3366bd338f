#include "pdilc/learning/learning_law.hpp"

#include <algorithm>

#include "pdilc/base/error.hpp"

namespace pdilc {

void learning_update(const double* l, const double* e, std::size_t n, int lead,
                     const LearningCoefficients& c, const QFilter& q, double* out, const double* e2,
                     const LearningCoefficients* c2) {
  require(lead >= 1 && static_cast<std::size_t>(lead) < n, "lead = ", lead,
          ": expected 1 <= lead < number of samples (", n, ")");
  require((e2 == nullptr) == (c2 == nullptr), "learning update: e2 and c2 go together");
  if (!e2) return table_learning_update(l, e, n, lead, c, c, 0, 0, q, out);
  const std::size_t m = static_cast<std::size_t>(lead);
  const std::size_t last = n - 1 - m;
  for (std::size_t i = 0; i <= last; ++i) out[i] = l[i] + c.a * e[i + m] + c.b * e[i + m - 1];
  for (std::size_t i = 0; i <= last; ++i) out[i] += c2->a * e2[i + m] + c2->b * e2[i + m - 1];
  for (std::size_t i = last + 1; i < n; ++i) out[i] = out[last];
  if (!q.is_identity()) q.apply(out, n, out);
}

void table_learning_update(const double* l, const double* e, std::size_t n, int lead,
                           const LearningCoefficients& outer, const LearningCoefficients& inner,
                           std::size_t inner_begin, std::size_t inner_end, const QFilter& q,
                           double* out) {
  require(lead >= 1 && static_cast<std::size_t>(lead) < n, "lead = ", lead,
          ": expected 1 <= lead < number of entries (", n, ")");
  const std::size_t m = static_cast<std::size_t>(lead);
  const std::size_t last = n - 1 - m;
  for (std::size_t i = 0; i <= last; ++i) {
    const LearningCoefficients& c = i >= inner_begin && i < inner_end ? inner : outer;
    out[i] = l[i] + c.a * e[i + m] + c.b * e[i + m - 1];
  }
  for (std::size_t i = last + 1; i < n; ++i) out[i] = out[last];
  if (!q.is_identity()) q.apply(out, n, out);
}

void position_learning_update(const double* l, const double* e, std::size_t n, int lead,
                              const LearningCoefficients& c, const QFilter& q, double* out) {
  learning_update(l, e, n, lead, c, q, out);
  out[0] = 0.0;
  out[n - 1] = 0.0;
}

}  // namespace pdilc
