#pragma once
// Anderson acceleration of a fixed-point iteration x = g(x) (type II, H. Walker and P. Ni,
// "Anderson acceleration for fixed-point iterations", SIAM J. Numer. Anal. 49(4), 2011), in its
// constrained (DIIS) form: from the last m + 1 iterates x_i with values g_i = g(x_i) and
// residuals f_i = g_i - x_i,
//   alpha = argmin || sum_i alpha_i f_i ||  subject to  sum_i alpha_i = 1,
//   x_next = sum_i alpha_i g_i.
// For a linear map with ||G||_2 <= 1 this is GMRES-like and the residuals never grow; when one
// does grow (a nonlinear map, a non-contraction), the safeguard restarts the memory, so that the
// next step is the plain iteration x_next = g(x). The least-squares problem is solved on the
// Gram matrix of the residuals (m x m), kept up to date with one dot product per stored
// residual a step, Tikhonov-regularised relative to its diagonal.
#include <cstddef>
#include <vector>

namespace pdilc {

struct AndersonOptions {
  int memory = 20;                // m: residuals kept (0: the plain iteration)
  double regularisation = 1e-12;  // relative to the mean diagonal of the Gram matrix
  double safeguard_growth = 1.0;  // restart when ||f_new|| > this x ||f_previous||
  void validate() const;          // throws naming the field
};

// The accelerator's state: the stored iterates. One per iteration, not thread-safe.
class Anderson {
 public:
  Anderson(std::size_t dimension, const AndersonOptions& options = {});
  // Records x and its value gx = g(x) and writes the next iterate to `next` (may alias neither).
  // Returns true when the safeguard restarted the memory at this step (next = gx then).
  bool step(const std::vector<double>& x, const std::vector<double>& gx, std::vector<double>& next);
  void restart();  // forget the stored iterates
  void reset();    // restart() and zero the restart count: a new problem
  int restarts() const { return restarts_; }
  std::size_t stored() const { return count_; }

 private:
  std::size_t dim_;
  AndersonOptions o_;
  std::vector<std::vector<double>> g_, f_;  // ring buffers of m + 1 values and residuals
  std::vector<double> gram_;                // (m + 1)^2, <f_i, f_j> by ring slot
  std::size_t head_ = 0, count_ = 0;        // next slot, slots in use
  double last_norm2_ = -1.0;                // ||f||^2 of the previous step
  int restarts_ = 0;
};

}  // namespace pdilc
