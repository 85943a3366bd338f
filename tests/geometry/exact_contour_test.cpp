// The exact contour error on paths with traps (shuffled points, self-approaching and rough
// polylines, coarse chords, cold starts), its refusals and its use from many threads, against
// brute-force searches.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <thread>
#include <vector>

#include "contour_test_support.hpp"
#include "pdilc/base/error.hpp"
#include "pdilc/geometry/contour_error.hpp"
#include "pdilc/geometry/contour_shape.hpp"
#include "pdilc/geometry/graph_contour.hpp"
#include "pdilc/geometry/polyline_contour.hpp"

using namespace pdilc;
using namespace pdilc::test;

TEST_CASE("exact error is global: shuffled points and self-approaching polylines", "[contour]") {
  // The search starts from the previous match; a useless start must cost time, not accuracy.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-40.0, 40.0);
  SECTION("graph shapes, points in random order") {
    // (w = 5: radius of curvature ~5 µm at the apex, so many points lie beyond the centre of
    // curvature, where the distance has several local minima.)
    for (const auto& shape :
         {make_triangle_shape(4000.0, 1000.0, 0.0), make_triangle_shape(4000.0, 1000.0, 5.0),
          make_triangle_shape(4000.0, 1000.0, 100.0), make_parabola_shape(4000.0, 1000.0)}) {
      const Path ref = reference_on(*shape, 600, 50);
      const ContourReference cr(shape, ref.x, ref.y);
      std::vector<double> px(cr.size()), py(cr.size()), out(cr.size());
      std::vector<std::size_t> order(cr.size());
      std::iota(order.begin(), order.end(), 0);
      std::shuffle(order.begin(), order.end(), rng);
      for (std::size_t k = 0; k < cr.size(); ++k) {
        px[k] = ref.x[order[k]] + jitter(rng);
        py[k] = ref.y[order[k]] + jitter(rng);
      }
      cr.exact(px.data(), py.data(), out.data());
      for (std::size_t k = 0; k < cr.size(); ++k) {
        const double radius = std::hypot(ref.x[order[k]] - px[k], ref.y[order[k]] - py[k]) + 1e-6;
        REQUIRE(std::abs(out[k] - brute_graph(*shape, px[k], py[k], radius)) <= 1e-9);
      }
    }
  }
  SECTION("polylines: a closed circle, a hairpin, a sampled triangle at rest at both ends") {
    std::vector<std::vector<double>> xs, ys;
    {  // full circle, the last point on the first: near the start the end is just as near
      std::vector<double> x, y;
      for (int k = 0; k <= 720; ++k) {
        x.push_back(300.0 * std::cos(2.0 * kPi * k / 720.0));
        y.push_back(300.0 * std::sin(2.0 * kPi * k / 720.0));
      }
      xs.push_back(x);
      ys.push_back(y);
    }
    {  // hairpin: out along y = 0 and back along y = 6 (legs 6 µm apart)
      std::vector<double> x, y;
      for (int k = 0; k <= 200; ++k) {
        x.push_back(5.0 * k);
        y.push_back(0.0);
      }
      for (int k = 200; k >= 0; --k) {
        x.push_back(5.0 * k);
        y.push_back(6.0);
      }
      xs.push_back(x);
      ys.push_back(y);
    }
    {  // a comb: every fourth vertex on the x axis, teeth of 1 µm in between (chords over many
       // segments lie far from the teeth)
      std::vector<double> x, y;
      for (int m = 0; m < 300; ++m)
        for (int k = 0; k < 4; ++k) {
          x.push_back(4.0 * m + k);
          y.push_back(k == 2 ? 1.0 : 0.0);
        }
      xs.push_back(x);
      ys.push_back(y);
    }
    {  // triangle samples with rest (duplicates) at both ends and at the apex
      const auto tri = make_triangle_shape(2000.0, 800.0, 0.0);
      Path p = reference_on(*tri, 1500, 100);
      std::vector<double> x = p.x, y = p.y;
      x.insert(x.begin() + 750, 30, 1000.0);
      y.insert(y.begin() + 750, 30, 800.0);
      xs.push_back(x);
      ys.push_back(y);
    }
    for (std::size_t c = 0; c < xs.size(); ++c) {
      const ContourReference cr(xs[c], ys[c]);
      std::vector<double> px(cr.size()), py(cr.size()), out(cr.size());
      for (std::size_t k = 0; k < cr.size(); ++k) {
        const std::size_t j = rng() % cr.size();
        px[k] = xs[c][j] + jitter(rng);
        py[k] = ys[c][j] + jitter(rng);
      }
      cr.exact(px.data(), py.data(), out.data());
      for (std::size_t k = 0; k < cr.size(); ++k) {
        INFO("polyline " << c << " point " << k);
        REQUIRE(std::abs(std::abs(out[k]) - brute_polyline(xs[c], ys[c], px[k], py[k])) <= 1e-9);
      }
    }
  }
}

