// The model-based learning laws against dense lifted computations: the norm-optimal increment
// (Riccati, causal/anticausal passes) against the argmin solved with dense N x N matrices, the
// adjoint against a dense P^T, ||P||_2 against a dense SVD, the monotonic error decrease of the
// lifted iteration, and the bad inputs.
#include "pdilc/learning/model_law.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <random>

#include "dense_p_support.hpp"
#include "pdilc/learning/adjoint_ilc.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/learning/norm_optimal.hpp"
#include "pdilc/plants/stage_file.hpp"

using namespace pdilc;
using pdilc::test::dense_p;

namespace {

AxisLoop paper_loop(int axis, int delay = 0) {
  AxisModel a = builtin_paper_stage().axis(axis);
  a.delay_samples = delay;
  return AxisLoop::from_axis(a, builtin_paper_stage().ts_s, Stage::axis_name(axis));
}

Eigen::VectorXd random_vector(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd v(n);
  for (std::size_t i = 0; i < n; ++i) v(i) = g(rng);
  return v;
}

double rel_diff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).norm() / std::max(1e-300, b.norm());
}

struct Case {
  int axis, delay;
  Architecture arch;
};

}  // namespace

TEST_CASE("norm-optimal increment equals the dense argmin", "[learning][norm-optimal]") {
  const std::size_t n = 160;
  const Case c = GENERATE(Case{0, 0, Architecture::parallel}, Case{1, 0, Architecture::parallel},
                          Case{0, 2, Architecture::serial}, Case{1, 0, Architecture::serial});
  const double w = GENERATE(1e-4, 1e-2, 1.0);
  CAPTURE(c.axis, c.delay, to_string(c.arch), w);
  const AxisLoop loop = paper_loop(c.axis, c.delay);
  const LoopModel model(loop, c.arch, n);
  const NormOptimalLaw law(model, w);
  const Eigen::MatrixXd P = dense_p(loop, c.arch, n);
  const Eigen::MatrixXd M = P.transpose() * P + w * Eigen::MatrixXd::Identity(n, n);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(M);
  const Eigen::VectorXd e = random_vector(n, 7), s = random_vector(n, 11);

  // L e = argmin ||e - P d||^2 + w ||d||^2 = (P^T P + w I)^{-1} P^T e.
  Eigen::VectorXd d(n);
  law.increment(e.data(), d.data());
  const Eigen::VectorXd d_dense = ldlt.solve(P.transpose() * e);
  CHECK(rel_diff(d, d_dense) < 1e-10);
  // The general solve: (P^T P + w I)^{-1} (P^T r + w s).
  law.solve(e.data(), s.data(), d.data());
  CHECK(rel_diff(d, ldlt.solve(P.transpose() * e + w * s)) < 1e-10);
  // The last input reaches no output of the trial: no change there.
  law.increment(e.data(), d.data());
  CHECK(d(n - 1) == Approx(0.0).margin(1e-14 * d.cwiseAbs().maxCoeff()));
  // The cost at the argmin is below the cost of nearby points (it is the minimum).
  const auto cost = [&](const Eigen::VectorXd& x) {
    return (e - P * x).squaredNorm() + w * x.squaredNorm();
  };
  const Eigen::VectorXd d0 = d;
  const Eigen::VectorXd dir = random_vector(n, 3);
  CHECK(cost(d0) < cost(d0 + 1e-3 * dir));
  CHECK(cost(d0) < cost(d0 - 1e-3 * dir));
  // L^T y = P (P^T P + w I)^{-1} y.
  Eigen::VectorXd lt(n);
  law.increment_transpose(s.data(), lt.data());
  CHECK(rel_diff(lt, P * ldlt.solve(s)) < 1e-10);
}

