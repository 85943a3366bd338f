#include "pdilc/compare/compare_report.hpp"

#include <nlohmann/json.hpp>
#include <sstream>

#include "pdilc/base/atomic_file.hpp"
#include "pdilc/base/output_directory.hpp"
#include "pdilc/base/text_format.hpp"
#include "pdilc/io/gnuplot.hpp"
#include "pdilc/io/json_util.hpp"

namespace pdilc {
namespace {

std::string v4(double v) { return format_number("%.4f", v); }

nlohmann::json rms_json(const RmsValues& v) {
  return {{"rms_x", v.rms_x}, {"rms_y", v.rms_y}, {"rms_contour", v.rms_contour}};
}

nlohmann::json pid_json(const PidGains& g) { return {{"kp", g.kp}, {"ki", g.ki}, {"kd", g.kd}}; }

nlohmann::json gains_json(const TuneCandidate& c) {
  nlohmann::json j;
  j["feedback"] = {{"x", pid_json(c.feedback[0])}, {"y", pid_json(c.feedback[1])}};
  j["learning"] = {{"x", pid_json(c.learning[0])}, {"y", pid_json(c.learning[1])}};
  if (c.contour) j["learning"]["contour"] = pid_json(*c.contour);
  j["architecture"] = to_string(c.architecture);
  j["lead"] = c.lead;
  j["q"] = c.q_spec().to_string();
  j["dx_um"] = optional_json(c.dx_um);
  return j;
}

// A learner is certified only where it does not diverge: the certificate is of the nominal
// plant, and a condition under which it diverges is named as not certified.
std::string certification_text(const LearnerResult& l) {
  if (!l.certified_monotonic) return "monotonic convergence NOT certified";
  std::string diverged;
  for (const auto& c : l.conditions)
    if (c.diverged_at > 0) diverged += (diverged.empty() ? "" : ", ") + c.condition;
  if (diverged.empty()) return "monotonic convergence certified";
  return "monotonic convergence certified on the nominal plant; NOT certified under " + diverged +
         ", where it diverges";
}

}  // namespace

std::string format_compare_table(const CompareOutcome& o) {
  std::ostringstream md;
  md << "| learner | converged (tuned) |";
  for (const auto& c : o.conditions) md << " " << c << " frozen / relearned |";
  md << "\n|---|---:|";
  for (std::size_t i = 0; i < o.conditions.size(); ++i) md << "---:|";
  md << "\n";
  for (const auto& l : o.learners) {
    md << "| " << l.name() << " | ";
    if (!l.tuned) {
      md << "not tuned |";
      for (std::size_t i = 0; i < o.conditions.size(); ++i) md << " - |";
      md << "\n";
      continue;
    }
    md << v4(l.limit_rms_contour) << (l.limit_reached ? "" : " (not reached)") << " |";
    for (const auto& c : l.conditions) {
      if (c.evaluated)
        md << " " << v4(c.frozen.rms_contour) << " / " << v4(c.relearned.rms_contour) << " |";
      else if (c.diverged_at > 0)
        md << " diverged at trial " << c.diverged_at << " |";
      else
        md << " failed |";
    }
    md << "\n";
  }
  md << "\nContour RMS [µm]; frozen: the tuned table at its learning limit, adapted to the "
        "condition; relearned: after the relearning iterations from it. Under a feed override "
        "a time-indexed table is resampled with the override in its learner's row and played "
        "by sample index in its -played row; PDILC's table is applied as learned.\n\n";
  for (const auto& l : o.learners) {
    md << "- " << l.name() << ": ";
    if (l.play_variant)
      md << "the tuned " << to_string(l.learner)
         << " table played by sample index as learned under the feed overrides (the last "
            "entry held beyond its end): a controller that does not know the override; the "
            "same as the "
         << to_string(l.learner) << " row under the other conditions\n";
    else if (l.ends_variant)
      md << "the tuned " << to_string(l.learner) << " gains with the rests "
         << (*l.ends_variant == PdilcEnds::time ? "learned in time (a hybrid table)"
                                                : "in the end cells, end nodes pinned")
         << "; its own limit, not searched\n";
    else if (l.tuned)
      md << l.gains.describe() << " (tuned in " << format_number("%.1f", l.tune_seconds) << " s; "
         << certification_text(l) << ")\n";
    else
      md << "excluded: " << l.reason << "\n";
    for (const auto& c : l.conditions)
      if (!c.evaluated)
        md << "  - " << c.condition << (c.diverged_at > 0 ? ": " : " failed: ") << c.message
           << "\n";
  }
  return md.str();
}

nlohmann::json compare_to_json(const CompareOutcome& o) {
  nlohmann::json j;
  j["scenario"] = o.scenario;
  j["conditions"] = o.conditions;
  j["master_peak_u"] = o.master_peak_u;
  nlohmann::json learners = nlohmann::json::object();
  for (const auto& l : o.learners) {
    nlohmann::json e;
    e["tuned"] = l.tuned;
    if (l.ends_variant) {
      e["variant_of"] = to_string(l.learner);
      e["ends"] = to_string(*l.ends_variant);
    }
    if (l.play_variant) {
      e["variant_of"] = to_string(l.learner);
      e["table"] = to_string(*l.play_variant);
    }
    if (!l.tuned) {
      e["reason"] = l.reason;
      e["gains"] = nullptr;
      e["conditions"] = nlohmann::json::object();
      learners[l.name()] = e;
      continue;
    }
    e["gains"] = gains_json(l.gains);
    e["setup"] = l.setup;
    e["converged_rms_contour"] = l.limit_rms_contour;
    e["limit_reached"] = l.limit_reached;
    e["certified_monotonic"] = l.certified_monotonic;
    e["tune_seconds"] = l.tune_seconds;
    nlohmann::json conds = nlohmann::json::object();
    for (const auto& c : l.conditions) {
      if (c.evaluated) {
        conds[c.condition] = {{"frozen", rms_json(c.frozen)},
                              {"relearned", rms_json(c.relearned)},
                              {"rest_share", c.rest_share}};
        if (c.overridden && time_indexed(l.learner))
          conds[c.condition]["table"] = to_string(c.play);
      } else {
        conds[c.condition] = {{"error", c.message}};
        if (c.diverged_at > 0) conds[c.condition]["diverged_at_trial"] = c.diverged_at;
      }
    }
    e["conditions"] = conds;
    learners[l.name()] = e;
  }
  j["learners"] = learners;
  j["verdict"] = o.verdict;
  j["seconds"] = o.seconds;
  require_finite_json(j);
  return j;
}

std::string write_compare_report(const CompareOutcome& o, const std::string& dir) {
  OutputDirectory out(dir);
  std::ostringstream md;
  md << "# pdilc compare: " << o.scenario << "\n\n"
     << "Each learner tuned to its converged optimum under the same constraints and budget, "
        "then evaluated under each condition.\n\n"
     << format_compare_table(o) << "\n## Verdict\n\n"
     << o.verdict << "\n\n";
  // The figure: contour RMS per condition (x: the conditions in order), frozen and relearned.
  PlotSpec p;
  p.title = "Contour RMS per condition (" + o.scenario + ")";
  p.xlabel = "condition";
  p.ylabel = "RMS contour error [µm]";
  p.logy = true;
  std::ostringstream tics;
  tics << "set xtics (";
  for (std::size_t i = 0; i < o.conditions.size(); ++i)
    tics << (i ? ", " : "") << "\"" << o.conditions[i] << "\" " << i;
  tics << ") rotate by -20\nset xrange [-0.5:" << o.conditions.size() - 0.5
       << "]\nset key outside right\nset grid ytics\n";
  p.extra = tics.str();
  for (const auto& l : o.learners)
    for (bool relearned : {false, true}) {
      PlotSeries s;
      s.title = l.name() + std::string(relearned ? " relearned" : " frozen");
      s.style = relearned ? "linespoints lw 2 pt 7" : "linespoints lw 1 dt 2 pt 6";
      for (std::size_t i = 0; i < l.conditions.size(); ++i) {
        const auto& c = l.conditions[i];
        const double v = relearned ? c.relearned.rms_contour : c.frozen.rms_contour;
        if (c.evaluated && v > 0.0) s.x.push_back(static_cast<double>(i)), s.y.push_back(v);
      }
      if (!s.x.empty()) p.series.push_back(s);
    }
  md << "![contour RMS per condition](compare_contour_rms.png)\n";
  if (!p.series.empty()) plot_to_file(p, out.file("compare_contour_rms.png"));
  write_file_atomic(out.file("report.md"), md.str());
  out.commit();
  return md.str();
}

}  // namespace pdilc
