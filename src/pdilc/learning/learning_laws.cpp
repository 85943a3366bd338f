#include "pdilc/learning/learning_laws.hpp"

#include <vector>

#include "pdilc/base/error.hpp"
#include "pdilc/learning/cross_coupled.hpp"

namespace pdilc {

ModelBasedLaw::ModelBasedLaw(const LearningSetup& setup) : kind_(setup.law.kind), q_(setup.q) {
  require(setup.law.model_based() && setup.model_law[0] && setup.model_law[1],
          "model-based learning law: the setup has law ", setup.law.to_string(),
          " without a model-based law on both axes (resolve_model_laws)");
  law_[0] = setup.model_law[0];
  law_[1] = setup.model_law[1];
}

std::string ModelBasedLaw::name() const { return to_string(kind_); }

void ModelBasedLaw::update(int axis, const double* l, const double* e, std::size_t n,
                           double* next) const {
  model_learning_update(l, e, n, *law_[axis], q_, next);
}

CrossCoupledLaw::CrossCoupledLaw(const TrialRunner& runner, const LearningSetup& setup)
    : runner_(runner),
      coupling_(setup.coupling),
      contour_(setup.contour_coeffs),
      lead_(setup.lead),
      q_(setup.q) {
  require(setup.controller == ControllerKind::ccilc, "cross-coupled learning law: controller ",
          to_string(setup.controller), ": expected ccilc");
  require(setup.grid_points == runner.size(), "cross-coupled learning law: the setup has ",
          setup.grid_points, " samples, the trajectory ", runner.size());
  coeffs_[0] = setup.coeffs[0];
  coeffs_[1] = setup.coeffs[1];
}

void CrossCoupledLaw::update(int axis, const double* l, const double* e, std::size_t n,
                             double* next) const {
  learning_update(l, e, n, lead_, coeffs_[axis], q_, next);
}

void CrossCoupledLaw::update_axes(const Tables& l, const std::array<const double*, 2>& e,
                                  Tables& next) const {
  const std::size_t n = runner_.size();
  for (int a = 0; a < 2; ++a)
    require(l[a].size() == n && next[a].size() == n, "cross-coupled learning law: table ",
            Stage::axis_name(a), " has ", l[a].size(), " entries: expected ", n);
  // Each axis' share of the estimated contour error, eqs. (C1)-(C2); per-thread scratch keeps
  // update_axes() const and thread-safe.
  thread_local std::vector<double> share[2];
  for (auto& s : share) s.resize(n);
  contour_shares(runner_.contour(), coupling_, e[0], e[1], share[0].data(), share[1].data());
  for (int a = 0; a < 2; ++a)  // eqs. (C3)-(C4)
    cross_coupled_update(l[a].data(), e[a], share[a].data(), n, lead_, coeffs_[a], contour_, q_,
                         next[a].data());
}

std::shared_ptr<const LearningLaw> make_learning_law(const TrialRunner& runner,
                                                     const LearningSetup& setup) {
  if (setup.controller == ControllerKind::ccilc)
    return std::make_shared<const CrossCoupledLaw>(runner, setup);
  if (setup.law.model_based()) return std::make_shared<const ModelBasedLaw>(setup);
  return std::make_shared<const PdTypeLaw>(setup);
}

}  // namespace pdilc
