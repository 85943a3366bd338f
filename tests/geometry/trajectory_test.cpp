// Built-in trajectories (smoothness, rest, master monotonic, y = f(x)) and CSV trajectories.
#include "pdilc/geometry/trajectory.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "../cli_runner.hpp"

using namespace pdilc;

TEST_CASE("the master profile is rest-to-rest with continuous acceleration", "[trajectory]") {
  MotionProfile m;
  m.length_um = 150.0, m.speed_um_s = 40.0, m.accel_time_s = 0.2, m.dwell_s = 0.5;
  double x, v, a;
  m.eval(0.0, x, v, a);
  CHECK(x == 0.0);
  m.eval(m.duration_s() + 1.0, x, v, a);
  CHECK(x == Approx(150.0).epsilon(1e-14));
  CHECK(v == 0.0);
  // Continuity of x, v, a across the whole move (finite steps: no jumps larger than the slope
  // allows), and v = dx/dt, a = dv/dt by central differences.
  const double h = 1e-6;
  double maxjump_a = 0.0;
  double xp, vp, ap;
  m.eval(0.0, xp, vp, ap);
  for (double t = h; t < m.duration_s(); t += 1e-4) {
    double x0, v0, a0, x1, v1, a1;
    m.eval(t - h, x0, v0, a0);
    m.eval(t + h, x1, v1, a1);
    m.eval(t, x, v, a);
    CHECK(v == Approx((x1 - x0) / (2 * h)).margin(1e-5));
    CHECK(a == Approx((v1 - v0) / (2 * h)).margin(1e-3));
    maxjump_a = std::max(maxjump_a, std::abs(a - ap));
    CHECK(v >= 0.0);  // the master never reverses
    ap = a;
  }
  // Peak acceleration is 1.5 V / Ta = 300 µm/s^2; at 0.1 ms steps a continuous a moves < 1.
  CHECK(maxjump_a < 1.0);
}

TEST_CASE("built-in contours: y = f(x) sampled along the master, at rest at both ends",
          "[trajectory]") {
  for (const auto& tr : {make_triangle(1e-3), make_parabola(1e-3)}) {
    INFO(tr.name);
    REQUIRE(tr.size() > 1000);
    CHECK(tr.t[1] - tr.t[0] == Approx(1e-3).epsilon(1e-12));
    for (std::size_t k = 0; k < tr.size(); ++k)
      CHECK(tr.y[k] == Approx(tr.shape->eval(tr.x[k]).f).margin(1e-12));
    CHECK(tr.x.front() == 0.0);
    CHECK(tr.y.front() == Approx(0.0).margin(1e-12));
    CHECK(tr.y.back() == Approx(0.0).margin(1e-9));
    // at rest at both ends: the first and last samples repeat
    CHECK(tr.x[1] == tr.x[0]);
    CHECK(tr.x[tr.size() - 2] == Approx(tr.x.back()).epsilon(1e-15));
  }
}

TEST_CASE("the rounded triangle is C2 and meets the legs", "[trajectory]") {
  const auto s = make_triangle_shape(100.0, 40.0, 5.0);  // slope 0.8, apex at x = 50
  CHECK(s->eval(20.0).f == Approx(16.0));
  CHECK(s->eval(80.0).f == Approx(16.0));
  CHECK(s->eval(44.999).df == Approx(0.8).epsilon(1e-6));
  CHECK(s->eval(55.001).df == Approx(-0.8).epsilon(1e-6));
  CHECK(s->eval(50.0).df == Approx(0.0).margin(1e-14));
  // continuity of f, f', f'' at the blend ends, and f' = d f / dx inside the blend
  for (double xb : {45.0, 55.0}) {
    const auto a = s->eval(xb - 1e-9), b = s->eval(xb + 1e-9);
    CHECK(a.f == Approx(b.f).margin(1e-9));
    CHECK(a.df == Approx(b.df).margin(1e-7));
    CHECK(a.d2f == Approx(b.d2f).margin(1e-6));
  }
  for (double x = 45.5; x < 55.0; x += 0.5) {
    const double h = 1e-5;
    CHECK(s->eval(x).df == Approx((s->eval(x + h).f - s->eval(x - h).f) / (2 * h)).margin(1e-8));
    CHECK(s->eval(x).d2f == Approx((s->eval(x + h).df - s->eval(x - h).df) / (2 * h)).margin(1e-6));
  }
}

