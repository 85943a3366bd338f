// `pdilc demo`: the main job on the built-in paper stage (README's first command).
#include <iostream>

#include "commands.hpp"
#include "demo.hpp"

namespace pdilc::cli {

void add_demo_command(CLI::App& app) {
  auto* sub =
      app.add_subcommand("demo", "run the main job on the built-in paper stage and write a report");
  struct Opts {
    std::string out = "report";
    DemoOptions demo;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("--out", o->out, "report directory")->capture_default_str();
  sub->add_option("--iterations", o->demo.iterations,
                  "learning iterations of the paper's evaluation")
      ->capture_default_str();
  sub->add_option("--tune-max-evals", o->demo.tune_max_evals, "the tuner's evaluation budget")
      ->capture_default_str();
  sub->add_option("--tune-max-time", o->demo.tune_max_time_s, "the tuner's time budget [s]")
      ->capture_default_str();
  sub->add_option("--compare-max-evals", o->demo.compare_max_evals,
                  "the comparison's evaluation budget per learner's tune")
      ->capture_default_str();
  sub->add_option("--compare-max-time", o->demo.compare_max_time_s,
                  "the comparison's time budget per learner's tune [s]")
      ->capture_default_str();
  on_run(sub, [o]() { return run_demo(o->out, std::cout, o->demo); });
}

}  // namespace pdilc::cli
