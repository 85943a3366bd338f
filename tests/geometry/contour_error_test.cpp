// The estimators of eqs. (10)-(15) and the exact contour error against geometry with known
// answers: lines, circles, a sharp corner, and a brute-force dense search on the built-in shapes.
#include "pdilc/geometry/contour_error.hpp"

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
#include "pdilc/geometry/contour_shape.hpp"
#include "pdilc/geometry/graph_contour.hpp"
#include "pdilc/geometry/polyline_contour.hpp"

using namespace pdilc;
using namespace pdilc::test;

TEST_CASE("straight line: all four estimators equal the exact distance on both sides",
          "[contour]") {
  // Slope 3/8 and even x keep the samples exactly collinear in floating point: the polyline's
  // Menger curvature is then exactly 0 (real round-off in the samples would be real curvature).
  const double slope = 0.375, L = 2000.0;
  const auto line = std::make_shared<LineShape>(slope, 30.0, L);
  // Reference from x = 100 to 1900 with rest samples at both ends.
  std::vector<double> rx, ry;
  for (int k = 0; k < 20; ++k) rx.push_back(100.0);
  for (int k = 0; k <= 900; ++k) rx.push_back(100.0 + 2.0 * k);
  for (int k = 0; k < 20; ++k) rx.push_back(1900.0);
  for (double x : rx) ry.push_back(slope * x + 30.0);
  const double il = 1.0 / std::sqrt(1.0 + slope * slope);
  const double tx = il, ty = slope * il, nx = -ty, ny = tx;

  // p = r - lag t - offset n: e = lag t + offset n, the exact error is `offset`.
  std::vector<double> px, py, expected;
  for (std::size_t k = 0; k < rx.size(); ++k) {
    const double lag = 5.0 + 10.0 * std::sin(0.01 * k);
    const double offset = (k % 2 == 0 ? 1.0 : -1.0) * (0.5 + 3.0 * std::abs(std::cos(0.013 * k)));
    px.push_back(rx[k] - lag * tx - offset * nx);
    py.push_back(ry[k] - lag * ty - offset * ny);
    expected.push_back(offset);
  }
  // Keep the feet inside the polyline [100, 1900] too: the first samples lag behind x = 100.
  const std::size_t first = 40;

  const ContourReference graph(line, rx, ry);
  const ContourReference poly(rx, ry);
  for (const ContourReference* ref : {&graph, &poly}) {
    const ContourErrors e = ref->all(px.data(), py.data());
    REQUIRE(e.exact.size() == rx.size());
    for (std::size_t k = first; k < rx.size(); ++k) {
      INFO("sample " << k << (ref->is_graph() ? " (graph)" : " (polyline)"));
      REQUIRE(e.exact[k] == Approx(expected[k]).epsilon(1e-12));
      REQUIRE(e.koren_linear[k] == Approx(expected[k]).epsilon(1e-12));
      REQUIRE(e.koren_circular[k] == Approx(expected[k]).epsilon(1e-12));
      REQUIRE(e.yeh_hsu[k] == Approx(expected[k]).epsilon(1e-12));
    }
  }
}

