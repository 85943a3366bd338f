#include "pdilc/tuning/local_search.hpp"

#include <algorithm>
#include <nlopt.hpp>

#include "pdilc/analysis/convergence.hpp"
#include "pdilc/analysis/limit_gradient.hpp"
#include "pdilc/analysis/noise_response.hpp"
#include "pdilc/analysis/sensitivity_gradient.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/tuning/objective_gradient.hpp"

namespace pdilc {
namespace {

// A constraint is differenced where g > -kNearActive (g is a relative margin: Ms - ms_max,
// sigma - (1 - margin)): farther inside, SLSQP's linearisation of it is never binding.
constexpr double kNearActive = 0.05;
// Central-difference step in the unit cube: sigma's Lanczos is converged to 1e-5 relative, so
// the difference's rounding is ~1e-5 / 1e-4 = 0.1 of sigma's slope at worst.
constexpr double kStep = 1e-4;

class GradientLocal {
 public:
  GradientLocal(const Evaluator& ev, const ParameterSpace& space, const TuneCandidate& base,
                long budget, const LocalSearchHooks& hooks)
      : method_(ev.settings().local),
        ev_(ev),
        space_(space),
        base_(base),
        budget_(budget),
        hooks_(hooks),
        probe_({ev.stage_with(base)}, ev.trajectory(), probe_settings(ev.settings())) {
    const Stage st = ev.stage_with(base);
    for (int a = 0; a < 2; ++a) {
      AxisModel lin = st.axis(a);  // the evaluator's linear loop
      lin.u_limit.reset();
      lin.friction = Friction{};
      loops_[a] = AxisLoop::from_axis(lin, st.ts_s, Stage::axis_name(a));
    }
  }

  std::string run(std::vector<double> x) {
    const unsigned dim = static_cast<unsigned>(x.size());
    // MMA's conservative approximations keep its iterates near the feasible region, where
    // SLSQP's full quasi-Newton steps leave the stable region (docs/tuning.md has the numbers).
    nlopt::opt opt(method_ == LocalMethod::slsqp ? nlopt::LD_SLSQP : nlopt::LD_MMA, dim);
    opt_ = &opt;
    opt.set_lower_bounds(std::vector<double>(dim, 0.0));
    opt.set_upper_bounds(std::vector<double>(dim, 1.0));
    opt.set_maxeval(static_cast<int>(std::min<long>(budget_, 1000000)));
    opt.set_xtol_rel(1e-4);
    opt.set_ftol_rel(1e-7);
    opt.set_min_objective(
        [](unsigned n, const double* p, double* grad, void* data) -> double {
          auto* s = static_cast<GradientLocal*>(data);
          if (!s->at(p, n, grad != nullptr)) return s->ev_.penalty();
          if (grad) std::copy(s->cur_.df.begin(), s->cur_.df.end(), grad);
          return s->cur_.e.objective;
        },
        this);
    opt.add_inequality_mconstraint(
        [](unsigned m, double* result, unsigned n, const double* p, double* grad, void* data) {
          auto* s = static_cast<GradientLocal*>(data);
          if (!s->at(p, n, grad != nullptr)) {
            std::fill(result, result + m, 1e3);
            if (grad) std::fill(grad, grad + m * n, 0.0);
            return;
          }
          for (unsigned i = 0; i < m; ++i) {
            result[i] = s->cur_.e.constraints.g[i];
            if (grad) std::copy(s->cur_.dg[i].begin(), s->cur_.dg[i].end(), grad + i * n);
          }
        },
        this, std::vector<double>(ConstraintValues::kCount, 1e-9));
    const std::string e = run_nlopt(opt, x);
    if (error_.empty()) error_ = e;
    return error_;
  }

 private:
  struct Point {
    std::vector<double> x;
    Evaluation e;
    bool valid = false, have_gradient = false;
    std::vector<double> df;
    std::vector<std::vector<double>> dg;
  };

  static TuneSettings probe_settings(TuneSettings s) {
    s.objective = TuneObjective::parse("at:1", LearningSettings::kMaxIterations);
    s.iterations = 1;
    s.long_run_iterations = 0;
    return s;
  }

  bool take() {
    if (used_ >= budget_ || !hooks_.reserve()) {
      opt_->force_stop();
      return false;
    }
    ++used_;
    return true;
  }

