#pragma once
// The lifted learning iteration of one axis (eqs. (21)-(23)), applied matrix-free in O(N).
//
// A learned table is made of parts, each updated by eq. (20) (learning_update()) on its own
// grid: TDILC one time-indexed part (the N samples); PDILC the position nodes (M), and with its
// rests learned in time (PdilcEnds::time) a time-indexed part before them (the samples until
// the master's reference moves) and one after them (since it stopped). Part p has n_p entries,
// coefficients a_p, b_p (h = Ts in time, Δx in position), its Q filter Q_p, and errors e_p on
// its grid, with u_p = min(n_p, available_p - m) entries that have an error e_p(i + m) (the
// rest hold the last of them: E). The update acts on the pre-filter vector v (the u_p updated
// entries of every part) as v_{j+1} = G v_j + c:
//   w   = Q E v           per part; PDILC pinned: the first and last node set to zero
//   l   = Phi w           l(k) = w[entry(k)]: TDILC the identity; PDILC the entry of sample k
//                         with the master at its reference x_d(k) (see docs/convergence.md for
//                         the slave's linearisation)
//   e   = -P_N l          P_N: the closed loop from learned signal to output, N samples, zero
//                         initial state (parallel: y for r = 0, u_ff = l; serial: y for r = l)
//   e_g = Psi e           per part: time parts their samples (a rest before the move also the
//                         m after it), the nodes e sampled where x_d passes them
//   (G v)_p(i) = w_p(i) + a_p e_g,p(i+m) + b_p e_g,p(i+m-1),   i < u_p
//   c_p(i)     = a_p e0_g,p(i+m) + b_p e0_g,p(i+m-1),        e0_g = Psi e0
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
  // One part of the table (see above).
  struct Part {
    bool position = false;      // the position nodes (else time-indexed)
    std::size_t table = 0;      // offset of its first entry in the table
    std::size_t entries = 0;    // n_p
    std::size_t first = 0;      // time: the sample of its first entry
    std::size_t available = 0;  // errors on its grid (entries, plus the lead beyond a rest)
    std::size_t updated = 0;    // u_p
    std::size_t v = 0, eg = 0;  // offsets in v and in the error grid
    LearningCoefficients coeffs;
    QFilter q;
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

  // The table entry each time sample reads (PDILC: at the master reference).
  const std::vector<std::uint32_t>& sample_entries() const { return entry_; }
  const std::vector<std::uint32_t>& sample_cells() const { return entry_; }  // the same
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
  Crossings crossings_;                                          // PDILC: Psi of the nodes
  // Scratch.
  std::vector<double> l_, y_, w_, eg_;
};

}  // namespace pdilc
