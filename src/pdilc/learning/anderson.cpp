#include "pdilc/learning/anderson.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "pdilc/base/error.hpp"

namespace pdilc {

void AndersonOptions::validate() const {
  require(memory >= 0 && memory <= 200, "Anderson memory ", memory, ": expected 0..200");
  require(std::isfinite(regularisation) && regularisation >= 0.0 && regularisation < 1.0,
          "Anderson regularisation ", regularisation, ": expected 0 <= value < 1");
  require(std::isfinite(safeguard_growth) && safeguard_growth >= 1.0, "Anderson safeguard growth ",
          safeguard_growth, ": expected >= 1");
}

Anderson::Anderson(std::size_t dimension, const AndersonOptions& options)
    : dim_(dimension), o_(options) {
  o_.validate();
  // The slots' storage is allocated when first used: a short run touches only what it needs.
  const std::size_t slots = static_cast<std::size_t>(o_.memory) + 1;
  g_.resize(slots);
  f_.resize(slots);
  gram_.assign(slots * slots, 0.0);
}

void Anderson::restart() {
  head_ = count_ = 0;
  last_norm2_ = -1.0;
}

void Anderson::reset() {
  restart();
  restarts_ = 0;
}

bool Anderson::step(const std::vector<double>& x, const std::vector<double>& gx,
                    std::vector<double>& next) {
  require(x.size() == dim_ && gx.size() == dim_, "Anderson: expected vectors of ", dim_,
          " entries, got ", x.size(), " and ", gx.size());
  const std::size_t slots = g_.size();
  std::vector<double>& f = f_[head_];
  f.resize(dim_);
  double nf2 = 0.0;
  for (std::size_t i = 0; i < dim_; ++i) {
    f[i] = gx[i] - x[i];
    nf2 += f[i] * f[i];
  }
  bool restarted = false;
  const double growth2 = o_.safeguard_growth * o_.safeguard_growth;
  if (last_norm2_ >= 0.0 && nf2 > growth2 * last_norm2_) {
    // The residual grew: forget the history (the new point, already in slot head_, stays).
    const std::size_t from = head_;
    restart();
    std::swap(f_[head_], f_[from]);
    ++restarts_;
    restarted = true;
  }
  last_norm2_ = nf2;
  const std::size_t slot = head_;
  g_[slot] = gx;
  count_ = std::min(count_ + 1, slots);
  head_ = (head_ + 1) % slots;
  // The Gram row of the new residual against every stored one (slots in use: the last count_).
  std::vector<std::size_t> used(count_);
  for (std::size_t i = 0; i < count_; ++i) used[i] = (slot + slots - i) % slots;  // newest first
  for (std::size_t j : used) {
    const std::vector<double>& fj = f_[j];
    double d = 0.0;
    for (std::size_t i = 0; i < dim_; ++i) d += f_[slot][i] * fj[i];
    gram_[slot * slots + j] = gram_[j * slots + slot] = d;
  }
  if (count_ == 1 || nf2 == 0.0) {
    next = gx;
    return restarted;
  }
  // min ||sum a_i f_i|| with sum a_i = 1: a = G^-1 1 / (1^T G^-1 1), on the diagonally scaled
  // Gram matrix (the residuals' norms span decades as the iteration converges).
  const auto n = static_cast<Eigen::Index>(count_);
  Eigen::MatrixXd G(n, n);
  Eigen::VectorXd s(n);
  for (Eigen::Index a = 0; a < n; ++a) {
    const double dii = gram_[used[a] * slots + used[a]];
    s(a) = dii > 0.0 ? 1.0 / std::sqrt(dii) : 1.0;
  }
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) G(a, b) = s(a) * s(b) * gram_[used[a] * slots + used[b]];
  G.diagonal().array() += o_.regularisation;
  const Eigen::VectorXd z = G.ldlt().solve(s);
  Eigen::VectorXd alpha = s.cwiseProduct(z);
  const double sum = alpha.sum();
  if (!std::isfinite(sum) || sum == 0.0) {  // a degenerate system: the plain step
    next = gx;
    return restarted;
  }
  alpha /= sum;
  next.assign(dim_, 0.0);
  for (Eigen::Index a = 0; a < n; ++a) {
    const double c = alpha(a);
    const std::vector<double>& ga = g_[used[a]];
    for (std::size_t i = 0; i < dim_; ++i) next[i] += c * ga[i];
  }
  return restarted;
}

}  // namespace pdilc