  // The current point at p, evaluated, with its gradients where `gradient`; false: no budget.
  bool at(const double* p, unsigned n, bool gradient) {
    std::vector<double> v(p, p + n);
    if (!cur_.valid || v != cur_.x) {
      if (used_ >= budget_) return opt_->force_stop(), false;
      Point next;
      if (!hooks_.evaluate(v, &next.e)) return opt_->force_stop(), false;
      ++used_;
      next.x = v;
      next.valid = true;

      cur_ = std::move(next);
    }
    if (gradient && !cur_.have_gradient) {
      for (long k = 1; k < kGradientCost; ++k)
        if (!take()) return false;
      if (!gradients()) return false;
      cur_.have_gradient = true;
    }
    return true;
  }

  bool gradients() {
    const std::size_t dim = cur_.x.size();
    const TuneSettings& S = ev_.settings();
    const TuneCandidate c = space_.decode(cur_.x, base_);
    const ConstraintValues& k = cur_.e.constraints;
    cur_.df.assign(dim, 0.0);  // a penalty region is flat
    cur_.dg.assign(ConstraintValues::kCount, std::vector<double>(dim, 0.0));
    if (cur_.e.limit_reached) {
      try {
        const bool u_peak = S.u_bound[0] > 0.0 || S.u_bound[1] > 0.0;
        const ObjectiveGradient og = objective_gradient(ev_, space_, cur_.x, base_, u_peak);
        cur_.df = og.gradient;
        for (int a = 0; a < 2; ++a)
          if (S.u_bound[a] > 0.0)
            for (std::size_t d = 0; d < dim; ++d)
              cur_.dg[6 + a][d] = og.u_peak_gradient[a][d] / S.u_bound[a];
      } catch (const std::exception& ex) {
        if (error_.empty()) error_ = std::string("objective gradient: ") + ex.what();
      }
    }
    std::vector<std::size_t> differenced;
    for (int a = 0; a < 2; ++a) {
      if (k.stable[a]) {
        const AxisLoop loop = loops_[a].with_pid(c.feedback[a]);
        LimitPartials lp;
        lp.feedback[a] = sensitivity_peak_gradient(loop, sensitivity_peak(loop));
        cur_.dg[a] = unit_gradient(space_, c, lp);
      } else if (k.g[a] > -kNearActive) {
        differenced.push_back(a);
      }
    }
    // sigma's exact gradient per axis, computed once where a constraint needs it.
    std::vector<double> dsigma[2];
    bool have_dsigma[2] = {false, false}, tried[2] = {false, false};
    const auto sigma_slope = [&](int a) {
      if (!tried[a]) tried[a] = true, have_dsigma[a] = norm2_unit_gradient(c, a, &dsigma[a]);
      return have_dsigma[a];
    };
    for (std::size_t i = 2; i < 6; ++i) {
      if (!(k.g[i] > -kNearActive)) continue;
      const int a = static_cast<int>(i % 2);
      // The monotonic constraint is sigma (also where the Toeplitz bound caps it: flat there,
      // sigma's slope leads back); rho is sigma's bound where the evaluator did not compute it
      // (rho >= sigma). Both then take sigma's exact gradient; a computed rho a difference.
      const bool sigma_like = i >= 4 || k.rho[a] >= k.norm2[a];
      if (sigma_like && sigma_slope(a)) {
        cur_.dg[i] = dsigma[a];
        continue;
      }
      differenced.push_back(i);
    }
    if (differenced.empty()) return true;
    // The 2 dim probes are independent: one batch, on the pool's workers.
    std::vector<TuneCandidate> probes;
    std::vector<double> width(dim);
    for (std::size_t d = 0; d < dim; ++d) {
      std::vector<double> hi = cur_.x, lo = cur_.x;
      hi[d] = std::min(1.0, hi[d] + kStep);
      lo[d] = std::max(0.0, lo[d] - kStep);
      if (!take() || !take()) return false;
      probes.push_back(space_.decode(hi, base_));
      probes.push_back(space_.decode(lo, base_));
      width[d] = hi[d] - lo[d];
    }
    const std::vector<ConstraintValues> values = probe(probes);
    for (std::size_t d = 0; d < dim; ++d) {
      const ConstraintValues &ch = values[2 * d], &cl = values[2 * d + 1];
      for (std::size_t i : differenced) {
        // Where the Toeplitz frequency bound caps the monotonic constraint above 1 (the bound is
        // 1 at a learning-filter zero), the constraint is flat: sigma's slope leads back.
        const bool capped = i >= 4 && k.monotonic[i - 4] < k.norm2[i - 4];
        const double vh = capped ? ch.norm2[i - 4] : ch.g[i];
        const double vl = capped ? cl.norm2[i - 4] : cl.g[i];
        cur_.dg[i][d] = (vh - vl) / width[d];
      }
    }
    return true;
  }

