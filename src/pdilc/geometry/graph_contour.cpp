// GraphContour, queries: the nearest point on the analytic curve (graph_contour.hpp). The
// construction of the chords is in graph_contour_build.cpp.
#include "pdilc/geometry/graph_contour.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "pdilc/base/error.hpp"

namespace pdilc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Newton on g(x) = d/dx |(x, f(x)) - p|^2 / 2 stops when its step is below this [µm]; the
// signed distance, taken by projection on the normal at the last iterate, is then off by at
// most |f''| (1 + f'^2) step^2 / 2 (second order: the tangential offset drops out).
constexpr double kNewtonStepTolUm = 1e-6;

inline void push_history(ContourCursor& cursor, std::size_t segment, double x) {
  cursor.segment = segment;
  cursor.x[2] = cursor.x[1];
  cursor.x[1] = cursor.x[0];
  cursor.x[0] = x;
  cursor.history = std::min(cursor.history + 1, 3);
}

// Extrapolation of the nearest point's x from the last matches (quadratic from three): on a
// smooth path it is off by about the third difference, ~1e-6 µm, and one Newton step is enough.
inline double extrapolate(const ContourCursor& c) {
  switch (c.history) {
    case 3:
      return 3.0 * (c.x[0] - c.x[1]) + c.x[2];
    case 2:
      return 2.0 * c.x[0] - c.x[1];
    default:
      return c.x[0];
  }
}

}  // namespace

double GraphContour::chord_dist2(const Segment& s, double px, double py) const {
  const double wx = px - s.x0, wy = py - s.y0;
  const double t = clamp01((wx * s.dx + wy * s.dy) * s.inv_len2);
  const double ex = wx - t * s.dx, ey = wy - t * s.dy;
  return ex * ex + ey * ey;
}

GraphContour::Candidate GraphContour::end_point(double x, double f, double df, double px,
                                                double py) const {
  // Nearest point at a node that is not the foot of a perpendicular (a contour end, a corner):
  // distance |q - p|, side relative to the tangent (1, f') there.
  const double ux = x - px, uy = f - py;
  const double d2 = ux * ux + uy * uy;
  const double side = uy - ux * df;  // proportional to <q - p, n>
  return {d2, side >= 0.0 ? std::sqrt(d2) : -std::sqrt(d2), x};
}

GraphContour::Candidate GraphContour::refine(std::size_t first, std::size_t last, std::size_t start,
                                             double px, double py) const {
  // Minimises D(x) = |(x, f(x)) - p|^2 over the smooth piece [x_a, x_b] spanned by the chords
  // first..last, on which D is convex (checked by the caller), through the root of
  // g = D'/2 = (x - px) + (f - py) f'.
  const Segment& A = segs_[first];
  const Segment& B = segs_[last];
  const double xa = A.x0, fa = A.y0, xb = B.x0 + B.dx, fb = B.y0 + B.dy;
  const double ga = (xa - px) + (fa - py) * A.df0;
  const double gb = (xb - px) + (fb - py) * B.df1;
  if (ga >= 0.0 && gb <= 0.0) {
    const Candidate ca = end_point(xa, fa, A.df0, px, py);
    const Candidate cb = end_point(xb, fb, B.df1, px, py);
    return ca.dist2 <= cb.dist2 ? ca : cb;
  }
  if (ga >= 0.0) return end_point(xa, fa, A.df0, px, py);
  if (gb <= 0.0) return end_point(xb, fb, B.df1, px, py);

  // Safeguarded Newton from the foot of the perpendicular on the nearest chord, keeping the
  // bracket g(lo) < 0 < g(hi); a step that leaves the bracket is replaced by false position
  // (g is nearly linear: D is convex) alternating with bisection, which guarantees progress.
  const Segment& S = segs_[start];
  double lo = xa, hi = xb, glo = ga, ghi = gb;
  auto false_position = [&] { return lo - glo * (hi - lo) / (ghi - glo); };
  double x = S.x0 + clamp01(((px - S.x0) * S.dx + (py - S.y0) * S.dy) * S.inv_len2) * S.dx;
  if (!(x > lo && x < hi)) x = false_position();
  if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
  Candidate c;
  int fallbacks = 0;
  for (int it = 0; it < 200; ++it) {
    const GraphPoint q = shape_->eval(x);
    const double ux = x - px, uy = q.f - py;
    const double g = ux + uy * q.df;
    const double gp = 1.0 + q.df * q.df + uy * q.d2f;
    // Signed distance by projection on the normal at x: exact at the root, and off by only
    // O(curvature * offset^2) near it.
    c.dist2 = ux * ux + uy * uy;
    c.eps = (uy - ux * q.df) / std::sqrt(1.0 + q.df * q.df);
    c.x = x;
    if (g == 0.0) break;
    if (g < 0.0) {
      lo = x;
      glo = g;
    } else {
      hi = x;
      ghi = g;
    }
    const double step = g / gp;
    // (Tested before the bracket: at the root the step can be below one ulp, x - step == x.)
    if (gp > 0.0 && std::abs(step) <= kNewtonStepTolUm) break;
    // x is a bracket end, so a bracket narrower than the tolerance holds x* within it of x.
    if (hi - lo <= kNewtonStepTolUm) break;
    double xn = x - step;
    if (!(gp > 0.0 && xn > lo && xn < hi)) {
      // Newton left the bracket: the root is likely near the end it aimed at (a foot at a
      // contour end), so probe just inside that end first; then false position / bisection.
      const int k = fallbacks++;
      if (k == 0 && gp > 0.0)
        xn = xn >= hi ? hi - 0.5 * kNewtonStepTolUm : lo + 0.5 * kNewtonStepTolUm;
      else
        xn = k % 2 == 1 ? false_position() : 0.5 * (lo + hi);
      if (!(xn > lo && xn < hi)) xn = 0.5 * (lo + hi);
    }
    x = xn;
  }
  return c;
}

