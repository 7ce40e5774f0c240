// The animation page of a spatial model (dimension: 3): src/output/animation_spatial.html with
// three.js embedded (animation_spatial_page.cpp.in), the bodies' x, y, z, qw, qx, qy, qz at every
// kept report time as base64 float32, the model's joints and spring-dampers as JSON.
#include "output/animation.hpp"

#include "output/files.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <iterator>
#include <stdexcept>
#include <string_view>

namespace skymbd::output {

namespace {

using detail::jsonNumber;
using detail::jsonString;

// the page's names of the joint types, in JointType3's order (distance its last value)
constexpr const char* kJointNames[] = {"spherical", "revolute", "universal", "cylindrical", "translational", "fixed", "distance"};
static_assert(std::size(kJointNames) == static_cast<std::size_t>(JointType3::distance) + 1,
              "one name in kJointNames per JointType3 value");
// every JointType3 value, so that -Wswitch (in -Wall) names one added to the enum after distance
// (then the static_assert above must count to it, and kJointNames name it)
[[maybe_unused]] constexpr bool isJointType3(JointType3 t) {
  switch (t) {
    case JointType3::spherical:
    case JointType3::revolute:
    case JointType3::universal:
    case JointType3::cylindrical:
    case JointType3::translational:
    case JointType3::fixed:
    case JointType3::distance:
      return true;
  }
  return false;
}
const char* const kQuantities[] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
constexpr int kPerBody = 7;

// (snprintf: "[" + std::string makes GCC 12 warn falsely of -Wrestrict)
std::string vec3(const Vec3& v) {
  char b[96];
  const auto f = [](double x) { return std::isfinite(x) ? x + 0.0 : 0.0; };  // (+ 0: no -0)
  std::snprintf(b, sizeof b, "[%.17g,%.17g,%.17g]", f(v.x()), f(v.y()), f(v.z()));
  return b;
}

Vec3 unitOr(const Vec3& v, const Vec3& fallback) {
  const double n = v.norm();
  return n > 0 && std::isfinite(n) ? Vec3(v / n) : fallback;
}

}  // namespace

Vec3 defaultTracePoint3(const Model& model, int body) {
  const SpatialModel& sm = model.spatial;
  std::vector<Vec3> pts;  // as the page collects the body's points (bodyPts), its centre included
  const auto see = [&](int b, const Vec3& p) {
    if (b == body) detail::addDistinctPoint(pts, p);
  };
  for (const Joint3& j : sm.joints) {
    see(j.body_i, j.geometry.point_i);
    see(j.body_j, j.geometry.point_j);
  }
  for (const Load3& l : sm.loads)
    if (l.type == LoadType3::spring_damper) {
      see(l.body, l.point);
      see(l.body_j, l.point_j);
    }
  return detail::defaultTraceOf(pts);
}

AnimationSummary writeSpatialAnimation(const std::string& path, const Model& model, const ResultTable& result,
                                       const AnimationOptions& options) {
  if (model.dimension != 3)
    throw std::invalid_argument("the spatial animation of model " + model.name + ", which is not spatial (dimension " +
                                std::to_string(model.dimension) + ", not 3)");
  const SpatialModel& sm = model.spatial;
  const int nb = static_cast<int>(sm.bodies.size());
  detail::checkTraceBody(options.trace_body, nb);
  const int rows = result.rows();
  const std::string model_name = model.mark.file.empty() ? model.name : model.mark.file.str();
  if (rows == 0) throw std::invalid_argument(result.path + ": no rows to animate (the run wrote none)");
  if (result.find("t") != 0)
    throw std::invalid_argument(result.header() + ": the first column is '" + (result.names.empty() ? "" : result.names[0]) +
                                "', not t: not a result file of skymbd run");
  // each body's 7 columns; the first body (and its first column) without them
  std::vector<int> cols(kPerBody * static_cast<std::size_t>(nb));
  int found = 0, missing = -1;
  std::string missing_column;
  for (int b = 0; b < nb; ++b) {
    bool all = true;
    for (int c = 0; c < kPerBody; ++c) {
      const std::string name = sm.bodies[b].name + "." + kQuantities[c];
      const int k = result.find(name);
      if (k < 0 && all && missing < 0) missing_column = name;
      all = all && k >= 0;
      cols[kPerBody * b + c] = k;
    }
    if (all) ++found;
    else if (missing < 0) missing = b;
  }
  if (missing >= 0) {
    const std::string name = sm.bodies[missing].name;
    if (found > 0)  // some of the model's bodies: a run with --bodies
      throw std::invalid_argument(result.header() + ": no columns of body '" + name + "' (" + std::to_string(found) +
                                  " of the model's " + std::to_string(nb) +
                                  " bodies are in the result: written with --bodies?): the animation draws every "
                                  "body; run again without --bodies");
    const bool planar = result.find(name + ".phi") >= 0;
    throw std::invalid_argument(result.header() + ": no column '" + missing_column + "': the result is not of model " +
                                model_name + (planar ? " (it is a planar result: its bodies have phi, not a quaternion)" : "") +
                                " (run it with this model, or give the model the result was made with)");
  }
  detail::checkTimes(result);
  for (int r = 0; r < rows; ++r) {
    for (int k : cols)
      if (!std::isfinite(result.columns[k][r]))
        throw std::invalid_argument(result.where(r) + ": column '" + result.names[k] +
                                    "' is empty: a body's position and orientation must be in every row");
    for (int b = 0; b < nb; ++b) {
      double n2 = 0;
      for (int c = 3; c < kPerBody; ++c) n2 += result.columns[cols[kPerBody * b + c]][r] * result.columns[cols[kPerBody * b + c]][r];
      if (!(std::abs(std::sqrt(n2) - 1.0) <= 1e-3)) {
        char norm[32];
        std::snprintf(norm, sizeof norm, "%.6g", std::sqrt(n2));
        throw std::invalid_argument(result.where(r) + ": the quaternion of body '" + sm.bodies[b].name + "' (" +
                                    sm.bodies[b].name + ".qw ... .qz) has norm " + norm + ", not 1: not an orientation");
      }
    }
  }

  AnimationSummary sum;
  sum.rows = rows;
  sum.trace_body = options.trace_body == -2 ? nb - 1 : options.trace_body;
  sum.trace_point3 = options.trace_body == -2 ? defaultTracePoint3(model, nb - 1) : options.trace_point3;
  std::vector<std::string> plot = options.plot;
  if (plot.empty() && sum.trace_body >= 0) {
    const std::string& b = sm.bodies[sum.trace_body].name;
    plot = {b + ".x", b + ".y", b + ".z"};
  }
  std::vector<int> plot_cols;
  for (const std::string& name : plot) plot_cols.push_back(result.require(name));

  const std::vector<int> keep =
      detail::framesKept(rows, kPerBody * static_cast<std::size_t>(nb) * sizeof(float), options.max_frame_bytes, sum.stride);
  sum.frames = static_cast<int>(keep.size());
  std::vector<float> frames(keep.size() * kPerBody * static_cast<std::size_t>(nb));
  std::size_t at = 0;
  for (int r : keep)
    for (int k : cols) frames[at++] = detail::toFloat(result, k, r);
  std::vector<float> series(keep.size() * plot_cols.size());
  at = 0;
  for (int k : plot_cols)
    for (int r : keep) series[at++] = detail::toFloat(result, k, r);  // NaN for an empty cell

  // the model as the page reads it
  std::string js;
  const auto add = [&js](std::initializer_list<std::string_view> parts) {
    for (const std::string_view p : parts) js += p;
  };
  const auto list = [&](const std::vector<std::string>& names) {
    js += '[';
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (k) js += ',';
      js += jsonString(names[k]);
    }
    js += ']';
  };
  add({"{\"name\":", jsonString(model.name), ",\"source\":", jsonString(result.path), ",\"dimension\":3,\"gravity\":",
       vec3(sm.gravity), ",\"bodies\":"});
  std::vector<std::string> body_names;
  for (const Body3& b : sm.bodies) body_names.push_back(b.name);
  list(body_names);
  js += ",\"joints\":[";
  for (std::size_t k = 0; k < sm.joints.size(); ++k) {
    const Joint3& j = sm.joints[k];
    const JointGeometry3& g = j.geometry;
    if (k) js += ',';
    add({"{\"name\":", jsonString(j.name), ",\"type\":\"", kJointNames[static_cast<int>(j.type)], "\",\"bi\":",
         std::to_string(j.body_i), ",\"bj\":", std::to_string(j.body_j), ",\"pi\":", vec3(g.point_i), ",\"pj\":",
         vec3(g.point_j), ",\"ai\":", vec3(unitOr(g.axis_i, Vec3::UnitZ())), ",\"aj\":",
         vec3(unitOr(g.axis_j, Vec3::UnitZ())), ",\"distance\":", jsonNumber(g.distance), "}"});
  }
  js += "],\"loads\":[";
  bool first = true;
  for (const Load3& l : sm.loads) {
    if (l.type != LoadType3::spring_damper && l.type != LoadType3::rotational_spring_damper) continue;
    if (!first) js += ',';
    first = false;
    if (l.type == LoadType3::spring_damper)
      add({"{\"name\":", jsonString(l.name), ",\"type\":\"spring_damper\",\"bi\":", std::to_string(l.body), ",\"bj\":",
           std::to_string(l.body_j), ",\"pi\":", vec3(l.point), ",\"pj\":", vec3(l.point_j), "}"});
    else
      add({"{\"name\":", jsonString(l.name), ",\"type\":\"rotational_spring_damper\",\"joint\":", std::to_string(l.joint), "}"});
  }
  js += "],\"times\":[";
  for (std::size_t k = 0; k < keep.size(); ++k) {
    if (k) js += ',';
    js += jsonNumber(result.columns[0][keep[k]]);
  }
  js += "],\"series\":";
  list(plot);
  js += ",\"trace\":";
  if (sum.trace_body >= 0)
    add({"[", std::to_string(sum.trace_body), ",", jsonNumber(sum.trace_point3.x()), ",", jsonNumber(sum.trace_point3.y()),
         ",", jsonNumber(sum.trace_point3.z()), "]"});
  else
    js += "null";
  std::string note;
  if (sum.stride > 1) {
    char b[240];
    std::snprintf(b, sizeof b,
                  "every %dth of the result's %d report times is shown (the page keeps its data under %zu MB); the "
                  "motion between them is interpolated",
                  sum.stride, rows, options.max_frame_bytes >> 20);
    note = b;
  }
  add({",\"note\":", jsonString(note), ",\"three\":", jsonString(kThreeJsRevision), "}"});

  const std::string page = detail::fillPage(kAnimationSpatialPage, {{"{{TITLE}}", "skymbd: " + detail::htmlText(model.name)},
                                                                    {"{{MODEL_JSON}}", js},
                                                                    {"{{FRAMES_B64}}", detail::base64(frames)},
                                                                    {"{{SERIES_B64}}", detail::base64(series)},
                                                                    {"{{THREE_JS}}", kThreeJs}});
  sum.bytes = page.size();
  try {
    writeFileWhole(path, page, "the animation");
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  return sum;
}

}  // namespace skymbd::output