  // d sigma / du of one axis at the current candidate (limit_gradient.hpp, norm2_gradient:
  // u^T dG v at the top singular pair); false where it does not apply or the budget is out.
  bool norm2_unit_gradient(const TuneCandidate& c, int axis, std::vector<double>* out) {
    if (!take()) return false;
    try {
      Stage quiet = ev_.stage_with(c);
      for (int a = 0; a < 2; ++a) quiet.axis(a).measurement = Measurement{};
      const LearningSetup setup =
          resolve_learning(quiet, ev_.trajectory(), ev_.learning_settings(c));
      AnalysisOptions ao;
      ao.spectral_radius = false;
      ao.keep_norm2_vector = true;
      // The gradient is stationary in the vector's error (dsigma = u^T dG v at a singular
      // pair): the search's own tolerance is enough.
      ao.norm2_tolerance = 1e-6;
      ao.norm2_max_applications = 300;
      const AxisConvergence conv = analyze_axis(loops_[axis].with_pid(c.feedback[axis]), setup,
                                                axis, ev_.trajectory().size(), ao);
      if (conv.norm2_right.empty()) return false;
      LearningStep step(TrialRunner(quiet, ev_.trajectory(), Integrator::exact), setup);
      const Norm2Gradient g = norm2_gradient(step, axis, conv.norm2_right);
      *out = unit_gradient(space_, c, g.gradient);
      return true;
    } catch (const std::exception& ex) {
      if (error_.empty()) error_ = std::string("sigma gradient: ") + ex.what();
      return false;
    }
  }

  std::vector<ConstraintValues> probe(const std::vector<TuneCandidate>& candidates) {
    ThreadedEvaluationPool here(1);
    EvaluationPool& pool = hooks_.pool ? *hooks_.pool : here;
    std::vector<ConstraintValues> out;
    for (const auto& e : pool.evaluate_all(probe_, candidates))
      out.push_back(e ? e->constraints : cur_.e.constraints);  // unusable: no slope from it
    return out;
  }

  LocalMethod method_;
  const Evaluator& ev_;
  const ParameterSpace& space_;
  TuneCandidate base_;
  long budget_;
  LocalSearchHooks hooks_;
  Evaluator probe_;  // the constraints without the limit (objective at:1)
  AxisLoop loops_[2];
  nlopt::opt* opt_ = nullptr;
  long used_ = 0;
  Point cur_;
  std::string error_;
};

}  // namespace

std::string run_nlopt(nlopt::opt& opt, std::vector<double>& x) {
  double f = 0.0;
  try {
    opt.optimize(x, f);
  } catch (const nlopt::forced_stop&) {
  } catch (const nlopt::roundoff_limited&) {
  } catch (const std::exception& ex) {
    return std::string("local search: ") + ex.what();
  }
  return "";
}

bool gradient_local_applies(const Evaluator& ev, const ParameterSpace& space,
                            const TuneCandidate& base, std::string* why) {
  const TuneSettings& S = ev.settings();
  if (!objective_gradient_applies(S, space, why)) return false;
  const auto no = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  if (S.max_transient > 0.0) return no("the transient constraint has no gradient");
  const Stage st = ev.stage_with(base);
  for (int a = 0; a < 2; ++a)
    if (S.objective_noise_um[a] > 0.0 || effective_noise_um(st.axis(a).measurement) > 0.0)
      return no("the noise-aware objective has no gradient");
  return true;
}

std::string gradient_local_search(const Evaluator& ev, const ParameterSpace& space,
                                  const TuneCandidate& base, std::vector<double> x, long budget,
                                  const LocalSearchHooks& hooks) {
  return GradientLocal(ev, space, base, budget, hooks).run(std::move(x));
}

}  // namespace pdilc
