#include "output/animation.hpp"

#include "elements/registry.hpp"
#include "output/files.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <stdexcept>
#include <string_view>

namespace skymbd::output {

namespace detail {

// JSON text of a string; '<' escaped too, so that no name can end the page's <script>
std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += static_cast<char>(c);
    else if (c < 0x20 || c == '<' || c == '>' || c == '&') {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else o += static_cast<char>(c);
  }
  return o + "\"";
}

std::string htmlText(const std::string& s) {
  std::string o;
  for (const char c : s) o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return o;
}

std::string jsonNumber(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", std::isfinite(x) ? x + 0.0 : 0.0);  // (+ 0: no -0)
  return b;
}

namespace {

void base64(const unsigned char* p, std::size_t n, std::string& out) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  out.reserve(out.size() + (n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const std::uint32_t v = (std::uint32_t(p[i]) << 16) | (std::uint32_t(p[i + 1]) << 8) | p[i + 2];
    out += k[v >> 18], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += k[v & 63];
  }
  if (i + 1 == n) {
    const std::uint32_t v = std::uint32_t(p[i]) << 16;
    out += k[v >> 18], out += k[(v >> 12) & 63], out += "==";
  } else if (i + 2 == n) {
    const std::uint32_t v = (std::uint32_t(p[i]) << 16) | (std::uint32_t(p[i + 1]) << 8);
    out += k[v >> 18], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += '=';
  }
}

}  // namespace

std::string base64(const std::vector<float>& v) {
  std::string s;
  base64(reinterpret_cast<const unsigned char*>(v.data()), v.size() * sizeof(float), s);
  return s;
}

// the page with each placeholder replaced where the template has it: found in the template
// first, so that a name holding "{{MODEL_JSON}}" is text, never a place to fill in
std::string fillPage(const char* page_template, const std::vector<std::pair<std::string, std::string>>& fills) {
  const std::string_view tpl = page_template;
  std::vector<std::pair<std::size_t, std::size_t>> at;  // (position in the template, fill)
  for (std::size_t k = 0; k < fills.size(); ++k) {
    const std::size_t p = tpl.find(fills[k].first);
    if (p == std::string_view::npos || tpl.find(fills[k].first, p + 1) != std::string_view::npos)
      throw std::logic_error("animation page: placeholder " + fills[k].first + " not there exactly once");
    at.emplace_back(p, k);
  }
  std::sort(at.begin(), at.end());
  std::string page;
  std::size_t from = 0;
  for (const auto& [p, k] : at) {
    page.append(tpl.substr(from, p - from));
    page += fills[k].second;
    from = p + fills[k].first.size();
  }
  page.append(tpl.substr(from));
  return page;
}

std::vector<int> framesKept(int rows, std::size_t per_frame, std::size_t max_frame_bytes, int& stride) {
  const std::size_t budget = std::max<std::size_t>(max_frame_bytes / std::max<std::size_t>(per_frame, 1), 2);
  stride = static_cast<int>((static_cast<std::size_t>(rows) + budget - 2) / (budget - 1));
  if (stride < 1) stride = 1;
  std::vector<int> keep;
  for (int r = 0; r < rows; r += stride) keep.push_back(r);
  if (keep.back() != rows - 1) keep.push_back(rows - 1);
  return keep;
}

void checkTimes(const ResultTable& result) {
  const std::vector<double>& t = result.columns[0];
  for (int r = 0; r < result.rows(); ++r) {
    if (!std::isfinite(t[r]))
      throw std::invalid_argument(result.where(r) + ": column 't' is empty");
    if (r > 0 && !(t[r] > t[r - 1]))
      throw std::invalid_argument(result.where(r) + ": t = " + jsonNumber(t[r]) +
                                  " does not increase (the previous row has " + jsonNumber(t[r - 1]) + ")");
  }
}

void checkTraceBody(int trace_body, int bodies) {
  if (trace_body < -2 || trace_body >= bodies)
    throw std::invalid_argument("the animation's trace body " + std::to_string(trace_body) + " is not a body of the model (" +
                                std::to_string(bodies) + " bodies: 0 to " + std::to_string(bodies - 1) +
                                "; -1 for none, -2 for the default)");
}

float toFloat(const ResultTable& result, int k, int r) {
  const double x = result.columns[k][r];
  if (std::isfinite(x) && std::abs(x) > static_cast<double>(FLT_MAX)) {
    char b[48];
    std::snprintf(b, sizeof b, "%.6g", x);
    throw std::invalid_argument(result.where(r) + ": column '" + result.names[k] + "' is " + b +
                                ", beyond float32 (3.4e38), which the page holds: it cannot be drawn or plotted");
  }
  return static_cast<float>(x);
}

}  // namespace detail