TEST_CASE("adjoint increment equals gamma times a dense P^T", "[learning][adjoint]") {
  const std::size_t n = 200;
  const Case c = GENERATE(Case{0, 0, Architecture::parallel}, Case{1, 3, Architecture::parallel},
                          Case{0, 0, Architecture::serial});
  CAPTURE(c.axis, c.delay, to_string(c.arch));
  const AxisLoop loop = paper_loop(c.axis, c.delay);
  const LoopModel model(loop, c.arch, n);
  const Eigen::MatrixXd P = dense_p(loop, c.arch, n);
  const double sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(P).singularValues()(0);

  const LoopNorm ln = lifted_loop_norm(model);
  CHECK(ln.converged);
  CHECK(ln.norm >= sigma * (1.0 - 1e-12));        // an upper bound ...
  CHECK(ln.norm == Approx(sigma).epsilon(1e-8));  // ... and a tight one
  CHECK(ln.rayleigh <= sigma * (1.0 + 1e-12));

  const double gamma = 1.0 / (sigma * sigma);
  const AdjointLaw law(model, gamma, ln.norm, "x");
  CHECK(law.step_bound() == Approx(2.0 / (sigma * sigma)).epsilon(1e-7));
  const Eigen::VectorXd e = random_vector(n, 5);
  Eigen::VectorXd d(n), t(n);
  law.increment(e.data(), d.data());
  CHECK(rel_diff(d, gamma * P.transpose() * e) < 1e-12);
  law.increment_transpose(e.data(), t.data());
  CHECK(rel_diff(t, gamma * P * e) < 1e-12);
}

TEST_CASE("model-based laws decrease the error monotonically on the lifted loop",
          "[learning][norm-optimal][adjoint]") {
  // e_j = e0 - P l_j with l_{j+1} from model_learning_update (Q = I): the trial map of an exact
  // model. ||e_{j+1}|| < ||e_j|| at every trial.
  const std::size_t n = 400;
  const int axis = GENERATE(0, 1);
  const AxisLoop loop = paper_loop(axis);
  const LoopModel model(loop, Architecture::parallel, n);
  const Eigen::MatrixXd P = dense_p(loop, Architecture::parallel, n);
  Eigen::VectorXd e0(n);  // a smooth error, like a tracking error
  for (std::size_t k = 0; k < n; ++k) e0(k) = std::sin(0.02 * k) + 0.3 * std::sin(0.11 * k);
  const double sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(P).singularValues()(0);
  const LawSpec no = LawSpec::parse("norm-optimal:0.001");
  LawSpec adj = LawSpec::parse("adjoint:1");
  adj.value[0] = adj.value[1] = 1.8 / (sigma * sigma);
  for (const LawSpec& spec : {no, adj}) {
    CAPTURE(spec.to_string());
    const auto law = make_model_law(spec, axis, model);
    Eigen::VectorXd l = Eigen::VectorXd::Zero(n), next(n), e = e0;
    double prev = e.norm();
    const double first = prev;
    for (int j = 0; j < 300; ++j) {
      model_learning_update(l.data(), e.data(), n, *law, QFilter(), next.data());
      l = next;
      e = e0 - P * l;
      REQUIRE(e.norm() < prev);  // strictly: every trial removes part of the error
      prev = e.norm();
    }
    CHECK(prev < 0.5 * first);  // measured: 0.32-0.43 of the first error after 300 trials
  }
}