TEST_CASE("polyline: random rough polylines against the minimum over all segments", "[contour]") {
  // Random walks with clusters of tiny steps and occasional spikes, visited by a wandering
  // point: whatever the skip chords and runs decide, the answer is the minimum over all segments.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<double> x = {0.0}, y = {0.0};
    for (int i = 1; i < 3000; ++i) {
      const bool cluster = (i / 200) % 2 == 1;  // stretches of tiny steps
      const double step = cluster ? 1e-3 * u01(rng) : 0.2 + u01(rng);
      x.push_back(x.back() + step);
      double dy = (u01(rng) - 0.5) * step;
      if (u01(rng) < 0.02) dy += (u01(rng) < 0.5 ? -1.0 : 1.0) * 0.8 * step;  // spike
      y.push_back(y.back() + dy);
    }
    const ContourReference cr(x, y);
    std::vector<double> px(cr.size()), py(cr.size()), out(cr.size());
    double wx = x[0], wy = y[0];
    for (std::size_t k = 0; k < cr.size(); ++k) {
      // A wandering point that follows the polyline loosely, jumping now and then.
      const std::size_t j = u01(rng) < 0.01 ? rng() % x.size() : k;
      wx = 0.9 * wx + 0.1 * x[j] + (u01(rng) - 0.5);
      wy = 0.9 * wy + 0.1 * y[j] + 4.0 * (u01(rng) - 0.5);
      px[k] = wx;
      py[k] = wy;
    }
    cr.exact(px.data(), py.data(), out.data());
    for (std::size_t k = 0; k < cr.size(); ++k) {
      INFO("trial " << trial << " point " << k);
      REQUIRE(std::abs(std::abs(out[k]) - brute_polyline(x, y, px[k], py[k])) <= 1e-9);
    }
  }
}

