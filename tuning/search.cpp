#include "pdilc/tuning/search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <nlopt.hpp>
#include <random>
#include <sstream>

#include "pdilc/base/enum_names.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/tuning/local_search.hpp"

namespace pdilc {

const char* to_string(TuneTermination t) {
  static constexpr EnumName<TuneTermination> kNames[] = {
      {TuneTermination::completed, "completed"},
      {TuneTermination::max_evals, "evaluation budget reached"},
      {TuneTermination::max_time, "time budget reached"},
      {TuneTermination::interrupted, "interrupted"}};
  return enum_name(kNames, t);
}

std::string SearchResult::summary() const {
  std::ostringstream os;
  os.precision(4);
  os << to_string(termination) << " after " << evaluations << " evaluations ("
     << feasible_evaluations << " feasible) in " << seconds << " s; best "
     << (found_feasible ? "feasible" : "INFEASIBLE") << " objective " << best.objective << " µm";
  if (!message.empty()) os << "; " << message;
  return os.str();
}

std::vector<std::vector<double>> halton_points(std::size_t count, std::size_t dim, unsigned seed) {
  static const unsigned primes[] = {2,  3,  5,  7,  11, 13, 17, 19, 23, 29, 31, 37,
                                    41, 43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89};
  require(dim <= sizeof primes / sizeof primes[0], "halton_points: at most 24 dimensions, got ",
          dim);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<double> shift(dim);
  for (auto& s : shift) s = uni(rng);
  std::vector<std::vector<double>> pts(count, std::vector<double>(dim));
  for (std::size_t i = 0; i < count; ++i)
    for (std::size_t d = 0; d < dim; ++d) {
      // Radical inverse of i + 1 in base p, then the Cranley-Patterson rotation.
      double f = 1.0, r = 0.0;
      for (std::size_t k = i + 1; k > 0; k /= primes[d]) {
        f /= primes[d];
        r += f * static_cast<double>(k % primes[d]);
      }
      r += shift[d];
      pts[i][d] = r - std::floor(r);
    }
  return pts;
}

namespace {

using Clock = std::chrono::steady_clock;

// Local runs: at most this many starts, and a later round only with at least this budget per
// run (a gradient run converges in ~150-400 evaluations on the triangle).
constexpr std::size_t kMaxStarts = 64;
constexpr long kMinLocalBudget = 100;

struct Combo {
  Architecture architecture;
  int lead;
};

class Search {
 public:
  Search(const Evaluator& ev, const ParameterSpace& space, const TuneCandidate& base,
         const std::atomic<bool>* stop, const std::function<void(const SearchStatus&)>& progress,
         EvaluationPool* pool)
      : ev_(ev), space_(space), base_(base), stop_(stop), progress_(progress), S_(ev.settings()) {
    if (!pool) own_pool_ = std::make_unique<ThreadedEvaluationPool>(S_.threads);
    pool_ = pool ? pool : own_pool_.get();
    start_ = Clock::now();
    for (Architecture a : S_.architectures)
      for (int m : S_.leads) combos_.push_back({a, m});
  }

