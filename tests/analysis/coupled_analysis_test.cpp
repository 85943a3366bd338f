// Cross-coupled ILC's joint lifted iteration against independently built dense matrices, its rho
// by structure against dense eigenvalues, and the lifted iteration against the learning run
// itself (the operator is the iteration CCILC runs).
#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "pdilc/analysis/coupled_convergence.hpp"
#include "pdilc/analysis/coupled_iteration.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;

namespace {

AxisLoop paper_loop(int axis) {
  return AxisLoop::from_axis(builtin_paper_stage().axis(axis), builtin_paper_stage().ts_s,
                             Stage::axis_name(axis));
}

// A small right-angle path: 0.06 s rest, 45 degrees up, a rounded turn, then along x (N = 160).
Trajectory small_path() {
  Trajectory t;
  t.name = "bend";
  t.ts_s = builtin_paper_stage().ts_s;
  double x = 0.0, y = 0.0;
  for (std::size_t k = 0; k < 160; ++k) {
    t.t.push_back(k * t.ts_s);
    t.x.push_back(x);
    t.y.push_back(y);
    if (k >= 60) {
      const double f = std::min(1.0, std::max(0.0, (k - 100.0) / 20.0));  // turn over 20 samples
      x += 0.05 * (std::sqrt(0.5) * (1.0 - f) + f);
      y += 0.05 * std::sqrt(0.5) * (1.0 - f);
    }
  }
  return t;
}

LearningSetup ccilc_setup(const Trajectory& tr, const std::string& q, const std::string& coupling,
                          int lead = 1) {
  LearningSettings s;
  s.controller = ControllerKind::ccilc;
  s.q = QFilterSpec::parse(q);
  s.lead = lead;
  s.coupling = parse_contour_estimator(coupling, "--coupling");
  s.gains_contour = PidGains{0.8, 0.3, 0.001};
  return resolve_learning(builtin_paper_stage(), tr, s);
}

Eigen::MatrixXd dense_p(const AxisLoop& loop, std::size_t n) {
  std::vector<double> d(n, 0.0), zero(n, 0.0), h(n), u(n);
  d[0] = 1.0;
  simulate_exact(loop, zero.data(), d.data(), n, h.data(), u.data());
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t j = 0; j <= k; ++j) P(k, j) = h[k - j];
  return P;
}

// The (a, b) stencil with lead m: (d x n), row i reads samples i + m and i + m - 1.
Eigen::MatrixXd stencil(const LearningCoefficients& c, std::size_t n, std::size_t m) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n - m, n);
  for (std::size_t i = 0; i + m < n; ++i) A(i, i + m) = c.a, A(i, i + m - 1) = c.b;
  return A;
}

// G block (a, b) = delta_ab R Q E - (delta_ab A_a + A_c D_a D_b) P_b Q E.
Eigen::MatrixXd dense_coupled(const LearningSetup& s, const ContourReference& ref) {
  const std::size_t n = ref.size(), m = static_cast<std::size_t>(s.lead), d = n - m;
  std::vector<double> g[2] = {std::vector<double>(n), std::vector<double>(n)};
  ref.coupling_gains(s.coupling, nullptr, nullptr, g[0].data(), g[1].data());
  Eigen::MatrixXd Q(n, n);
  Eigen::VectorXd col(n);
  for (std::size_t j = 0; j < n; ++j) {
    col.setZero();
    col(j) = 1.0;
    s.q.apply(col.data(), n, Q.col(j).data());
  }
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, d);
  for (std::size_t i = 0; i < n; ++i) E(i, std::min(i, d - 1)) = 1.0;
  const Eigen::MatrixXd QE = Q * E;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(n, n).topRows(d);
  const Eigen::MatrixXd Ac = stencil(s.contour_coeffs, n, m);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(2 * d, 2 * d);
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) {
      const Eigen::MatrixXd Pb = dense_p(paper_loop(b), n);
      Eigen::MatrixXd Dab = Eigen::MatrixXd::Zero(n, n);
      for (std::size_t k = 0; k < n; ++k) Dab(k, k) = g[a][k] * g[b][k];
      Eigen::MatrixXd T = -(Ac * Dab) * Pb;
      if (a == b) T += R - stencil(s.coeffs[a], n, m) * Pb;
      G.block(a * d, b * d, d, d) = T * QE;
    }
  return G;
}

}  // namespace

