// `pdilc tune`: optimise the feedback and learning gains under convergence constraints.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "interrupt.hpp"
#include "pdilc/base/output_directory.hpp"
#include "pdilc/tuning/tune_scenario.hpp"
#ifdef PDILC_WITH_MPI
#include "pdilc/mpi/mpi_tune.hpp"
#endif
#include "scenario_options.hpp"

namespace pdilc::cli {
namespace {

// The option of a scenario file's key: the same name with dashes (one exception).
std::string option_of(const std::string& key) {
  if (key == "max_time_s") return "--max-time";
  std::string o = "--" + key;
  for (char& c : o)
    if (c == '_') c = '-';
  return o;
}

struct Opts {
  TuneScenario sc;
  bool json = false, no_report = false;
  std::string scenario_file;
};

// The report directory, the JSON or the text on stdout; the exit status.
int present(const Opts& o, const TuneRequest& req, const TuneOutcome& out,
            std::optional<OutputDirectory>& report, bool tty) {
  if (tty) std::fprintf(stderr, "\n");
  if (report) {
    write_tune_report(req, out, report->staging());
    report->commit();
  }
  if (o.json) {
    std::cout << tune_to_json(out).dump(2) << "\n";
  } else {
    for (const std::string& line : tune_findings(out)) std::cout << "- " << line << "\n";
    std::cout << "\n"
              << format_tune_table(out) << "\n"
              << out.search.best.candidate.describe() << "\n"
              << out.certificate.summary() << "\n";
    // CCILC: the rows above have the coupling removed; the joint iteration certifies it.
    if (out.coupled)
      std::cout << "the per-axis rows have the coupling removed (context only); "
                << out.coupled->summary() << "\n";
    std::cout << out.summary() << "\n";
    if (!o.no_report) std::cout << "report and tuned config: " << o.sc.out << "/\n";
  }
  // The report is kept (it says why), but a point that diverges is not a result to deploy.
  if (out.verification_diverged())
    fail("tune: the tuned point's verification run diverged at trial ", out.diverged_at_trial(),
         ": not certified; see the report's verification line");
  return 0;
}

}  // namespace

void add_tune_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "tune", "optimise PID and learning gains under convergence constraints (NLopt)");
  auto o = std::make_shared<Opts>();
  TuneScenario& sc = o->sc;
  TuneSettings& s = sc.settings;
  add_scenario_options(sub, sc.stage, sc.trajectory, sc.axis_x, sc.axis_y);
  sub->add_option("--controller", sc.controller, "tdilc | pdilc")->capture_default_str();
  sub->add_option("--objective", sc.objective,
                  "converged (the learning limit's contour RMS) | at:J (after J iterations) | "
                  "mean:J (mean over iterations 1..J)")
      ->capture_default_str();
  sub->add_option("--iterations", s.iterations,
                  "J at which the report also shows the values (at:J / mean:J set it)")
      ->capture_default_str();
  sub->add_option("--long-run", s.long_run_iterations,
                  "after the search, run the tuned and the paper's gains this many iterations "
                  "(-1: 10 x J for at:J and mean:J, none for converged; 0: no) to show what "
                  "happens beyond J")
      ->capture_default_str();
  sub->add_option("--free", sc.free,
                  "free parameter NAME=LO:HI[:log] (repeatable; names in docs/tuning.md)");
  sub->add_option("--fix", sc.fix, "fixed parameter NAME=VALUE (repeatable)");
  sub->add_option("--architectures", sc.architectures, "enumerated: parallel,serial")
      ->capture_default_str();
  sub->add_option("--leads", sc.leads, "enumerated leads m, e.g. 1,2")->capture_default_str();
  sub->add_option("--q-order", s.q_order, "Butterworth order of a low-pass Q")
      ->capture_default_str();
  sub->add_option("--ends", sc.ends,
                  "PDILC's rests: time (learned in time, a hybrid table) | pinned (the paper's "
                  "position table, end nodes pinned to zero)")
      ->capture_default_str();
  sub->add_option("--index", sc.index,
                  "PDILC's slave lookup: commanded (the commanded master position) | measured "
                  "(the measured master position: the paper's reading)")
      ->capture_default_str();
  sub->add_option("--weight-axes", s.weight_axes, "objective weight of RMS x + RMS y")
      ->capture_default_str();
  sub->add_option("--weight-speed", s.weight_speed,
                  "objective weight of the mean contour RMS over the iterations")
      ->capture_default_str();
  sub->add_option("--ms-max", s.ms_max, "sensitivity peak bound of each feedback loop")
      ->capture_default_str();
  sub->add_option("--rho-margin", s.rho_margin, "margin on rho < 1 (eq. (23))")
      ->capture_default_str();
  sub->add_option("--monotonic-margin", s.monotonic_margin,
                  "margin on sigma < 1, or on the frequency bound above --monotonic-band")
      ->capture_default_str();
  sub->add_option("--monotonic-band", s.monotonic_band_hz,
                  "lowest frequency [Hz] of the band the margin may apply to instead of sigma "
                  "(0: sigma only)")
      ->capture_default_str();
  sub->add_option("--local", sc.local,
                  "the local phase: mma | slsqp (exact gradients) | cobyla (derivative-free)")
      ->capture_default_str();
  sub->add_option("--require", sc.require,
                  "the convergence required: monotonic (sigma < 1 and rho < 1) | rho (eq. (23) "
                  "only: any transient)")
      ->capture_default_str();
  sub->add_option("--max-transient", s.max_transient,
                  "constraint: worst trial's contour RMS <= F x the first trial's (0: none; "
                  "costs a learning run per evaluation)")
      ->capture_default_str();
  sub->add_option("--expand-box", s.expand_box,
                  "widen a bound the optimum touches without a constraint explaining it, and "
                  "search on (true | false)")
      ->capture_default_str();
  sub->add_option("--u-max", s.u_max,
                  "control-effort bound: auto (u_limit, else --u-auto-factor x the paper gains' "
                  "peak) | none | U")
      ->capture_default_str();
  sub->add_option("--u-auto-factor", s.u_auto_factor,
                  "automatic bound: this x the peak |u| of the paper's gains")
      ->capture_default_str();
  sub->add_option("--u-margin", s.u_margin, "margin on max|u| <= its bound")->capture_default_str();
  sub->add_option("--seed", s.seed,
                  "seed of the low-discrepancy start (same seed and budget: same result)")
      ->capture_default_str();
  sub->add_option("--global-points", s.global_points,
                  "global points per architecture (each point's last coordinate picks its lead)")
      ->capture_default_str();
  sub->add_option("--global-radius", s.global_radius,
                  "half-width of the global points' box around the start (unit-cube "
                  "coordinates; 0.5 and more: the whole box)")
      ->capture_default_str();
  sub->add_option("--local-starts", s.local_starts, "local COBYLA refinements")
      ->capture_default_str();
  sub->add_option("--max-evals", s.max_evals, "evaluation budget")->capture_default_str();
  sub->add_option("--max-time", s.max_time_s, "time budget [s]")->capture_default_str();
  sub->add_option("--threads", s.threads, "parallel evaluations")->capture_default_str();
  sub->add_flag(
      "--robust", s.robust,
      "optimise the worst case over plants perturbed within the identified standard deviations");
  sub->add_option("--robust-plants", s.robust_plants, "perturbed plants")->capture_default_str();
  sub->add_option("--robust-stages", sc.robust_stages,
                  "more stage files A.toml,B.toml,... (machines of one product line): one "
                  "controller for the worst case over them and the tuned stage");
  sub->add_option("--out", sc.out, "report directory (report.md, figures, tuned.toml)")
      ->capture_default_str();
  sub->add_flag("--no-report", o->no_report, "no report directory");
  sub->add_flag("--json", o->json, "print a JSON document on stdout");
  sub->add_option("--scenario", o->scenario_file,
                  "TOML file with a [tune] table: any of these options (docs/tuning.md); the "
                  "command line wins");
  on_run(sub, [o, sub]() {
    TuneScenario& sc = o->sc;
    // The request, and the report directory's staging directory first: a bad --out fails
    // before the search.
    std::optional<OutputDirectory> report;
    const auto prepare = [&](bool reports) {
      if (!o->scenario_file.empty())
        apply_tune_scenario_file(o->scenario_file, sc, [sub](const std::string& key) {
          return sub->count(option_of(key)) > 0;
        });
      if (reports && !o->no_report) report.emplace(sc.out);
      const ScenarioOptions where{sc.stage, sc.trajectory, "exact", sc.axis_x, sc.axis_y};
      return make_tune_request(sc, where.load_stage());
    };
    // Ctrl-C ends the search early with the best point so far (a second one quits).
    const StopRequest stop;
    const bool tty = ::isatty(STDERR_FILENO);
    const auto progress = [tty](const SearchStatus& st) {
      if (!tty) return;
      std::fprintf(stderr, "\rtune %-6s | best %.4f µm%s | %ld evals | %.1f s, budget %.0f s   ",
                   st.phase.c_str(), st.best_objective, st.best_feasible ? "" : " (infeasible)",
                   st.evaluations, st.elapsed_s, st.budget_s);
      std::fflush(stderr);
    };
#ifdef PDILC_WITH_MPI
    // Under mpirun: the evaluations on every rank, the report from rank 0 alone.
    if (launched_by_mpirun()) {
      const MpiSession session;
      TuneRequest req;
      const RankedTune ranked = run_tune_on_ranks(
          session,
          [&] {
            req = prepare(session.rank() == 0);
            return req;
          },
          &stop.flag(), progress);
      if (session.rank() != 0) return 0;  // rank 0 reports, and its status is the job's
      return present(*o, req, *ranked.outcome, report, tty);
    }
#endif
    const TuneRequest req = prepare(true);
    const TuneOutcome out = run_tune(req, &stop.flag(), progress);
    return present(*o, req, out, report, tty);
  });
}

}  // namespace pdilc::cli
