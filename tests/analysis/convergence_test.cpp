// The lifted-system convergence analysis against independent dense matrices (impulse response ->
// Toeplitz P, dense Q from its documented construction, explicit E, Phi, Psi), against the
// frequency response computed from a long impulse response, and eq. (24) against long runs of the
// learning law itself.
#include "pdilc/analysis/convergence.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <sstream>

#include "pdilc/analysis/converged_prediction.hpp"
#include "pdilc/analysis/lifted_operator.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/learning/learning_law.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/report/convergence_explanation.hpp"
#include "tests/learning/dense_p_support.hpp"

using namespace pdilc;

namespace {

constexpr double kPi = 3.14159265358979323846;

AxisLoop paper_loop(int axis, int delay = 0) {
  AxisModel a = builtin_paper_stage().axis(axis);
  a.delay_samples = delay;
  return AxisLoop::from_axis(a, builtin_paper_stage().ts_s, Stage::axis_name(axis));
}

LearningSetup tdilc_setup(const std::string& q, int lead = 1,
                          Architecture arch = Architecture::parallel) {
  const Stage& st = builtin_paper_stage();
  LearningSettings s;
  s.controller = ControllerKind::tdilc;
  s.q = QFilterSpec::parse(q);
  s.lead = lead;
  s.architecture = arch;
  return resolve_learning(st, make_trajectory("triangle", st.ts_s), s);
}

// A short triangle (2201 samples at 1 kHz) whose master cruises at 0.2 µm per sample.
Trajectory short_triangle() {
  TriangleSpec t;
  t.motion.length_um = 300.0;
  t.motion.speed_um_s = 200.0;
  t.motion.accel_time_s = 0.3;
  t.motion.dwell_s = 0.2;
  t.height_um = 100.0;
  t.round_um = 20.0;
  return make_triangle(builtin_paper_stage().ts_s, t);
}

LearningSetup pdilc_setup(const Trajectory& tr, const std::string& q, double dx,
                          PdilcEnds ends = PdilcEnds::time) {
  LearningSettings s;
  s.controller = ControllerKind::pdilc;
  s.q = QFilterSpec::parse(q);
  s.dx_um = dx;
  s.ends = ends;
  return resolve_learning(builtin_paper_stage(), tr, s);
}

std::size_t reflect(long p, long n) {
  while (p < 0 || p >= n) {
    if (p < 0) p = -1 - p;
    if (p >= n) p = 2 * n - 1 - p;
  }
  return static_cast<std::size_t>(p);
}

// Dense Q on M points from its documented construction C F^T F S (or q I).
Eigen::MatrixXd dense_q(const QFilter& q, std::size_t M) {
  if (q.is_scalar()) return q.scalar() * Eigen::MatrixXd::Identity(M, M);
  const std::size_t P = q.edge_padding(), L = M + 2 * P;
  const std::vector<double> f = q.forward_impulse_response(L);
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(L, L);
  for (std::size_t i = 0; i < L; ++i)
    for (std::size_t j = 0; j <= i; ++j) F(i, j) = f[i - j];
  Eigen::MatrixXd FS = Eigen::MatrixXd::Zero(L, M);  // F S: sum the columns S maps together
  for (std::size_t k = 0; k < L; ++k)
    FS.col(reflect(static_cast<long>(k) - static_cast<long>(P), M)) += F.col(k);
  return (F.transpose() * FS).middleRows(P, M);
}

// G = (R - A Psi P Phi) P0 Q E, every factor built explicitly from the setup: the table as one
// sequence (TDILC: the N samples; PDILC: a time-indexed rest before the move, the nodes, a rest
// after it, or the nodes alone with the ends pinned, P0), each entry with its coefficients,
// one Q over the whole table.
Eigen::MatrixXd dense_g(const AxisLoop& loop, const LearningSetup& s, int axis, std::size_t N) {
  const bool pd = s.controller == ControllerKind::pdilc;
  const std::size_t m = static_cast<std::size_t>(s.lead);
  const std::size_t before = pd ? s.rest_before : 0, after = pd ? s.rest_after : 0;
  const std::size_t M = pd ? s.grid.nodes : N, T = before + M + after;
  const std::vector<double> h = test::impulse_response(loop, s.architecture, N);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(N, N);
  for (std::size_t k = 0; k < N; ++k)
    for (std::size_t j = 0; j < k; ++j) P(k, j) = h[k - j];
  // Phi (N x T): the entry each sample applies at the master reference, written out (the
  // sample grid interpolates between two nodes); Psi (T x N): the error row of every entry.
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Zero(N, T);
  const std::size_t k_arrive = after > 0 ? N - after : N;
  for (std::size_t k = 0; k < N; ++k) {
    if (!pd) {
      Phi(k, k) = 1.0;
    } else if (k < before) {
      Phi(k, k) = 1.0;
    } else if (k >= k_arrive) {
      Phi(k, before + M + (k - k_arrive)) = 1.0;
    } else {
      const double x = s.master_ref_positions[k];
      const std::size_t c = s.grid.cell(x);
      const double w = s.grid.weight(c, x);
      Phi(k, before + c) += 1.0 - w;
      if (w != 0.0) Phi(k, before + c + 1) += w;
    }
  }
  Eigen::MatrixXd Psi = Eigen::MatrixXd::Zero(T, N);
  for (std::size_t i = 0; i < T; ++i) {
    if (!pd || i < before) {
      Psi(i, i) = 1.0;
    } else if (i < before + M) {
      const Crossings& c = s.master_ref_crossings;
      Psi(i, c.k_lo[i - before]) += 1.0 - c.w[i - before];
      Psi(i, c.k_hi[i - before]) += c.w[i - before];
    } else {
      Psi(i, k_arrive + (i - before - M)) = 1.0;
    }
  }
  const Eigen::MatrixXd X = Psi * P * Phi;
  const std::size_t u = T - m;
  Eigen::MatrixXd RA = Eigen::MatrixXd::Zero(u, T), QE = Eigen::MatrixXd::Zero(T, u);
  for (std::size_t i = 0; i < u; ++i) {
    const bool node = !pd || (i >= before && i < before + M);
    const LearningCoefficients& c = node ? s.coeffs[axis] : s.time_coeffs[axis];
    RA.row(i) = -c.a * X.row(i + m) - c.b * X.row(i + m - 1);
    RA(i, i) += 1.0;
  }
  const Eigen::MatrixXd Q = dense_q(s.q, T);
  for (std::size_t i = 0; i < T; ++i)  // E: the entries beyond u hold the last updated one
    QE.col(std::min(i, u - 1)) += Q.col(i);
  if (pd && s.ends == PdilcEnds::pinned) {  // P0: the pinned end nodes
    QE.row(0).setZero();
    QE.row(T - 1).setZero();
  }
  return RA * QE;
}

Eigen::MatrixXd operator_matrix(LiftedIteration& it, bool transpose) {
  const std::size_t d = it.dim();
  Eigen::MatrixXd G(d, d);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(d), col(d);
  for (std::size_t j = 0; j < d; ++j) {
    e(j) = 1.0;
    transpose ? it.apply_transpose(e.data(), col.data()) : it.apply(e.data(), col.data());
    G.col(j) = col;
    e(j) = 0.0;
  }
  return G;
}

double max_abs(const Eigen::MatrixXd& A) { return A.cwiseAbs().maxCoeff(); }

double strict_upper_max(const Eigen::MatrixXd& A) {
  double worst = 0.0;
  for (Eigen::Index j = 0; j < A.cols(); ++j)
    for (Eigen::Index i = 0; i < j; ++i) worst = std::max(worst, std::abs(A(i, j)));
  return worst;
}

double sigma_max(const Eigen::MatrixXd& A) {
  Eigen::BDCSVD<Eigen::MatrixXd> svd(A);
  return svd.singularValues()(0);
}

AnalysisOptions tight() {
  AnalysisOptions o;
  o.norm2_tolerance = 1e-12;
  o.norm2_max_applications = 2000;
  return o;
}

// Checks the operator against the dense G (columns and transpose), and the analysis' sigma
// against the SVD. Returns the dense G for further checks.
Eigen::MatrixXd check_against_dense(const AxisLoop& loop, const LearningSetup& s, int axis,
                                    std::size_t N, const AxisConvergence& r) {
  const Eigen::MatrixXd G = dense_g(loop, s, axis, N);
  LiftedIteration it(loop, s, axis, N);
  REQUIRE(static_cast<std::size_t>(G.rows()) == it.dim());
  const double scale = max_abs(G);
  REQUIRE(max_abs(operator_matrix(it, false) - G) <= 1e-12 * scale);
  REQUIRE(max_abs(operator_matrix(it, true) - G.transpose()) <= 1e-12 * scale);
  const double sv = sigma_max(G);
  REQUIRE(r.norm2 == Approx(sv).epsilon(1e-8));
  REQUIRE(r.norm2 <= sv * (1.0 + 1e-12));  // a Rayleigh-Ritz value is a lower bound
  REQUIRE(std::abs(r.norm2 - sv) <= std::max(r.norm2_rel_accuracy, 1e-12) * sv);
  return G;
}

}  // namespace