TEST_CASE("polyline: estimator tangents and the sign at end points and vertices", "[contour]") {
  // Reference at rest before and after moving along +x, then turning left (up) at (10, 0).
  const std::vector<double> rx = {0, 0, 0, 5, 10, 10, 10, 10};
  const std::vector<double> ry = {0, 0, 0, 0, 0, 5, 10, 10};
  const ContourReference cr(rx, ry);
  // p below the start (right of travel): positive; beyond the start on the tangent line: the
  // distance to the end point counted as right (+); outside the corner (right, below-right).
  const std::vector<double> px = {2, -3, -3, 5, 13, 13, 7, 10};
  const std::vector<double> py = {-1, 0, 4, 2, -4, 5, 3, 14};
  const ContourErrors e = cr.all(px.data(), py.data());
  REQUIRE(e.exact[0] == Approx(1.0).epsilon(1e-14));   // foot on the first segment
  REQUIRE(e.exact[1] == Approx(3.0).epsilon(1e-14));   // start point, on the tangent
  REQUIRE(e.exact[2] == Approx(-5.0).epsilon(1e-14));  // start point, left side
  REQUIRE(e.exact[3] == Approx(-2.0).epsilon(1e-14));  // left of travel
  REQUIRE(e.exact[4] == Approx(5.0).epsilon(1e-14));   // the corner vertex (10, 0)
  REQUIRE(e.exact[5] == Approx(3.0).epsilon(1e-14));   // right of the second leg
  REQUIRE(e.exact[6] == Approx(-3.0).epsilon(1e-14));  // inside the corner, nearer leg
  REQUIRE(e.exact[7] == Approx(4.0).epsilon(1e-14));   // end point, on the tangent
  // Koren linear: chord r(k) -> r(k+1), at rest the nearest moving chord (first/last).
  // Sample 0 at rest: chord (0,0)->(5,0) = +x: eps = e_y = 0 - (-1) = 1.
  REQUIRE(e.koren_linear[0] == Approx(1.0).epsilon(1e-14));
  // Sample 7 at rest at the end: last moving chord (10,5)->(10,10) = +y: eps = -e_x = -(10-10).
  REQUIRE(e.koren_linear[7] == Approx(0.0).margin(1e-14));
  // Sample 4 at the corner vertex: chord to (10,5) is +y: eps = -e_x = -(10 - 13) = 3.
  REQUIRE(e.koren_linear[4] == Approx(3.0).epsilon(1e-14));
  // Yeh-Hsu at the corner: tangent from the neighbours (5,0) -> (10,5), i.e. 45°.
  const double c = std::sqrt(0.5);
  REQUIRE(e.yeh_hsu[4] == Approx(-c * (10.0 - 13.0) + c * (0.0 + 4.0)).epsilon(1e-14));
  // Koren circular there: Menger curvature of (5,0), (10,0), (10,5): radius 5/sqrt(2), left.
  const double kappa = 1.0 / (5.0 * c);
  const double exx = 10.0 - 13.0, eyy = 0.0 + 4.0;
  const double cx = c - 0.5 * exx * kappa, cy = c + 0.5 * eyy * kappa;
  REQUIRE(e.koren_circular[4] == Approx(-cx * exx + cy * eyy).epsilon(1e-14));
}

TEST_CASE("rms of the contour errors against a hand computation", "[contour]") {
  ContourErrors e;
  e.exact = {3.0, -4.0};
  e.koren_linear = {1.0, 1.0, 1.0, -1.0};
  e.koren_circular = {-2.0};
  const ContourRms r = e.rms();
  REQUIRE(r.exact == Approx(std::sqrt(12.5)).epsilon(1e-15));
  REQUIRE(r.koren_linear == Approx(1.0).epsilon(1e-15));
  REQUIRE(r.koren_circular == Approx(2.0).epsilon(1e-15));
  REQUIRE(r.yeh_hsu == 0.0);  // empty series

  // exact_rms equals rms() of the stored exact errors.
  const auto shape = make_parabola_shape(3000.0, 600.0);
  const Path ref = reference_on(*shape, 1200, 100);
  const Path act = lagging_path(*shape, ref, 12, 2.0);
  const ContourReference cr(shape, ref.x, ref.y);
  const ContourErrors all = cr.all(act.x.data(), act.y.data());
  double s = 0.0;
  for (double v : all.exact) s += v * v;
  REQUIRE(cr.exact_rms(act.x.data(), act.y.data()) == Approx(std::sqrt(s / 1200.0)).epsilon(1e-14));
  REQUIRE(all.rms().exact == Approx(std::sqrt(s / 1200.0)).epsilon(1e-14));
}