TEST_CASE("circle arc: exact error R - |p - c|, Koren circular beats linear and Yeh-Hsu",
          "[contour]") {
  const double R = 2000.0, cx = 500.0, cy = -300.0;
  const auto arc = std::make_shared<ArcShape>(cx, cy, R, 60.0 * kPi / 180.0);
  // Reference: uniform angle steps from 145° down to 35° (clockwise = increasing x).
  const std::size_t n = 2201;
  const double phi0 = 145.0 * kPi / 180.0, phi1 = 35.0 * kPi / 180.0;
  const double dphi = (phi0 - phi1) / (n - 1);
  std::vector<double> rx(n), ry(n), phi(n);
  for (std::size_t k = 0; k < n; ++k) {
    phi[k] = phi0 - dphi * k;
    rx[k] = cx + R * std::cos(phi[k]);
    ry[k] = cy + R * std::sin(phi[k]);
  }
  const ContourReference graph(arc, rx, ry);
  const ContourReference poly(rx, ry);

  // Actual point: behind the reference by the angle delta (arc lag R delta), rho inside the
  // circle. On this right-turning arc n is the outward radius, so with e = r - p:
  //   exact = rho = R - |p - c|,  Yeh-Hsu = <e, n> = R - (R - rho) cos(delta),
  //   Koren circular (kappa = -1/R) = <e, n> - |e|^2/(2R) = rho - rho^2/(2R),
  // i.e. errors (R - rho)(1 - cos delta) ~ lag^2/(2R) against rho^2/(2R), whatever the lag.
  struct Case {
    double lag_um, rho_um;
  };
  const double sagitta = R * (1.0 - std::cos(0.5 * dphi));  // chord vs arc [µm]
  for (const Case& cs : {Case{20.0, 0.0}, Case{20.0, 2.0}, Case{35.0, -3.0}, Case{5.0, 4.0}}) {
    const double delta = cs.lag_um / R;
    std::vector<double> px(n), py(n);
    for (std::size_t k = 0; k < n; ++k) {
      px[k] = cx + (R - cs.rho_um) * std::cos(phi[k] + delta);
      py[k] = cy + (R - cs.rho_um) * std::sin(phi[k] + delta);
    }
    const double yeh = R - (R - cs.rho_um) * std::cos(delta);
    const double circ = cs.rho_um - cs.rho_um * cs.rho_um / (2.0 * R);
    for (const ContourReference* ref : {&graph, &poly}) {
      const ContourErrors e = ref->all(px.data(), py.data());
      // Skip the first samples, whose actual point lags behind the start of the contour.
      for (std::size_t k = 100; k < n; ++k) {
        INFO("lag " << cs.lag_um << " rho " << cs.rho_um << " sample " << k
                    << (ref->is_graph() ? " (graph)" : " (polyline)"));
        const double dist_c = std::hypot(px[k] - cx, py[k] - cy);
        if (ref->is_graph())
          REQUIRE(std::abs(e.exact[k] - (R - dist_c)) <= 1e-9);
        else  // the polyline lies inside the circle by at most the sagitta
          REQUIRE(std::abs(e.exact[k] - (R - dist_c)) <= sagitta + 1e-9);
        // Polyline: Menger curvature of three points on the circle is exactly -1/R, and the
        // direction V(i+1) - V(i-1) of uniform steps is the tangent at V(i).
        // (At the polyline's last vertex the tangent is one-sided: the chord, not the tangent.)
        if (!ref->is_graph() && k + 1 == n) continue;
        REQUIRE(e.yeh_hsu[k] == Approx(yeh).epsilon(1e-9).margin(1e-9));
        REQUIRE(e.koren_circular[k] == Approx(circ).epsilon(1e-9).margin(1e-9));
        const double err_circ = std::abs(e.koren_circular[k] - cs.rho_um);
        const double err_yeh = std::abs(e.yeh_hsu[k] - cs.rho_um);
        const double err_lin = std::abs(e.koren_linear[k] - cs.rho_um);
        REQUIRE(err_circ <= cs.rho_um * cs.rho_um / (2.0 * R) + 1e-9);
        if (cs.lag_um > 4.0 * std::abs(cs.rho_um)) {
          REQUIRE(err_circ < 0.1 * err_yeh);
          REQUIRE(err_circ < 0.1 * err_lin);
        }
      }
      if (cs.rho_um == 0.0) {
        // On the circle behind the reference: exact 0, Koren circular ~0, the others ~lag^2/2R.
        const std::size_t k = n / 2;
        REQUIRE(std::abs(e.exact[k]) <= (ref->is_graph() ? 1e-9 : sagitta + 1e-9));
        REQUIRE(std::abs(e.koren_circular[k]) <= 1e-9);
        REQUIRE(e.yeh_hsu[k] == Approx(cs.lag_um * cs.lag_um / (2.0 * R)).epsilon(1e-3));
      }
    }
  }
}