TEST_CASE("TDILC, Q = I, m = 1: G = I - aP - bP' from h, rho from its diagonal, sigma from the SVD",
          "[convergence][dense]") {
  const std::size_t N = 2000;
  const LearningSetup s = tdilc_setup("none");
  const AxisLoop loop = paper_loop(0);
  const AxisConvergence r = analyze_axis(loop, s, 0, N, tight());
  const Eigen::MatrixXd G = check_against_dense(loop, s, 0, N, r);
  // eq. (21)-(23): rows y(1..N-1), columns u(0..N-2), p1 = h(1) on the diagonal of P.
  const std::vector<double> h = test::impulse_response(loop, Architecture::parallel, N);
  const double a = s.coeffs[0].a, b = s.coeffs[0].b;
  Eigen::MatrixXd T(N - 1, N - 1);
  for (std::size_t i = 0; i + 1 < N; ++i)
    for (std::size_t j = 0; j + 1 < N; ++j)
      T(i, j) = (i == j ? 1.0 : 0.0) - a * (i + 1 > j ? h[i + 1 - j] : 0.0) -
                b * (i > j ? h[i - j] : 0.0);
  REQUIRE(max_abs(G - T) <= 1e-14 * max_abs(T));
  // Lower-triangular (exactly): its eigenvalues are its diagonal.
  REQUIRE(strict_upper_max(G) == 0.0);
  const double rho = G.diagonal().cwiseAbs().maxCoeff();
  REQUIRE(r.rho_method == RhoMethod::structure);
  REQUIRE(r.spectral_radius == Approx(rho).epsilon(1e-13));
  REQUIRE(r.spectral_radius == Approx(std::abs(1.0 - a * h[1])).epsilon(1e-13));
  REQUIRE(r.first_markov == Approx(h[1]).epsilon(1e-12));
  REQUIRE(r.toeplitz);
}

