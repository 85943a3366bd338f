#pragma once
// The demo: what `pdilc demo` runs on the paper's stage, step by step: identify the axes from
// the bundled logs, reproduce the paper's evaluation on the identified models, tune, compare the
// learning laws, export.
#include <ostream>
#include <string>

namespace pdilc {

struct DemoOptions {
  int iterations = 200;       // reproduce
  int tune_iterations = 100;  // J of the tuner's objective
  long tune_max_evals = 1200;
  double tune_max_time_s = 60.0;
  // compare: each learner's tune (TDILC, PDILC, CCILC) gets these budgets (evaluations; the
  // time a cap).
  long compare_max_evals = 300;
  double compare_max_time_s = 15.0;

  // Throws pdilc::Error naming demo's own option (--iterations, --tune-max-evals, ...) for a
  // value the steps would refuse later: run_demo checks them all before any work.
  void validate() const;
};

// Prints the tables to `out` and writes the report folder `dir`. Returns the exit code.
int run_demo(const std::string& dir, std::ostream& out, const DemoOptions& options = {});

}  // namespace pdilc