bool GraphContour::newton(double px, double py, double x, double m2, double& eps, double& d,
                          double& xs) const {
  // Newton on g = D'/2 from a predicted x; no bracket (the caller certifies the result). Stops
  // once the projection error |f''| (1 + f'^2) step^2 / 2 is below 1e-12 µm: on a smooth path the
  // prediction is that good and one evaluation suffices.
  const double xb = segs_.front().x0, xe = segs_.back().x0 + segs_.back().dx;
  for (int it = 0; it < 4; ++it) {
    const GraphPoint q = shape_->eval(x);
    const double ux = x - px, uy = q.f - py;
    const double g = ux + uy * q.df;
    const double w = 1.0 + q.df * q.df;
    const double gp = w + uy * q.d2f;
    if (!(gp > 0.0)) return false;
    const double step = g / gp;
    if ((2.0 * std::abs(q.d2f) + m2) * w * step * step <= 2e-12 && std::abs(step) <= 1e-3) {
      // Normal and tangential components of q(x) - p: eps (the signed distance, accurate to
      // second order) and g / |(1, f')|; d = |eps| + |tangential| >= |q(x) - p| bounds the
      // distance from above for the certificate.
      const double iw = 1.0 / std::sqrt(w);
      eps = (uy - ux * q.df) * iw;
      d = std::abs(eps) + std::abs(g) * iw;
      xs = x - step;
      return xs > xb && xs < xe;  // a minimum at a contour end is not a stationary point
    }
    x -= step;
    if (!(x >= xb && x <= xe)) return false;
  }
  return false;
}

bool GraphContour::predicted(double px, double py, std::size_t j, ContourCursor& cursor,
                             double& eps) const {
  // Fast path: Newton on the analytic curve from the extrapolated nearest point, then a
  // certificate that this stationary point is the global minimum: the nearest point q has
  // |q_x - px| <= |q - p| <= d (d the distance found), and D(x) = |(x, f(x)) - p|^2 is convex on
  // [px - d, px + d] when every chord there has conv_lo < py < conv_hi. Returns false when the
  // certificate fails (the caller then searches).
  const Segment& s = segs_[j];
  if (s.kind == Kind::kStraight) {
    // The chord is the curve: project; certified if [px - d, px + d] stays on this chord.
    const double wx = px - s.x0, wy = py - s.y0;
    const double t = (wx * s.dx + wy * s.dy) * s.inv_len2;
    if (t > 0.0 && t < 1.0) {
      const double e = (wx * s.dy - wy * s.dx) * std::sqrt(s.inv_len2);
      const double d = std::abs(e);
      if (s.x0 <= px - d && px + d <= s.x0 + s.dx) {
        eps = e;
        push_history(cursor, j, s.x0 + t * s.dx);
        return true;
      }
    }
  } else if (s.kind == Kind::kKink) {
    return false;
  }
  const double x0 =
      cursor.history > 0
          ? extrapolate(cursor)
          : s.x0 + clamp01(((px - s.x0) * s.dx + (py - s.y0) * s.dy) * s.inv_len2) * s.dx;
  const double xb = segs_.front().x0, xe = segs_.back().x0 + segs_.back().dx;
  double d, xs;
  if (!newton(px, py, std::min(std::max(x0, xb), xe), s.m2, eps, d, xs)) return false;

  // Certificate over [px - d, px + d], d >= |q(x) - p| >= the minimum distance: every chord
  // reaching into it must be convex for this py.
  const double lo = px - d, hi = px + d;
  auto convex = [&](const Segment& c) { return c.conv_lo < py && py < c.conv_hi; };
  if (!convex(s)) return false;
  const std::size_t n = segs_.size();
  std::size_t a = j, b = j;
  while (a > 0 && segs_[a].x0 > lo)
    if (!convex(segs_[--a])) return false;
  while (b + 1 < n && segs_[b].x0 + segs_[b].dx < hi)
    if (!convex(segs_[++b])) return false;
  push_history(cursor, j, xs);
  return true;
}