TEST_CASE("TDILC with a forgetting factor against dense matrices", "[convergence][dense]") {
  const std::size_t N = 2000;
  const LearningSetup s = tdilc_setup("forget:0.95");
  const AxisLoop loop = paper_loop(1);
  const AxisConvergence r = analyze_axis(loop, s, 1, N, tight());
  const Eigen::MatrixXd G = check_against_dense(loop, s, 1, N, r);
  REQUIRE(strict_upper_max(G) == 0.0);
  REQUIRE(r.spectral_radius == Approx(G.diagonal().cwiseAbs().maxCoeff()).epsilon(1e-13));
  REQUIRE(r.asymptotically_stable);
  REQUIRE(r.monotonic);  // 0.95 * sup|1 - LH| < 1
}

TEST_CASE("TDILC with the zero-phase low-pass against dense eigenvalues and SVD",
          "[convergence][dense]") {
  // The dense non-symmetric eigen-solver takes ~20 s at N = 2000 on this machine: N = 1000.
  const std::size_t N = 1000;
  const LearningSetup s = tdilc_setup("lowpass:2:20");
  for (int axis : {0, 1}) {
    const AxisLoop loop = paper_loop(axis);
    AnalysisOptions o = tight();
    o.rho_max_applications = 8000;
    const AxisConvergence r = analyze_axis(loop, s, axis, N, o);
    REQUIRE_THAT(explain_axis(r, loop, s), Catch::Contains("because of the trial's end"));
    const Eigen::MatrixXd G = check_against_dense(loop, s, axis, N, r);
    REQUIRE(strict_upper_max(G) > 1e-6 * max_abs(G));  // not triangular
    Eigen::EigenSolver<Eigen::MatrixXd> es(G, false);
    const double rho = es.eigenvalues().cwiseAbs().maxCoeff();
    REQUIRE(r.rho_method == RhoMethod::arnoldi);
    REQUIRE(r.rho_reliable);
    REQUIRE(r.spectral_radius == Approx(rho).epsilon(1e-8));
    REQUIRE(!r.toeplitz);
    // sigma exceeds the frequency bound through the trial's end (the held last value, filtered):
    // the dense SVD's top right singular vector agrees.
    Eigen::BDCSVD<Eigen::MatrixXd> svd(G, Eigen::ComputeThinV);
    const Eigen::VectorXd v = svd.matrixV().col(0);
    const Eigen::Index k = v.size() / 50;
    const double end_share = v.tail(k).squaredNorm();
    REQUIRE(end_share > 0.5);
    REQUIRE(r.sigma_end_share == Approx(end_share).epsilon(1e-3));
    REQUIRE(r.norm2 > r.freq_sup);
  }
}

