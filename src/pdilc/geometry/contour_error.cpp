#include "pdilc/geometry/contour_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "pdilc/base/enum_names.hpp"
#include "pdilc/base/error.hpp"

namespace pdilc {
namespace {

constexpr EnumName<ContourEstimator> kEstimatorNames[] = {
    {ContourEstimator::koren_linear, "linear"},
    {ContourEstimator::koren_circular, "circular"},
    {ContourEstimator::yeh_hsu, "vector"}};

double rms_of(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

void check_samples(const std::vector<double>& rx, const std::vector<double>& ry) {
  require(rx.size() == ry.size(), "contour reference: rx has ", rx.size(), " samples but ry has ",
          ry.size(), ": expected equal sizes");
  require(rx.size() >= 2, "contour reference: rx has ", rx.size(),
          " sample(s): expected >= 2 samples");
  for (std::size_t k = 0; k < rx.size(); ++k) {
    if (!std::isfinite(rx[k]))
      fail("contour reference: rx[", k, "] = ", rx[k], ": expected a finite number [µm]");
    if (!std::isfinite(ry[k]))
      fail("contour reference: ry[", k, "] = ", ry[k], ": expected a finite number [µm]");
  }
}

inline bool moves(double x0, double y0, double x1, double y1) {
  const double dx = x1 - x0, dy = y1 - y0;
  return dx * dx + dy * dy > 0.0;  // the same test PolylineContour uses to skip duplicates
}

}  // namespace

ContourEstimator parse_contour_estimator(const std::string& text, const std::string& option) {
  return enum_from_name(kEstimatorNames, text, option);
}

const char* to_string(ContourEstimator e) { return enum_name(kEstimatorNames, e); }

ContourRms ContourErrors::rms() const {
  return {rms_of(exact), rms_of(koren_linear), rms_of(koren_circular), rms_of(yeh_hsu)};
}

ContourReference::ContourReference(std::shared_ptr<const GraphShape> shape, std::vector<double> rx,
                                   std::vector<double> ry)
    : rx_(std::move(rx)), ry_(std::move(ry)) {
  require(shape != nullptr, "contour reference: shape = null: expected a GraphShape");
  check_samples(rx_, ry_);
  const std::size_t n = rx_.size();
  for (std::size_t k = 1; k < n; ++k)
    if (rx_[k] < rx_[k - 1])
      fail("contour reference: rx[", k, "] = ", rx_[k], " < rx[", k - 1, "] = ", rx_[k - 1],
           ": expected rx non-decreasing for a graph contour (traversed in increasing x)");
  graph_.emplace(shape);

  // The reference must lie on the contour: a mismatched shape would make every estimator and
  // the exact error meaningless. Tolerance: 1e-6 of the contour's size (CSV round-off).
  const double xb = shape->x_begin(), xe = shape->x_end();
  double extent = std::max(1.0, xe - xb);
  for (double y : ry_) extent = std::max(extent, std::abs(y));
  const double tol = 1e-6 * extent;
  tan_x_.resize(n);
  tan_y_.resize(n);
  kappa_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (rx_[k] < xb - tol || rx_[k] > xe + tol)
      fail("contour reference: rx[", k, "] = ", rx_[k], ": outside the x range [", xb, ", ", xe,
           "] of the contour (", shape->describe(), ")");
    const GraphPoint q = shape->eval(rx_[k]);
    if (!(std::abs(ry_[k] - q.f) <= tol))
      fail("contour reference: ry[", k, "] = ", ry_[k], " but the contour (", shape->describe(),
           ") gives f(rx[", k, "] = ", rx_[k], ") = ", q.f,
           ": expected the reference on the contour (tolerance ", tol, " µm)");
    // Tangent from the functional relationship y = f(x) (eq. (13)): t ~ (1, f'); curvature
    // kappa = f'' / (1 + f'^2)^(3/2), > 0 when the contour turns left.
    const double w = 1.0 + q.df * q.df;
    const double il = 1.0 / std::sqrt(w);
    tan_x_[k] = il;
    tan_y_[k] = q.df * il;
    kappa_[k] = q.d2f * il / w;
  }
  precompute_chords();
}

ContourReference::ContourReference(std::vector<double> rx, std::vector<double> ry)
    : rx_(std::move(rx)), ry_(std::move(ry)) {
  check_samples(rx_, ry_);
  const std::size_t n = rx_.size();
  bool any = false;
  for (std::size_t k = 1; k < n && !any; ++k) any = moves(rx_[0], ry_[0], rx_[k], ry_[k]);
  require(any, "contour reference: all ", n,
          " points (rx, ry) coincide: expected a polyline with at least one segment of "
          "non-zero length");
  polyline_.emplace(rx_.data(), ry_.data(), n);
  const PolylineContour& pl = *polyline_;
  const std::size_t nv = pl.vertex_count();

  // Vertex of each sample (duplicates share one).
  std::vector<std::size_t> vertex(n);
  std::size_t v = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if (moves(pl.vertex_x(v), pl.vertex_y(v), rx_[k], ry_[k])) ++v;
    vertex[k] = v;
  }
  require(v + 1 == nv, "contour reference: internal error: ", v + 1, " vertices instead of ", nv);