double GraphContour::signed_distance(double px, double py, ContourCursor& cursor) const {
  double eps;
  const std::size_t n = segs_.size();
  std::size_t j = std::min(cursor.segment, n - 1);
  while (j + 1 < n && segs_[j + 1].x0 <= px) ++j;
  while (j > 0 && segs_[j].x0 > px) --j;
  if (predicted(px, py, j, cursor, eps)) return eps;
  const Candidate c = search(px, py, j);
  push_history(cursor, j, c.x);
  return c.eps;
}

void GraphContour::signed_distances(const double* px, const double* py, std::size_t n,
                                    double* out) const {
  walk_path(*this, px, py, n, [&](std::size_t k, double e) { out[k] = e; });
}

double GraphContour::sum_of_squares(const double* px, const double* py, std::size_t n) const {
  double s = 0.0;
  walk_path(*this, px, py, n, [&](std::size_t, double e) { s += e * e; });
  return s;
}

GraphContour::Candidate GraphContour::search(double px, double py, std::size_t j) const {
  // Full search (corners, beyond a centre of curvature, first sample, jumps of the path).
  const std::size_t n = segs_.size();

  // Upper bound ub on the distance to the curve (chord distance + deviation bound), tightened
  // while scanning outwards from the chord above px. The nearest point q has
  // |q_x - px| <= |q - p| <= ub: only chords reaching into [px - ub, px + ub] can hold it.
  auto bound = [&](std::size_t i) {
    return std::sqrt(chord_dist2(segs_[i], px, py)) + segs_[i].delta;
  };
  double ub = bound(j);
  std::size_t lo = j, hi = j;
  while (lo > 0 && px - segs_[lo].x0 < ub) {
    --lo;
    ub = std::min(ub, bound(lo));
  }
  while (hi + 1 < n && segs_[hi + 1].x0 - px < ub) {
    ++hi;
    ub = std::min(ub, bound(hi));
  }

  // Candidates: chords whose lower bound (distance - deviation) does not exceed ub. Consecutive
  // candidates on one smooth piece are refined together (one Newton solve); corners separate
  // pieces (a corner's chord is shorter than round-off, its end nodes belong to the neighbours).
  const double margin = 1e-12 * scale_um_;
  auto candidate = [&](std::size_t i, double& c) {
    if (segs_[i].kind == Kind::kKink) return false;
    c = std::sqrt(chord_dist2(segs_[i], px, py));
    return c - segs_[i].delta <= ub + margin;
  };
  Candidate best{kInf, 0.0, px};
  for (std::size_t i = lo; i <= hi; ++i) {
    double c;
    if (!candidate(i, c)) continue;
    const std::size_t first = i;
    std::size_t start = i;
    double cmin = c;
    while (i + 1 <= hi && candidate(i + 1, c)) {
      ++i;
      if (c < cmin) {
        cmin = c;
        start = i;
      }
    }
    const std::size_t last = i;
    bool straight = true, convex = true;
    for (std::size_t k = first; k <= last; ++k) {
      const Segment& s = segs_[k];
      straight = straight && s.kind == Kind::kStraight;
      convex = convex && s.conv_lo < py && py < s.conv_hi;
    }
    Candidate cand;
    if (straight) {
      // Collinear straight chords are the curve itself: project on the nearest one.
      const Segment& s = segs_[start];
      const double wx = px - s.x0, wy = py - s.y0;
      const double t = (wx * s.dx + wy * s.dy) * s.inv_len2;
      if (t <= 0.0)
        cand = end_point(s.x0, s.y0, s.df0, px, py);
      else if (t >= 1.0)
        cand = end_point(s.x0 + s.dx, s.y0 + s.dy, s.df1, px, py);
      else {
        const double eps = (wx * s.dy - wy * s.dx) * std::sqrt(s.inv_len2);
        cand = {eps * eps, eps, s.x0 + t * s.dx};
      }
    } else if (convex) {
      cand = refine(first, last, start, px, py);
    } else {
      // p beyond a centre of curvature: D may have several minima on the piece; refine each
      // chord on its own.
      cand.dist2 = kInf;
      for (std::size_t k = first; k <= last; ++k) {
        const Candidate ck = refine(k, k, k, px, py);
        if (ck.dist2 < cand.dist2) cand = ck;
      }
    }
    if (cand.dist2 < best.dist2) best = cand;
  }
  return best;
}

}  // namespace pdilc