TEST_CASE("Lead m = 2 on a plant with a one-sample delay: triangular, rho = |1 - a h(2)|",
          "[convergence][dense]") {
  const std::size_t N = 2000;
  const LearningSetup s = tdilc_setup("none", 2);
  const AxisLoop loop = paper_loop(0, 1);
  const std::vector<double> h = test::impulse_response(loop, Architecture::parallel, 4);
  REQUIRE(h[1] == 0.0);
  REQUIRE(h[2] != 0.0);
  const AxisConvergence r = analyze_axis(loop, s, 0, N, tight());
  const Eigen::MatrixXd G = check_against_dense(loop, s, 0, N, r);
  REQUIRE(strict_upper_max(G) == 0.0);
  REQUIRE(r.rho_method == RhoMethod::structure);
  REQUIRE(r.spectral_radius == Approx(G.diagonal().cwiseAbs().maxCoeff()).epsilon(1e-13));
  REQUIRE(r.spectral_radius == Approx(std::abs(1.0 - s.coeffs[0].a * h[2])).epsilon(1e-13));
  REQUIRE(r.markov_at_lead == Approx(h[2]).epsilon(1e-12));
}

TEST_CASE(
    "Lead m = 2 with h(1) != 0: sigma against the SVD, the eigenproblem is flagged unreliable",
    "[convergence][dense]") {
  const std::size_t N = 1000;
  const LearningSetup s = tdilc_setup("none", 2);
  const AxisLoop loop = paper_loop(1);
  const AxisConvergence r = analyze_axis(loop, s, 1, N, tight());
  const Eigen::MatrixXd G = check_against_dense(loop, s, 1, N, r);
  REQUIRE(strict_upper_max(G) > 0.0);
  // A lower-triangular Toeplitz matrix plus one small superdiagonal is a Jordan-like, strongly
  // non-normal matrix: its dense eigenvalues and those of its transpose differ far beyond
  // rounding, and so do Arnoldi's. The analysis says so and reports sigma as the bound.
  Eigen::EigenSolver<Eigen::MatrixXd> e1(G, false), e2(Eigen::MatrixXd(G.transpose()), false);
  const double r1 = e1.eigenvalues().cwiseAbs().maxCoeff(),
               r2 = e2.eigenvalues().cwiseAbs().maxCoeff();
  REQUIRE(std::abs(r1 - r2) > 1e-6 * r1);
  REQUIRE(r.rho_method == RhoMethod::bound);
  REQUIRE(!r.rho_reliable);
  REQUIRE(r.spectral_radius >= r.norm2);
  REQUIRE(r.spectral_radius >= std::max(r1, r2) * (1.0 - 1e-12));
}

TEST_CASE("The serial architecture against dense matrices", "[convergence][dense]") {
  const std::size_t N = 2000;
  const LearningSetup s = tdilc_setup("forget:0.98", 1, Architecture::serial);
  const AxisLoop loop = paper_loop(1);
  const AxisConvergence r = analyze_axis(loop, s, 1, N, tight());
  const Eigen::MatrixXd G = check_against_dense(loop, s, 1, N, r);
  REQUIRE(strict_upper_max(G) == 0.0);
  REQUIRE(r.spectral_radius == Approx(G.diagonal().cwiseAbs().maxCoeff()).epsilon(1e-13));
  // Serial: p1 = h(1) is the plant's first Markov parameter times the PID's first output for a
  // unit reference step, u(0) = Kp + Kd/Ts + Ki Ts.
  const std::vector<double> hp = test::impulse_response(paper_loop(1), Architecture::parallel, 2);
  REQUIRE(r.first_markov == Approx(hp[1] * (loop.coeffs.ce + loop.coeffs.cs)).epsilon(1e-12));
}