TEST_CASE("CCILC's coupled iteration equals the dense joint matrix", "[analysis][ccilc]") {
  const Trajectory tr = small_path();
  const ContourReference ref = make_contour_reference(tr);
  const std::string q = GENERATE("none", "forget:0.9", "lowpass:2:30");
  const std::string coupling = GENERATE("linear", "circular", "vector");
  const int lead = GENERATE(1, 3);
  CAPTURE(q, coupling, lead);
  const LearningSetup s = ccilc_setup(tr, q, coupling, lead);
  CoupledIteration it(paper_loop(0), paper_loop(1), s, ref);
  const Eigen::MatrixXd G = dense_coupled(s, ref);
  const LinearMap map = it.as_map();
  const Eigen::MatrixXd Gop = dense_iteration_matrix(map);
  CHECK((Gop - G).norm() <= 1e-11 * G.norm());
  Eigen::MatrixXd Gt(G.rows(), G.cols());
  Eigen::VectorXd e = Eigen::VectorXd::Zero(G.rows());
  for (Eigen::Index j = 0; j < G.rows(); ++j) {
    e(j) = 1.0;
    it.apply_transpose(e.data(), Gt.col(j).data());
    e(j) = 0.0;
  }
  CHECK((Gt - G.transpose()).norm() <= 1e-11 * G.norm());

  const CoupledConvergence r = analyze_coupled(paper_loop(0), paper_loop(1), s, ref);
  const double rho = Eigen::EigenSolver<Eigen::MatrixXd>(G).eigenvalues().cwiseAbs().maxCoeff();
  const double sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(G).singularValues()(0);
  CHECK(r.norm2 == Approx(sigma).epsilon(1e-10));
  if (s.q.is_scalar() && lead == 1) {
    // Structure: the 2 x 2 diagonal blocks. A dense eigen-solver on this defective, nearly
    // triangular matrix is accurate to ~(eps ||G||)^(1/N) only: compare loosely.
    CHECK(r.rho_method == RhoMethod::structure);
    CHECK(r.spectral_radius == Approx(rho).epsilon(1e-3));
  } else if (r.rho_reliable) {
    // Non-normal: two dense matrices equal to 1e-11 have eigenvalues 2e-6 apart (measured).
    CHECK(r.spectral_radius == Approx(rho).epsilon(1e-5));
  }
  CHECK(r.linearised == (coupling == "circular"));
}

TEST_CASE("CCILC's coupled iteration is the iteration the learning run performs",
          "[analysis][ccilc]") {
  // With the linear or vector gains (which depend on the reference only) the run is linear:
  // l_j = Q E v_j with v_{j+1} = G v_j + c, v_0 = 0.
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = test::short_triangle(st);
  const std::string coupling = GENERATE("linear", "vector");
  CAPTURE(coupling);
  LearningSettings ls;
  ls.controller = ControllerKind::ccilc;
  ls.q = QFilterSpec::parse("lowpass:2:10");
  ls.coupling = parse_contour_estimator(coupling, "--coupling");
  ls.gains_contour = PidGains{1.0, 0.2, 0.0};
  ls.iterations = 6;
  const LearningSetup s = resolve_learning(st, tr, ls);
  const TrialRunner runner(st, tr, Integrator::exact);
  const LearningRun run = run_learning(runner, s);
  REQUIRE(run.status == RunStatus::completed);

  const ContourReference ref = make_contour_reference(tr);
  CoupledIteration it(paper_loop(0), paper_loop(1), s, ref);
  const std::size_t d = it.dim() / 2, n = tr.size();
  std::vector<double> c(it.dim()), v(it.dim(), 0.0), next(it.dim());
  it.constant_term(run.first.x.e.data(), run.first.y.e.data(), c.data());
  for (int j = 0; j < ls.iterations; ++j) {  // v_6: the pre-filter vector of the last trial
    it.apply(v.data(), next.data());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = next[i] + c[i];
  }
  for (int a = 0; a < 2; ++a) {
    std::vector<double> w(n);
    LiftedIteration(paper_loop(a), s, a, n).extend_and_filter(v.data() + a * d, w.data());
    double scale = 0.0, diff = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      scale = std::max(scale, std::abs(run.learned[a][k]));
      diff = std::max(diff, std::abs(w[k] - run.learned[a][k]));
    }
    CHECK(scale > 0.0);
    CHECK(diff <= 1e-9 * scale);
  }
}