  // Tangent at a vertex: direction of the neighbouring distinct points (one-sided at the ends).
  // Curvature: Menger curvature of the circle through three consecutive distinct points
  // (the nearest triple at the ends), 0 where they are collinear.
  std::vector<double> vtx(nv), vty(nv), vk(nv, 0.0);
  for (std::size_t i = 0; i < nv; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == nv ? i : i + 1;
    const double dx = pl.vertex_x(b) - pl.vertex_x(a), dy = pl.vertex_y(b) - pl.vertex_y(a);
    const double len = std::sqrt(dx * dx + dy * dy);
    if (len > 0.0) {
      vtx[i] = dx / len;
      vty[i] = dy / len;
    } else {  // reversal (V_{i-1} = V_{i+1}): the incoming direction
      const double ix = pl.vertex_x(i) - pl.vertex_x(a), iy = pl.vertex_y(i) - pl.vertex_y(a);
      const double il = std::sqrt(ix * ix + iy * iy);
      vtx[i] = ix / il;
      vty[i] = iy / il;
    }
    if (nv >= 3) {
      const std::size_t c = std::min(std::max<std::size_t>(i, 1), nv - 2);
      const double ax = pl.vertex_x(c) - pl.vertex_x(c - 1),
                   ay = pl.vertex_y(c) - pl.vertex_y(c - 1);
      const double bx = pl.vertex_x(c + 1) - pl.vertex_x(c),
                   by = pl.vertex_y(c + 1) - pl.vertex_y(c);
      const double cx = ax + bx, cy = ay + by;
      const double den = std::sqrt((ax * ax + ay * ay) * (bx * bx + by * by) * (cx * cx + cy * cy));
      vk[i] = den > 0.0 ? 2.0 * (ax * by - ay * bx) / den : 0.0;
    }
  }
  tan_x_.resize(n);
  tan_y_.resize(n);
  kappa_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    tan_x_[k] = vtx[vertex[k]];
    tan_y_[k] = vty[vertex[k]];
    kappa_[k] = vk[vertex[k]];
  }
  precompute_chords();
}

void ContourReference::precompute_chords() {
  // Direction of the reference motion for Koren's linear estimator (eq. (11)): the chord
  // r(k) -> r(k+1). Where the reference does not move, the nearest moving chord in sample
  // count (ties: the later one), i.e. the first moving chord before motion starts and the last
  // after it ends. A reference that never moves falls back to the contour tangent.
  const std::size_t n = rx_.size();
  const std::size_t none = n;
  std::vector<std::size_t> next(n, none), prev(n, none);
  for (std::size_t k = n - 1; k-- > 0;)
    next[k] = moves(rx_[k], ry_[k], rx_[k + 1], ry_[k + 1]) ? k : next[k + 1];
  for (std::size_t k = 1; k < n; ++k)
    prev[k] = moves(rx_[k - 1], ry_[k - 1], rx_[k], ry_[k]) ? k - 1 : prev[k - 1];
  chord_x_.resize(n);
  chord_y_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t m = next[k];
    if (prev[k] != none && (m == none || k - prev[k] < m - k)) m = prev[k];
    if (m == none) {
      chord_x_[k] = tan_x_[k];
      chord_y_[k] = tan_y_[k];
      continue;
    }
    const double dx = rx_[m + 1] - rx_[m], dy = ry_[m + 1] - ry_[m];
    const double len = std::sqrt(dx * dx + dy * dy);
    chord_x_[k] = dx / len;
    chord_y_[k] = dy / len;
  }
}