TEST_CASE("PDILC on a grid that differs from the samples against dense matrices",
          "[convergence][dense]") {
  const Trajectory tr = short_triangle();
  for (PdilcEnds ends : {PdilcEnds::time, PdilcEnds::pinned}) {
    // 0.3 µm cells, 0.2 µm per sample
    const LearningSetup s = pdilc_setup(tr, "none", 0.3, ends);
    REQUIRE(s.grid_points != tr.size());
    if (ends == PdilcEnds::time) {
      // The rests: 0.2 s at each end of this triangle, each with the sample the master's
      // reference leaves its start (before) or reaches its end (after): 201 samples.
      CHECK(s.rest_before == 201);
      CHECK(s.rest_after == 201);
    }
    for (int axis : {0, 1}) {
      INFO(to_string(ends) << ", axis " << axis);
      const AxisLoop loop = paper_loop(axis);
      const AxisConvergence r = analyze_axis(loop, s, axis, tr.size(), tight());
      const Eigen::MatrixXd G = check_against_dense(loop, s, axis, tr.size(), r);
      // Zero-order hold in position + crossing sampling + strictly proper loop, and the rests in
      // time before and after: lower-triangular.
      REQUIRE(strict_upper_max(G) <= 1e-15 * max_abs(G));
      REQUIRE(r.rho_method == RhoMethod::structure);
      REQUIRE(r.spectral_radius == Approx(G.diagonal().cwiseAbs().maxCoeff()).epsilon(1e-12));
      const std::size_t first_node = ends == PdilcEnds::pinned ? 0 : s.rest_before;
      if (ends == PdilcEnds::pinned)  // the pinned first node: column 0 of G is zero
        REQUIRE(G.col(0).cwiseAbs().maxCoeff() == 0.0);
      // The lead diagonal of Psi P Phi: G_ii = 1 - a d_i for the nodes that learn.
      const double a = s.coeffs[axis].a;
      const std::size_t from = first_node + (ends == PdilcEnds::pinned ? 1 : 0);
      const std::size_t count = s.grid_points - 1 - (ends == PdilcEnds::pinned ? 1 : 0);
      const Eigen::VectorXd dd =
          (Eigen::VectorXd::Ones(count) - G.diagonal().segment(from, count)) / a;
      REQUIRE(dd.minCoeff() >= r.lead_diag_min - 1e-9 * std::abs(r.lead_diag_min));
      REQUIRE(dd.maxCoeff() <= r.lead_diag_max + 1e-9 * std::abs(r.lead_diag_max));
      REQUIRE(r.position_domain);
      REQUIRE(!r.freq_exact);  // 1.5 samples per grid step: the LTI equivalent is approximate
    }
  }
  // With one low-pass Q over the whole table (at the grid's rate): G against dense.
  const LearningSetup s = pdilc_setup(tr, "lowpass:2:20", 0.3);
  const AxisLoop loop = paper_loop(1);
  const AxisConvergence r = analyze_axis(loop, s, 1, tr.size(), tight());
  check_against_dense(loop, s, 1, tr.size(), r);
}

TEST_CASE("PDILC with dx equal to the travel per sample has an exact LTI equivalent",
          "[convergence]") {
  const Trajectory tr = short_triangle();
  const LearningSetup s = pdilc_setup(tr, "none", 0.2);
  const AxisConvergence r = analyze_axis(paper_loop(1), s, 1, tr.size());
  REQUIRE(r.freq_exact);
  // The same frequency bound as TDILC with the same a, b (eq. (20) with dx = V Ts).
  LearningSetup t = tdilc_setup("none");
  t.coeffs[1] = s.coeffs[1];
  const AxisConvergence rt = analyze_axis(paper_loop(1), t, 1, 4000);
  REQUIRE(r.freq_sup == Approx(rt.freq_sup).epsilon(1e-12));
  REQUIRE(r.first_markov == Approx(rt.first_markov).epsilon(1e-12));
}

TEST_CASE("sigma of the Toeplitz G stays below the frequency bound and approaches it as N grows",
          "[convergence]") {
  const LearningSetup s = tdilc_setup("none");
  const AxisLoop loop = paper_loop(0);
  AnalysisOptions o = tight();
  o.norm2_tolerance = 1e-11;
  double prev = 0.0, gap_first = 0.0, gap_last = 0.0, sup = 0.0;
  for (std::size_t N : {500, 2000, 8000, 32000}) {
    const AxisConvergence r = analyze_axis(loop, s, 0, N, o);
    REQUIRE(r.toeplitz);
    REQUIRE(r.freq_valid);
    sup = r.freq_sup;
    INFO("N = " << N << " sigma " << r.norm2 << " sup " << r.freq_sup);
    REQUIRE(r.norm2 <= r.freq_sup * (1.0 + 1e-12));
    REQUIRE(r.norm2 >= prev * (1.0 - 1e-12));  // T_N is a compression of T_{N+k}
    prev = r.norm2;
    const double gap = (r.freq_sup - r.norm2) / r.freq_sup;
    if (N == 500) gap_first = gap;
    gap_last = gap;
  }
  REQUIRE(gap_last < gap_first / 50.0);
  REQUIRE(gap_last < 1e-5);
  // The bound itself, from an independent DTFT of a long simulated impulse response.
  const std::size_t K = 400000;
  const std::vector<double> h = test::impulse_response(loop, Architecture::parallel, K);
  double hmax = 0.0;
  for (double v : h) hmax = std::max(hmax, std::abs(v));
  REQUIRE(std::abs(h[K - 1]) < 1e-13 * hmax);  // decayed: the truncated DTFT is H
  const AxisConvergence r = analyze_axis(loop, s, 0, 2000);
  const auto bound_at = [&](double w) {
    std::complex<double> H = 0.0;
    for (std::size_t k = 1; k < K; ++k) H += h[k] * std::polar(1.0, -w * k);
    const std::complex<double> L = s.coeffs[0].a * std::polar(1.0, w) + s.coeffs[0].b;
    return std::abs(1.0 - L * H);
  };
  REQUIRE(bound_at(r.freq_peak_rad) == Approx(r.freq_sup).epsilon(1e-9));
  REQUIRE(r.freq_peak_hz == Approx(r.freq_peak_rad / (2 * kPi) * 1000.0).epsilon(1e-12));
  for (double w : {1e-4, 1e-3, 3e-3, 1e-2, 0.03, 0.1, 0.5, 1.0, 3.0})
    REQUIRE(bound_at(w) <= r.freq_sup * (1.0 + 1e-12));
  (void)sup;
}