TEST_CASE("contour references refuse bad input with a message naming the argument",
          "[contour][bad-input]") {
  const auto tri = make_triangle_shape(1000.0, 200.0, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  using V = std::vector<double>;
  REQUIRE_THROWS_WITH(ContourReference(tri, V{0, 1, 2}, V{0, 0.4}),
                      Catch::Contains("rx has 3 samples but ry has 2: expected equal sizes"));
  REQUIRE_THROWS_WITH(ContourReference(V{1}, V{1}),
                      Catch::Contains("rx has 1 sample(s): expected >= 2 samples"));
  REQUIRE_THROWS_WITH(ContourReference(V{0, nan, 2}, V{0, 1, 2}),
                      Catch::Contains("rx[1] = nan: expected a finite number [µm]"));
  REQUIRE_THROWS_WITH(ContourReference(tri, V{0, 1, 2}, V{0, 0.4, INFINITY}),
                      Catch::Contains("ry[2] = inf: expected a finite number [µm]"));
  REQUIRE_THROWS_WITH(ContourReference(tri, V{0, 2, 1}, V{0, 0.8, 0.4}),
                      Catch::Contains("rx[2] = 1 < rx[1] = 2: expected rx non-decreasing"));
  REQUIRE_THROWS_WITH(ContourReference(nullptr, V{0, 1}, V{0, 1}), Catch::Contains("shape = null"));
  REQUIRE_THROWS_WITH(ContourReference(tri, V{0, 1, 1200}, V{0, 0.4, 0}),
                      Catch::Contains("rx[2] = 1200: outside the x range [0, 1000]"));
  REQUIRE_THROWS_WITH(ContourReference(tri, V{0, 1, 2}, V{0, 0.4, 5}),
                      Catch::Contains("ry[2] = 5 but the contour"));
  REQUIRE_THROWS_WITH(ContourReference(tri, V{0, 1, 2}, V{0, 0.4, 5}),
                      Catch::Contains("expected the reference on the contour"));
  REQUIRE_THROWS_WITH(ContourReference(V{3, 3, 3}, V{1, 1, 1}),
                      Catch::Contains("all 3 points (rx, ry) coincide: expected a polyline with "
                                      "at least one segment of non-zero length"));
  REQUIRE_THROWS_WITH(GraphContour(nullptr), Catch::Contains("contour shape = null"));
  GraphContourSettings bad;
  bad.max_deviation_um = 0.0;
  REQUIRE_THROWS_WITH(GraphContour(tri, bad),
                      Catch::Contains("contour.max_deviation_um = 0: expected > 0 [µm]"));
  bad = {};
  bad.max_turn_rad = 2.0;
  REQUIRE_THROWS_WITH(GraphContour(tri, bad), Catch::Contains("contour.max_turn_rad = 2"));
  const double px0[] = {1.0};
  REQUIRE_THROWS_WITH(PolylineContour(px0, nullptr, 1), Catch::Contains("points = null"));

  // Actual points.
  const ContourReference cr(tri, V{0, 1, 2}, V{0, 0.4, 0.8});
  V px = {0, 1, 2}, py = {0, nan, 0}, out(3);
  REQUIRE_THROWS_WITH(cr.exact(px.data(), py.data(), out.data()),
                      Catch::Contains("py[1] = nan: expected a finite number [µm]"));
  py[1] = 0;
  px[2] = -INFINITY;
  REQUIRE_THROWS_WITH(cr.exact_rms(px.data(), py.data()),
                      Catch::Contains("px[2] = -inf: expected a finite number [µm]"));
  REQUIRE_THROWS_WITH(cr.all(nullptr, py.data()), Catch::Contains("px = null: expected 3 samples"));
  REQUIRE_THROWS_WITH(cr.exact(px.data(), py.data(), nullptr), Catch::Contains("out = null"));
}

TEST_CASE("one contour reference serves many threads at once", "[contour]") {
  // Immutable reference, per-call state only: concurrent evaluations equal the serial ones.
  const auto shape = make_triangle_shape(4000.0, 1000.0, 100.0);
  const Path ref = reference_on(*shape, 3000, 200);
  const ContourReference graph(shape, ref.x, ref.y);
  const ContourReference poly(ref.x, ref.y);
  std::vector<Path> paths;
  for (int t = 0; t < 4; ++t) paths.push_back(lagging_path(*shape, ref, 5 + 4 * t, 1.0 + t));
  for (const ContourReference* cr : {&graph, &poly}) {
    std::vector<std::vector<double>> serial(paths.size()), parallel(paths.size());
    for (std::size_t t = 0; t < paths.size(); ++t) {
      serial[t].resize(cr->size());
      parallel[t].resize(cr->size());
      cr->exact(paths[t].x.data(), paths[t].y.data(), serial[t].data());
    }
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < paths.size(); ++t)
      threads.emplace_back([&, t] {
        for (int rep = 0; rep < 20; ++rep)
          cr->exact(paths[t].x.data(), paths[t].y.data(), parallel[t].data());
      });
    for (auto& th : threads) th.join();
    for (std::size_t t = 0; t < paths.size(); ++t) REQUIRE(parallel[t] == serial[t]);
  }
}