void ContourReference::check_actual(const double* px, const double* py) const {
  require(px != nullptr, "contour error: px = null: expected ", size(), " samples");
  require(py != nullptr, "contour error: py = null: expected ", size(), " samples");
  // One branch-free pass (NaN fails the comparison); the slow pass only names the culprit.
  constexpr double kMax = std::numeric_limits<double>::max();
  bool finite = true;
  for (std::size_t k = 0; k < size(); ++k)
    finite = finite & (std::abs(px[k]) <= kMax) & (std::abs(py[k]) <= kMax);
  if (finite) return;
  for (std::size_t k = 0; k < size(); ++k) {
    if (!std::isfinite(px[k]))
      fail("contour error: px[", k, "] = ", px[k], ": expected a finite number [µm]");
    if (!std::isfinite(py[k]))
      fail("contour error: py[", k, "] = ", py[k], ": expected a finite number [µm]");
  }
}

void ContourReference::exact(const double* px, const double* py, double* out) const {
  require(out != nullptr, "contour error: out = null: expected room for ", size(), " samples");
  check_actual(px, py);
  if (graph_)
    graph_->signed_distances(px, py, size(), out);
  else
    polyline_->signed_distances(px, py, size(), out);
}

double ContourReference::exact_rms(const double* px, const double* py) const {
  check_actual(px, py);
  const double s =
      graph_ ? graph_->sum_of_squares(px, py, size()) : polyline_->sum_of_squares(px, py, size());
  return std::sqrt(s / static_cast<double>(size()));
}

void ContourReference::coupling_gains(ContourEstimator est, const double* ex, const double* ey,
                                      double* gx, double* gy) const {
  require((ex == nullptr) == (ey == nullptr),
          "coupling gains: ex and ey must both be given or both "
          "be null");
  require(gx != nullptr && gy != nullptr, "coupling gains: gx, gy = null: expected room for ",
          size(), " samples");
  const std::size_t n = size();
  switch (est) {
    case ContourEstimator::koren_linear:
      // Koren, linear contour (eqs. (10)-(11)), theta from the chord of the reference motion.
      for (std::size_t k = 0; k < n; ++k) gx[k] = -chord_y_[k], gy[k] = chord_x_[k];
      return;
    case ContourEstimator::koren_circular:
      // Koren, circular approximation (eqs. (10), (12)) with 1/R = kappa (no division: kappa = 0
      // is the linear case): eps = -C_x e_x + C_y e_y, C_x = sin - e_x kappa/2,
      // C_y = cos + e_y kappa/2, sin and cos of the contour tangent at r(k).
      for (std::size_t k = 0; k < n; ++k) {
        const double hx = ex ? 0.5 * ex[k] * kappa_[k] : 0.0;
        const double hy = ey ? 0.5 * ey[k] * kappa_[k] : 0.0;
        gx[k] = -(tan_y_[k] - hx);
        gy[k] = tan_x_[k] + hy;
      }
      return;
    case ContourEstimator::yeh_hsu:
      // Yeh and Hsu error vector (eqs. (13)-(15)): eps = <e, n>, n = (-t_y, t_x).
      for (std::size_t k = 0; k < n; ++k) gx[k] = -tan_y_[k], gy[k] = tan_x_[k];
      return;
  }
}

ContourErrors ContourReference::all(const double* px, const double* py) const {
  const std::size_t n = size();
  ContourErrors out;
  out.exact.resize(n);
  exact(px, py, out.exact.data());
  std::vector<double> ex(n), ey(n), gx(n), gy(n);
  for (std::size_t k = 0; k < n; ++k) ex[k] = rx_[k] - px[k], ey[k] = ry_[k] - py[k];  // e = r - p
  const auto estimate = [&](ContourEstimator est, std::vector<double>& eps) {
    coupling_gains(est, ex.data(), ey.data(), gx.data(), gy.data());
    eps.resize(n);
    for (std::size_t k = 0; k < n; ++k) eps[k] = gx[k] * ex[k] + gy[k] * ey[k];
  };
  estimate(ContourEstimator::koren_linear, out.koren_linear);
  estimate(ContourEstimator::koren_circular, out.koren_circular);
  estimate(ContourEstimator::yeh_hsu, out.yeh_hsu);
  return out;
}

}  // namespace pdilc
