#include "pdilc/mpi/evaluation_wire.hpp"

#include <cmath>
#include <cstring>
#include <tuple>

#include "pdilc/base/error.hpp"
#include "pdilc/plants/stage_file.hpp"

namespace pdilc {
namespace {

// Appends to and reads from one message, in the same order.
class Writer {
 public:
  void put(double v) { m.push_back(v); }
  void put(const PidGains& g) { put(g.kp), put(g.ki), put(g.kd); }
  template <class Opt>
  void put_optional(const Opt& o) {
    put(o ? 1.0 : 0.0);
    if (o) put(*o);
  }
  std::vector<double> m;
};

class Reader {
 public:
  Reader(const std::vector<double>& m, const char* what) : m_(m), what_(what) {}
  double get() {
    require(i_ < m_.size(), "MPI message: ", what_, " of ", m_.size(),
            " numbers is too short (a rank running another pdilc version?)");
    return m_[i_++];
  }
  // An integer in lo..hi, exact.
  long integer(long lo, long hi) {
    const double v = get();
    require(v == std::floor(v) && v >= static_cast<double>(lo) && v <= static_cast<double>(hi),
            "MPI message: ", what_, ": ", v, " at position ", i_ - 1, ": expected an integer in ",
            lo, "..", hi);
    return static_cast<long>(v);
  }
  bool flag() { return integer(0, 1) == 1; }
  void get(PidGains& g) { g.kp = get(), g.ki = get(), g.kd = get(); }
  void end() const {
    require(i_ == m_.size(), "MPI message: ", what_, " has ", m_.size(), " numbers, expected ", i_);
  }

 private:
  const std::vector<double>& m_;
  const char* what_;
  std::size_t i_ = 0;
};

void put_candidate(Writer& w, const TuneCandidate& c) {
  for (int a = 0; a < 2; ++a) w.put(c.feedback[a]), w.put(c.learning[a]);
  w.put_optional(c.contour);
  w.put(static_cast<double>(c.architecture));
  w.put(c.lead);
  w.put(c.q_forgetting), w.put(c.q_cutoff_hz), w.put(c.q_order);
  w.put_optional(c.dx_um);
}

TuneCandidate get_candidate(Reader& r) {
  TuneCandidate c;
  for (int a = 0; a < 2; ++a) r.get(c.feedback[a]), r.get(c.learning[a]);
  if (r.flag()) r.get(c.contour.emplace());
  c.architecture = static_cast<Architecture>(r.integer(0, 1));
  c.lead = static_cast<int>(r.integer(1, 1L << 40));
  c.q_forgetting = r.get(), c.q_cutoff_hz = r.get();
  c.q_order = static_cast<int>(r.integer(0, 1 << 20));
  if (r.flag()) c.dx_um = r.get();
  return c;
}

template <class T>
void fnv(std::uint64_t& h, const T* data, std::size_t count) {
  const auto* b = reinterpret_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < count * sizeof(T); ++i) h = (h ^ b[i]) * 1099511628211ull;
}

}  // namespace

EvaluatorKey EvaluatorKey::of(const Evaluator& ev) {
  const TuneSettings& s = ev.settings();
  EvaluatorKey k;
  k.kind = s.objective.kind;
  k.objective_iterations = s.objective.iterations;
  k.iterations = s.iterations;
  k.u_bound[0] = s.u_bound[0], k.u_bound[1] = s.u_bound[1];
  k.plants = ev.plant_count();
  return k;
}

TuneSettings EvaluatorKey::settings(const TuneSettings& request) const {
  TuneSettings s = request;
  s.objective.kind = kind;
  s.objective.iterations = objective_iterations;
  s.iterations = iterations;
  s.u_bound[0] = u_bound[0], s.u_bound[1] = u_bound[1];
  return s;
}

bool EvaluatorKey::operator<(const EvaluatorKey& o) const {
  return std::tie(kind, objective_iterations, iterations, u_bound[0], u_bound[1], plants) <
         std::tie(o.kind, o.objective_iterations, o.iterations, o.u_bound[0], o.u_bound[1],
                  o.plants);
}

std::vector<double> pack_job(const EvaluatorKey& k, const TuneCandidate& c) {
  Writer w;
  w.put(static_cast<double>(k.kind));
  w.put(k.objective_iterations), w.put(k.iterations);
  w.put(k.u_bound[0]), w.put(k.u_bound[1]);
  w.put(static_cast<double>(k.plants));
  put_candidate(w, c);
  return w.m;
}

