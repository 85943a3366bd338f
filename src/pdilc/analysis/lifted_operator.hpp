#pragma once
// The lifted learning iteration of one axis (eqs. (21)-(23)), applied matrix-free in O(N).
//
// One learning update (learning_update(), eqs. (5), (20)) acts on the pre-filter vector v of
// length M - m (M grid points: the N time samples for TDILC, the position grid's nodes for PDILC;
// m the lead) as v_{j+1} = G v_j + c, with
//   w   = Q E v           E: extend to M points by holding the last value; Q: the Q filter
//   l   = Phi w           TDILC: identity; PDILC: l(k) = w[cell(x_d(k))] (lookup at the master
//                         reference x_d, see docs/convergence.md for the slave's linearisation)
//   e   = -P_N l          P_N: the closed loop from learned signal to output, N samples, zero
//                         initial state (parallel: y for r = 0, u_ff = l; serial: y for r = l)
//   e_g = Psi e           TDILC: identity; PDILC: e sampled where x_d passes the nodes
//   (G v)(i) = w(i) + a e_g(i+m) + b e_g(i+m-1),   i = 0 .. M-1-m
//   c(i)     = a e0_g(i+m) + b e0_g(i+m-1),        e0_g = Psi e0, e0 the feedback-only error
// and the learned signal applied in trial j is l_j = Q E v_j. So G = (R - A Psi P_N Phi) Q E
// with R the restriction to the first M - m points and A the (a, b) stencil: for TDILC with
// Q = I, m = 1 it is I - aP - bP' (eq. (23)), P the lifted closed loop with rows y(1..N-1),
// columns u(0..N-2) and p1 = h(1) on its diagonal (eq. (21)).
// A model-based law (norm-optimal, adjoint; pdilc/learning/model_law.hpp) replaces the stencil
// by its operator L (m = 1, M = N): (G v)(i) = w(i) - (L P_N w)(i), i = 0 .. N-2, c = R L e0, so
// G = R (I - L P_N) Q E, with L the law's own implementation (its Riccati passes, its P^T).
#include <Eigen/Dense>
#include <complex>
#include <cstdint>
#include <vector>

#include "pdilc/learning/learning_setup.hpp"
#include "pdilc/sim/closed_loop.hpp"

namespace pdilc {

// The iteration matrix G of one axis and its building blocks, matrix-free. A workspace: holds
// scratch buffers, so use one per thread (construction is O(N)).
class LiftedIteration {
 public:
  // axis: 0 = x, 1 = y. samples: N, the trial length; for PDILC it must equal the number of
  // samples the setup was resolved for (setup.master_ref_positions.size()). Throws pdilc::Error
  // naming the argument for a feedback-only setup, a bad axis, or too few samples.
  LiftedIteration(const AxisLoop& loop, const LearningSetup& setup, int axis, std::size_t samples);

  std::size_t dim() const { return M_ - m_; }     // length of v
  std::size_t samples() const { return N_; }      // N
  std::size_t grid_points() const { return M_; }  // M
  int lead() const { return static_cast<int>(m_); }
  bool position_domain() const { return pdilc_; }
  const LearningCoefficients& coefficients() const { return coeffs_; }
  const QFilter& q() const { return q_; }
  Architecture architecture() const { return arch_; }
  const AxisLoop& loop() const { return loop_; }

  void apply(const double* v, double* out);            // out = G v      (dim -> dim)
  void apply_transpose(const double* u, double* out);  // out = G^T u    (dim -> dim)
  void constant_term(const double* e0, double* c);     // c from the feedback-only error e0 (N)

  // Building blocks (O(N) each); out must not alias in.
  void extend_and_filter(const double* v, double* w) const;   // w = Q E v   (dim -> M)
  void to_time(const double* w, double* l) const;             // l = Phi w   (M -> N)
  void to_time_transpose(const double* l, double* w) const;   // w = Phi^T l (N -> M)
  void to_grid(const double* e, double* eg) const;            // eg = Psi e  (N -> M)
  void to_grid_transpose(const double* eg, double* e) const;  // e = Psi^T eg (M -> N)
  void closed_loop(const double* l, double* y);               // y = P_N l   (N -> N)
  void closed_loop_transpose(const double* y, double* l);     // l = P_N^T y = J P_N J y
  // v = E^T Q^T P0 w (M -> dim; P0 pins PDILC's end nodes): the adjoint of extend_and_filter.
  // w is overwritten.
  void filter_transpose(double* w, double* v) const;
  // The model-based law of this axis, or null for the PD-type stencil.
  const ModelLaw* model_law() const { return law_.get(); }

  // Cell (table index) each time sample reads (PDILC), and the samples of each cell.
  const std::vector<std::uint32_t>& sample_cells() const { return cell_; }
  // The m-th subdiagonal of Psi P_N Phi, d(i) = (Psi P_N Phi)(i+m, i), i = 0..M-1-m, in O(M)
  // from one step response (PDILC: the lifted analogue of h(m); TDILC: h(m) for every i).
  std::vector<double> lead_diagonal();

 private:
  AxisLoop loop_;
  LoopModel model_;  // P_N of loop_
  std::shared_ptr<const ModelLaw> law_;
  Architecture arch_ = Architecture::parallel;
  LearningCoefficients coeffs_;
  QFilter q_;
  bool pdilc_ = false;
  std::size_t N_ = 0, M_ = 0, m_ = 1;
  std::vector<std::uint32_t> cell_;  // PDILC: cell(x_d(k)), k < N
  Crossings crossings_;              // PDILC: Psi
  // Scratch.
  std::vector<double> l_, y_, w_, eg_;
};

}  // namespace pdilc
