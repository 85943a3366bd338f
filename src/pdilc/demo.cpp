#include "pdilc/demo.hpp"

#include <cstdio>
#include <sstream>

#include "pdilc/atomic_file.hpp"
#include "pdilc/learning_run.hpp"
#include "pdilc/paper_results.hpp"
#include "plants/stage_file.hpp"

namespace pdilc {
namespace {

std::string row(const char* name, const IterationRecord& r, const paper::RmsRow& p) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "| %-9s | %8.2f | %8.2f | %8.2f | %8.2f | %8.2f | %8.2f |\n", name, r.rms_x,
                p.x, r.rms_y, p.y, r.rms_contour, p.contour);
  return buf;
}

}  // namespace

int run_demo(const std::string& dir, std::ostream& out) {
  const Stage& stage = builtin_paper_stage();
  std::ostringstream md;
  md << "# pdilc demo report\n\nStage: " << stage.description << " (Ts = " << stage.ts_s * 1e3
     << " ms).\n\n## Feedback only, the paper's scenarios\n\n"
     << "| scenario  | RMS x    | paper x  | RMS y    | paper y  | contour  | paper c  |\n"
     << "|-----------|----------|----------|----------|----------|----------|----------|\n";
  for (const char* name : {"triangle", "parabola"}) {
    const Trajectory tr = make_trajectory(name, stage.ts_s);
    const TrialRunner runner(stage, tr, Integrator::exact);
    const LearningRun run = run_learning(runner, resolve_learning(stage, tr, LearningSettings{}));
    md << row(name, run.final_record(),
              std::string(name) == "triangle" ? paper::kTriangleSimFb : paper::kParabolaExpFb);
  }
  md << "\nPaper: triangle from Table II (simulation), parabola from Table IV (experiment). RMS in µm;"
        " contour = exact contour error.\n";
  out << md.str();
  write_file_atomic(dir + "/report.md", md.str());
  out << "\nwrote " << dir << "/report.md\n";
  return 0;
}

}  // namespace pdilc
