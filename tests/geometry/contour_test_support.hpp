#pragma once
// Shapes with known geometry and brute-force references shared by the contour tests: a line, a
// circle arc and corners as GraphShapes, reference and lagging paths on a shape, and dense
// searches for the nearest point of a graph or a polyline.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include "pdilc/base/constants.hpp"
#include "pdilc/geometry/contour_error.hpp"
#include "pdilc/geometry/contour_shape.hpp"

namespace pdilc::test {

// y = slope x + offset over [0, length].
class LineShape final : public GraphShape {
 public:
  LineShape(double slope, double offset, double length) : m_(slope), b_(offset), L_(length) {}
  GraphPoint eval(double x) const override { return {m_ * x + b_, m_, 0.0}; }
  double x_begin() const override { return 0.0; }
  double x_end() const override { return L_; }
  std::string describe() const override { return "test line"; }

 private:
  double m_, b_, L_;
};

// Upper arc y = cy + sqrt(R^2 - (x - cx)^2) for |x - cx| <= R sin(half_angle): traversed in
// increasing x it turns right (clockwise), centre on the right.
class ArcShape final : public GraphShape {
 public:
  ArcShape(double cx, double cy, double r, double half_angle)
      : cx_(cx), cy_(cy), r_(r), half_(r * std::sin(half_angle)) {}
  GraphPoint eval(double x) const override {
    const double u = x - cx_;
    const double w = std::sqrt(r_ * r_ - u * u);
    return {cy_ + w, -u / w, -r_ * r_ / (w * w * w)};
  }
  double x_begin() const override { return cx_ - half_; }
  double x_end() const override { return cx_ + half_; }
  std::string describe() const override { return "test arc"; }

 private:
  double cx_, cy_, r_, half_;
};

// Straight (y = 0) up to x = 10, then bending down, y = -4 (x - 10)^2: C^1, f'' jumps.
class BendShape final : public GraphShape {
 public:
  GraphPoint eval(double x) const override {
    if (x <= 10.0) return {0.0, 0.0, 0.0};
    return {-4.0 * (x - 10.0) * (x - 10.0), -8.0 * (x - 10.0), -8.0};
  }
  double x_begin() const override { return 0.0; }
  double x_end() const override { return 20.0; }
  std::string describe() const override { return "test bend"; }
};

struct Path {
  std::vector<double> x, y;
};

// Smooth rest-to-rest master motion from x0 to x1 over n samples (quintic smooth step, rest
// samples at both ends), y = f(x).
inline Path reference_on(const GraphShape& s, std::size_t n, std::size_t rest) {
  Path p;
  const double x0 = s.x_begin(), x1 = s.x_end();
  for (std::size_t k = 0; k < n; ++k) {
    const double v = std::min(1.0, std::max(0.0, (static_cast<double>(k) - rest) /
                                                     static_cast<double>(n - 1 - 2 * rest)));
    const double sigma = v * v * v * (10.0 - 15.0 * v + 6.0 * v * v);
    const double x = x0 + (x1 - x0) * sigma;
    p.x.push_back(x);
    p.y.push_back(s.eval(x).f);
  }
  return p;
}

// An actual path: the contour point of the reference `lag` samples earlier, pushed sideways by
// a smooth offset along the contour normal [µm].
inline Path lagging_path(const GraphShape& s, const Path& ref, std::size_t lag, double amplitude) {
  Path p;
  for (std::size_t k = 0; k < ref.x.size(); ++k) {
    const double x = ref.x[k >= lag ? k - lag : 0];
    const GraphPoint q = s.eval(x);
    const double il = 1.0 / std::sqrt(1.0 + q.df * q.df);
    const double off = amplitude * std::sin(2.0 * kPi * static_cast<double>(k) / 700.0);
    // n = (-f', 1)/|.|; p = q - off n: off > 0 puts p on the right (positive error).
    p.x.push_back(x + off * q.df * il);
    p.y.push_back(q.f - off * il);
  }
  return p;
}

// Brute force on the analytic curve: dense sampling (0.01 µm) of |(x, f(x)) - p|^2 over every x
// that can hold the nearest point (|x - px| <= radius, radius >= the distance to any curve
// point), then golden-section refinement around the best sample. Returns the signed distance.
inline double brute_graph(const GraphShape& s, double px, double py, double radius) {
  const double lo = std::max(s.x_begin(), px - radius), hi = std::min(s.x_end(), px + radius);
  auto D = [&](double x) {
    const double f = s.eval(x).f;
    return (x - px) * (x - px) + (f - py) * (f - py);
  };
  const std::size_t m = static_cast<std::size_t>(std::ceil((hi - lo) / 0.01)) + 1;
  std::size_t best = 0;
  double bestD = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i <= m; ++i) {
    const double d = D(lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(m));
    if (d < bestD) {
      bestD = d;
      best = i;
    }
  }
  auto xs = [&](std::size_t i) {
    return lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(m);
  };
  double a = xs(best == 0 ? 0 : best - 1), b = xs(std::min(best + 1, m));
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = b - g * (b - a), d = a + g * (b - a);
  double Dc = D(c), Dd = D(d);
  for (int it = 0; it < 200; ++it) {
    if (Dc < Dd) {
      b = d;
      d = c;
      Dd = Dc;
      c = b - g * (b - a);
      Dc = D(c);
    } else {
      a = c;
      c = d;
      Dc = Dd;
      d = a + g * (b - a);
      Dd = D(d);
    }
  }
  double x = 0.5 * (a + b);
  for (double e : {lo, hi})
    if (D(e) < D(x)) x = e;
  const GraphPoint q = s.eval(x);
  const double dist = std::sqrt(D(x));
  const double side = (q.f - py) - (x - px) * q.df;
  return side >= 0.0 ? dist : -dist;
}

// Brute force on a polyline: the minimum over all segments.
inline double brute_polyline(const std::vector<double>& vx, const std::vector<double>& vy,
                             double px, double py) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j + 1 < vx.size(); ++j) {
    const double dx = vx[j + 1] - vx[j], dy = vy[j + 1] - vy[j];
    const double l2 = dx * dx + dy * dy;
    if (l2 == 0.0) continue;
    const double wx = px - vx[j], wy = py - vy[j];
    const double t = std::min(1.0, std::max(0.0, (wx * dx + wy * dy) / l2));
    best = std::min(best, std::hypot(wx - t * dx, wy - t * dy));
  }
  return best;
}

}  // namespace pdilc::test