TEST_CASE("model-based law bad input", "[learning][norm-optimal][adjoint]") {
  const auto msg = [](const std::string& text) {
    try {
      LawSpec::parse(text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(msg("norm-optimal:0") ==
        "--law norm-optimal: the weight w of axis x is 0: expected w > 0 (the weight of the "
        "change of the learned signal)");
  CHECK(msg("norm-optimal:1,-2") ==
        "--law norm-optimal: the weight w of axis y is -2: expected w > 0 (the weight of the "
        "change of the learned signal)");
  CHECK(msg("adjoint:nan") ==
        "--law adjoint: the step gamma of axis x is nan: expected a finite step, 0 < gamma < "
        "2/||P||^2");
  CHECK(msg("adjoint:1,inf") ==
        "--law adjoint: the step gamma of axis y is inf: expected a finite step, 0 < gamma < "
        "2/||P||^2");
  CHECK(msg("norm-optimal") == "--law norm-optimal: expected norm-optimal:W or norm-optimal:WX,WY");
  CHECK(msg("adjoint:x") ==
        "--law adjoint:x: \"x\" is not a number (expected adjoint:GAMMA or adjoint:GX,GY)");
  CHECK(msg("pd:1") == "--law pd:1: pd takes no parameter");
  CHECK(msg("newton") == "--law newton: expected pd, norm-optimal or adjoint");
  CHECK(LawSpec::parse("adjoint:2.5,3").to_string() == "adjoint:2.5,3");
  CHECK(LawSpec::parse("norm-optimal:0.01").to_string() == "norm-optimal:0.01");

  // The step's upper bound needs the model: the message states it.
  const LoopModel model(paper_loop(0), Architecture::parallel, 300);
  const double bound = 2.0 / std::pow(lifted_loop_norm(model).norm, 2);
  LawSpec big = LawSpec::parse("adjoint:1");
  big.value[0] = 1.01 * bound;
  try {
    make_model_law(big, 0, model);
    FAIL("no error");
  } catch (const Error& e) {
    const std::string m = e.what();
    CHECK(m.rfind("adjoint step gamma = ", 0) == 0);
    CHECK(m.find(" for axis x: expected 0 < gamma < 2/||P||^2 = ") != std::string::npos);
    CHECK(m.find("(||P||_2 = ") != std::string::npos);
  }
  // A step <= 0 is refused by the same check, with the bound.
  for (double g : {0.0, -3.0}) {
    big.value[0] = g;
    try {
      make_model_law(big, 0, model);
      FAIL("no error");
    } catch (const Error& e) {
      const std::string m = e.what();
      CHECK(m.rfind("adjoint step gamma = " + std::string(g == 0.0 ? "0" : "-3") +
                        " for axis x: expected 0 < gamma < 2/||P||^2 = ",
                    0) == 0);
    }
  }
  big.value[0] = 0.99 * bound;
  CHECK_NOTHROW(make_model_law(big, 0, model));
}

TEST_CASE("model-based laws in the learning run: no trial increases an axis error",
          "[learning][norm-optimal][adjoint]") {
  // The built-in triangle on the exact path (the model is the plant): e_{j+1} = (I - P L) e_j
  // with ||I - P L|| <= 1, so neither axis' RMS error grows at any trial.
  struct Case {
    const char* law;
    Architecture arch;
  };
  const Case c = GENERATE(Case{"norm-optimal:0.001", Architecture::parallel},
                          Case{"norm-optimal:0.1", Architecture::parallel},
                          Case{"adjoint:30,25", Architecture::parallel},
                          Case{"norm-optimal:0.01", Architecture::serial},
                          Case{"adjoint:1", Architecture::serial});
  CAPTURE(c.law, to_string(c.arch));
  const Stage& st = builtin_paper_stage();
  const Trajectory tr = make_trajectory("triangle", st.ts_s);
  LearningSettings ls;
  ls.controller = ControllerKind::tdilc;
  ls.law = LawSpec::parse(c.law);
  ls.architecture = c.arch;
  ls.iterations = 60;
  const LearningSetup s = resolve_learning(st, tr, ls);
  const LearningRun run = run_learning(TrialRunner(st, tr, Integrator::exact), s);
  REQUIRE(run.status == RunStatus::completed);
  REQUIRE(run.history.size() == 61);
  for (std::size_t j = 1; j < run.history.size(); ++j) {
    CAPTURE(j);
    // Non-increasing (to rounding: the serial loop reaches 2.7e-4 µm, where it stalls).
    REQUIRE(run.history[j].rms_x <= run.history[j - 1].rms_x * (1.0 + 1e-12));
    REQUIRE(run.history[j].rms_y <= run.history[j - 1].rms_y * (1.0 + 1e-12));
  }
  CHECK(run.final_record().rms_contour < 0.1 * run.history[0].rms_contour);
}
