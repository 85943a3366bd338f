// `pdilc analyze`: the convergence analysis of the learning iteration of each axis
// (eqs. (21)-(24); docs/convergence.md): rho, sigma, the frequency bound, p1, and what they mean.
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "pdilc/analysis/converged_prediction.hpp"
#include "pdilc/analysis/convergence.hpp"
#include "pdilc/analysis/coupled_convergence.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/learning/trial.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/report/convergence_explanation.hpp"
#include "scenario_options.hpp"

namespace pdilc::cli {
namespace {

struct AnalyzeOptions {
  ScenarioOptions scenario;
  LearningOptions learning;
  std::optional<long long> samples;
  bool json = false;
};

// A finite number, or null (never NaN or inf in a JSON document).
nlohmann::json finite(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

int run_analyze(const AnalyzeOptions& o) {
  LearningSettings s = o.learning.settings();
  require(s.controller != ControllerKind::fb,
          "--controller fb: feedback only has no learning "
          "iteration to analyse: expected tdilc or pdilc");
  if (o.samples) {
    require(*o.samples > static_cast<long long>(s.lead) + 1, "--samples ", *o.samples,
            ": expected more than --lead + 1 = ", s.lead + 1, " samples");
    // Measured: ~190 bytes a sample (N = 10^6: 190 MB).
    require_size(static_cast<double>(*o.samples), kMaxTrialSamples, 190.0, "--samples", "samples");
  }
  const bool ccilc = s.controller == ControllerKind::ccilc;
  require(!(ccilc && o.samples),
          "--samples: CCILC's coupling gains follow the trajectory's "
          "contour: analyse it on the trajectory itself (without --samples)");

  // The analysis is of the linear part of each axis.
  Stage stage = o.scenario.load_stage();
  std::vector<std::string> notes;
  for (int a = 0; a < 2; ++a) {
    AxisModel& ax = stage.axis(a);
    if (ax.is_linear()) continue;
    std::ostringstream os;
    os << Stage::axis_name(a) << ": " << (ax.u_limit ? "actuator saturation" : "")
       << (ax.u_limit && ax.friction.active() ? " and " : "")
       << (ax.friction.active() ? "friction" : "")
       << " dropped: the lifted analysis is of the axis' linear part";
    notes.push_back(os.str());
    ax.u_limit.reset();
    ax.friction = Friction{};
  }
  const Trajectory tr = o.scenario.load_trajectory(stage);
  LearningSetup setup = resolve_learning(stage, tr, s);
  Trajectory analysed = tr;
  if (o.samples) {
    const auto n = static_cast<std::size_t>(*o.samples);
    if (time_indexed(s.controller)) {
      notes.push_back("--samples " + std::to_string(n) + ": the lifted matrices have N = " +
                      std::to_string(n) + " samples (the trajectory has " +
                      std::to_string(tr.size()) + "); eq. (24) is not evaluated");
      resolve_model_laws(stage, n, setup);  // a model-based law's model has N samples too
    } else {
      // PDILC: a master at constant nominal speed V (the trajectory's cruise speed) for n samples,
      // from rest at x = 0; the slave stays at 0. Its grid, lookup and crossings replace the
      // trajectory's.
      const double V = setup.nominal_speed_um_s;
      Trajectory c;
      c.name = "constant-speed master";
      c.ts_s = stage.ts_s;
      c.t.resize(n), c.x.resize(n), c.y.resize(n);
      for (std::size_t k = 0; k < n; ++k) {
        c.t[k] = static_cast<double>(k) * stage.ts_s;
        (s.master == 0 ? c.x : c.y)[k] = V * c.t[k];
        (s.master == 0 ? c.y : c.x)[k] = 0.0;
      }
      if (!s.dx_um && !setup.grid.sample_grid()) s.dx_um = setup.step;
      setup = resolve_learning(stage, c, s);
      analysed = c;
      std::ostringstream os;
      os.precision(6);
      os << "--samples " << n
         << ": PDILC analysed on a master moving at the constant nominal speed " << V
         << " µm/s for " << n << " samples (dx = " << setup.step << " µm, " << setup.grid_points
         << " nodes); eq. (24) is not evaluated";
      notes.push_back(os.str());
    }
  }
  const std::size_t N = o.samples ? static_cast<std::size_t>(*o.samples) : tr.size();
  const AxisLoop lx = AxisLoop::from_axis(stage.x, stage.ts_s, "x");
  const AxisLoop ly = AxisLoop::from_axis(stage.y, stage.ts_s, "y");
  ConvergenceReport rep = analyze_convergence(lx, ly, setup, N);
  explain_convergence(rep, lx, ly, setup);
  if (s.controller == ControllerKind::pdilc)
    notes.push_back(
        std::string("PDILC: the slave's lookup and crossings use the measured master at run time; "
                    "rho, sigma and the frequency bound linearise them at the master reference, "
                    "the learning limit does not (docs/convergence.md)"));

  // CCILC: the joint iteration of both axes (the per-axis rows are its coupling-free part).
  std::optional<CoupledConvergence> coupled;
  if (ccilc) {
    coupled = analyze_coupled(lx, ly, setup, make_contour_reference(tr));
    notes.push_back(
        "CCILC: the per-axis rows and their explanations are of each axis' learning with the "
        "coupling removed; the coupled line is the joint iteration CCILC runs; eq. (24) is not "
        "evaluated for it (`pdilc simulate` runs it)");
  }

  // eq. (24): the learning limit where the iteration converges (a setup with rho >= 1 has a
  // fixed point learning never reaches: not computed, reported as not reached).
  std::optional<ConvergedPrediction> pred;
  const double rho = reachability_rho(rep);
  if (!o.samples && !ccilc && rep.asymptotically_stable()) {
    Stage quiet = stage;  // the limit is of the noise-free iteration
    for (int a = 0; a < 2; ++a) quiet.axis(a).measurement = Measurement{};
    pred = predict_converged(TrialRunner(quiet, tr, Integrator::exact), setup, &rep);
  }
  const auto limit_line = [&]() -> std::string {
    if (o.samples) return "not evaluated (--samples)";
    if (ccilc) return "not evaluated for CCILC (`pdilc simulate` runs it)";
    if (!pred) {
      LearningLimit none;
      none.rho = rho;
      return none.summary();
    }
    return pred->limit.summary();
  };

  if (o.json) {
    nlohmann::json j;
    j["stage"] = stage.name;
    j["trajectory"] = analysed.name;
    j["controller"] = to_string(s.controller);
    j["architecture"] = to_string(s.architecture);
    j["q"] = s.q.to_string();
    j["lead"] = s.lead;
    j["law"] = s.law.to_string();
    j["setup"] = rep.setup;
    j["samples"] = N;
    j["grid_points"] = setup.grid_points;
    for (int a = 0; a < 2; ++a) {
      const AxisConvergence& r = rep.axes[a];
      nlohmann::json ax;
      ax["spectral_radius"] = finite(r.spectral_radius);
      ax["method"] = to_string(r.rho_method);
      ax["rho_reliable"] = r.rho_reliable;
      ax["norm2"] = finite(r.norm2);
      ax["norm2_rel_accuracy"] = finite(r.norm2_rel_accuracy);
      ax["freq_sup"] = r.freq_valid ? finite(r.freq_sup) : nlohmann::json(nullptr);
      ax["freq_peak_hz"] = r.freq_valid ? finite(r.freq_peak_hz) : nlohmann::json(nullptr);
      ax["freq_exact"] = r.freq_exact;
      const bool band = r.freq_valid && r.band_hz > 0.0;
      ax["band_hz"] = finite(r.band_hz);
      ax["band_sup"] = band ? finite(r.band_sup) : nlohmann::json(nullptr);
      ax["band_peak_hz"] = band ? finite(r.band_peak_hz) : nlohmann::json(nullptr);
      ax["first_markov"] = finite(r.first_markov);
      ax["markov_at_lead"] = finite(r.markov_at_lead);
      ax["lead_diagonal"] = {finite(r.lead_diag_min), finite(r.lead_diag_max)};
      ax["law"] = r.law;
      ax["by_construction"] = r.by_construction;
      ax["a"] = finite(r.a);
      ax["b"] = finite(r.b);
      ax["feedback_stable"] = r.feedback_stable;
      ax["asymptotically_stable"] = r.asymptotically_stable;
      ax["monotonic"] = r.monotonic;
      ax["explanation"] = r.explanation;
      if (pred && pred->limit.reached())
        ax["predicted"] = {{"rms_error0_um", finite(pred->axes[a].rms_error0)},
                           {"rms_error_um", finite(pred->axes[a].rms_error)},
                           {"solved", pred->solved()}};
      else
        ax["predicted"] = nullptr;
      j["axes"][Stage::axis_name(a)] = ax;
    }
    if (coupled) {
      const CoupledConvergence& c = *coupled;
      j["coupled"] = {
          {"spectral_radius", finite(c.spectral_radius)},
          {"method", to_string(c.rho_method)},
          {"rho_reliable", c.rho_reliable},
          {"norm2", finite(c.norm2)},
          {"norm2_rel_accuracy", finite(c.norm2_rel_accuracy)},
          {"freq_sup", c.freq_valid ? finite(c.freq_sup) : nlohmann::json(nullptr)},
          {"freq_peak_hz", c.freq_valid ? finite(c.freq_peak_hz) : nlohmann::json(nullptr)},
          {"freq_direction_deg",
           c.freq_valid ? finite(c.freq_direction_deg) : nlohmann::json(nullptr)},
          {"directions", c.directions},
          {"coupling", c.coupling},
          {"linearised", c.linearised},
          {"contour_a", finite(c.contour_a)},
          {"contour_b", finite(c.contour_b)},
          {"dimension", c.dimension},
          {"asymptotically_stable", c.asymptotically_stable},
          {"monotonic", c.monotonic},
          {"explanation", c.explanation}};
    }
    nlohmann::json lim;
    const bool reached = pred && pred->limit.reached();
    lim["reached"] = reached;
    lim["rho"] = finite(rho);
    const auto value = [&](double v) { return reached ? finite(v) : nlohmann::json(nullptr); };
    lim["rms_x"] = value(pred ? pred->limit.rms_x : 0.0);
    lim["rms_y"] = value(pred ? pred->limit.rms_y : 0.0);
    lim["rms_contour"] = value(pred ? pred->limit.rms_contour : 0.0);
    lim["residual"] = pred ? finite(pred->limit.residual) : nlohmann::json(nullptr);
    lim["trial_maps"] = pred ? pred->limit.trial_maps : 0;
    lim["method"] = pred ? to_string(pred->limit.method) : "none";
    lim["summary"] = limit_line();
    j["limit"] = lim;
    j["notes"] = notes;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "stage " << stage.name << ", trajectory " << analysed.name << "\n" << rep.summary();
  if (coupled) std::cout << "\n" << coupled->summary() << "\n\n" << coupled->explanation << "\n";
  std::cout << "\nlearning limit: " << limit_line() << "\n";
  if (pred && pred->limit.reached())
    for (int a = 0; a < 2; ++a)
      std::cout << Stage::axis_name(a) << ": " << pred->summary(a) << "\n";
  for (const auto& n : notes) std::cout << "\nnote: " << n << "\n";
  return 0;
}

}  // namespace

void add_analyze_command(CLI::App& app) {
  auto o = std::make_shared<AnalyzeOptions>();
  CLI::App* sub = app.add_subcommand(
      "analyze",
      "convergence analysis of the learning iteration per axis: spectral radius (eq. (23)), "
      "induced 2-norm, frequency-domain bound, first Markov parameter, eq. (24)");
  o->scenario.add_to(sub, false);
  o->learning.add_to(sub, "tdilc", false);
  sub->add_option(
      "--samples", o->samples,
      "trial length N for the lifted matrices (TDILC: overrides the trajectory's length; PDILC: "
      "a master at the trajectory's nominal speed for N samples)");
  sub->add_flag("--json", o->json, "print JSON instead of the table");
  on_run(sub, [o] { return run_analyze(*o); });
}

}  // namespace pdilc::cli
