// The lifted iteration of the model-based laws (norm-optimal, adjoint) against an independently
// built dense G = R (I - L P) Q E, its transpose, the verdicts and rho of the analysis against
// dense eigenvalues, and the frequency bound against the symbol computed from a long impulse
// response.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <complex>

#include "../learning/dense_p_support.hpp"
#include "pdilc/analysis/convergence.hpp"
#include "pdilc/analysis/krylov.hpp"
#include "pdilc/analysis/lifted_operator.hpp"
#include "pdilc/base/constants.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;
using pdilc::test::dense_p;

namespace {

// A trajectory of n samples (TDILC's lifted matrices do not depend on the reference).
Trajectory flat(std::size_t n) {
  Trajectory t;
  t.name = "flat";
  t.ts_s = builtin_paper_stage().ts_s;
  for (std::size_t k = 0; k < n; ++k) {
    t.t.push_back(k * t.ts_s);
    t.x.push_back(0.01 * k);
    t.y.push_back(0.0);
  }
  return t;
}

LearningSetup setup_for(const std::string& law, const std::string& q, std::size_t n,
                        Architecture arch = Architecture::parallel) {
  LearningSettings s;
  s.controller = ControllerKind::tdilc;
  s.law = LawSpec::parse(law);
  s.q = QFilterSpec::parse(q);
  s.architecture = arch;
  return resolve_learning(builtin_paper_stage(), flat(n), s);
}

AxisLoop paper_loop(int axis) {
  return AxisLoop::from_axis(builtin_paper_stage().axis(axis), builtin_paper_stage().ts_s,
                             Stage::axis_name(axis));
}

// G = R (I - L P) Q E with L from the dense formulas and Q applied column by column.
Eigen::MatrixXd dense_g(const LearningSetup& s, int axis, std::size_t n) {
  const Eigen::MatrixXd P = dense_p(paper_loop(axis), s.architecture, n);
  Eigen::MatrixXd L;
  if (s.law.kind == LawKind::norm_optimal) {
    const double w = s.law.value[axis];
    L = (P.transpose() * P + w * Eigen::MatrixXd::Identity(n, n)).ldlt().solve(P.transpose());
  } else {
    L = s.law.value[axis] * P.transpose();
  }
  Eigen::MatrixXd Q(n, n);
  Eigen::VectorXd col(n);
  for (std::size_t j = 0; j < n; ++j) {
    col.setZero();
    col(j) = 1.0;
    s.q.apply(col.data(), n, Q.col(j).data());
  }
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, n - 1);
  for (std::size_t i = 0; i < n; ++i) E(i, std::min(i, n - 2)) = 1.0;
  const Eigen::MatrixXd full = (Eigen::MatrixXd::Identity(n, n) - L * P) * Q * E;
  return full.topRows(n - 1);
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

}  // namespace

TEST_CASE("model-based laws: the lifted operator equals a dense G", "[analysis][norm-optimal]") {
  const std::size_t n = 120;
  const std::string law = GENERATE("norm-optimal:0.001", "norm-optimal:0.05,0.2", "adjoint:3");
  const std::string q = GENERATE("none", "forget:0.9", "lowpass:2:20");
  const Architecture arch = GENERATE(Architecture::parallel, Architecture::serial);
  CAPTURE(law, q, to_string(arch));
  const LearningSetup s = setup_for(law, q, n, arch);
  for (int axis = 0; axis < 2; ++axis) {
    LiftedIteration it(paper_loop(axis), s, axis, n);
    REQUIRE(it.dim() == n - 1);
    const Eigen::MatrixXd G = dense_g(s, axis, n);
    CHECK(rel(dense_iteration_matrix(it), G) < 1e-10);
    Eigen::MatrixXd Gt(n - 1, n - 1);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n - 1);
    for (std::size_t j = 0; j + 1 < n; ++j) {
      e(j) = 1.0;
      it.apply_transpose(e.data(), Gt.col(j).data());
      e(j) = 0.0;
    }
    CHECK(rel(Gt, G.transpose()) < 1e-10);
  }
}

