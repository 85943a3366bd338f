#pragma once
// Test helpers for the Q filter, written independently of the code under test: its operators
// as dense matrices (one unit vector at a time) and the mirror reflection of its edge padding.
#include <Eigen/Dense>
#include <cstddef>
#include <vector>

#include "pdilc/learning/q_filter.hpp"

namespace pdilc::test {

// The n x n matrix of apply (or apply_transpose; padded: the *_padded variants).
inline Eigen::MatrixXd dense_of(const QFilter& q, std::size_t n, bool transpose,
                                bool padded = false) {
  Eigen::MatrixXd M(n, n);
  std::vector<double> e(n, 0.0), col(n);
  for (std::size_t j = 0; j < n; ++j) {
    e[j] = 1.0;
    if (transpose)
      padded ? q.apply_transpose_padded(e.data(), n, col.data())
             : q.apply_transpose(e.data(), n, col.data());
    else
      padded ? q.apply_padded(e.data(), n, col.data()) : q.apply(e.data(), n, col.data());
    for (std::size_t i = 0; i < n; ++i) M(i, j) = col[i];
    e[j] = 0.0;
  }
  return M;
}

// Mirror reflection, independent of QFilter::mirror_index: fold back until inside [0, n).
inline std::size_t reflect(long p, long n) {
  while (p < 0 || p >= n) {
    if (p < 0) p = -1 - p;
    if (p >= n) p = 2 * n - 1 - p;
  }
  return static_cast<std::size_t>(p);
}

}  // namespace pdilc::test
