#pragma once
// A controller frozen at its learning limit on a trajectory, for the compare tests: the paper
// stage's gains with the paper-compatible Q.
#include "pdilc/compare/condition_evaluation.hpp"
#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/plants/stage_file.hpp"

namespace pdilc::test {

inline FrozenController frozen(ControllerKind k, const Trajectory& tr,
                               PdilcEnds ends = PdilcEnds::pinned) {
  FrozenController c;
  c.stage = builtin_paper_stage();
  c.settings.controller = k;
  c.settings.q = QFilterSpec::parse("lowpass:2:1");
  c.settings.ends = ends;
  c.setup = resolve_learning(c.stage, tr, c.settings);
  LearningStep step(TrialRunner(c.stage, tr, Integrator::exact), c.setup);
  c.limit = converged_limit(step).learned;
  return c;
}

}  // namespace pdilc::test
