#include "pdilc/learning/model_law.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "pdilc/base/enum_names.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/base/number_text.hpp"
#include "pdilc/learning/adjoint_ilc.hpp"
#include "pdilc/learning/norm_optimal.hpp"
#include "pdilc/plants/stage.hpp"

namespace pdilc {
namespace {

constexpr EnumName<LawKind> kLawNames[] = {
    {LawKind::pd, "pd"}, {LawKind::norm_optimal, "norm-optimal"}, {LawKind::adjoint, "adjoint"}};

const char* what_value(LawKind k) { return k == LawKind::norm_optimal ? "weight w" : "step gamma"; }

}  // namespace

const char* to_string(LawKind k) { return enum_name(kLawNames, k); }

LawSpec LawSpec::parse(const std::string& text) {
  LawSpec s;
  const auto colon = text.find(':');
  s.kind = enum_from_name(kLawNames, text.substr(0, colon), "--law");
  if (s.kind == LawKind::pd) {
    require(colon == std::string::npos, "--law ", text, ": pd takes no parameter");
    return s;
  }
  const std::string usage = s.kind == LawKind::norm_optimal ? "norm-optimal:W or norm-optimal:WX,WY"
                                                            : "adjoint:GAMMA or adjoint:GX,GY";
  require(colon != std::string::npos, "--law ", text, ": expected ", usage);
  std::vector<double> v;
  std::istringstream is(text.substr(colon + 1));
  std::string part;
  while (std::getline(is, part, ',')) {
    char* end = nullptr;
    const double x = std::strtod(part.c_str(), &end);
    require(!part.empty() && *end == '\0', "--law ", text, ": \"", part,
            "\" is not a number (expected ", usage, ")");
    v.push_back(x);
  }
  require(v.size() == 1 || v.size() == 2, "--law ", text, ": expected ", usage);
  s.value[0] = v[0];
  s.value[1] = v.size() == 2 ? v[1] : v[0];
  s.validate();
  return s;
}

std::string LawSpec::to_string() const {
  if (kind == LawKind::pd) return "pd";
  std::string s = std::string(pdilc::to_string(kind)) + ":" + exact_number(value[0], "--law");
  if (value[1] != value[0]) s += "," + exact_number(value[1], "--law");
  return s;
}

void LawSpec::validate() const {
  if (kind == LawKind::pd) return;
  // The adjoint step's range (0, 2/||P||^2) needs the loop model: make_model_law checks it and
  // states the bound, for a step <= 0 too; here only that it is a number.
  const bool adjoint = kind == LawKind::adjoint;
  for (int a = 0; a < 2; ++a)
    require(std::isfinite(value[a]) && (adjoint || value[a] > 0.0), "--law ",
            pdilc::to_string(kind), ": the ", what_value(kind), " of axis ", Stage::axis_name(a),
            " is ", value[a],
            adjoint ? ": expected a finite step, 0 < gamma < 2/||P||^2"
                    : ": expected w > 0 (the weight of the change of the learned signal)");
}

std::shared_ptr<const ModelLaw> make_model_law(const LawSpec& spec, int axis,
                                               const LoopModel& model) {
  spec.validate();
  const std::string name = Stage::axis_name(axis);
  switch (spec.kind) {
    case LawKind::norm_optimal:
      return std::make_shared<NormOptimalLaw>(model, spec.value[axis]);
    case LawKind::adjoint: {
      const LoopNorm n = lifted_loop_norm(model);
      return std::make_shared<AdjointLaw>(model, spec.value[axis], n.norm, name);
    }
    case LawKind::pd:
      break;
  }
  fail("learning law pd is not model-based (learning_law.hpp)");
}

void model_learning_update(const double* l, const double* e, std::size_t n, const ModelLaw& law,
                           const QFilter& q, double* out) {
  require(n == law.model().samples() && n >= 2, "model-based learning update: ", n,
          " samples, the law's model has ", law.model().samples());
  law.increment(e, out);
  for (std::size_t i = 0; i + 1 < n; ++i) out[i] += l[i];
  out[n - 1] = out[n - 2];
  if (!q.is_identity()) q.apply(out, n, out);
}

}  // namespace pdilc