TEST_CASE("model-based laws: rho, sigma and the verdicts", "[analysis][norm-optimal]") {
  // Short trials, where the smallest singular value of P' (the right-half-plane zero makes it
  // decay like |z0|^-N) is still resolvable: rho = sigma = max eigenvalue of the symmetric G.
  const std::size_t n = 150;
  const std::string law = GENERATE("norm-optimal:0.001", "adjoint:5");
  const std::string q = GENERATE("none", "forget:0.95");
  CAPTURE(law, q);
  const LearningSetup s = setup_for(law, q, n);
  for (int axis = 0; axis < 2; ++axis) {
    const AxisConvergence r = analyze_axis(paper_loop(axis), s, axis, n);
    const Eigen::MatrixXd G = dense_g(s, axis, n);
    CHECK((G - G.transpose()).norm() < 1e-10 * G.norm());  // symmetric, as the analysis assumes
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(G).eigenvalues();
    const double rho = ev.cwiseAbs().maxCoeff();
    CHECK(rho < 1.0);
    CHECK(r.by_construction);
    CHECK(r.rho_method == RhoMethod::symmetric);
    CHECK(r.spectral_radius == Approx(rho).epsilon(1e-8));
    CHECK(r.norm2 == Approx(rho).epsilon(1e-8));
    CHECK(r.asymptotically_stable);
    CHECK(r.monotonic);
    CHECK(r.law != "pd");
  }
  // On another loop than the law's model (the feedback gains changed), nothing holds by
  // construction: the numbers decide.
  const AxisLoop other = paper_loop(0).with_pid({4.0, 1.0, 1.0});
  const AxisConvergence r = analyze_axis(other, s, 0, n);
  CHECK_FALSE(r.by_construction);
  CHECK(r.rho_method != RhoMethod::symmetric);
}

TEST_CASE("model-based laws: the frequency bound is the symbol of 1 - L H",
          "[analysis][norm-optimal]") {
  // Serial architecture: H(1) = 1, so the bound is below 1 and has an interior maximum.
  const std::size_t n = 2000;
  const std::string law = GENERATE("norm-optimal:0.01", "adjoint:1");
  CAPTURE(law);
  const LearningSetup s = setup_for(law, "none", n, Architecture::serial);
  const AxisLoop loop = paper_loop(1);
  const AxisConvergence r = analyze_axis(loop, s, 1, n);
  REQUIRE(r.freq_valid);
  // Independent: H as the DTFT of a simulated impulse response (truncated where it has decayed
  // to 1e-15 of its peak), on a grid of 1500 frequencies.
  std::size_t K = 100000;
  std::vector<double> d(K, 0.0), h(K), u(K);
  d[0] = 1.0;
  simulate_exact(loop, d.data(), nullptr, K, h.data(), u.data());
  double hmax = 0.0;
  for (double v : h) hmax = std::max(hmax, std::abs(v));
  while (K > 2 && std::abs(h[K - 1]) < 1e-15 * hmax) --K;
  REQUIRE(K < 99000);  // decayed inside the simulated window
  double best = 0.0;
  for (int i = 0; i <= 1500; ++i) {
    const double w = kPi * i / 1500.0;
    std::complex<double> H = 0.0, z = 1.0;
    const std::complex<double> step = std::polar(1.0, -w);
    for (std::size_t k = 1; k < K; ++k) {
      z = (k % 256 == 0) ? std::polar(1.0, -w * static_cast<double>(k)) : z * step;
      H += h[k] * z;
    }
    const double g = s.law.kind == LawKind::norm_optimal
                         ? s.law.value[1] / (std::norm(H) + s.law.value[1])
                         : std::abs(1.0 - s.law.value[1] * std::norm(H));
    best = std::max(best, g);
  }
  CHECK(r.freq_sup >= best * (1.0 - 1e-9));         // the analysis refines past the grid
  CHECK(r.freq_sup == Approx(best).epsilon(1e-4));  // and agrees with it
  CHECK(r.freq_sup < 1.0);
}

TEST_CASE("model-based laws: the lifted iteration is the iteration the learning run performs",
          "[analysis][norm-optimal][adjoint]") {
  // l_j = Q E v_j with v_{j+1} = G v_j + c, v_0 = 0, against run_learning on the exact path.
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = make_trajectory("triangle", st.ts_s);
  const std::string law = GENERATE("norm-optimal:0.002", "adjoint:20");
  const std::string q = GENERATE("none", "lowpass:2:2");
  CAPTURE(law, q);
  LearningSettings ls;
  ls.controller = ControllerKind::tdilc;
  ls.law = LawSpec::parse(law);
  ls.q = QFilterSpec::parse(q);
  ls.iterations = 5;
  const LearningSetup s = resolve_learning(st, tr, ls);
  const LearningRun run = run_learning(TrialRunner(st, tr, Integrator::exact), s);
  REQUIRE(run.status == RunStatus::completed);
  const std::size_t n = tr.size();
  for (int a = 0; a < 2; ++a) {
    LiftedIteration it(paper_loop(a), s, a, n);
    std::vector<double> c(it.dim()), v(it.dim(), 0.0), next(it.dim()), w(n);
    it.constant_term((a == 0 ? run.first.x : run.first.y).e.data(), c.data());
    for (int j = 0; j < ls.iterations; ++j) {
      it.apply(v.data(), next.data());
      for (std::size_t i = 0; i < v.size(); ++i) v[i] = next[i] + c[i];
    }
    it.extend_and_filter(v.data(), w.data());
    double scale = 0.0, diff = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      scale = std::max(scale, std::abs(run.learned[a][k]));
      diff = std::max(diff, std::abs(w[k] - run.learned[a][k]));
    }
    CHECK(scale > 0.0);
    CHECK(diff <= 1e-9 * scale);
  }
}
