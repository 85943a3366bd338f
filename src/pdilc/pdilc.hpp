#pragma once
// pdilc's common path in one include (docs/architecture.md): a stage, a trajectory, learning
// settings and runs, the convergence analysis, the learning limit, tuning and export. Each
// header can also be included alone as <pdilc/LAYER/name.hpp>.
#include "pdilc/analysis/converged_prediction.hpp"
#include "pdilc/analysis/convergence.hpp"
#include "pdilc/analysis/coupled_convergence.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/version.hpp"
#include "pdilc/compare/comparison.hpp"
#include "pdilc/export/export_files.hpp"
#include "pdilc/geometry/contour_error.hpp"
#include "pdilc/geometry/trajectory.hpp"
#include "pdilc/identification/identify.hpp"
#include "pdilc/learning/learning_limit.hpp"
#include "pdilc/learning/learning_run.hpp"
#include "pdilc/learning/learning_setup.hpp"
#include "pdilc/learning/trial.hpp"
#include "pdilc/plants/stage.hpp"
#include "pdilc/plants/stage_file.hpp"
#include "pdilc/report/reproduce.hpp"
#include "pdilc/sim/closed_loop.hpp"
#include "pdilc/tuning/tune.hpp"
#include "pdilc/tuning/tuned_config.hpp"
