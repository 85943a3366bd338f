#include "pdilc/compare/verdict.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pdilc/base/text_format.hpp"
#include "pdilc/compare/comparison.hpp"

namespace pdilc {
namespace {

std::string name_of(const LearnerResult& l) { return upper_case(l.name()); }
std::string um(double v) { return format_number("%.4g", v) + " µm"; }
// Two significant digits ("26 %", "0.17 %").
std::string percent(double v) { return significant(100.0 * v, 2) + " %"; }

const RmsValues& pick(const ConditionResult& c, bool relearned) {
  return relearned ? c.relearned : c.frozen;
}

// "nominal: CCILC best after relearning (0.1 µm, 12 % below TDILC's 0.11 µm)".
std::string best_sentence(const CompareOutcome& o, const std::string& label, bool relearned) {
  std::vector<std::pair<double, std::string>> v;
  // The played rows are discussed under the overrides (override_verdict) and are the learner's
  // own row elsewhere.
  for (const auto& l : o.learners)
    if (const ConditionResult* c = l.find(label); c && c->evaluated && !l.play_variant)
      v.emplace_back(pick(*c, relearned).rms_contour, upper_case(l.name()));
  if (v.empty()) return "";
  std::stable_sort(v.begin(), v.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::ostringstream os;
  os << v[0].second << " (" << um(v[0].first);
  if (v.size() > 1) {
    const double gap = v[1].first > 0.0 ? (v[1].first - v[0].first) / v[1].first : 0.0;
    os << ", " << percent(gap) << " below " << v[1].second << "'s " << um(v[1].first);
  }
  os << ")";
  return os.str();
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i)
    s += (i == 0 ? "" : i + 1 == items.size() ? " and " : ", ") + items[i];
  return s;
}

// Contour RMS values within this relative difference are reported as level, not as a win: on
// the sample grid PDILC's table and a resampled time table interpolate the same entries, and
// their results differ in the fourth digit.
constexpr double kLevel = 0.01;

// One bullet: where PDILC's frozen table (applied as learned) is below `other`'s frozen table
// under the feed overrides `labels`, level with it, and above it, with both numbers.
std::string override_bullet(const LearnerResult& pd, const LearnerResult& other,
                            const std::vector<std::string>& labels, const std::string& against) {
  std::vector<std::string> wins, level, losses;
  for (const std::string& label : labels) {
    const ConditionResult* p = pd.find(label);
    const ConditionResult* t = other.find(label);
    if (!p || !t || !p->evaluated || !t->evaluated) continue;
    const double vp = p->frozen.rms_contour, vt = t->frozen.rms_contour;
    const std::string item = label + " (" + um(vp) + " against " + um(vt) + ")";
    (std::abs(vp - vt) <= kLevel * std::max(vp, vt) ? level
     : vp < vt                                      ? wins
                                                    : losses)
        .push_back(item);
  }
  const std::size_t kinds = !wins.empty() + !level.empty() + !losses.empty();
  if (kinds == 0) return "";
  const std::string lvl = "is level with it (within " + percent(kLevel) + ")";
  std::string s = "- Against " + against + ": PDILC's frozen table ";
  if (kinds == 1)
    return s +
           (!wins.empty()    ? "wins"
            : !level.empty() ? lvl
                             : "loses") +
           " under every override: " +
           join(!wins.empty()    ? wins
                : !level.empty() ? level
                                 : losses) +
           ".";
  std::vector<std::string> parts;
  if (!wins.empty()) parts.push_back("wins in " + join(wins));
  if (!level.empty()) parts.push_back(lvl + " in " + join(level));
  if (!losses.empty()) parts.push_back("loses in " + join(losses));
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i ? "; " : "") + parts[i];
  return s + ".";
}

// Where position indexing wins under the feed overrides: PDILC's frozen table, which knows
// nothing of the override, against each time-indexed table played by sample index (what its
// controller does without knowing it) and resampled with the override (the best it can do).
std::string override_verdict(const CompareOutcome& o) {
  const LearnerResult* pd = o.find(ControllerKind::pdilc);
  if (!pd || !pd->tuned) return "";
  std::vector<std::string> labels;
  for (const ConditionResult& c : pd->conditions)
    if (c.overridden && c.evaluated) labels.push_back(c.condition);
  if (labels.empty()) return "";
  std::vector<std::string> bullets;
  for (ControllerKind k : {ControllerKind::tdilc, ControllerKind::ccilc}) {
    const LearnerResult* resampled = o.find(k);
    const LearnerResult* played = o.played(k);
    const std::string name = upper_case(to_string(k));
    if (played && played->tuned)
      bullets.push_back(override_bullet(
          *pd, *played, labels,
          name + "'s table played by sample index (it does not know the override)"));
    if (resampled && resampled->tuned)
      bullets.push_back(override_bullet(
          *pd, *resampled, labels,
          name + "'s table resampled with the override (the best a time-indexed table can do)"));
  }
  std::string s;
  for (const std::string& b : bullets)
    if (!b.empty()) s += "\n" + b;
  return s.empty() ? s
                   : "\n\nPosition indexing under the feed overrides (frozen contour RMS, PDILC's "
                     "table applied as learned):" +
                         s;
}

// The best learner per condition, the paper's claim and what the numbers point at.
std::string claim_verdict(const CompareOutcome& o) {
  std::ostringstream os;
  // Who is excluded, and why.
  for (const auto& l : o.learners)
    if (!l.tuned) os << name_of(l) << " is excluded: " << l.reason << ". ";
  if (!o.any_compared()) {
    os << "No learner could be compared on " << o.scenario << ".";
    return os.str();
  }
  // Best per condition, after relearning and frozen.
  std::vector<std::string> best;
  for (const std::string& label : o.conditions) {
    const std::string r = best_sentence(o, label, true), f = best_sentence(o, label, false);
    if (r.empty()) continue;
    best.push_back(label + ": " + r + " after relearning" +
                   (f.empty() ? "" : "; frozen at the limit " + f));
  }
  os << "Best contour RMS on " << o.scenario << " per condition: " << join(best) << ". ";
  // The paper's claim: PDILC better than TDILC.
  const LearnerResult* pd = o.find(ControllerKind::pdilc);
  const LearnerResult* td = o.find(ControllerKind::tdilc);
  if (!pd || !td || !pd->tuned || !td->tuned) {
    os << "The paper's claim (PDILC better than TDILC) cannot be checked here: "
       << (!pd || !td ? "both learners must be compared" : "one of them was not tuned") << ".";
    return os.str();
  }
  // Each condition twice (frozen, relearned): where PDILC is below TDILC, and the ratio range
  // PDILC / TDILC where it is not.
  std::vector<std::string> holds, fails;
  double lo = 0.0, hi = 0.0;
  for (const std::string& label : o.conditions) {
    const ConditionResult* p = pd->find(label);
    const ConditionResult* t = td->find(label);
    if (!p || !t || !p->evaluated || !t->evaluated) continue;
    for (bool relearned : {false, true}) {
      const double vp = pick(*p, relearned).rms_contour, vt = pick(*t, relearned).rms_contour;
      const std::string item = label + (relearned ? " relearned" : " frozen");
      if (vp < vt) {
        holds.push_back(item + " (" + um(vp) + " against " + um(vt) + ")");
      } else {
        fails.push_back(item);
        const double r = vt > 0.0 ? vp / vt : 1.0;
        lo = fails.size() == 1 ? r : std::min(lo, r);
        hi = fails.size() == 1 ? r : std::max(hi, r);
      }
    }
  }
  if (fails.empty()) {
    os << "The paper's claim (PDILC better than TDILC) holds under every condition: " << join(holds)
       << ".";
    return os.str();
  }
  const std::string range = format_number("%.3g", lo) +
                            (hi > lo ? "-" + format_number("%.3g", hi) : std::string()) +
                            " times TDILC's";
  if (holds.empty())
    os << "The paper's claim (PDILC better than TDILC) does not hold here under any condition: "
          "PDILC's contour RMS is "
       << range << " in all " << fails.size() << " comparisons (frozen and relearned). ";
  else
    os << "The paper's claim (PDILC better than TDILC) holds here only in " << join(holds)
       << "; in the other " << fails.size() << " comparisons (" << join(fails)
       << ") PDILC's contour RMS is " << range << ". ";
  // What the numbers point at where it does not: the rests, then the motion.
  const ConditionResult* pn = pd->find("nominal");
  if (!pn || !pn->evaluated) pn = pd->conditions.empty() ? nullptr : &pd->conditions.front();
  const ConditionResult* tn = pn ? td->find(pn->condition) : nullptr;
  if (pn && pn->evaluated && tn && tn->evaluated) {
    const double motion = pn->frozen.rms_contour * std::sqrt(std::max(0.0, 1.0 - pn->rest_share));
    os << percent(pn->rest_share) << " of PDILC's squared contour error (" << pn->condition
       << ", frozen) lies in the rests before and after the motion, where the master stands still"
       << (pd->ends == PdilcEnds::pinned
               ? " and a pinned position table cannot act (its end cells hold the rests, the end "
                 "nodes are pinned). "
               : " (its hybrid table learns them in time). ");
    if (motion <= tn->frozen.rms_contour)
      os << "Without them PDILC's contour RMS would be " << um(motion) << ", not above TDILC's "
         << um(tn->frozen.rms_contour)
         << ": what separates PDILC from TDILC lies in the rests, not in learning in the "
            "position domain during the motion.";
    else
      os << "Without them PDILC's contour RMS would still be " << um(motion) << ", above TDILC's "
         << um(tn->frozen.rms_contour) << ": the difference is made during the motion, not by "
         << "the end treatment alone. "
         << (pd->cell_samples <= 1.5
                 ? "PDILC's position cell (" + format_number("%.4g", pd->cell_um) + " µm) spans " +
                       format_number("%.2g", pd->cell_samples) +
                       " sample at cruise speed, so the grid's resolution is not the cause; "
                       "its slave learns at the " +
                       std::string(pd->index == PdilcIndex::measured ? "measured" : "commanded") +
                       " master position, and its tuned gains are those its convergence "
                       "constraints allow."
                 : "PDILC's position cell (" + format_number("%.4g", pd->cell_um) + " µm) spans " +
                       format_number("%.3g", pd->cell_samples) +
                       " samples at cruise speed: its table is constant over them, a "
                       "resolution TDILC's time table does not lose.");
  }
  // The end treatment alone: the same gains, the rests treated the other way.
  if (const LearnerResult* pv = o.variant(ControllerKind::pdilc)) {
    const ConditionResult* a = pd->find("nominal");
    const ConditionResult* b = pv->find("nominal");
    const ConditionResult* tdn = td->find("nominal");
    if (a && b && a->evaluated && b->evaluated && a->frozen.rms_contour > 0.0) {
      const double d = (b->frozen.rms_contour - a->frozen.rms_contour) / a->frozen.rms_contour;
      os << " With the same gains and the rests "
         << (*pv->ends_variant == PdilcEnds::time ? "learned in time (a hybrid table)"
                                                  : "in pinned end cells")
         << ", PDILC's converged contour RMS is " << um(b->frozen.rms_contour) << " (nominal) "
         << "instead of " << um(a->frozen.rms_contour) << ": the end treatment alone moves it by "
         << format_number("%+.0f", 100.0 * d) << " %"
         << (!tdn || !tdn->evaluated ? "."
             : b->frozen.rms_contour < tdn->frozen.rms_contour
                 ? ", below TDILC's " + um(tdn->frozen.rms_contour) + "."
                 : ", still not below TDILC's " + um(tdn->frozen.rms_contour) + ".");
    }
  }
  const LearnerResult* cc = o.find(ControllerKind::ccilc);
  if (cc && cc->tuned)
    if (const ConditionResult* c = cc->find("nominal"); c && c->evaluated)
      if (const ConditionResult* t = td->find("nominal");
          t && t->evaluated && t->relearned.rms_contour > 0.0) {
        const double d =
            (c->relearned.rms_contour - t->relearned.rms_contour) / t->relearned.rms_contour;
        os << " The contour coupling of CCILC moves the nominal relearned contour RMS by "
           << format_number("%+.0f", 100.0 * d) << " % against TDILC's per-axis learning.";
      }
  return os.str();
}

}  // namespace

std::string compare_verdict(const CompareOutcome& o) {
  return claim_verdict(o) + override_verdict(o);
}

}  // namespace pdilc
