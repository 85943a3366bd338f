// `pdilc reproduce`: the paper's evaluation on the built-in stage, with tables and figures.
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "pdilc/base/output_directory.hpp"
#include "pdilc/base/size_limits.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/report/reproduce.hpp"

namespace pdilc::cli {

void add_reproduce_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "reproduce", "the paper's evaluation: triangle and parabola, FB / FB+TDILC / FB+PDILC");
  struct Opts {
    std::string stage = "paper", out = "report/reproduce", q = "none", architecture = "parallel";
    int iterations = 200, lead = 1, threads = 2;
    bool json = false, no_figures = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("--stage", o->stage, "stage file, or 'paper'")->capture_default_str();
  sub->add_option("--iterations", o->iterations, "learning iterations")->capture_default_str();
  sub->add_option("--q", o->q, "Q filter: none | forget:F | lowpass:ORDER:HZ[:F]")
      ->capture_default_str();
  sub->add_option("--lead", o->lead, "lead m")->capture_default_str();
  sub->add_option("--architecture", o->architecture, "parallel | serial")->capture_default_str();
  sub->add_option("--threads", o->threads, "worker threads")->capture_default_str();
  sub->add_option("--out", o->out, "report directory (figures and report.md)")
      ->capture_default_str();
  sub->add_flag("--no-figures", o->no_figures, "tables only");
  sub->add_flag("--json", o->json, "print a JSON document on stdout");
  on_run(sub, [o]() {
    require_thread_count(o->threads);  // as every subcommand's --threads
    // The report directory's staging directory first: a bad --out fails before the run.
    std::optional<OutputDirectory> out;
    if (!o->no_figures) out.emplace(o->out);
    const Stage stage = load_stage(o->stage);
    ReproduceSettings rs;
    rs.iterations = o->iterations;
    rs.q = QFilterSpec::parse(o->q);
    rs.lead = o->lead;
    rs.architecture = parse_architecture(o->architecture);
    rs.threads = o->threads;
    require(rs.iterations > 0, "--iterations ", rs.iterations,
            ": expected at least 1 learning iteration");
    const ReproduceResult r = run_reproduce(stage, rs);
    std::string md;
    if (out) {
      md = write_reproduce_report(stage, r, out->staging());
      out->commit();
    }
    if (o->json) {
      std::cout << reproduce_to_json(r).dump(2) << "\n";
    } else {
      for (const auto& s : r.scenarios)
        std::cout << s.name << " (" << s.paper_source << ")\n" << format_reproduce_table(s) << "\n";
      std::cout << "computed in " << r.seconds << " s";
      if (!o->no_figures) std::cout << "; report: " << o->out << "/report.md";
      std::cout << "\n";
    }
    return 0;
  });
}

}  // namespace pdilc::cli
