#include "pdilc/analysis/spectral_estimates.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <sstream>

#include "pdilc/base/constants.hpp"

namespace pdilc {
namespace {

std::string num(double v, int precision) {
  std::ostringstream os;
  os << std::setprecision(precision) << v;
  return os.str();
}

}  // namespace

std::vector<double> lanczos_start(std::size_t d, double tpk, int blocks) {
  std::vector<double> x0(d);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const std::size_t b = d / static_cast<std::size_t>(blocks);
  for (std::size_t i = 0; i < d; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const double rnd = static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
    const std::size_t j = b ? i % b : i;
    const std::size_t len = b ? b : d;
    x0[i] = std::sin(kPi * (j + 1.0) / (len + 1.0)) * std::cos(tpk * static_cast<double>(j)) +
            1e-2 * rnd;
  }
  return x0;
}

Norm2Estimate estimate_norm2(const LinearMap& G, const Eigen::MatrixXd& dense,
                             std::vector<double> x0, const AnalysisOptions& o) {
  Norm2Estimate r;
  if (dense.size() > 0) {
    Eigen::BDCSVD<Eigen::MatrixXd> svd(dense, Eigen::ComputeThinV);
    r.norm2 = svd.singularValues()(0);
    r.rel_accuracy = 1e-14;
    r.converged = true;
    r.top = svd.matrixV().col(0);
    return r;
  }
  const std::size_t d = G.dim;
  std::vector<double> tmp(d);
  const auto op = [&](const double* x, double* y) {
    G.apply(x, tmp.data());
    G.apply_transpose(tmp.data(), y);
  };
  const TopEigen te = lanczos_top(op, d, std::move(x0), o.norm2_tolerance, o.norm2_max_applications,
                                  o.lanczos_basis, o.lanczos_keep);
  r.norm2 = std::sqrt(std::max(0.0, te.theta));
  r.top = te.vector;
  r.applications = te.applications;
  r.converged = te.converged;
  r.rel_accuracy = te.theta > 0.0 ? te.residual / (2.0 * te.theta) : 1.0;
  return r;
}

RhoEstimate estimate_rho(const LinearMap& G, Eigen::MatrixXd& dense, bool small, double sigma_upper,
                         const AnalysisOptions& o) {
  return estimate_rho(G, dense, small, sigma_upper, o, ArnoldiStarts{});
}

RhoEstimate estimate_rho(const LinearMap& G, Eigen::MatrixXd& dense, bool small, double sigma_upper,
                         const AnalysisOptions& o, const ArnoldiStarts& starts) {
  RhoEstimate r;
  const std::size_t d = G.dim;
  double rg = -1.0, rt = -1.0;
  int apps = 0;
  std::string how;
  const auto agree = [&] {
    return rg >= 0.0 && rt >= 0.0 && std::abs(rg - rt) <= o.rho_agreement * std::max(rg, rt);
  };
  const int budget = starts.max_applications > 0 ? starts.max_applications : o.rho_max_applications;
  const auto start = [d](const Eigen::VectorXd& v) {
    return v.size() == static_cast<Eigen::Index>(d) && v.norm() > 0.0 ? v.data() : nullptr;
  };
  if (!small) {
    rg = arnoldi_rho(G, false, o.rho_tolerance, budget, apps, start(starts.right));
    if (rg >= 0.0) rt = arnoldi_rho(G, true, o.rho_tolerance, budget, apps, start(starts.left));
    how = "Arnoldi on G and G^T";
    if (agree()) r.method = RhoMethod::arnoldi;
  }
  if (r.method == RhoMethod::skipped && d <= std::max(o.dense_limit, o.dense_always)) {
    if (dense.size() == 0) dense = dense_iteration_matrix(G);
    rg = dense_rho(dense);
    rt = dense_rho(dense.transpose());
    how = "dense eigenvalues of G and G^T";
    if (agree()) r.method = RhoMethod::dense;
  }
  r.applications = apps;
  if (r.method != RhoMethod::skipped) {
    r.rho = std::max(rg, rt);
    r.reliable = true;
    r.note = how + " agree to " + num(std::abs(rg - rt) / std::max(rg, rt), 2);
    return r;
  }
  r.method = RhoMethod::bound;
  r.reliable = false;
  r.rho = sigma_upper;
  std::ostringstream os;
  os << "The eigenvalues of this non-triangular G could not be computed reliably in floating "
        "point at this size (";
  if (rg >= 0.0 && rt >= 0.0)
    os << how << " give " << num(rg, 8) << " and " << num(rt, 8)
       << ": an ill-conditioned, strongly non-normal eigenproblem";
  else
    os << how << " did not converge within " << budget << " applications";
  os << "), so rho is reported as its upper bound sigma = " << num(r.rho, 8) << ".";
  r.note = os.str();
  return r;
}

}  // namespace pdilc