TEST_CASE("eq. (24): TDILC converges to the predicted error and learned signal",
          "[convergence][eq24]") {
  // Paper stage, Table 1 gains, Q = forget:0.9. Why it converges: G = 0.9 (I - aP - bP') is a
  // Toeplitz section with sigma <= 0.9 sup|1 - LH| ~ 0.91 < 1 (and rho = 0.9 |1 - a p1| ~ 0.90),
  // so ||v_j - v_inf|| shrinks by >= 9% per trial: 500 trials reach rounding.
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle();
  const std::size_t N = tr.size();
  LearningSettings ls;
  ls.controller = ControllerKind::tdilc;
  ls.q = QFilterSpec::parse("forget:0.9");
  const LearningSetup s = resolve_learning(st, tr, ls);
  const AxisLoop lx = paper_loop(0), ly = paper_loop(1);
  const ConvergenceReport rep = analyze_convergence(lx, ly, s, N);
  REQUIRE(rep.asymptotically_stable());
  REQUIRE(rep.monotonic());
  const ConvergedPrediction p = predict_converged(TrialRunner(st, tr, Integrator::exact), s, &rep);
  REQUIRE(p.solved());
  REQUIRE(p.limit.reached());
  for (int axis : {0, 1}) {
    const AxisLoop& loop = axis == 0 ? lx : ly;
    const std::vector<double>& ref = axis == 0 ? tr.x : tr.y;
    const AxisPrediction& pa = p.axes[axis];
    REQUIRE(rep.axes[axis].norm2 < 0.92);
    // The learning law itself, trial after trial.
    std::vector<double> l(N, 0.0), next(N), y(N), u(N), e(N);
    for (int j = 0; j <= 500; ++j) {
      simulate_exact(loop, ref.data(), j == 0 ? nullptr : l.data(), N, y.data(), u.data());
      for (std::size_t k = 0; k < N; ++k) e[k] = ref[k] - y[k];
      if (j == 0)
        for (std::size_t k = 0; k < N; ++k) REQUIRE(e[k] == Approx(pa.error0[k]).margin(1e-12));
      if (j == 500) break;
      learning_update(l.data(), e.data(), N, s.lead, s.coeffs[axis], s.q, next.data());
      l.swap(next);
    }
    double de = 0.0, dl = 0.0, emax = 0.0, lmax = 0.0;
    for (std::size_t k = 0; k < N; ++k) {
      de = std::max(de, std::abs(e[k] - pa.error[k]));
      dl = std::max(dl, std::abs(l[k] - p.limit.learned[axis][k]));
      emax = std::max(emax, std::abs(pa.error0[k]));
      lmax = std::max(lmax, std::abs(p.limit.learned[axis][k]));
    }
    INFO("axis " << axis << ": max |e - e_inf| = " << de << ", max |l - l_inf| = " << dl);
    REQUIRE(de <= 1e-9 * emax);
    REQUIRE(dl <= 1e-9 * lmax);
    REQUIRE(pa.rms_error < 0.95 * pa.rms_error0);       // the learning did something
    REQUIRE(pa.learned_time == p.limit.learned[axis]);  // TDILC: Phi = I
  }
}

