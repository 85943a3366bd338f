#pragma once
// The tuner's evaluations as MPI messages: a job (which evaluator, which candidate) and its
// result, packed into arrays of doubles. Every number travels as its own bits, so a rank's
// evaluation arrives equal to the one this process would have computed (integers and flags are
// exact as doubles). No MPI here: the packing is tested on its own.
#include <cstdint>
#include <string>
#include <vector>

#include "pdilc/tuning/evaluator.hpp"
#include "pdilc/tuning/tune.hpp"

namespace pdilc {

// What distinguishes the evaluators one search uses (tune.cpp, local_search.cpp): the
// objective (the constraint probes evaluate at:1), the resolved effort bounds, and how many of
// the request's plants (the probes use the nominal one). Everything else is the request's.
struct EvaluatorKey {
  ObjectiveKind kind = ObjectiveKind::converged;
  int objective_iterations = 0, iterations = 100;
  double u_bound[2] = {0.0, 0.0};
  std::size_t plants = 1;
  static EvaluatorKey of(const Evaluator& ev);
  // The request's settings with this key's fields.
  TuneSettings settings(const TuneSettings& request) const;
  bool operator<(const EvaluatorKey& o) const;
};

std::vector<double> pack_job(const EvaluatorKey& key, const TuneCandidate& c);
// Throws pdilc::Error naming the message where its length or a value is not a job's.
void unpack_job(const std::vector<double>& m, EvaluatorKey& key, TuneCandidate& c);
std::vector<double> pack_evaluation(const Evaluation& e);
Evaluation unpack_evaluation(const std::vector<double>& m);

// A fingerprint of what every rank must agree on to compute the same evaluations: the plants,
// the trajectory and the settings an evaluation reads (FNV-1a over their text and bits).
std::uint64_t request_digest(const TuneRequest& request);

}  // namespace pdilc