TEST_CASE("sharp corner: nearest of both legs inside, the apex outside, estimators fail",
          "[contour]") {
  const double L = 2000.0, H = 500.0, s = 2.0 * H / L;  // slope 0.5, apex (1000, 500)
  const auto tri = make_triangle_shape(L, H, 0.0);
  REQUIRE(GraphContour(tri).corner_count() == 1);
  REQUIRE(GraphContour(make_triangle_shape(L, H, 50.0)).corner_count() == 0);
  REQUIRE(GraphContour(make_parabola_shape(L, H)).corner_count() == 0);

  const double q = std::sqrt(1.0 + s * s);
  // Signed distances to the infinite lines of the legs (positive below: right of travel).
  auto left = [&](double x, double y) { return (s * x - y) / q; };
  auto right = [&](double x, double y) { return (s * L - s * x - y) / q; };
  struct Pt {
    double x, y, expected;
  };
  std::vector<Pt> pts;
  // Inside the corner (below the apex), feet on the legs: the nearer leg wins.
  for (double x : {985.0, 990.0, 996.0, 1000.0, 1003.0, 1010.0, 1020.0})
    for (double y : {470.0, 485.0, 492.0, 497.0}) {
      const double a = left(x, y), b = right(x, y);
      pts.push_back({x, y, std::min(a, b)});
    }
  // Outside beyond the apex, inside the apex's wedge (between the outward normals (-s, 1) and
  // (s, 1)): the apex itself is nearest, on the left of travel.
  for (double dx : {-4.0, -1.0, 0.0, 2.0, 4.5})
    for (double dy : {10.0, 20.0}) pts.push_back({1000.0 + dx, 500.0 + dy, -std::hypot(dx, dy)});
  // Outside but beyond the wedge: the foot on a leg.
  pts.push_back({980.0, 505.0, left(980.0, 505.0)});
  pts.push_back({1030.0, 505.0, right(1030.0, 505.0)});

  // Graph contour and the same triangle as a polyline (with the apex as a vertex).
  const Path ref = reference_on(*tri, 801, 0);
  std::vector<double> vx, vy;
  for (int k = 0; k <= 400; ++k) {
    vx.push_back(2.5 * k);
    vy.push_back(tri->eval(2.5 * k).f);
  }
  for (int k = 401; k <= 800; ++k) {
    vx.push_back(2.5 * k);
    vy.push_back(tri->eval(2.5 * k).f);
  }
  const ContourReference graph(tri, ref.x, ref.y);
  const ContourReference poly(vx, vy);
  for (const ContourReference* cr : {&graph, &poly}) {
    std::vector<double> px(cr->size(), 500.0), py(cr->size(), 0.0);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      px[i] = pts[i].x;
      py[i] = pts[i].y;
    }
    std::vector<double> out(cr->size());
    cr->exact(px.data(), py.data(), out.data());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      INFO("p = (" << pts[i].x << ", " << pts[i].y << ")"
                   << (cr->is_graph() ? " graph" : " polyline"));
      REQUIRE(out[i] == Approx(pts[i].expected).epsilon(1e-12).margin(1e-10));
    }
  }

  // Known failure of the estimators at a corner: the reference 5 µm past the apex, the actual
  // point 20 µm behind on the first leg (exactly on the contour). The estimators use the second
  // leg's direction and report about |e| sin(turn angle) instead of 0.
  {
    std::vector<double> rx = {995.0, 1000.0, 1005.0, 1010.0};
    std::vector<double> ry;
    for (double x : rx) ry.push_back(tri->eval(x).f);
    const ContourReference cr(tri, rx, ry);
    const double back = 15.0 / q;  // 15 µm of arc before the apex on the first leg
    std::vector<double> px(4, 1000.0 - back), py(4, 500.0 - s * back);
    const ContourErrors e = cr.all(px.data(), py.data());
    const double turn = 2.0 * std::atan(s);
    const double ex = rx[2] - px[2], ey = ry[2] - py[2];
    REQUIRE(std::abs(e.exact[2]) <= 1e-9);
    REQUIRE(std::abs(e.yeh_hsu[2]) > 0.3 * std::hypot(ex, ey) * std::sin(turn));
    REQUIRE(std::abs(e.koren_linear[2]) > 0.3 * std::hypot(ex, ey) * std::sin(turn));
    REQUIRE(std::abs(e.koren_circular[2]) > 0.3 * std::hypot(ex, ey) * std::sin(turn));
  }
}

TEST_CASE("rounded triangle, sharp triangle and parabola match a brute-force search to 1e-9 µm",
          "[contour]") {
  struct Shape {
    std::shared_ptr<const GraphShape> shape;
    const char* name;
  };
  for (const Shape& sh : {Shape{make_triangle_shape(4000.0, 1000.0, 100.0), "rounded triangle"},
                          Shape{make_triangle_shape(4000.0, 1000.0, 5.0), "tight triangle"},
                          Shape{make_triangle_shape(4000.0, 1000.0, 0.0), "sharp triangle"},
                          Shape{make_parabola_shape(4000.0, 1000.0), "parabola"}}) {
    const Path ref = reference_on(*sh.shape, 3000, 200);
    const Path act = lagging_path(*sh.shape, ref, 15, 3.0);
    const ContourReference cr(sh.shape, ref.x, ref.y);
    std::vector<double> out(cr.size());
    cr.exact(act.x.data(), act.y.data(), out.data());
    double worst = 0.0;
    for (std::size_t k = 0; k < cr.size(); k += 3) {
      const double radius = std::hypot(ref.x[k] - act.x[k], ref.y[k] - act.y[k]) + 1e-6;
      const double b = brute_graph(*sh.shape, act.x[k], act.y[k], radius);
      worst = std::max(worst, std::abs(out[k] - b));
    }
    INFO(sh.name << ": worst difference " << worst << " µm");
    REQUIRE(worst <= 1e-9);
    // A path that actually goes somewhere: errors of a few µm, not zero.
    double mx = 0.0;
    for (double v : out) mx = std::max(mx, std::abs(v));
    REQUIRE(mx > 1.0);
  }
}
