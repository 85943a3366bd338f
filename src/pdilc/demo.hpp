#pragma once
// The demo: what `pdilc demo` runs on the built-in paper stage, step by step.
#include <ostream>
#include <string>

namespace pdilc {

// Runs the demo, printing its tables to `out` and writing the report to `dir`. Returns the
// process exit code.
int run_demo(const std::string& dir, std::ostream& out);

}  // namespace pdilc
