// GraphContour, construction: the adaptive resampling of the graph into chords, with the bounds
// the queries rely on (graph_contour.hpp). The queries are in graph_contour.cpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "pdilc/base/error.hpp"
#include "pdilc/geometry/graph_contour.hpp"

namespace pdilc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Interior samples per candidate chord when resampling a graph.
constexpr int kSamplesPerChord = 8;
// Below this width a piece whose slope still jumps is a corner, not steep smooth curvature [µm].
constexpr double kKinkWidthUm = 1e-6;
// Hard cap on the resampling, against pathological shapes.
constexpr std::size_t kMaxSegments = 4000000;

}  // namespace

void GraphContourSettings::validate() const {
  require(std::isfinite(max_deviation_um) && max_deviation_um > 0.0,
          "contour.max_deviation_um = ", max_deviation_um, ": expected > 0 [µm]");
  require(std::isfinite(max_turn_rad) && max_turn_rad > 0.0 && max_turn_rad <= 0.5,
          "contour.max_turn_rad = ", max_turn_rad, ": expected 0 < value <= 0.5 [rad]");
}

// ---------------------------------------------------------------------------------------------
// GraphContour: construction

GraphContour::Node GraphContour::node(double x) const {
  const GraphPoint p = shape_->eval(x);
  if (!std::isfinite(p.f) || !std::isfinite(p.df) || !std::isfinite(p.d2f))
    fail("contour shape '", shape_->describe(), "' gives f(", x, ") = ", p.f, ", f' = ", p.df,
         ", f'' = ", p.d2f, ": expected finite values");
  return {x, p.f, p.df, p.d2f};
}

GraphContour::GraphContour(std::shared_ptr<const GraphShape> shape,
                           const GraphContourSettings& settings)
    : shape_(std::move(shape)), settings_(settings) {
  require(shape_ != nullptr, "contour shape = null: expected a GraphShape");
  settings_.validate();
  const double xb = shape_->x_begin(), xe = shape_->x_end();
  require(std::isfinite(xb) && std::isfinite(xe) && xe > xb, "contour shape x range [", xb, ", ",
          xe, "]: expected finite x_begin < x_end [µm]");

  // Start from a few pieces so that the sampled acceptance tests cannot step over a feature.
  constexpr int kStartPieces = 16;
  std::vector<Node> start(kStartPieces + 1);
  scale_um_ = std::max(1.0, xe - xb);
  for (int i = 0; i <= kStartPieces; ++i) {
    const double x = i == kStartPieces ? xe : xb + (xe - xb) * i / kStartPieces;
    start[i] = node(x);
    scale_um_ = std::max(scale_um_, std::abs(start[i].f));
  }
  std::vector<Segment> raw;
  for (int i = 0; i < kStartPieces; ++i) subdivide(start[i], start[i + 1], 0, raw);

  // Merge consecutive collinear straight pieces (the legs of a triangle become one chord each).
  for (const Segment& s : raw) {
    if (!segs_.empty()) {
      Segment& b = segs_.back();
      if (b.kind == Kind::kStraight && s.kind == Kind::kStraight && b.df0 == s.df0 &&
          b.df1 == s.df1 && b.df0 == b.df1) {
        const double x1 = s.x0 + s.dx, y1 = s.y0 + s.dy;
        b.dx = x1 - b.x0;
        b.dy = y1 - b.y0;
        b.inv_len2 = 1.0 / (b.dx * b.dx + b.dy * b.dy);
        b.delta = std::max(b.delta, s.delta);
        continue;
      }
    }
    segs_.push_back(s);
  }
}

void GraphContour::push_segment(const Node& a, const Node& b, Kind kind, double delta, double m2,
                                std::vector<Segment>& out) const {
  require(out.size() < kMaxSegments, "contour shape '", shape_->describe(), "' needs more than ",
          kMaxSegments, " chords: expected a piecewise C^2 graph");
  Segment s;
  s.x0 = a.x;
  s.y0 = a.f;
  s.dx = b.x - a.x;
  s.dy = b.f - a.f;
  s.inv_len2 = 1.0 / (s.dx * s.dx + s.dy * s.dy);
  s.delta = delta;
  s.df0 = a.df;
  s.df1 = b.df;
  s.m2 = m2;
  // f over the segment lies within delta of the chord, hence in [fmin, fmax].
  const double fmin = std::min(a.f, b.f) - delta, fmax = std::max(a.f, b.f) + delta;
  if (kind == Kind::kKink) {
    s.conv_lo = kInf;
    s.conv_hi = -kInf;
  } else if (m2 > 0.0) {
    s.conv_lo = fmax - 0.5 / m2;
    s.conv_hi = fmin + 0.5 / m2;
  } else {
    s.conv_lo = -kInf;
    s.conv_hi = kInf;
  }
  s.kind = kind;
  out.push_back(s);
}

