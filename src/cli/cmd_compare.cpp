// `pdilc compare`: TDILC, PDILC and CCILC, each tuned, under the conditions where they differ.
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "interrupt.hpp"
#include "pdilc/base/output_directory.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/compare/compare_report.hpp"
#include "scenario_options.hpp"

namespace pdilc::cli {

void add_compare_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "compare",
      "tune TDILC, PDILC and CCILC each, and compare them under feed-rate overrides, "
      "master friction and encoder noise");
  struct Opts {
    TuneScenario sc;
    std::string learners = "tdilc,pdilc,ccilc";
    std::string conditions = kDefaultConditions;
    int relearn = 10;
    bool json = false, no_report = false;
  };
  auto o = std::make_shared<Opts>();
  TuneScenario& sc = o->sc;
  TuneSettings& s = sc.settings;
  // Bounded by evaluations, so that the same seed gives the same comparison; the time budget
  // is a cap that binds only on a slow or loaded machine.
  s.max_evals = 1200;
  s.max_time_s = 30.0;
  s.long_run_iterations = 0;  // compare shows the limit, not the run beyond J
  sc.out = "report/compare";
  add_scenario_options(sub, sc.stage, sc.trajectory, sc.axis_x, sc.axis_y);
  sub->add_option("--learners", o->learners, "comma-separated: tdilc, pdilc, ccilc")
      ->capture_default_str();
  sub->add_option(
         "--conditions", o->conditions,
         "comma-separated: nominal, override:F (F x the speed), override-profile:F1:F2[:...] "
         "(the override turned during the move: F1 at the start of the master's travel, "
         "Fn at its end, linear between equally spaced fractions), master-friction[:F] "
         "(Coulomb friction [input units]; default 5 % of the master's peak |u|), "
         "noise:S:Q (encoder noise [µm RMS], quantisation [µm])")
      ->capture_default_str();
  sub->add_option("--relearn", o->relearn,
                  "learning iterations from the frozen table under each condition")
      ->capture_default_str();
  sub->add_option("--max-time", s.max_time_s, "time budget of each learner's tune [s]")
      ->capture_default_str();
  sub->add_option("--max-evals", s.max_evals, "evaluation budget of each learner's tune")
      ->capture_default_str();
  sub->add_option("--seed", s.seed, "seed of each tune (same seed and budget: same result)")
      ->capture_default_str();
  sub->add_option("--threads", s.threads, "parallel evaluations")->capture_default_str();
  sub->add_option("--architectures", sc.architectures, "enumerated: parallel,serial")
      ->capture_default_str();
  sub->add_option("--leads", sc.leads, "enumerated leads m, e.g. 1,2")->capture_default_str();
  sub->add_option("--out", sc.out, "report directory (report.md, figure)")->capture_default_str();
  sub->add_flag("--no-report", o->no_report, "no report directory");
  sub->add_flag("--json", o->json, "print a JSON document on stdout");
  on_run(sub, [o]() {
    CompareRequest req;
    req.scenario = o->sc;
    req.learners = parse_learners(o->learners);
    req.conditions = parse_conditions(o->conditions);
    req.relearn_iterations = o->relearn;
    req.validate();
    std::optional<OutputDirectory> report;  // a bad --out fails before the tunes
    if (!o->no_report) report.emplace(o->sc.out);
    const ScenarioOptions where{o->sc.stage, o->sc.trajectory, "exact", o->sc.axis_x, o->sc.axis_y};
    req.stage = where.load_stage();
    req.trajectory = where.load_trajectory(req.stage);
    const StopRequest stop;
    const CompareOutcome out = run_compare(req, &stop.flag());
    if (report) {
      write_compare_report(out, report->staging());
      report->commit();
    }
    if (o->json)
      std::cout << compare_to_json(out).dump(2) << "\n";
    else
      std::cout << format_compare_table(out) << "\n"
                << out.verdict << "\n"
                << "compared in " << format_number("%.1f", out.seconds) << " s"
                << (o->no_report ? std::string() : "; report: " + o->sc.out + "/") << "\n";
    if (!out.any_compared()) {
      std::cerr << "pdilc: compare: no learner could be compared\n";
      return 1;
    }
    return 0;
  });
}

}  // namespace pdilc::cli
