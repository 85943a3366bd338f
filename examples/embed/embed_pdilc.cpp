// Embedding pdilc: load the paper's stage, run 50 PDILC iterations on the built-in triangle and
// print the contour RMS of each iteration's trial [µm], the last one as
// "final rms_contour_um = ..."; then the learning limit, what the same PDILC converges to with
// the paper-compatible zero-phase low-pass Q (second order, 1 Hz), as "limit ...". Uses only
// the installed headers and find_package(pdilc).
#include <cstdio>
#include <pdilc/pdilc.hpp>

int main() {
  try {
    const pdilc::Stage& stage = pdilc::builtin_paper_stage();
    const pdilc::Trajectory triangle = pdilc::make_trajectory("triangle", stage.ts_s);
    pdilc::LearningSettings settings;
    settings.controller = pdilc::ControllerKind::pdilc;
    settings.iterations = 50;
    const pdilc::LearningSetup setup = pdilc::resolve_learning(stage, triangle, settings);
    const pdilc::TrialRunner runner(stage, triangle, pdilc::Integrator::exact);
    const pdilc::LearningRun run = pdilc::run_learning(runner, setup);
    for (const auto& r : run.history)
      std::printf("iteration %3d: rms_contour_um = %.9g\n", r.iteration, r.rms_contour);
    std::printf("final rms_contour_um = %.17g\n", run.final_record().rms_contour);

    // The learning limit: the fixed point of the trial-to-trial map, found in tens of trials
    // instead of the thousands the learning itself takes (learning_limit.hpp).
    settings.q = pdilc::QFilterSpec::parse("lowpass:2:1");
    const pdilc::LearningSetup lowpass = pdilc::resolve_learning(stage, triangle, settings);
    pdilc::LearningStep step(runner, lowpass);
    const pdilc::LearningLimit limit = pdilc::converged_limit(step);
    std::printf("limit %s\n", limit.summary().c_str());
    std::printf("limit rms_contour_um = %.9g\n", limit.rms_contour);
    return 0;
  } catch (const pdilc::Error& e) {
    std::fprintf(stderr, "embed_pdilc: %s\n", e.what());
    return 1;
  }
}
