#pragma once
// Contour error of a 2-axis stage (paper Sec. II.C): the exact error (distance from the actual
// point to the nearest point of the reference contour, signed by side) and the three estimators
// of eqs. (10)-(15):
//   Koren linear,   eqs. (10)-(11): eps = -sin(theta) e_x + cos(theta) e_y, theta the direction
//                   of the reference motion, from the chord r(k) -> r(k+1);
//   Koren circular, eqs. (10), (12): C_x = sin(theta) - e_x/(2R), C_y = cos(theta) + e_y/(2R),
//                   eps = -C_x e_x + C_y e_y, theta the contour tangent and R = 1/kappa the
//                   signed radius of curvature at the reference point;
//   Yeh and Hsu,    eqs. (13)-(15): eps = <e, n>, n the left normal (14) of the contour tangent
//                   at the reference point (the error vector is eps n).
// Axis errors e = r - p [µm]. Sign: eps > 0 when the actual point lies to the right of the
// direction of travel (n = (-t_y, t_x) is the left normal; see pdilc/geometry/contour_cursor.hpp
// and docs/contour_error.md for the full conventions).
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pdilc/geometry/contour_shape.hpp"
#include "pdilc/geometry/graph_contour.hpp"
#include "pdilc/geometry/polyline_contour.hpp"

namespace pdilc {

// The estimators of eqs. (10)-(15) as the command line names them (cross-coupled learning's
// coupling gains): "linear" (Koren, eq. (11)), "circular" (Koren, eq. (12)), "vector" (Yeh and
// Hsu, eqs. (13)-(15)).
enum class ContourEstimator { koren_linear, koren_circular, yeh_hsu };
// Throws pdilc::Error "OPTION TEXT: expected linear, circular or vector".
ContourEstimator parse_contour_estimator(const std::string& text, const std::string& option);
const char* to_string(ContourEstimator e);

struct ContourRms {
  double exact = 0, koren_linear = 0, koren_circular = 0, yeh_hsu = 0;  // [µm]
};

struct ContourErrors {
  std::vector<double> exact, koren_linear, koren_circular, yeh_hsu;  // [µm] per sample, signed
  // Root mean square of each (0 for an empty series).
  ContourRms rms() const;
};

// Everything that depends on the reference only, precomputed once per trajectory; immutable, so
// many threads can evaluate contour errors against one instance at once (const methods, no
// mutable members, no allocation in exact()/exact_rms()).
class ContourReference {
 public:
  // Graph contour (built-in shapes), traversed in the direction of increasing x. rx, ry: the
  // reference samples [µm] (rx non-decreasing, inside the shape's x range, ry = f(rx)).
  ContourReference(std::shared_ptr<const GraphShape> shape, std::vector<double> rx,
                   std::vector<double> ry);
  // Polyline contour through the reference samples, traversed in sample order; consecutive
  // duplicate points (the stage at rest) are skipped.
  ContourReference(std::vector<double> rx, std::vector<double> ry);

  std::size_t size() const { return rx_.size(); }
  bool is_graph() const { return graph_.has_value(); }
  const std::vector<double>& rx() const { return rx_; }
  const std::vector<double>& ry() const { return ry_; }

  // Exact signed contour error [µm] of the actual points (px[k], py[k]), k < size(), into
  // out[k]. Throws pdilc::Error for null pointers or non-finite actual points.
  void exact(const double* px, const double* py, double* out) const;
  // RMS of the exact contour error [µm], without storing it.
  double exact_rms(const double* px, const double* py) const;
  // Exact error and the three estimators.
  ContourErrors all(const double* px, const double* py) const;
  // The coupling gains of an estimator at every sample: eps(k) = gx(k) ex(k) + gy(k) ey(k) is
  // that estimator's contour error for axis errors e = r - p (the gains cross-coupled control
  // distributes a contour correction with). Koren linear: (-sin theta, cos theta) of the chord
  // (eq. (11)); Koren circular: (-C_x, C_y) of eq. (12), which depend on the errors themselves;
  // Yeh and Hsu: the normal n of eq. (14). ex, ey: the axis errors [µm], or both null for the
  // gains at e = 0 (the reference alone). gx, gy receive size() values each.
  void coupling_gains(ContourEstimator estimator, const double* ex, const double* ey, double* gx,
                      double* gy) const;

 private:
  void precompute_chords();
  void check_actual(const double* px, const double* py) const;

  std::vector<double> rx_, ry_;
  // Per sample: unit chord direction of the reference motion (eq. (11)), unit contour tangent
  // at the reference point (eqs. (12)-(14)) and signed curvature there [1/µm] (eq. (12)).
  std::vector<double> chord_x_, chord_y_, tan_x_, tan_y_, kappa_;
  std::optional<GraphContour> graph_;
  std::optional<PolylineContour> polyline_;
};

}  // namespace pdilc
