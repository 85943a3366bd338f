// pdilc: simulate, analyse and tune PID + iterative learning control on multi-axis stages.
#include <algorithm>
#include <iostream>

#include "checked_stdout.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "parse_error.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/utf8.hpp"
#include "pdilc/base/version.hpp"

namespace pdilc::cli {
namespace {
Action* g_selected = nullptr;
std::vector<std::unique_ptr<Action>> g_actions;

// Standard output through a buffer that remembers write errors. Never destroyed: std::cout
// may still be flushed after main returns.
CheckedStdout& checked_stdout() {
  static CheckedStdout* out = new CheckedStdout;
  return *out;
}

// Everything written to stdout reached it (a full disk, a closed pipe: exit status 1).
bool stdout_ok() {
  std::cout.flush();
  if (checked_stdout().ok()) return true;
  std::cerr << "pdilc: cannot write to standard output: " << checked_stdout().why() << "\n";
  return false;
}

// One line, whatever a file quoted in the message held.
void report(const char* prefix, const char* what) {
  std::cerr << "pdilc: " << prefix << pdilc::printable(what) << "\n";
}

}  // namespace

void on_run(CLI::App* sub, Action action) {
  g_actions.push_back(std::make_unique<Action>(std::move(action)));
  Action* a = g_actions.back().get();
  sub->callback([a] { g_selected = a; });
}

}  // namespace pdilc::cli

int main(int argc, char** argv) {
  using namespace pdilc::cli;
  install_signal_handling();
  std::cout.rdbuf(&checked_stdout());
  CLI::App app{
      "pdilc: PID + time- and position-domain iterative learning control for multi-axis stages"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("pdilc ") + pdilc::version());
  add_simulate_command(app);
  add_demo_command(app);
  add_reproduce_command(app);
  add_tune_command(app);
  add_analyze_command(app);
  // SUBCOMMANDS
  add_export_command(app);
  add_learn_command(app);
  add_compare_command(app);
  add_identify_command(app);
  int status = 0;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end the parse with exit code 0: CLI11 prints them.
    if (e.get_exit_code() == 0) {
      status = app.exit(e);
      return stdout_ok() ? status : std::max(status, 1);
    }
    std::cerr << "pdilc: " << parse_error_message(app, e, argc, argv) << "\n";
    return 1;  // nothing was written to stdout
  }
  if (!g_selected) return 2;
  try {
    status = (*g_selected)();
  } catch (const pdilc::Error& e) {
    report("", e.what());
    status = 1;
  } catch (const std::exception& e) {
    report("internal error: ", e.what());
    status = 3;
  }
  return stdout_ok() ? status : std::max(status, 1);
}