void unpack_job(const std::vector<double>& m, EvaluatorKey& k, TuneCandidate& c) {
  Reader r(m, "an evaluation job");
  k.kind = static_cast<ObjectiveKind>(r.integer(0, 2));
  k.objective_iterations = static_cast<int>(r.integer(0, 1L << 30));
  k.iterations = static_cast<int>(r.integer(0, 1L << 30));
  k.u_bound[0] = r.get(), k.u_bound[1] = r.get();
  k.plants = static_cast<std::size_t>(r.integer(1, 1L << 30));
  c = get_candidate(r);
  r.end();
}

std::vector<double> pack_evaluation(const Evaluation& e) {
  Writer w;
  put_candidate(w, e.candidate);
  w.put(e.objective);
  const ConstraintValues& k = e.constraints;
  for (int a = 0; a < 2; ++a) {
    w.put(k.stable[a] ? 1.0 : 0.0);
    for (double v : {k.pole_radius[a], k.ms[a], k.rho[a], k.monotonic[a], k.norm2[a], k.freq_sup[a],
                     k.u_peak[a]})
      w.put(v);
  }
  w.put(k.transient);
  w.put(static_cast<double>(k.g.size()));
  for (double v : k.g) w.put(v);
  for (double v : {e.rms_x, e.rms_y, e.rms_contour, e.noise_contour, e.expected_contour}) w.put(v);
  w.put(e.limit_reached), w.put(e.trial_maps), w.put(e.simulated), w.put(e.diverged);
  w.put(e.seconds);
  return w.m;
}

Evaluation unpack_evaluation(const std::vector<double>& m) {
  Reader r(m, "an evaluation");
  Evaluation e;
  e.candidate = get_candidate(r);
  e.objective = r.get();
  ConstraintValues& k = e.constraints;
  for (int a = 0; a < 2; ++a) {
    k.stable[a] = r.flag();
    for (double* v : {&k.pole_radius[a], &k.ms[a], &k.rho[a], &k.monotonic[a], &k.norm2[a],
                      &k.freq_sup[a], &k.u_peak[a]})
      *v = r.get();
  }
  k.transient = r.get();
  k.g.resize(static_cast<std::size_t>(r.integer(0, 1 << 20)));
  for (double& v : k.g) v = r.get();
  for (double* v : {&e.rms_x, &e.rms_y, &e.rms_contour, &e.noise_contour, &e.expected_contour})
    *v = r.get();
  e.limit_reached = r.flag();
  e.trial_maps = static_cast<int>(r.integer(0, 1L << 40));
  e.simulated = r.flag();
  e.diverged = r.flag();
  e.seconds = r.get();
  r.end();
  return e;
}

std::uint64_t request_digest(const TuneRequest& req) {
  std::uint64_t h = 1469598103934665603ull;
  for (const Stage& s : tune_plants(req)) {
    const std::string text = stage_to_toml(s);
    fnv(h, text.data(), text.size());
    fnv(h, &s.ts_s, 1);  // the text's numbers are rounded for people; the bits are not
    for (int a = 0; a < 2; ++a) {
      fnv(h, s.axis(a).plant.num.data(), s.axis(a).plant.num.size());
      fnv(h, s.axis(a).plant.den.data(), s.axis(a).plant.den.size());
    }
  }
  const Trajectory& t = req.trajectory;
  for (const auto* v : {&t.t, &t.x, &t.y}) fnv(h, v->data(), v->size());
  const TuneSettings& s = req.settings;
  const double numbers[] = {static_cast<double>(s.controller),
                            static_cast<double>(s.objective.kind),
                            static_cast<double>(s.objective.iterations),
                            static_cast<double>(s.iterations),
                            s.weight_axes,
                            s.weight_speed,
                            s.ms_max,
                            s.rho_margin,
                            s.monotonic_margin,
                            s.u_margin,
                            static_cast<double>(s.requirement),
                            s.max_transient,
                            s.objective_noise_um[0],
                            s.objective_noise_um[1],
                            static_cast<double>(s.ends),
                            static_cast<double>(s.index),
                            static_cast<double>(s.robust),
                            static_cast<double>(s.robust_plants),
                            s.robust_sigma,
                            static_cast<double>(s.seed)};
  fnv(h, numbers, sizeof numbers / sizeof numbers[0]);
  return h;
}

}  // namespace pdilc
