#include "pdilc/analysis/fixed_point_solve.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "pdilc/base/error.hpp"

namespace pdilc {

FixedPointSolve solve_fixed_point(const LinearMap& G, bool transpose, const std::vector<double>& b,
                                  std::vector<double>& x, double tol, int max_applications,
                                  int restart) {
  const std::size_t n = G.dim;
  require(b.size() == n, "fixed-point solve: right-hand side of ", b.size(), " entries: expected ",
          n);
  require(restart >= 1 && max_applications >= 1,
          "fixed-point solve: expected restart >= 1 and max_applications >= 1");
  const auto& op = transpose ? G.apply_transpose : G.apply;
  FixedPointSolve out;
  x.assign(n, 0.0);
  const Eigen::Map<const Eigen::VectorXd> bv(b.data(), static_cast<Eigen::Index>(n));
  const double bnorm = bv.norm();
  if (bnorm == 0.0) return out.converged = true, out;
  Eigen::Map<Eigen::VectorXd> xv(x.data(), static_cast<Eigen::Index>(n));
  Eigen::VectorXd Av(n), r(n);
  // A v = v - G v.
  const auto apply_a = [&](const Eigen::VectorXd& v, Eigen::VectorXd& av) {
    op(v.data(), av.data());
    av = v - av;
    ++out.applications;
  };
  const int m = restart;
  Eigen::MatrixXd V(n, m + 1), H = Eigen::MatrixXd::Zero(m + 1, m);
  Eigen::VectorXd cs(m), sn(m), g(m + 1);
  r = bv;  // x = 0
  while (true) {
    double beta = r.norm();
    out.residual = beta / bnorm;
    if (out.residual <= tol) return out.converged = true, out;
    if (out.applications >= max_applications) return out;
    V.col(0) = r / beta;
    g.setZero();
    g(0) = beta;
    H.setZero();
    int j = 0;
    for (; j < m && out.applications < max_applications; ++j) {
      Eigen::VectorXd w(n);
      apply_a(V.col(j), w);
      for (int i = 0; i <= j; ++i) {  // modified Gram-Schmidt
        H(i, j) = V.col(i).dot(w);
        w -= H(i, j) * V.col(i);
      }
      H(j + 1, j) = w.norm();
      if (H(j + 1, j) > 0.0) V.col(j + 1) = w / H(j + 1, j);
      for (int i = 0; i < j; ++i) {  // the earlier rotations on the new column
        const double t = cs(i) * H(i, j) + sn(i) * H(i + 1, j);
        H(i + 1, j) = -sn(i) * H(i, j) + cs(i) * H(i + 1, j);
        H(i, j) = t;
      }
      const double d = std::hypot(H(j, j), H(j + 1, j));
      cs(j) = H(j, j) / d, sn(j) = H(j + 1, j) / d;
      H(j, j) = d, H(j + 1, j) = 0.0;
      g(j + 1) = -sn(j) * g(j);
      g(j) = cs(j) * g(j);
      if (std::abs(g(j + 1)) / bnorm <= 0.1 * tol || H(j, j) == 0.0) {
        ++j;
        break;
      }
    }
    // x += V y, H y = g (upper triangular, j columns).
    const Eigen::VectorXd y = H.topLeftCorner(j, j).triangularView<Eigen::Upper>().solve(g.head(j));
    xv += V.leftCols(j) * y;
    // The true residual (not the recursion's estimate): the limit's accuracy rests on it.
    Eigen::VectorXd ax(n);
    apply_a(xv, ax);
    r = bv - ax;
    if (!std::isfinite(r.norm())) return out.residual = INFINITY, out;
  }
}

}  // namespace pdilc
