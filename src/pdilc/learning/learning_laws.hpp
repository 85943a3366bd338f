#pragma once
// The LearningLaw implementations beside eq. (20)'s PdTypeLaw (learning_step.hpp), and the choice
// of a setup's own law. Each runs inside LearningStep: the same trials, measurement model,
// divergence handling and tables as TDILC/PDILC.
//  - ModelBasedLaw: norm-optimal or adjoint ILC on each axis' loop model (model_law.hpp), TDILC.
//  - CrossCoupledLaw: per-axis learning plus the contour term of eqs. (C1)-(C4)
//    (cross_coupled.hpp), CCILC; it couples the axes, so it overrides update_axes().
#include <memory>

#include "pdilc/learning/learning_step.hpp"

namespace pdilc {

class ModelBasedLaw : public LearningLaw {
 public:
  // Throws unless the setup has a model-based law on both axes.
  explicit ModelBasedLaw(const LearningSetup& setup);
  std::string name() const override;  // "norm-optimal" | "adjoint"
  void update(int axis, const double* l, const double* e, std::size_t n,
              double* next) const override;

 private:
  std::shared_ptr<const ModelLaw> law_[2];
  LawKind kind_;
  QFilter q_;
};

class CrossCoupledLaw : public LearningLaw {
 public:
  // Throws unless the setup is CCILC's and the runner's trajectory is the setup's (its contour
  // reference gives the coupling gains).
  CrossCoupledLaw(const TrialRunner& runner, const LearningSetup& setup);
  std::string name() const override { return "cross-coupled"; }
  // One axis alone, without the contour term (eq. (C3) with a_c = b_c = 0).
  void update(int axis, const double* l, const double* e, std::size_t n,
              double* next) const override;
  // Eqs. (C1)-(C4): both axes, each with its share of the estimated contour error.
  void update_axes(const Tables& l, const std::array<const double*, 2>& e,
                   Tables& next) const override;

 private:
  TrialRunner runner_;  // holds the contour reference (shared, not copied)
  ContourEstimator coupling_;
  LearningCoefficients coeffs_[2], contour_;
  int lead_ = 1;
  QFilter q_;
};

// The law a setup runs: CrossCoupledLaw for CCILC, ModelBasedLaw for a model-based TDILC law,
// else PdTypeLaw (eq. (20); PDILC with its end nodes pinned).
std::shared_ptr<const LearningLaw> make_learning_law(const TrialRunner& runner,
                                                     const LearningSetup& setup);

}  // namespace pdilc
