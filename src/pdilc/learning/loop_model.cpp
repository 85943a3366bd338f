#include "pdilc/learning/loop_model.hpp"

#include <algorithm>
#include <cmath>

#include "pdilc/base/constants.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/sim/lanczos.hpp"

namespace pdilc {
namespace {

struct Scratch {
  std::vector<double> zeros, u, rev, tmp;
  void size(std::size_t n) {
    if (zeros.size() != n) zeros.assign(n, 0.0);
    u.resize(n), rev.resize(n), tmp.resize(n);
  }
};

Scratch& scratch(std::size_t n) {
  thread_local Scratch s;
  s.size(n);
  return s;
}

void simulate(const AxisLoop& loop, Architecture arch, const double* l, std::size_t n, double* y,
              Scratch& s) {
  if (arch == Architecture::parallel)
    simulate_exact(loop, s.zeros.data(), l, n, y, s.u.data());
  else
    simulate_exact(loop, l, nullptr, n, y, s.u.data());
}

}  // namespace

LoopModel::LoopModel(const AxisLoop& loop, Architecture arch, std::size_t samples)
    : loop_(loop), arch_(arch), n_(samples), ss_(learned_signal_loop(loop, arch)) {
  require(samples >= 2, "loop model: samples = ", samples, ": expected >= 2");
}

void LoopModel::apply(const double* l, double* y) const {
  Scratch& s = scratch(n_);
  simulate(loop_, arch_, l, n_, y, s);
}

void LoopModel::apply_transpose(const double* y, double* l) const {
  // P_N is lower-triangular Toeplitz, so P_N^T = J P_N J.
  Scratch& s = scratch(n_);
  std::reverse_copy(y, y + n_, s.rev.begin());
  simulate(loop_, arch_, s.rev.data(), n_, s.tmp.data(), s);
  std::reverse_copy(s.tmp.begin(), s.tmp.end(), l);
}

bool same_loop(const AxisLoop& a, const AxisLoop& b) {
  const auto& p = a.plant;
  const auto& q = b.plant;
  if (p.order() != q.order() || p.Bd.size() != q.Bd.size() || p.C.size() != q.C.size())
    return false;
  return p.Ad == q.Ad && p.Bd == q.Bd && p.C == q.C && p.D == q.D && p.ts_s == q.ts_s &&
         a.pid.kp == b.pid.kp && a.pid.ki == b.pid.ki && a.pid.kd == b.pid.kd &&
         a.delay_samples == b.delay_samples;
}

LoopNorm lifted_loop_norm(const LoopModel& model) {
  const std::size_t n = model.samples();
  std::vector<double> tmp(n);
  const auto op = [&](const double* x, double* y) {
    model.apply(x, tmp.data());
    model.apply_transpose(tmp.data(), y);
  };
  // Start near the top singular vector of a long Toeplitz section: a half-sine window times the
  // frequency where |H| peaks (coarse grid), plus a little of a fixed pseudo-random vector.
  const LearnedSignalLoop& ss = model.state_space();
  double peak = 0.0, best = -1.0;
  for (int i = 0; i <= 512; ++i) {
    const double w = kPi * std::pow(10.0, -4.0 + 4.0 * i / 512.0);
    const double mag = std::abs(ss.response(w));
    if (mag > best) best = mag, peak = w;
  }
  std::vector<double> x0(n);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (std::size_t i = 0; i < n; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const double rnd = static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
    x0[i] = std::sin(kPi * (i + 1.0) / (n + 1.0)) * std::cos(peak * static_cast<double>(i)) +
            1e-2 * rnd;
  }
  const TopEigen te = lanczos_top(op, n, std::move(x0), 1e-10, 600, 24, 6);
  LoopNorm r;
  r.rayleigh = std::sqrt(std::max(0.0, te.theta));
  r.norm = std::sqrt(std::max(0.0, te.theta + te.residual));
  r.applications = te.applications;
  r.converged = te.converged;
  return r;
}

}  // namespace pdilc