TEST_CASE("CSV trajectories: good file and every bad input", "[trajectory][bad-input]") {
  const std::string dir = test::scratch_dir("trajectory_csv");
  const auto write = [&](const std::string& name, const std::string& text) {
    test::write_text(dir + "/" + name, text);
    return dir + "/" + name;
  };
  std::string good = "t,x,y\n";
  for (int k = 0; k < 20; ++k)
    good += std::to_string(k * 1e-3) + "," + std::to_string(k * 0.5) + "," +
            std::to_string(k * 0.25) + "\n";
  const auto tr = load_trajectory_csv(write("good.csv", good), 1e-3);
  CHECK(tr.size() == 20);
  CHECK(tr.shape == nullptr);
  CHECK(tr.x[4] == Approx(2.0));

  const std::string p1 = write("header.csv", "time,x,y\n0,0,0\n");
  REQUIRE_THROWS_WITH(
      load_trajectory_csv(p1, 1e-3),
      Catch::Contains(p1 + ":1: header is \"time,x,y\": expected exactly \"t,x,y\""));
  const std::string p2 = write("malformed.csv", "t,x,y\n0,0,0\n0.001,abc,0\n");
  REQUIRE_THROWS_WITH(load_trajectory_csv(p2, 1e-3),
                      Catch::Contains(p2 + ":3: column x: \"abc\" is not a number"));
  const std::string p3 = write("nan.csv", "t,x,y\n0,0,0\n0.001,nan,0\n");
  REQUIRE_THROWS_WITH(load_trajectory_csv(p3, 1e-3),
                      Catch::Contains(p3 + ":3: column x: \"nan\": expected a finite number"));
  std::string nonuniform = good;
  nonuniform.replace(nonuniform.find("0.005000"), 8, "0.005500");
  const std::string p4 = write("nonuniform.csv", nonuniform);
  REQUIRE_THROWS_WITH(load_trajectory_csv(p4, 1e-3),
                      Catch::Contains(p4 + ":7: column t: step") &&
                          Catch::Contains("expected a uniform step of 0.001 s"));
  const std::string p5 = write("short.csv", "t,x,y\n0,0,0\n0.001,1,1\n");
  REQUIRE_THROWS_WITH(load_trajectory_csv(p5, 1e-3),
                      Catch::Contains(p5 + ": 2 data rows: expected at least 10 (too short)"));
  const std::string p6 = write("fields.csv", "t,x,y\n0,0\n");
  REQUIRE_THROWS_WITH(load_trajectory_csv(p6, 1e-3),
                      Catch::Contains(p6 + ":2: 2 fields: expected 3 (t,x,y)"));
  REQUIRE_THROWS_WITH(load_trajectory_csv(dir + "/missing.csv", 1e-3),
                      Catch::Contains("missing.csv: cannot open file"));
  std::string still = "t,x,y\n";
  for (int k = 0; k < 20; ++k) still += std::to_string(k * 1e-3) + ",1,2\n";
  const std::string p7 = write("still.csv", still);
  REQUIRE_THROWS_WITH(load_trajectory_csv(p7, 1e-3), Catch::Contains("never moves"));
}

TEST_CASE("F11: positions that would overflow the loop are refused at their line and column",
          "[geometry][bad-input]") {
  const auto text = [](const std::string& x, const std::string& y) {
    std::string s = "t,x,y\n";
    for (int k = 0; k < 20; ++k)
      s += std::to_string(k * 1e-3) + "," + (k == 7 ? x : std::to_string(k)) + "," +
           (k == 7 ? y : std::to_string(k)) + "\n";
    return s;
  };
  // y = 1e308 used to run and be reported as a divergence; x, y = +-1e308 as a Q filter failure,
  // neither naming the file.
  REQUIRE_THROWS_WITH(parse_trajectory_csv(text("7", "1e308"), "big.csv", 1e-3),
                      "big.csv:9: column y: 1e+308 µm: expected a position within +-1000000000 µm "
                      "(1 km; positions are in µm)");
  REQUIRE_THROWS_WITH(parse_trajectory_csv(text("-1e308", "1e308"), "big.csv", 1e-3),
                      Catch::StartsWith("big.csv:9: column x: -1e+308 µm"));
  // 1 km is still a trajectory.
  CHECK(parse_trajectory_csv(text("1e9", "-1e9"), "km.csv", 1e-3).x[7] == 1e9);
}