TEST_CASE("eq. (24): PDILC's master axis converges to the predicted error and table",
          "[convergence][eq24]") {
  // Master x (linear in its reference: its table is looked up at x_d and its errors sampled where
  // x_d passes the nodes), 0.3 µm cells, Q = forget:0.9: rho = 0.9 max_i |1 - a d_i| < 1. The
  // learning law written out here, for both end treatments: the pinned position table, and the
  // hybrid one (the rests learned in time with the coefficients of h = Ts).
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = short_triangle();
  const std::size_t N = tr.size();
  for (PdilcEnds ends : {PdilcEnds::pinned, PdilcEnds::time}) {
    INFO(to_string(ends));
    const LearningSetup s = pdilc_setup(tr, "forget:0.9", 0.3, ends);
    const std::size_t M = s.grid_points, B = s.rest_before, A = s.rest_after, T = B + M + A;
    const AxisLoop lx = paper_loop(0), ly = paper_loop(1);
    const ConvergenceReport rep = analyze_convergence(lx, ly, s, N);
    REQUIRE(rep.axes[0].asymptotically_stable);
    REQUIRE(rep.axes[0].spectral_radius < 0.91);
    LimitOptions lo;
    lo.tolerance = 1e-11;
    lo.max_trial_maps = 2000;
    const ConvergedPrediction p =
        predict_converged(TrialRunner(st, tr, Integrator::exact), s, &rep, lo);
    REQUIRE(p.solved());
    const double q = 0.9, a = s.coeffs[0].a, b = s.coeffs[0].b;
    const double at = s.time_coeffs[0].a, bt = s.time_coeffs[0].b;
    std::vector<double> table(T, 0.0), next(T), lt(N), y(N), u(N), e(N), eg(M);
    for (int j = 0; j <= 1200; ++j) {
      for (std::size_t k = 0; k < N; ++k)
        lt[k] = k < B                 ? table[k]
                : A > 0 && k >= N - A ? table[B + M + (k - (N - A))]
                                      : table[B + s.grid.cell(s.master_ref_positions[k])];
      simulate_exact(lx, tr.x.data(), j == 0 ? nullptr : lt.data(), N, y.data(), u.data());
      for (std::size_t k = 0; k < N; ++k) e[k] = tr.x[k] - y[k];
      if (j == 1200) break;
      sample_at_crossings(s.master_ref_crossings, e.data(), eg.data());
      // The table's errors as one sequence: the rest before at its samples, the nodes where the
      // reference passes them (from the first sample of the move), the rest after at its
      // samples; the stencil runs across the joins, the last entry holds.
      std::vector<double> E(T);
      for (std::size_t i = 0; i < B; ++i) E[i] = e[i];
      for (std::size_t i = 0; i < M; ++i) E[B + i] = eg[i];
      for (std::size_t i = 0; i < A; ++i) E[B + M + i] = e[N - A + i];
      for (std::size_t i = 0; i + 1 < T; ++i) {
        const bool node = i >= B && i < B + M;
        next[i] = q * (table[i] + (node ? a : at) * E[i + 1] + (node ? b : bt) * E[i]);
      }
      next[T - 1] = next[T - 2];
      if (ends == PdilcEnds::pinned) next[0] = next[M - 1] = 0.0;
      table.swap(next);
    }
    double de = 0.0, dl = 0.0, emax = 0.0, lmax = 0.0;
    for (std::size_t k = 0; k < N; ++k) {
      de = std::max(de, std::abs(e[k] - p.axes[0].error[k]));
      emax = std::max(emax, std::abs(p.axes[0].error0[k]));
    }
    for (std::size_t i = 0; i < T; ++i) {
      dl = std::max(dl, std::abs(table[i] - p.limit.learned[0][i]));
      lmax = std::max(lmax, std::abs(p.limit.learned[0][i]));
    }
    INFO("max |e - e_inf| = " << de << ", max |table - l_inf| = " << dl);
    REQUIRE(de <= 1e-8 * emax);
    REQUIRE(dl <= 1e-8 * lmax);
    REQUIRE(p.axes[0].rms_error < 0.95 * p.axes[0].rms_error0);
  }
}

TEST_CASE("The paper's stage: p1 < 0 on both axes, so Q = I and Table 1's gains cannot converge",
          "[convergence][paper]") {
  const Stage& st = builtin_paper_stage();
  const AxisLoop x = paper_loop(0), y = paper_loop(1);
  const LearningSetup s = tdilc_setup("none");
  ConvergenceReport rep = analyze_convergence(x, y, s, 12001);
  explain_convergence(rep, x, y, s);
  for (int a = 0; a < 2; ++a) {
    const AxisConvergence& r = rep.axes[a];
    INFO(r.explanation);
    REQUIRE(r.first_markov < 0.0);
    REQUIRE(r.a > 0.0);
    REQUIRE(r.spectral_radius > 1.0);
    REQUIRE(r.spectral_radius == Approx(1.0 - r.a * r.first_markov).epsilon(1e-13));
    REQUIRE(!r.asymptotically_stable);
    REQUIRE(!r.monotonic);
    REQUIRE_THAT(r.explanation,
                 Catch::Contains("cannot hold with Q = I and positive learning gains"));
    REQUIRE_THAT(r.explanation, Catch::Contains("right-half-plane zero"));
    // The remedies it names are checked numbers: the forgetting factor that makes rho < 1.
    REQUIRE_THAT(r.explanation, Catch::Contains("a forgetting factor q < "));
  }
  // With q just below 1/|1 - a p1| the same stage is asymptotically stable.
  const double qmax = 1.0 / rep.axes[1].spectral_radius;
  std::ostringstream qs;
  qs.precision(12);
  qs << "forget:" << qmax * (1.0 - 1e-7);
  const LearningSetup sq = tdilc_setup(qs.str());
  REQUIRE(analyze_axis(y, sq, 1, 12001).asymptotically_stable);
  // PDILC on the same stage (dx = the travel per sample): the same verdict.
  LearningSettings ps;
  ps.controller = ControllerKind::pdilc;
  ps.dx_um = 0.2;
  const Trajectory tri = make_trajectory("triangle", st.ts_s);
  const LearningSetup sp = resolve_learning(st, tri, ps);
  ConvergenceReport rp = analyze_convergence(x, y, sp, tri.size());
  explain_convergence(rp, x, y, sp);
  for (const auto& r : rp.axes) {
    REQUIRE(r.first_markov < 0.0);
    REQUIRE(r.spectral_radius > 1.0);
    REQUIRE_THAT(r.explanation,
                 Catch::Contains("cannot hold with Q = I and positive learning gains"));
  }
  REQUIRE_THAT(rp.summary(), Catch::Contains("structure"));
}

