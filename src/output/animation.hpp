// The animation of a result: one self-contained HTML page (src/output/animation.html, embedded in
// the program at build time) holding the model's geometry and the bodies' x, y, phi at every
// report time as base64 float32, drawn on a canvas by the page's own script (no network, no
// library). Written by `skymbd animate` and `skymbd run --animate`. A spatial model's page
// (dimension: 3; src/output/animation_spatial.html) holds x, y, z, qw, qx, qy, qz per body and
// frame and draws them in 3-D with three.js, whose source is embedded in the page (Debian's
// libjs-three, read by CMake).
#pragma once

#include "model/model.hpp"
#include "output/csv_reader.hpp"

#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace skymbd::output {

struct AnimationOptions {
  std::vector<std::string> plot;  ///< columns plotted below the mechanism (empty: the traced body's x and y)
  int trace_body = -2;            ///< body whose point is traced; -2: the default (the last body's farthest point)
  Vec2 trace_point = Vec2::Zero();  ///< in the body's frame
  Vec3 trace_point3 = Vec3::Zero();  ///< spatial models: the traced point in the body's frame
  /// The frames' data is kept under this many bytes (float32 x, y, phi per body and frame): a
  /// result with more report times is thinned to every k-th (the last always kept). Spatial:
  /// float32 x, y, z, qw, qx, qy, qz per body and frame.
  std::size_t max_frame_bytes = 12u << 20;
};

struct AnimationSummary {
  int rows = 0;      ///< report times in the result
  int frames = 0;    ///< frames in the page (rows, or fewer when thinned)
  int stride = 1;    ///< every stride-th row kept
  std::size_t bytes = 0;  ///< size of the page
  int trace_body = -1;
  Vec2 trace_point = Vec2::Zero();
  Vec3 trace_point3 = Vec3::Zero();  ///< spatial models
};

/// The body point traced by default, from the points the page draws the body through (its joint
/// and force-element points, each distinct one once, its centre included when a joint is there):
/// with exactly one such point, off the centre (a pendulum's last link, drawn as a rod through the
/// centre to the point mirrored), that point mirrored (its free end); otherwise the point farthest
/// from the centre of mass (the first of equal lengths, in the order of the joints then the
/// spring-dampers); its centre when it has none. The pages list the same point (detail::defaultTraceOf).
Vec2 defaultTracePoint(const Model& model, int body);
/// The same for a spatial model (model.spatial): joint and spring-damper points.
Vec3 defaultTracePoint3(const Model& model, int body);

/// Writes the page for model and its result table to path (written whole, then renamed into
/// place). Throws std::invalid_argument when the result does not belong to the model (a body's
/// x, y or phi column missing), has no rows, its times do not increase, a column to plot is
/// missing, a value drawn or plotted is beyond float32 (|x| > FLT_MAX), options.trace_body is
/// not -2, -1 (none) or a body of the model, or the file cannot be written. A spatial model (dimension: 3) gets the 3-D page
/// (writeSpatialAnimation).
AnimationSummary writeAnimation(const std::string& path, const Model& model, const ResultTable& result,
                                const AnimationOptions& options);

/// The page of a spatial model: as writeAnimation, the columns a body's x, y, z, qw, qx, qy, qz
/// (a quaternion of norm off 1 by more than 1e-3 is refused: not an orientation), the trace
/// options.trace_body and trace_point3. Throws std::invalid_argument as writeAnimation, and for a
/// model that is not spatial (model.dimension != 3).
AnimationSummary writeSpatialAnimation(const std::string& path, const Model& model, const ResultTable& result,
                                       const AnimationOptions& options);

/// The HTML page with its placeholders ({{TITLE}}, {{MODEL_JSON}}, {{FRAMES_B64}}, {{SERIES_B64}}).
extern const char* const kAnimationPage;
/// The spatial page, its placeholders those of kAnimationPage and {{THREE_JS}}.
extern const char* const kAnimationSpatialPage;
/// three.js (three.min.js), embedded in the spatial page, and its revision ("111").
extern const char* const kThreeJs;
extern const char* const kThreeJsRevision;

namespace detail {  // shared by the two pages' writers (animation.cpp, animation_spatial.cpp)
std::string jsonString(const std::string& s);
std::string htmlText(const std::string& s);
std::string jsonNumber(double x);
std::string base64(const std::vector<float>& v);
/// tpl with each placeholder (there exactly once) replaced by its text
std::string fillPage(const char* tpl, const std::vector<std::pair<std::string, std::string>>& fills);
/// The rows kept within max_frame_bytes at per_frame bytes a row: every stride-th and the last.
std::vector<int> framesKept(int rows, std::size_t per_frame, std::size_t max_frame_bytes, int& stride);
/// Checks t: the first column, finite, increasing; throws std::invalid_argument.
void checkTimes(const ResultTable& result);
/// Checks options.trace_body: -2 (the default), -1 (none) or a body (0 to bodies - 1); throws
/// std::invalid_argument.
void checkTraceBody(int trace_body, int bodies);
/// result.columns[k][r] as float32 (NaN and infinities kept); throws std::invalid_argument (the
/// row and column named) for a finite value beyond FLT_MAX, whose cast would be undefined.
float toFloat(const ResultTable& result, int k, int r);

/// Adds p to the points a body is drawn through, as the pages' addPt: once (equal to one there
/// within 1e-12 in every coordinate: not added), in the order seen.
template <class V>
void addDistinctPoint(std::vector<V>& pts, const V& p) {
  for (const V& q : pts) {
    bool same = true;
    for (int k = 0; k < p.size(); ++k) same = same && std::abs(p[k] - q[k]) < 1e-12;
    if (same) return;
  }
  pts.push_back(p);
}
/// The default trace point of a body drawn through pts (defaultTracePoint; the pages'
/// defaultPoint: the same rule, lengths compared squared, summed in the same order).
template <class V>
V defaultTraceOf(const std::vector<V>& pts) {
  const auto norm2 = [](const V& p) {
    double n2 = 0;
    for (int k = 0; k < p.size(); ++k) n2 += p[k] * p[k];
    return n2;
  };
  if (pts.size() == 1 && norm2(pts[0]) > 0) return V(-pts[0]);
  V far = V::Zero();
  double far2 = 0;
  for (const V& p : pts)
    if (norm2(p) > far2) far = p, far2 = norm2(p);  // (strictly: the first of equal lengths)
  return far;
}
}  // namespace detail

}  // namespace skymbd::output
