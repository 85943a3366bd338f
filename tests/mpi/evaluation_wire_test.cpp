// The MPI messages of the tuner: an evaluation travels bit for bit (the MPI run's search is the
// threaded run's only if every number arrives as computed), a message that is not one is an
// error naming what was wrong, and the request digest tells ranks that would compute different
// evaluations apart.
#include "pdilc/mpi/evaluation_wire.hpp"

#include <catch2/catch.hpp>
#include <cstring>

#include "pdilc/plants/stage_file.hpp"
#include "tests/test_trajectories.hpp"

using namespace pdilc;
using Catch::Contains;

namespace {

TuneRequest small_request() {
  TuneRequest req;
  req.stage = builtin_paper_stage();
  req.trajectory = test::short_triangle(req.stage);
  req.settings.controller = ControllerKind::tdilc;
  req.space = ParameterSpace::defaults(req.stage, ControllerKind::tdilc, req.stage.ts_s);
  return req;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("an evaluation and a job travel bit for bit", "[mpi][wire]") {
  const TuneRequest req = small_request();
  TuneSettings s = req.settings;
  s.u_bound[0] = 3.25, s.u_bound[1] = 1.0 / 3.0;
  const Evaluator ev({req.stage}, req.trajectory, s);
  TuneCandidate c = baseline_candidate(req.stage);
  c.lead = 3;
  c.dx_um = 0.1 + 1e-17;
  c.contour = PidGains{0.1, 0.2, 1.0 / 7.0};
  const Evaluation e = ev.evaluate(c);
  REQUIRE(e.simulated);  // a real evaluation: the limit was computed
  const std::vector<double> m = pack_evaluation(e);
  const Evaluation back = unpack_evaluation(m);
  CHECK(same_bits(pack_evaluation(back), m));
  CHECK(back.objective == e.objective);
  CHECK(back.constraints.g == e.constraints.g);
  CHECK(back.constraints.norm2[1] == e.constraints.norm2[1]);
  CHECK(back.limit_reached == e.limit_reached);
  CHECK(back.trial_maps == e.trial_maps);
  CHECK(back.candidate.describe() == c.describe());
  CHECK(*back.candidate.dx_um == *c.dx_um);
  CHECK(back.candidate.contour->kd == c.contour->kd);

  EvaluatorKey key;
  TuneCandidate cb;
  unpack_job(pack_job(EvaluatorKey::of(ev), c), key, cb);
  CHECK(key.u_bound[1] == s.u_bound[1]);
  CHECK(key.plants == 1);
  CHECK(!(key < EvaluatorKey::of(ev)));
  CHECK(!(EvaluatorKey::of(ev) < key));
  // The evaluator the key rebuilds computes the same evaluation.
  const Evaluator rebuilt({req.stage}, req.trajectory, key.settings(req.settings));
  Evaluation again = rebuilt.evaluate(cb);
  again.seconds = e.seconds;
  CHECK(same_bits(pack_evaluation(again), m));
}

TEST_CASE("a message that is not a job or an evaluation is an error naming it", "[mpi][wire]") {
  const TuneRequest req = small_request();
  const Evaluator ev({req.stage}, req.trajectory, req.settings);
  std::vector<double> job = pack_job(EvaluatorKey::of(ev), baseline_candidate(req.stage));
  EvaluatorKey key;
  TuneCandidate c;
  std::vector<double> short_job(job.begin(), job.end() - 2);
  CHECK_THROWS_WITH(unpack_job(short_job, key, c),
                    Contains("an evaluation job of") && Contains("is too short"));
  std::vector<double> long_job = job;
  long_job.push_back(0.0);
  CHECK_THROWS_WITH(unpack_job(long_job, key, c),
                    Contains("expected " + std::to_string(job.size())));
  std::vector<double> bad_plants = job;
  bad_plants[5] = 0.5;  // the key's plant count
  CHECK_THROWS_WITH(unpack_job(bad_plants, key, c), Contains("expected an integer in 1.."));
  CHECK_THROWS_WITH(unpack_evaluation(job), Contains("an evaluation"));
}

TEST_CASE("the request digest tells different evaluations apart", "[mpi][wire]") {
  const TuneRequest a = small_request();
  TuneRequest b = a;
  CHECK(request_digest(a) == request_digest(b));
  // One coefficient one unit in the last place away: another plant.
  b.stage.y.plant.den[2] = std::nextafter(b.stage.y.plant.den[2], 10.0);
  CHECK(request_digest(a) != request_digest(b));
  b = a;
  b.stages.push_back(a.stage);  // one more plant in the worst case
  CHECK(request_digest(a) != request_digest(b));
  b = a;
  b.settings.monotonic_margin = 0.02;
  CHECK(request_digest(a) != request_digest(b));
  b = a;
  b.trajectory.y.back() += 1e-9;
  CHECK(request_digest(a) != request_digest(b));
  // What only rank 0's search reads (budget, threads) is not in it.
  b = a;
  b.settings.threads = 1;
  b.settings.max_evals = 7;
  CHECK(request_digest(a) == request_digest(b));
}