  SearchResult run() {
    const std::size_t dim = space_.dimension();
    // Budget: the global stage takes at most half of the evaluations when local starts follow.
    // The architectures are enumerated (each gets global_points points); the leads are one more
    // coordinate of the low-discrepancy sequence, so a long list of leads costs no more points:
    // each point's last coordinate picks its lead.
    const std::size_t n_arch = S_.architectures.size(), n_lead = S_.leads.size();
    const long global_budget =
        S_.local_starts > 0 ? std::max<long>(1, S_.max_evals / 2) : S_.max_evals;
    const long per_arch = std::max<long>(
        1, std::min<long>(S_.global_points, global_budget / static_cast<long>(n_arch)));
    // The global points and their evaluations are held in memory.
    require_size(static_cast<double>(n_arch) * static_cast<double>(per_arch + n_lead), 10'000'000,
                 static_cast<double>(sizeof(Evaluation) + 8 * dim + 64),
                 "tune: --global-points " + std::to_string(S_.global_points) + " for " +
                     std::to_string(n_arch) + " architectures",
                 "points");
    std::vector<std::pair<std::size_t, std::vector<double>>> jobs;  // (combo, unit point)
    const std::size_t lead_dim = n_lead > 1 ? 1 : 0;
    const auto pts = halton_points(static_cast<std::size_t>(per_arch), dim + lead_dim, S_.seed);
    // The start point in every combination first, then the points in turn across the
    // architectures: a time budget that ends the global stage early leaves every architecture
    // equally explored, not the first one only.
    for (std::size_t c = 0; c < combos_.size(); ++c)
      jobs.push_back({c, space_.encode(base_with(c, base_))});
    // The points fill the neighbourhood of the start (TuneSettings::global_radius): in a box
    // wide enough that the constraints, not the box, stop the optimum, the feasible region is a
    // small part of it, and points spread over all of it are almost all infeasible.
    const std::vector<double> centre = space_.encode(base_);
    const double radius = S_.global_radius;
    for (const auto& p : pts) {
      const std::size_t lead =
          lead_dim ? std::min(n_lead - 1, static_cast<std::size_t>(p[dim] * n_lead)) : 0;
      std::vector<double> unit(p.begin(), p.begin() + static_cast<long>(dim));
      for (std::size_t d = 0; d < dim; ++d)
        unit[d] = std::min(1.0, std::max(0.0, centre[d] + (2.0 * unit[d] - 1.0) * radius));
      for (std::size_t a = 0; a < n_arch; ++a) jobs.push_back({a * n_lead + lead, unit});
    }
    phase_ = "global";
    std::vector<Evaluation> results(jobs.size());
    std::vector<bool> done(jobs.size(), false);
    parallel(jobs.size(), [&](std::size_t i) {
      if (!reserve()) return;
      results[i] = evaluate(jobs[i].first, jobs[i].second);
      done[i] = true;
    });
    // Local refinements from the best distinct global points.
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < jobs.size(); ++i)
      if (done[i]) order.push_back(i);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return results[a].better_than(results[b]);
    });
    std::vector<std::size_t> starts;
    for (std::size_t i : order) {
      if (starts.size() >= kMaxStarts) break;
      bool distinct = true;
      for (std::size_t s : starts)
        if (jobs[s].first == jobs[i].first && distance(jobs[s].second, jobs[i].second) < 0.05)
          distinct = false;
      if (distinct) starts.push_back(i);
    }
    // Rounds of --local-starts parallel local runs from the best distinct global points, in
    // order, each round sharing what is left of the budget: a local run that converges before
    // its share leaves it to the next round's starts (the landscape has several basins:
    // measured, local runs from different starts end 30 % apart). Each round waits for its runs,
    // so a seed and an evaluation budget still reproduce a search.
    phase_ = "local";
    const std::size_t batch = static_cast<std::size_t>(std::max(0, S_.local_starts));
    for (std::size_t next = 0; batch > 0 && next < starts.size() && dim > 0 && budget_left();) {
      const long remaining = S_.max_evals - evaluations_.load();
      const std::size_t n = std::min(batch, starts.size() - next);
      const long per_start = remaining / static_cast<long>(n);
      if (per_start < kMinLocalBudget && next > 0) break;
      parallel(n, [&](std::size_t k) {
        local(jobs[starts[next + k]].first, jobs[starts[next + k]].second,
              std::max<long>(1, per_start));
      });
      next += n;
    }
    return finish();
  }

  // A local search from `start` alone (its own architecture and lead): the search continued
  // in a widened box.
  SearchResult refine(const TuneCandidate& start) {
    phase_ = "expand";
    std::size_t combo = combos_.size();
    for (std::size_t c = 0; c < combos_.size(); ++c)
      if (combos_[c].architecture == start.architecture && combos_[c].lead == start.lead) combo = c;
    if (combo == combos_.size()) combos_.push_back({start.architecture, start.lead});
    const std::vector<double> x = space_.encode(start);
    if (reserve()) evaluate(combo, x);
    if (space_.dimension() > 0 && budget_left()) local(combo, x, S_.max_evals - reserved_.load());
    return finish();
  }

 private:
  TuneCandidate base_with(std::size_t combo, TuneCandidate c) const {
    c.architecture = combos_[combo].architecture;
    c.lead = combos_[combo].lead;
    return c;
  }

  static double distance(const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
    return std::sqrt(s);
  }

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  // Takes one evaluation out of the budget, or says there is none left (the time, a stop
  // request, or the evaluations). Threads reserve before they evaluate, so that no more than
  // max_evals evaluations run, however many threads ask at once.
  bool reserve() {
    if (!budget_left()) return false;
    if (reserved_.fetch_add(1) < S_.max_evals) return true;
    int expected = 0;
    stop_reason_.compare_exchange_strong(expected, static_cast<int>(TuneTermination::max_evals));
    return false;
  }

  bool budget_left() {
    TuneTermination t = TuneTermination::completed;
    if (stop_ && stop_->load())
      t = TuneTermination::interrupted;
    else if (elapsed() >= S_.max_time_s)
      t = TuneTermination::max_time;
    else if (evaluations_.load() >= S_.max_evals)
      t = TuneTermination::max_evals;
    if (t == TuneTermination::completed) return true;
    int expected = 0;
    stop_reason_.compare_exchange_strong(expected, static_cast<int>(t));
    return false;
  }

  // Runs f(0..count-1) on the pool's workers, each index once.
  template <class F>
  void parallel(std::size_t count, F&& f) {
    pool_->for_each(count, f);
  }

  Evaluation evaluate(std::size_t combo, const std::vector<double>& unit) {
    Evaluation e;
    try {
      e = pool_->evaluate(ev_, space_.decode(unit, base_with(combo, base_)));
    } catch (const std::exception& ex) {
      // Never let an exception cross into NLopt: an unusable point is a penalty.
      e.candidate = space_.decode(unit, base_with(combo, base_));
      e.objective = ev_.penalty();
      e.constraints.g.assign(ConstraintValues::kCount, 1e3);
      std::lock_guard<std::mutex> lock(m_);
      if (errors_.empty()) errors_ = ex.what();
    }
    ++evaluations_;
    std::lock_guard<std::mutex> lock(m_);
    if (e.feasible())
      ++feasible_;
    else if (!e.constraints.g.empty())
      ++violated_[e.constraints.worst().substr(0, e.constraints.worst().find(" ("))];
    if (!have_best_ || e.better_than(best_)) best_ = e, have_best_ = true;
    if (progress_ && elapsed() - last_progress_ > 0.25) {
      last_progress_ = elapsed();
      progress_({evaluations_.load(), elapsed(), S_.max_time_s, best_.objective, best_.feasible(),
                 phase_});
    }
    return e;
  }

  void local(std::size_t combo, std::vector<double> x, long budget) {
    if (S_.local != LocalMethod::cobyla && with_gradient(combo, x, budget)) return;
    const std::size_t dim = x.size();
    struct Cache {
      std::vector<double> x;
      Evaluation e;
      bool valid = false;
    } cache;
    long used = 0;
    bool out_of_budget = false;
    Evaluation unevaluated;
    unevaluated.objective = ev_.penalty();
    unevaluated.constraints.g.assign(ConstraintValues::kCount, 1e3);
    const auto evaluate_at = [&](const double* p) -> const Evaluation& {
      std::vector<double> v(p, p + dim);
      if (!cache.valid || v != cache.x) {
        if (!reserve()) {
          // No budget left: stop COBYLA; the point it asked for is not evaluated.
          out_of_budget = true;
          return unevaluated;
        }
        cache.x = v;
        cache.e = evaluate(combo, v);
        cache.valid = true;
        ++used;
      }
      return cache.e;
    };
    nlopt::opt opt(nlopt::LN_COBYLA, static_cast<unsigned>(dim));
    opt.set_lower_bounds(std::vector<double>(dim, 0.0));
    opt.set_upper_bounds(std::vector<double>(dim, 1.0));
    opt.set_maxeval(static_cast<int>(std::min<long>(budget, 1000000)));
    opt.set_xtol_rel(1e-4);
    opt.set_ftol_rel(1e-7);
    opt.set_initial_step(0.05);
    struct Ctx {
      decltype(evaluate_at)* at;
      nlopt::opt* opt;
      const bool* out_of_budget;
    } ctx{&evaluate_at, &opt, &out_of_budget};
    opt.set_min_objective(
        [](unsigned, const double* p, double*, void* data) -> double {
          auto* c = static_cast<Ctx*>(data);
          const double f = (*c->at)(p).objective;
          if (*c->out_of_budget) c->opt->force_stop();
          return f;
        },
        &ctx);
    opt.add_inequality_mconstraint(
        [](unsigned m, double* result, unsigned, const double* p, double*, void* data) {
          auto* c = static_cast<Ctx*>(data);
          const Evaluation& e = (*c->at)(p);
          for (unsigned i = 0; i < m; ++i)
            result[i] = i < e.constraints.g.size() ? e.constraints.g[i] : 0.0;
        },
        &ctx, std::vector<double>(ConstraintValues::kCount, 1e-9));
    if (const std::string e = run_nlopt(opt, x); !e.empty()) {
      std::lock_guard<std::mutex> lock(m_);
      if (errors_.empty()) errors_ = e;
    }
    (void)used;
  }

  // The gradient local search (local_search.hpp); false where it does not apply (the reason is
  // noted in the result's message, and COBYLA runs instead).
  bool with_gradient(std::size_t combo, const std::vector<double>& x, long budget) {
    std::string why;
    const TuneCandidate b = base_with(combo, base_);
    if (!gradient_local_applies(ev_, space_, b, &why)) {
      std::lock_guard<std::mutex> lock(m_);
      note_ = "local search by COBYLA (no gradient: " + why + ")";
      return false;
    }
    LocalSearchHooks hooks;
    hooks.evaluate = [&](const std::vector<double>& v, Evaluation* e) {
      if (!reserve()) return false;
      *e = evaluate(combo, v);
      return true;
    };
    hooks.reserve = [&] {
      // A gradient's cost counts as evaluations, so that budgets stay comparable.
      if (!reserve()) return false;
      ++evaluations_;
      ++charged_;
      return true;
    };
    hooks.pool = pool_;
    const std::string error = gradient_local_search(ev_, space_, b, x, budget, hooks);
    std::lock_guard<std::mutex> lock(m_);
    if (!error.empty() && errors_.empty()) errors_ = error;
    return true;
  }

  SearchResult finish() {
    SearchResult r;
    r.best = best_;
    r.found_feasible = have_best_ && best_.feasible();
    r.evaluations = evaluations_.load();
    r.feasible_evaluations = feasible_;
    r.seconds = elapsed();
    r.termination = static_cast<TuneTermination>(stop_reason_.load());
    r.message = errors_.empty() ? "" : "first error inside an evaluation: " + errors_;
    const std::string charged =
        charged_ > 0 ? std::to_string(charged_.load()) + " evaluations charged for gradients" : "";
    for (const std::string& m : {note_, charged})
      if (!m.empty()) r.message += (r.message.empty() ? "" : "; ") + m;
    long most = 0;
    for (const auto& [name, count] : violated_)
      if (count > most) most = count, r.most_violated = name;
    return r;
  }

  const Evaluator& ev_;
  const ParameterSpace& space_;
  TuneCandidate base_;
  const std::atomic<bool>* stop_;
  std::function<void(const SearchStatus&)> progress_;
  std::unique_ptr<EvaluationPool> own_pool_;
  EvaluationPool* pool_ = nullptr;
  const TuneSettings& S_;
  std::vector<Combo> combos_;
  Clock::time_point start_;
  std::atomic<long> evaluations_{0};
  std::atomic<long> reserved_{0};
  std::atomic<long> charged_{0};  // of evaluations_: the gradients' cost (local_search.hpp)
  std::atomic<int> stop_reason_{0};
  std::mutex m_;
  Evaluation best_;
  bool have_best_ = false;
  long feasible_ = 0;
  std::map<std::string, long> violated_;
  std::string errors_;
  std::string note_;  // why the local search fell back to COBYLA
  std::string phase_ = "global";
  double last_progress_ = -1.0;
};

}  // namespace

SearchResult run_refinement(const Evaluator& evaluator, const ParameterSpace& space,
                            const TuneCandidate& start, const std::atomic<bool>* stop,
                            const std::function<void(const SearchStatus&)>& progress,
                            EvaluationPool* pool) {
  return Search(evaluator, space, start, stop, progress, pool).refine(start);
}

SearchResult run_search(const Evaluator& evaluator, const ParameterSpace& space,
                        const TuneCandidate& base, const std::atomic<bool>* stop,
                        const std::function<void(const SearchStatus&)>& progress,
                        EvaluationPool* pool) {
  return Search(evaluator, space, base, stop, progress, pool).run();
}

}  // namespace pdilc