TEST_CASE("graph contour: coarse chords and cold starts still give the exact nearest point",
          "[contour]") {
  // Coarse chords (deviation up to 0.5 µm) make the chord bounds loose and cold cursors force the
  // search from scratch; a tight parabola (radius of curvature 20 µm at the vertex) puts many
  // points beyond the centre of curvature. None of it may cost accuracy.
  std::mt19937 rng(11);
  GraphContourSettings coarse;
  coarse.max_deviation_um = 0.5;
  coarse.max_turn_rad = 0.5;
  for (const auto& shape :
       {make_parabola_shape(400.0, 1000.0), make_parabola_shape(4000.0, 1000.0),
        make_triangle_shape(1000.0, 300.0, 5.0), make_triangle_shape(1000.0, 300.0, 0.0)}) {
    for (const GraphContourSettings& settings : {GraphContourSettings{}, coarse}) {
      const GraphContour contour(shape, settings);
      std::uniform_real_distribution<double> ux(shape->x_begin() - 20.0, shape->x_end() + 20.0);
      std::uniform_real_distribution<double> off(-40.0, 40.0);
      // Random points, plus points just off the axis below the apex or vertex, deeper than the
      // radius of curvature: two local minima of the distance, only one of them the nearest.
      std::vector<std::pair<double, double>> pts;
      for (int i = 0; i < 400; ++i) {
        const double x = ux(rng);
        const double xc = std::min(std::max(x, shape->x_begin()), shape->x_end());
        pts.push_back({x, shape->eval(xc).f + off(rng)});
      }
      const double xm = 0.5 * (shape->x_begin() + shape->x_end());
      for (double a : {-2.0, -0.3, 0.4, 1.0, 3.0})
        for (double depth : {20.5, 21.0, 22.0, 25.0, 35.0, 60.0})
          pts.push_back({xm + a, shape->eval(xm).f - depth});
      for (const auto& pt : pts) {
        const double px = pt.first, py = pt.second;
        const double xc = std::min(std::max(px, shape->x_begin()), shape->x_end());
        ContourCursor cold;
        const double eps = contour.signed_distance(px, py, cold);
        const double radius = std::hypot(px - xc, py - shape->eval(xc).f) + 1e-6;
        INFO(shape->describe() << ", max deviation " << settings.max_deviation_um << ", p = (" << px
                               << ", " << py << ")");
        REQUIRE(std::abs(eps - brute_graph(*shape, px, py, radius)) <= 1e-9);
      }
    }
  }
}

TEST_CASE("graph contour: a straight piece does not hide a nearer bend beyond its end",
          "[contour]") {
  // Above x = 9 the foot on the straight piece is 3 µm away, but the bend just past x = 10
  // comes nearer (the projection alone would be wrong).
  const auto bend = std::make_shared<BendShape>();
  const GraphContour contour(bend);
  for (double px : {8.0, 8.5, 9.0, 9.5}) {
    for (double py : {-3.0, -2.0, 1.5}) {
      ContourCursor cursor;
      const double eps = contour.signed_distance(px, py, cursor);
      INFO("p = (" << px << ", " << py << ")");
      REQUIRE(std::abs(eps - brute_graph(*bend, px, py, 10.0)) <= 1e-9);
    }
  }
  ContourCursor cursor;
  REQUIRE(std::abs(contour.signed_distance(9.0, -3.0, cursor)) < 2.99);
}
