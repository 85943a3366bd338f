#pragma once
// The lifted learning iteration of one axis (eqs. (21)-(23)), applied matrix-free in O(N).
//
// A learned table is one sequence of T entries updated by eq. (20) (table_learning_update()):
// TDILC the N samples; PDILC the position nodes (M), and with its rests learned in time
// (PdilcEnds::time) the samples before them (until the master's reference moves) and after
// them (since it stopped), in index order. Entry i has coefficients a_i, b_i (h = Ts in time
// and on the sample grid, Δx on a uniform grid), one Q filters the whole table, and its
// errors e_g(i) are its rows of Psi: a time entry the error at its sample, a node the error
// where x_d passes it. The u = T - m entries that have an error e_g(i + m) are updated (the
// rest hold the last of them: E). The update acts on the pre-filter vector v (the u updated
// entries) as v_{j+1} = G v_j + c:
//   w   = Q E v           PDILC pinned: then the first and last node set to zero
//   l   = Phi w           l(k) = w[entry(k)]: TDILC the identity; PDILC the entry of sample k
//                         with the master at its reference x_d(k) (see docs/convergence.md for
//                         the slave's linearisation with --index measured)
//   e   = -P_N l          P_N: the closed loop from learned signal to output, N samples, zero
//                         initial state (parallel: y for r = 0, u_ff = l; serial: y for r = l)
//   e_g = Psi e           the rows of the entries
//   (G v)(i) = w(i) + a_i e_g(i+m) + b_i e_g(i+m-1),   i < u
//   c(i)     = a_i e0_g(i+m) + b_i e0_g(i+m-1),        e0_g = Psi e0
// So G = (R - A Psi P_N Phi) Q E: for TDILC with Q = I, m = 1 it is I - aP - bP' (eq. (23)), P
// the lifted closed loop with rows y(1..N-1), columns u(0..N-2) and p1 = h(1) on its diagonal
// (eq. (21)).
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
  // The table as one part (see above): its entries, their rows of Psi and coefficients.
  struct Part {
    bool position = false;      // PDILC (nodes, with or without the rests)
    bool pinned = false;        // PDILC pinned: the first and last entry set to zero after Q
    std::size_t table = 0;      // offset of its first entry in the table
    std::size_t entries = 0;    // T
    std::size_t available = 0;  // rows of Psi (errors on its grid): T
    std::size_t updated = 0;    // u
    std::size_t v = 0, eg = 0;  // offsets in v and in the error grid
    Crossings rows;             // row r: e_g(r) = (1 - w) e(k_lo) + w e(k_hi)
    // Entries [inner_begin, inner_end) learn with `coeffs` (the nodes, or TDILC's samples),
    // the others (PDILC's rests) with `outer`.
    LearningCoefficients coeffs, outer;
    std::size_t inner_begin = 0, inner_end = 0;
    QFilter q;
    const LearningCoefficients& coeff(std::size_t i) const {
      return i >= inner_begin && i < inner_end ? coeffs : outer;
    }
  };

  // axis: 0 = x, 1 = y. samples: N, the trial length; for PDILC it must equal the number of
  // samples the setup was resolved for (setup.master_ref_positions.size()). Throws pdilc::Error
  // naming the argument for a feedback-only setup, a bad axis, or too few samples.
  LiftedIteration(const AxisLoop& loop, const LearningSetup& setup, int axis, std::size_t samples);

  std::size_t dim() const { return dim_; }        // length of v
  std::size_t samples() const { return N_; }      // N
  std::size_t grid_points() const { return M_; }  // M: the nodes (TDILC: N)
  std::size_t table_size() const { return T_; }   // entries of the learned table
  const std::vector<Part>& parts() const { return parts_; }
  std::size_t position_part() const { return main_; }  // PDILC: the nodes' part
  int lead() const { return static_cast<int>(m_); }
  bool position_domain() const { return pdilc_; }
  bool pinned() const { return pinned_; }
  const LearningCoefficients& coefficients() const { return parts_[main_].coeffs; }
  const QFilter& q() const { return parts_[main_].q; }  // of the main part
  Architecture architecture() const { return arch_; }
  const AxisLoop& loop() const { return loop_; }

  void apply(const double* v, double* out);            // out = G v      (dim -> dim)
  void apply_transpose(const double* u, double* out);  // out = G^T u    (dim -> dim)
  void constant_term(const double* e0, double* c);     // c from the feedback-only error e0 (N)

  // Building blocks (O(N) each); out must not alias in.
  void extend_and_filter(const double* v, double* w) const;   // w = Q E v   (dim -> T)
  void to_time(const double* w, double* l) const;             // l = Phi w   (T -> N)
  void to_time_transpose(const double* l, double* w) const;   // w = Phi^T l (N -> T)
  void to_grid(const double* e, double* eg) const;            // eg = Psi e  (N -> errors)
  void to_grid_transpose(const double* eg, double* e) const;  // e = Psi^T eg (errors -> N)
  void closed_loop(const double* l, double* y);               // y = P_N l   (N -> N)
  void closed_loop_transpose(const double* y, double* l);     // l = P_N^T y = J P_N J y
  // v = E^T Q^T P0 w (T -> dim; P0 pins PDILC's end nodes): the adjoint of extend_and_filter.
  // w is overwritten.
  void filter_transpose(double* w, double* v) const;
  // The model-based law of this axis, or null for the PD-type stencil.
  const ModelLaw* model_law() const { return law_.get(); }

  // The table entry each time sample reads (PDILC: at the master reference; on the sample grid
  // the lower of the two nodes interpolated, with the weight sample_weights()[k] on the next).
  const std::vector<std::uint32_t>& sample_entries() const { return entry_; }
  const std::vector<double>& sample_weights() const { return weight_; }
  // The lead subdiagonal of Psi P_N Phi per entry of v: d(i) = (Psi P_N Phi)(row of e(i + m),
  // entry i), in O(N) from one impulse response (TDILC: h(m); PDILC's nodes: the lifted
  // analogue of h(m), which varies along the trial because cells hold different numbers of
  // samples).
  std::vector<double> lead_diagonal();
  // G's diagonal where G is lower-triangular (scalar Q; TDILC with h(1..m-1) = 0, PDILC with
  // m = 1): its eigenvalues. q (1 - a_p d(i) - b_p d'(i)), d' the (m-1)-th subdiagonal.
  std::vector<double> triangular_diagonal();

 private:
  // (Psi P_N Phi)(row, entry) for rows offset by `shift` from each entry's lead row.
  std::vector<double> subdiagonal(std::size_t shift);

  AxisLoop loop_;
  LoopModel model_;  // P_N of loop_
  std::shared_ptr<const ModelLaw> law_;
  Architecture arch_ = Architecture::parallel;
  std::vector<Part> parts_;
  std::size_t main_ = 0;  // the main part: the nodes (PDILC) or the samples (TDILC)
  bool pdilc_ = false, pinned_ = false;
  std::size_t N_ = 0, M_ = 0, T_ = 0, m_ = 1, dim_ = 0, G_ = 0;  // G_: error-grid length
  std::vector<std::uint32_t> entry_;                             // table entry of sample k
  std::vector<double> weight_;                                   // its interpolation weight
  // Scratch.
  std::vector<double> l_, y_, w_, eg_;
};

}  // namespace pdilc