namespace {

using detail::base64;
using detail::jsonString;
using detail::htmlText;

std::string num(double x) { return detail::jsonNumber(x); }

std::string vec(const Vec2& v) {
  char b[64];
  std::snprintf(b, sizeof b, "[%.17g,%.17g]", v.x(), v.y());
  return b;
}

}  // namespace

Vec2 defaultTracePoint(const Model& model, int body) {
  std::vector<Vec2> pts;  // as the page collects the body's points (bodyPts), its centre included
  const auto see = [&](int b, const Vec2& p) {
    if (b == body) detail::addDistinctPoint(pts, p);
  };
  for (const Joint& j : model.joints) {  // as the page draws: body_i of a line joint carries a line, not a point
    if (j.type == JointType::gear) continue;
    const bool line = j.type == JointType::point_on_line || j.type == JointType::revolute_translational ||
                      j.type == JointType::rack_pinion;
    if (!line) see(j.body_i, j.point_i);
    see(j.body_j, j.point_j);
  }
  for (const Load& l : model.loads)
    if (l.type == LoadType::spring_damper) {
      see(l.body, l.point);
      see(l.body_j, l.point_j);
    }
  return detail::defaultTraceOf(pts);
}

AnimationSummary writeAnimation(const std::string& path, const Model& model, const ResultTable& result,
                                const AnimationOptions& options) {
  if (model.dimension == 3) return writeSpatialAnimation(path, model, result, options);
  const int nb = static_cast<int>(model.bodies.size());
  detail::checkTraceBody(options.trace_body, nb);
  const int rows = result.rows();
  const std::string model_name = model.mark.file.empty() ? model.name : model.mark.file.str();
  if (rows == 0) throw std::invalid_argument(result.path + ": no rows to animate (the run wrote none)");
  const int tc = result.find("t");
  if (tc != 0)
    throw std::invalid_argument(result.header() + ": the first column is '" + (result.names.empty() ? "" : result.names[0]) +
                                "', not t: not a result file of skymbd run");
  std::vector<int> cols(3 * static_cast<std::size_t>(nb));
  int found = 0, missing = -1;  // bodies whose x, y, phi are all there; the first that is not
  std::string missing_column;    // (its first column missing)
  for (int b = 0; b < nb; ++b) {
    bool all = true;
    for (int c = 0; c < 3; ++c) {
      const std::string name = model.bodies[b].name + "." + (c == 0 ? "x" : c == 1 ? "y" : "phi");
      const int k = result.find(name);
      if (k < 0 && all && missing < 0) missing_column = name;
      all = all && k >= 0;
      cols[3 * b + c] = k;
    }
    if (all) ++found;
    else if (missing < 0) missing = b;
  }
  if (missing >= 0) {
    const std::string name = model.bodies[missing].name;
    if (found > 0)  // some of the model's bodies: a run with --bodies
      throw std::invalid_argument(result.header() + ": no columns of body '" + name + "' (" + std::to_string(found) +
                                  " of the model's " + std::to_string(nb) +
                                  " bodies are in the result: written with --bodies?): the animation draws every "
                                  "body; run again without --bodies");
    const bool spatial = result.find(name + ".qw") >= 0;
    throw std::invalid_argument(result.header() + ": no column '" + missing_column + "': the result is not of model " +
                                model_name + (spatial ? " (it is a spatial result: its bodies have a quaternion, not phi)" : "") +
                                " (run it with this model, or give the model the result was made with)");
  }
  const std::vector<double>& t = result.columns[0];
  detail::checkTimes(result);
  for (int r = 0; r < rows; ++r) {
    for (int k : cols)
      if (!std::isfinite(result.columns[k][r]))
        throw std::invalid_argument(result.where(r) + ": column '" + result.names[k] +
                                    "' is empty: a body's position must be in every row");
  }
  AnimationSummary sum;
  sum.rows = rows;
  sum.trace_body = options.trace_body == -2 ? nb - 1 : options.trace_body;
  sum.trace_point = options.trace_body == -2 ? defaultTracePoint(model, nb - 1) : options.trace_point;
  std::vector<std::string> plot = options.plot;
  if (plot.empty() && sum.trace_body >= 0)
    plot = {model.bodies[sum.trace_body].name + ".x", model.bodies[sum.trace_body].name + ".y"};
  std::vector<int> plot_cols;
  for (const std::string& name : plot) plot_cols.push_back(result.require(name));

  // frames: every stride-th row (and the last) within the budget
  const std::vector<int> keep =
      detail::framesKept(rows, 3 * static_cast<std::size_t>(nb) * sizeof(float), options.max_frame_bytes, sum.stride);
  sum.frames = static_cast<int>(keep.size());

  std::vector<float> frames(keep.size() * 3 * static_cast<std::size_t>(nb));
  std::size_t at = 0;
  for (int r : keep)
    for (int k : cols) frames[at++] = detail::toFloat(result, k, r);
  std::vector<float> series(keep.size() * plot_cols.size());
  at = 0;
  for (int k : plot_cols)
    for (int r : keep) series[at++] = detail::toFloat(result, k, r);  // NaN for an empty cell

  // the model as the page reads it (appended piece by piece: "," + std::string makes GCC 12 warn
  // falsely of -Wrestrict)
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
  add({"{\"name\":", jsonString(model.name), ",\"source\":", jsonString(result.path), ",\"bodies\":"});
  std::vector<std::string> body_names;
  for (const Body& b : model.bodies) body_names.push_back(b.name);
  list(body_names);
  js += ",\"joints\":[";
  for (std::size_t k = 0; k < model.joints.size(); ++k) {
    const Joint& j = model.joints[k];
    if (k) js += ',';
    add({"{\"name\":", jsonString(j.name), ",\"type\":", jsonString(elements::jointType(j.type).name), ",\"bi\":",
         std::to_string(j.body_i), ",\"bj\":", std::to_string(j.body_j), ",\"pi\":", vec(j.point_i), ",\"pj\":",
         vec(j.point_j), ",\"ax\":", vec(j.axis_i.normalized()), ",\"ratio\":", num(j.ratio), ",\"radius\":",
         num(j.radius), "}"});
  }
  js += "],\"loads\":[";
  bool first = true;
  for (const Load& l : model.loads) {
    if (l.type != LoadType::spring_damper && l.type != LoadType::rotational_spring_damper) continue;
    if (!first) js += ',';
    first = false;
    add({"{\"name\":", jsonString(l.name), ",\"type\":",
         l.type == LoadType::spring_damper ? "\"spring_damper\"" : "\"rotational_spring_damper\"", ",\"bi\":",
         std::to_string(l.body), ",\"bj\":", std::to_string(l.body_j), ",\"pi\":", vec(l.point), ",\"pj\":",
         vec(l.point_j), "}"});
  }
  js += "],\"times\":[";
  for (std::size_t k = 0; k < keep.size(); ++k) {
    if (k) js += ',';
    js += num(t[keep[k]]);
  }
  js += "],\"series\":";  // the columns plotted, in order (their data in SERIES_B64)
  list(plot);
  js += ",\"trace\":";
  if (sum.trace_body >= 0)
    add({"[", std::to_string(sum.trace_body), ",", num(sum.trace_point.x()), ",", num(sum.trace_point.y()), "]"});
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
  add({",\"note\":", jsonString(note), "}"});

  const std::string page = detail::fillPage(kAnimationPage, {{"{{TITLE}}", "skymbd: " + htmlText(model.name)},
                                     {"{{MODEL_JSON}}", js},
                                     {"{{FRAMES_B64}}", base64(frames)},
                                     {"{{SERIES_B64}}", base64(series)}});
  sum.bytes = page.size();

  try {
    writeFileWhole(path, page, "the animation");
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  return sum;
}

}  // namespace skymbd::output