TEST_CASE("Convergence analysis refuses bad input with the argument named",
          "[convergence][bad-input]") {
  const AxisLoop loop = paper_loop(0);
  LearningSetup fb = tdilc_setup("none");
  fb.controller = ControllerKind::fb;
  REQUIRE_THROWS_WITH(analyze_axis(loop, fb, 0, 100),
                      Catch::Contains("controller fb has no learning iteration"));
  const LearningSetup s = tdilc_setup("none", 3);
  REQUIRE_THROWS_WITH(analyze_axis(loop, s, 2, 100),
                      Catch::Contains("axis 2: expected 0 (x) or 1 (y)"));
  REQUIRE_THROWS_WITH(analyze_axis(loop, s, 0, 4),
                      Catch::Contains("samples = 4: expected more than lead + 1 = 4"));
  REQUIRE_NOTHROW(analyze_axis(loop, s, 0, 5));
  const Trajectory tr = short_triangle();
  const LearningSetup p = pdilc_setup(tr, "none", 0.3);
  REQUIRE_THROWS_WITH(
      analyze_axis(loop, p, 0, 1000),
      Catch::Contains("samples = 1000: the PDILC setup was resolved for a trajectory of 2201"));
  AnalysisOptions o;
  o.norm2_tolerance = 0.0;
  REQUIRE_THROWS_WITH(analyze_axis(loop, s, 0, 100, o),
                      Catch::Contains("norm2_tolerance = 0: expected 0 < tol < 1"));
  o = {};
  o.lanczos_keep = 30;
  REQUIRE_THROWS_WITH(analyze_axis(loop, s, 0, 100, o),
                      Catch::Contains("lanczos_keep = 30: expected 1 .. lanczos_basis - 2"));
  o = {};
  o.frequency_points = 3;
  REQUIRE_THROWS_WITH(analyze_axis(loop, s, 0, 100, o),
                      Catch::Contains("frequency_points = 3: expected >= 16"));
  o = {};
  o.rho_max_applications = 0;
  REQUIRE_THROWS_WITH(analyze_axis(loop, s, 0, 100, o),
                      Catch::Contains("rho_max_applications = 0"));
  // eq. (24) of a setup resolved for another trajectory.
  REQUIRE_THROWS_WITH(
      predict_converged(TrialRunner(builtin_paper_stage(), short_triangle(), Integrator::exact),
                        tdilc_setup("none")),
      Catch::Contains("learning setup was resolved for"));
}

TEST_CASE("An unstable feedback loop is reported, not hidden", "[convergence]") {
  AxisModel a = builtin_paper_stage().y;
  a.feedback.kp = -50.0;  // positive feedback
  const AxisLoop loop = AxisLoop::from_axis(a, 1e-3, "y");
  const AxisConvergence r = analyze_axis(loop, tdilc_setup("none"), 1, 300);
  REQUIRE(!r.feedback_stable);
  REQUIRE(!r.freq_valid);
  REQUIRE(!r.asymptotically_stable);
  REQUIRE(std::isfinite(r.spectral_radius));
  REQUIRE(std::isfinite(r.norm2));
  REQUIRE_THAT(explain_axis(r, loop, tdilc_setup("none")),
               Catch::Contains("the feedback loop alone is unstable"));
  // A violently unstable loop over a long trial overflows its simulations: still no inf or NaN.
  a.feedback.kp = -5000.0;
  const AxisLoop wild = AxisLoop::from_axis(a, 1e-3, "y");
  const Trajectory tr = short_triangle();
  const AxisConvergence w = analyze_axis(wild, pdilc_setup(tr, "none", 0.3), 1, tr.size());
  REQUIRE(!w.feedback_stable);
  for (double v :
       {w.spectral_radius, w.norm2, w.freq_sup, w.first_markov, w.lead_diag_min, w.lead_diag_max})
    REQUIRE(std::isfinite(v));
}