void GraphContour::subdivide(const Node& a, const Node& b, int depth,
                             std::vector<Segment>& out) const {
  const double h = b.x - a.x;
  Node s[kSamplesPerChord + 2];
  s[0] = a;
  s[kSamplesPerChord + 1] = b;
  for (int i = 1; i <= kSamplesPerChord; ++i)
    s[i] = node(a.x + h * static_cast<double>(i) / (kSamplesPerChord + 1));

  double dev = 0.0, m2 = 0.0, turn = 0.0;
  bool straight = true;
  for (int i = 0; i <= kSamplesPerChord + 1; ++i) {
    const double chord = a.f + (b.f - a.f) * ((s[i].x - a.x) / h);
    dev = std::max(dev, std::abs(s[i].f - chord));
    m2 = std::max(m2, std::abs(s[i].d2f));
    straight = straight && s[i].d2f == 0.0 && s[i].df == a.df;
  }
  // A smooth f has |f'(x2) - f'(x1)| <= max|f''| |x2 - x1|: a larger jump hides a corner.
  bool smooth = true;
  double angle[kSamplesPerChord + 2];
  for (int i = 0; i <= kSamplesPerChord + 1; ++i) angle[i] = std::atan(s[i].df);
  for (int i = 0; i <= kSamplesPerChord; ++i) {
    const double jump = std::abs(s[i + 1].df - s[i].df);
    const double allowed = 1.5 * m2 * (s[i + 1].x - s[i].x) + 1e-12 * (1.0 + std::abs(s[i].df));
    smooth = smooth && jump <= allowed;
    turn += std::abs(angle[i + 1] - angle[i]);
  }
  // Interpolation bound: |f - chord| <= h^2/8 max|f''|.
  const double dev_bound = std::max(dev, m2 * h * h / 8.0);
  const double round_off = 1e-12 * scale_um_;

  if (smooth && straight && dev <= round_off) {
    push_segment(a, b, Kind::kStraight, round_off, 0.0, out);
    return;
  }
  const bool tiny = h <= 64.0 * kEps * std::max(std::abs(a.x), std::abs(b.x)) || depth > 200;
  if ((smooth && dev_bound <= settings_.max_deviation_um && turn <= settings_.max_turn_rad) ||
      tiny) {
    push_segment(a, b, Kind::kCurved, 1.5 * dev_bound + round_off, 1.5 * m2, out);
    return;
  }
  if (!smooth && h <= kKinkWidthUm) {
    // Locate the slope discontinuity by bisection down to adjacent doubles; the chord across it
    // is shorter than 1e-12 µm, so the corner point is its start node to round-off.
    Node lo = a, hi = b;
    for (;;) {
      const double xm = 0.5 * (lo.x + hi.x);
      if (!(xm > lo.x && xm < hi.x)) break;
      const Node mid = node(xm);
      if (std::abs(mid.df - lo.df) >= std::abs(hi.df - mid.df))
        hi = mid;
      else
        lo = mid;
    }
    if (lo.x > a.x) subdivide(a, lo, depth + 1, out);
    const double len = std::hypot(hi.x - lo.x, hi.f - lo.f);
    push_segment(lo, hi, Kind::kKink, len + round_off, 0.0, out);
    if (b.x > hi.x) subdivide(hi, b, depth + 1, out);
    return;
  }
  const Node mid = node(0.5 * (a.x + b.x));
  subdivide(a, mid, depth + 1, out);
  subdivide(mid, b, depth + 1, out);
}

std::size_t GraphContour::corner_count() const {
  return static_cast<std::size_t>(std::count_if(
      segs_.begin(), segs_.end(), [](const Segment& s) { return s.kind == Kind::kKink; }));
}

}  // namespace pdilc
