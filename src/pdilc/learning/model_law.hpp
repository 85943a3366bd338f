#pragma once
// The time-domain learning laws that use the loop model P_N (pdilc/learning/loop_model.hpp) of
// each axis, as references for what the stage model permits:
//   norm-optimal (Amann, Owens, Rogers 1996):  L = (P^T P + w I)^{-1} P^T
//       the increment minimises ||e_{j+1}||^2 + w ||l_{j+1} - l_j||^2 (norm_optimal.hpp)
//   adjoint (gradient):                        L = gamma P^T                   (adjoint_ilc.hpp)
// Both enter the same update as the PD-type law of learning_law.hpp, with lead 1:
//   v(i)    = l_j(i) + (L e_j)(i),   i = 0 .. N-2
//   v(N-1)  = v(N-2)                 (the last sample, which reaches no output of the trial, holds)
//   l_{j+1} = Q v
// With Q = I the error contracts monotonically: e_{j+1} = (I - P L) e_j, and I - P L is
// symmetric with eigenvalues w / (sigma_i^2 + w) (norm-optimal, any w > 0) or 1 - gamma sigma_i^2
// (adjoint, 0 < gamma < 2 / ||P||^2), sigma_i the singular values of P_N.
#include <complex>
#include <memory>
#include <string>

#include "pdilc/learning/loop_model.hpp"
#include "pdilc/learning/q_filter.hpp"

namespace pdilc {

enum class LawKind { pd, norm_optimal, adjoint };
const char* to_string(LawKind k);

struct LawSpec {
  LawKind kind = LawKind::pd;  // pd: eqs. (5), (20) (learning_law.hpp)
  // Per axis (x, y): the weight w [µm^2 per input unit^2] (norm-optimal) or the step gamma
  // [input unit^2 per µm^2] (adjoint); in the serial architecture the learned signal is in µm and
  // both are dimensionless.
  double value[2] = {0.0, 0.0};
  // "pd" | "norm-optimal:W[,WY]" | "adjoint:GAMMA[,GAMMA_Y]" (one value: both axes); throws
  // naming the option on bad text, a weight <= 0 or a step that is not finite (the step's range
  // needs the model: make_model_law).
  static LawSpec parse(const std::string& text);
  std::string to_string() const;  // inverse of parse
  bool model_based() const { return kind != LawKind::pd; }
  void validate() const;  // w > 0, gamma finite (its range needs the model: make_model_law)
};

// The learning operator L of one axis' model-based law. Immutable, thread-safe.
class ModelLaw {
 public:
  explicit ModelLaw(const LoopModel& model) : model_(model) {}
  virtual ~ModelLaw() = default;
  // delta = L e (N samples each; delta must not alias e).
  virtual void increment(const double* e, double* delta) const = 0;
  // out = L^T y (for the transpose of the lifted iteration).
  virtual void increment_transpose(const double* y, double* out) const = 0;
  virtual std::string describe() const = 0;  // e.g. "norm-optimal, w = 0.01"
  // The symbol L(e^{j omega}) of the law on a long trial, given the loop's H(e^{j omega}):
  // P_N^T tends to the Toeplitz operator of conj(H), so adjoint: gamma conj(H); norm-optimal:
  // conj(H) / (|H|^2 + w). 1 - L H is then 1 - gamma |H|^2 or w / (|H|^2 + w).
  virtual std::complex<double> symbol(std::complex<double> H) const = 0;
  const LoopModel& model() const { return model_; }

 private:
  LoopModel model_;
};

// The law of `spec` for one axis on its model. Throws pdilc::Error for a pd spec, and for an
// adjoint step outside (0, 2/||P||^2), naming the axis and the bound.
std::shared_ptr<const ModelLaw> make_model_law(const LawSpec& spec, int axis,
                                               const LoopModel& model);

// One update (the rule above): l (current learned signal, n samples), e (this trial's errors),
// out (the next learned signal; may alias neither).
void model_learning_update(const double* l, const double* e, std::size_t n, const ModelLaw& law,
                           const QFilter& q, double* out);

}  // namespace pdilc
