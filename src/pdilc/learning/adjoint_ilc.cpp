#include "pdilc/learning/adjoint_ilc.hpp"

#include <cmath>
#include <sstream>

#include "pdilc/base/error.hpp"

namespace pdilc {

AdjointLaw::AdjointLaw(const LoopModel& model, double step, double norm, const std::string& axis)
    : ModelLaw(model), gamma_(step), norm_(norm) {
  require(std::isfinite(norm) && norm > 0.0, "adjoint law, axis ", axis, ": ||P||_2 = ", norm,
          ": expected a loop whose output responds to the learned signal");
  const double bound = step_bound();
  require(std::isfinite(step) && step > 0.0 && step < bound, "adjoint step gamma = ", step,
          " for axis ", axis, ": expected 0 < gamma < 2/||P||^2 = ", bound, " (||P||_2 = ", norm,
          ")");
}

void AdjointLaw::increment(const double* e, double* delta) const {
  model().apply_transpose(e, delta);
  for (std::size_t k = 0; k < model().samples(); ++k) delta[k] *= gamma_;
}

void AdjointLaw::increment_transpose(const double* y, double* out) const {
  model().apply(y, out);
  for (std::size_t k = 0; k < model().samples(); ++k) out[k] *= gamma_;
}

std::string AdjointLaw::describe() const {
  std::ostringstream os;
  os.precision(6);
  os << "adjoint, gamma = " << gamma_ << " (bound 2/||P||^2 = " << step_bound() << ")";
  return os.str();
}

}  // namespace pdilc
