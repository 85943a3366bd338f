#pragma once
// Each `pdilc` subcommand lives in its own file src/cli/cmd_<name>.cpp and registers itself
// with one of these functions; main.cpp calls them in order.
#include <CLI/CLI.hpp>
#include <functional>

namespace pdilc::cli {

// A subcommand's action. Throwing pdilc::Error prints one line "pdilc: <message>" and exits 1.
using Action = std::function<int()>;
// Registers `action` to run when `sub` was selected. Sets the process exit code.
void on_run(CLI::App* sub, Action action);

void add_simulate_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_reproduce_command(CLI::App& app);
void add_tune_command(CLI::App& app);
void add_identify_command(CLI::App& app);
void add_analyze_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_learn_command(CLI::App& app);

}  // namespace pdilc::cli
