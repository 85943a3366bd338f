// `pdilc demo`: the main job on the built-in paper stage (README's first command).
#include <iostream>

#include "cli/commands.hpp"
#include "pdilc/demo.hpp"

namespace pdilc::cli {

void add_demo_command(CLI::App& app) {
  auto* sub = app.add_subcommand("demo", "run the main job on the built-in paper stage and write a report");
  auto out = std::make_shared<std::string>("report");
  sub->add_option("--out", *out, "report directory")->capture_default_str();
  on_run(sub, [out]() { return run_demo(*out, std::cout); });
}

}  // namespace pdilc::cli
