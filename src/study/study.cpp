#include "study/study.hpp"

#include "analysis/redundancy.hpp"
#include "analysis/simulation.hpp"
#include "io/model_io.hpp"
#include "model/text.hpp"
#include "output/result_writer.hpp"
#include "solvers/linear_solver.hpp"
#include "solvers/partitioned.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>

namespace skymbd::study {

namespace {

constexpr const char* kTopKeys[] = {"model", "design", "parameters", "runs", "samples", "seed", "outputs", "simulation"};

std::string shown(const std::string& s) { return printable(s, 60); }
std::string oneLine(const std::string& s) { return printable(s, std::string::npos, true); }

const char* kindOf(const YAML::Node& n) {
  if (n.IsMap()) return "a mapping";
  if (n.IsSequence()) return "a list";
  if (n.IsNull()) return "nothing";
  return "a single value";
}

std::string fmt17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
// the shortest text that reads back as v (a parameter's value: -9.81, not -9.8100000000000005)
std::string shortest(double v) {
  char b[40];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

// a plain decimal number of a YAML scalar (the model reader's rule), or nothing
bool plainNumber(const YAML::Node& n, double& v) {
  if (!n.IsScalar() || n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str") return false;
  const std::string& t = n.Scalar();
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e && b != e && std::isfinite(v);
}

// the study file's reader: every error "file:line:col: message" at its node
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  SourceMark markOf(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return {file_, m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1};
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& msg) const { throw ModelError(markOf(n), oneLine(msg)); }
  [[noreturn]] void failAt(const SourceMark& m, const std::string& msg) const { throw ModelError(m, oneLine(msg)); }
  // where a value is, or its key when the value is empty
  YAML::Node at(const YAML::Node& map, const char* key) const {
    const YAML::Node n = map[key];
    if (n && !n.IsNull()) return n;
    for (const auto& kv : map)
      if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.first;
    return map;
  }
  void checkKeys(const YAML::Node& map, const std::string& what, const std::vector<std::string>& keys) const {
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, what + ": a field name must be a plain word, got " + kindOf(kv.first));
      const std::string k = kv.first.Scalar();
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) {
        std::string list;
        for (const std::string& s : keys) list += (list.empty() ? "" : ", ") + s;
        fail(kv.first, what + ": unknown field '" + shown(k) + "' (expected one of: " + list + ")");
      }
      if (!seen.insert(k).second) fail(kv.first, what + ": field '" + k + "' is given twice");
    }
  }
  double number(const YAML::Node& n, const std::string& what) const {
    if (!n || n.IsNull()) fail(n, what + " has no value (a number is expected)");
    if (!n.IsScalar()) fail(n, what + " must be a number, got " + kindOf(n));
    double v = 0.0;
    if (!plainNumber(n, v)) fail(n, what + " must be a finite plain number, got '" + shown(n.Scalar()) + "'");
    return v;
  }
  std::size_t count(const YAML::Node& n, const std::string& what, std::size_t max) const {
    if (!n || !n.IsScalar() || n.Tag() == "!") fail(n, what + " must be a whole number from 1 to " + std::to_string(max));
    const std::string& t = n.Scalar();
    unsigned long long v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec == std::errc::result_out_of_range || (r.ec == std::errc() && r.ptr == t.data() + t.size() && v > max))
      fail(n, what + " must be at most " + std::to_string(max) + ", got '" + shown(t) + "'");
    if (r.ec != std::errc() || r.ptr != t.data() + t.size() || t.empty() || v < 1)
      fail(n, what + " must be a whole number from 1 to " + std::to_string(max) + ", got '" + shown(t) + "'");
    return static_cast<std::size_t>(v);
  }
  std::string text(const YAML::Node& n, const std::string& what) const {
    if (!n || !n.IsScalar() || n.Scalar().empty()) fail(n, what + " must be a non-empty text, got " + kindOf(n));
    return n.Scalar();
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// the path's steps: "joints.B.point_i[0]" -> B, point_i, [0]; the kinds of the words (a key or
// an element's name) are set when the path is resolved in the base document
std::vector<PathStep> splitPath(const std::string& path, std::string& error) {
  std::vector<PathStep> steps;
  std::size_t i = 0;
  const std::size_t n = path.size();
  if (n == 0) {
    error = "the path is empty";
    return steps;
  }
  while (i < n) {
    std::size_t j = i;
    while (j < n && path[j] != '.' && path[j] != '[') ++j;
    if (j == i) {
      error = "the path '" + shown(path) + "' has an empty part";
      return {};
    }
    steps.push_back({PathStep::key, path.substr(i, j - i), 0});
    while (j < n && path[j] == '[') {
      const std::size_t close = path.find(']', j);
      std::size_t v = 0;
      const auto r = close == std::string::npos ? std::from_chars_result{nullptr, std::errc::invalid_argument}
                                                : std::from_chars(path.data() + j + 1, path.data() + close, v);
      if (close == std::string::npos || close == j + 1 || r.ec != std::errc() || r.ptr != path.data() + close) {
        error = "the path '" + shown(path) + "' has a bad index (write [0], [1], ...)";
        return {};
      }
      steps.push_back({PathStep::index, {}, v});
      j = close + 1;
    }
    if (j < n) {
      if (path[j] != '.' || j + 1 == n) {
        error = "the path '" + shown(path) + "' must be words separated by '.', with [index] after a word";
        return {};
      }
      ++j;
    }
    i = j;
  }
  return steps;
}

// the node a resolved path names in a document, rebound step by step (Node::reset: assignment
// would write into the node); empty error when it is found
YAML::Node follow(const YAML::Node& root, std::vector<PathStep>& steps, std::string& error, bool resolve) {
  YAML::Node cur;
  cur.reset(root);
  std::string where;
  for (PathStep& s : steps) {
    const std::string here = where.empty() ? std::string("the model") : "'" + where + "'";
    if (s.kind == PathStep::index) {
      if (!cur.IsSequence() || s.at >= cur.size()) {
        error = here + " has no element [" + std::to_string(s.at) + "]" +
                (cur.IsSequence() ? " (it has " + std::to_string(cur.size()) + ")" : std::string(" (it is not a list)"));
        return {};
      }
      YAML::Node next = cur[s.at];
      cur.reset(next);
      where += "[" + std::to_string(s.at) + "]";
      continue;
    }
    if (resolve) s.kind = cur.IsSequence() ? PathStep::name : PathStep::key;
    if (s.kind == PathStep::name) {
      if (!cur.IsSequence()) {
        error = here + " is not a list of elements";
        return {};
      }
      YAML::Node found;
      bool ok = false;
      for (std::size_t k = 0; k < cur.size() && !ok; ++k) {
        YAML::Node el = cur[k];
        if (!el.IsMap()) continue;
        const YAML::Node& cel = el;
        const YAML::Node nm = cel["name"];
        if (nm && nm.IsScalar() && nm.Scalar() == s.text) {
          found.reset(el);
          ok = true;
        }
      }
      if (!ok) {
        error = here + " has no element named '" + shown(s.text) + "'";
        return {};
      }
      cur.reset(found);
    } else {
      if (!cur.IsMap()) {
        error = here + " has no field '" + shown(s.text) + "' (it is " + kindOf(cur) + ")";
        return {};
      }
      const YAML::Node& cm = cur;
      if (!cm[s.text]) {
        error = here + " has no field '" + shown(s.text) + "' (a field to vary must be written in the base model)";
        return {};
      }
      YAML::Node next = cur[s.text];
      cur.reset(next);
    }
    where += (where.empty() ? "" : ".") + s.text;
  }
  return cur;
}

YAML::Node loadDocument(const std::string& text, const Reader& r, const std::string& what) {
  try {
    std::vector<YAML::Node> docs = YAML::LoadAll(text);
    if (docs.size() != 1) r.failAt({r.file(), docs.empty() ? 1 : 0, 1}, what + " must hold one YAML document");
    return docs[0];
  } catch (const YAML::Exception& e) {
    r.failAt({r.file(), e.mark.line >= 0 ? e.mark.line + 1 : 1, e.mark.column >= 0 ? e.mark.column + 1 : 1},
             what + ": " + e.msg);
  }
}

std::string readWhole(const std::string& path, std::string& error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = "it is a directory";
    return {};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = std::strerror(errno);
    return {};
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string emit(const YAML::Node& doc) {
  YAML::Emitter e;
  e << doc;
  return std::string(e.c_str()) + "\n";
}

// a body column "crank.phi" (spatial: "link1.qw"): body index and field (the column's place in
// output::bodyQuantities), or false
bool findColumn(const Model& m, const std::string& col, int& body, int& field) {
  const std::size_t dot = col.rfind('.');
  if (dot == std::string::npos) return false;
  const std::string b = col.substr(0, dot), f = col.substr(dot + 1);
  body = m.findBody(b);
  if (body < 0) return false;
  const output::BodyQuantities& bq = output::bodyQuantities(m);
  for (int k = 0; k < bq.size(); ++k)
    if (f == bq.names[static_cast<std::size_t>(k)]) {
      field = k;
      return true;
    }
  return false;
}

// the quantities of a body's columns, as the error of a bad output column lists them
std::string fieldList(const Model& m) {
  const output::BodyQuantities& bq = output::bodyQuantities(m);
  std::string s = "BODY." + std::string(bq.names[0]);
  for (int k = 1; k < bq.size(); ++k) s += (k + 1 == bq.size() ? " or ." : ", .") + std::string(bq.names[static_cast<std::size_t>(k)]);
  return s;
}

}  // namespace

std::vector<std::string> Study::header() const {
  std::vector<std::string> h{"run"};
  for (const Parameter& p : parameters) h.push_back(p.path);
  for (const Output& o : outputs) switch (o.kind) {
      case Output::at: h.push_back(o.column + "@" + o.t_text); break;
      case Output::max:
        h.push_back("max(" + o.column + ")");
        h.push_back("t_max(" + o.column + ")");
        break;
      case Output::min:
        h.push_back("min(" + o.column + ")");
        h.push_back("t_min(" + o.column + ")");
        break;
      case Output::final: h.push_back("final(" + o.column + ")"); break;
    }
  for (const char* c : {"steps", "status", "error"}) h.push_back(c);
  return h;
}

std::size_t outputColumns(const Study& s) {
  std::size_t n = 0;
  for (const Output& o : s.outputs) n += (o.kind == Output::max || o.kind == Output::min) ? 2 : 1;
  return n;
}

Study readStudyFile(const std::string& path) {
  Study st;
  st.file = path;
  const Reader r(path);
  std::string err;
  const std::string text = readWhole(path, err);
  if (!err.empty()) r.failAt({path, 0, 0}, "cannot read the study file: " + err);
  const YAML::Node doc = loadDocument(text, r, "study file");
  if (!doc.IsMap()) r.fail(doc, "a study file is a mapping (model, design, parameters, outputs), got " + std::string(kindOf(doc)));
  r.checkKeys(doc, "study", std::vector<std::string>(std::begin(kTopKeys), std::end(kTopKeys)));
  for (const char* k : {"model", "design", "parameters"})
    if (!doc[k]) r.fail(doc, std::string("study: missing field '") + k + "'");

  // the base model, relative to the study file
  const YAML::Node model_node = r.at(doc, "model");
  const std::string model_rel = r.text(doc["model"], "model (the base model file)");
  std::filesystem::path mp(model_rel);
  if (mp.is_relative()) mp = std::filesystem::path(path).parent_path() / mp;
  st.model_file = mp.lexically_normal().string();
  const std::string model_text = readWhole(st.model_file, err);
  if (!err.empty()) r.fail(model_node, "model: cannot read '" + shown(st.model_file) + "': " + err);
  const Model base = io::readModelFile(st.model_file);  // its own errors, at its lines (planar or spatial)
  const Reader mr(st.model_file);
  YAML::Node mdoc = loadDocument(model_text, mr, "model file");

  // settings for every run, written into the base document's simulation
  if (const YAML::Node sim = doc["simulation"]) {
    if (!sim.IsMap()) r.fail(r.at(doc, "simulation"), "simulation: must be a mapping of settings, got " + std::string(kindOf(sim)));
    const YAML::Node& cmdoc = mdoc;
    if (!cmdoc["simulation"] || !cmdoc["simulation"].IsMap()) mdoc["simulation"] = YAML::Node(YAML::NodeType::Map);
    YAML::Node msim = mdoc["simulation"];
    for (const auto& kv : sim) {
      if (!kv.first.IsScalar()) r.fail(kv.first, "simulation: a setting's name must be a plain word");
      if (!kv.second.IsScalar()) r.fail(kv.first, "simulation: '" + shown(kv.first.Scalar()) + "' must be a single value");
      msim[kv.first.Scalar()] = kv.second.Scalar();
    }
  }
  st.base_text = emit(mdoc);
  try {
    const Model with = io::readModelString(st.base_text, st.model_file);
    checkRunSettings(with.settings);
    st.t_end = with.settings.t_end;
  } catch (const ModelError& e) {
    r.fail(r.at(doc, "simulation"), "simulation: the base model with these settings: " + e.detail());
  } catch (const std::invalid_argument& e) {
    r.fail(doc["simulation"] ? r.at(doc, "simulation") : model_node, std::string("settings of the runs: ") + e.what());
  }
  mdoc = loadDocument(st.base_text, mr, "model file");

  // the design
  const YAML::Node dn = r.at(doc, "design");
  st.design = r.text(doc["design"], "design");
  if (st.design != "grid" && st.design != "list" && st.design != "random")
    r.fail(dn, "design must be grid, list or random, got '" + shown(st.design) + "'");
  const bool grid = st.design == "grid", list = st.design == "list", random = st.design == "random";
  for (const char* k : {"runs", "samples", "seed"}) {
    const bool belongs = (std::strcmp(k, "runs") == 0 && list) || (std::strcmp(k, "runs") != 0 && random);
    if (doc[k] && !belongs) r.fail(r.at(doc, k), std::string("'") + k + "' does not apply to design " + st.design);
  }

  // the parameters
  const YAML::Node pn = doc["parameters"];
  if (!pn.IsSequence() || pn.size() == 0)
    r.fail(r.at(doc, "parameters"), "parameters must be a non-empty list of {path: ...}, got " + std::string(kindOf(pn)));
  if (pn.size() > kMaxParameters) r.fail(pn, "at most " + std::to_string(kMaxParameters) + " parameters");
  std::vector<std::vector<double>> grid_values;
  struct Dist {
    bool normal = false;
    double a = 0.0, b = 0.0;
  };
  std::vector<Dist> dists;
  std::set<std::string> seen;
  for (const YAML::Node& p : pn) {
    if (!p.IsMap()) r.fail(p, "a parameter is a mapping {path: ..., ...}, got " + std::string(kindOf(p)));
    std::vector<std::string> keys{"path"};
    if (grid) keys.insert(keys.end(), {"values", "from", "to", "count"});
    if (random) keys.insert(keys.end(), {"uniform", "normal"});
    r.checkKeys(p, "parameter", keys);
    if (!p["path"]) r.fail(p, "parameter: missing field 'path' (e.g. bodies.crank.mass)");
    Parameter par;
    par.path = r.text(p["path"], "path");
    par.mark = r.markOf(p["path"]);
    par.steps = splitPath(par.path, err);
    if (!err.empty()) r.fail(p["path"], err);
    if (!seen.insert(par.path).second) r.fail(p["path"], "the parameter '" + shown(par.path) + "' is given twice");
    const YAML::Node target = follow(mdoc, par.steps, err, true);
    if (!err.empty()) r.fail(p["path"], "path '" + shown(par.path) + "' names nothing in " + st.model_file + ": " + err);
    double v0 = 0.0;
    if (!plainNumber(target, v0))
      r.fail(p["path"], "path '" + shown(par.path) + "' is not a numeric field of " + st.model_file + " (it is " +
                            (target.IsScalar() ? "'" + shown(target.Scalar()) + "'" : std::string(kindOf(target))) + ")");
    if (grid) {
      std::vector<double> vals;
      if (p["values"]) {
        if (p["from"] || p["to"] || p["count"]) r.fail(p, "parameter: give values or from/to/count, not both");
        const YAML::Node vn = p["values"];
        if (!vn.IsSequence() || vn.size() == 0) r.fail(r.at(p, "values"), "values must be a non-empty list of numbers");
        if (vn.size() > kMaxRuns) r.fail(vn, "values: at most " + std::to_string(kMaxRuns));
        for (const YAML::Node& v : vn) vals.push_back(r.number(v, "values of " + par.path));
      } else {
        for (const char* k : {"from", "to", "count"})
          if (!p[k]) r.fail(p, std::string("parameter '") + par.path + "': give values: [...] or from, to and count (missing '" + k + "')");
        const double from = r.number(p["from"], "from"), to = r.number(p["to"], "to");
        const std::size_t count = r.count(p["count"], "count", kMaxRuns);
        for (std::size_t k = 0; k < count; ++k)
          vals.push_back(count == 1 ? from : k + 1 == count ? to : from + (to - from) * (static_cast<double>(k) / static_cast<double>(count - 1)));
        if (!std::isfinite(to - from)) r.fail(p["to"], "from and to are too far apart");
      }
      grid_values.push_back(vals);
    } else if (random) {
      const bool u = static_cast<bool>(p["uniform"]), nrm = static_cast<bool>(p["normal"]);
      if (u == nrm) r.fail(p, "parameter '" + shown(par.path) + "': give uniform: [lo, hi] or normal: [mean, sd] (one of them)");
      const char* k = u ? "uniform" : "normal";
      const YAML::Node dn2 = p[k];
      if (!dn2.IsSequence() || dn2.size() != 2) r.fail(r.at(p, k), std::string(k) + " must be a list of two numbers");
      Dist d{!u, r.number(dn2[0], k), r.number(dn2[1], k)};
      if (u && !(d.a <= d.b)) r.fail(dn2, "uniform: [lo, hi] needs lo <= hi");
      if (u && !std::isfinite(d.b - d.a)) r.fail(dn2, "uniform: the bounds are too far apart");
      if (!u && !(d.b >= 0.0)) r.fail(dn2, "normal: [mean, sd] needs sd >= 0");
      dists.push_back(d);
    }
    st.parameters.push_back(std::move(par));
  }
  const std::size_t np = st.parameters.size();

  // the runs
  if (grid) {
    std::size_t total = 1;
    for (const auto& v : grid_values) {
      if (total > kMaxRuns / v.size() || total * v.size() > kMaxRuns)
        r.fail(dn, "the grid has more than " + std::to_string(kMaxRuns) + " runs (the product of the parameters' counts); split the study");
      total *= v.size();
    }
    st.runs.assign(total, std::vector<double>(np));
    for (std::size_t i = 0; i < total; ++i) {
      std::size_t rest = i;
      for (std::size_t k = np; k-- > 0;) {  // the last parameter varies fastest
        st.runs[i][k] = grid_values[k][rest % grid_values[k].size()];
        rest /= grid_values[k].size();
      }
    }
  } else if (list) {
    const YAML::Node rn = doc["runs"];
    if (!rn) r.fail(dn, "design list: missing field 'runs' (a list of rows, one value per parameter)");
    if (!rn.IsSequence() || rn.size() == 0) r.fail(r.at(doc, "runs"), "runs must be a non-empty list of rows");
    if (rn.size() > kMaxRuns) r.fail(rn, "runs: more than " + std::to_string(kMaxRuns) + " rows; split the study");
    for (const YAML::Node& row : rn) {
      if (!row.IsSequence() || row.size() != np)
        r.fail(row, "a row of runs must be a list of " + std::to_string(np) + " numbers (one per parameter), got " +
                        (row.IsSequence() ? std::to_string(row.size()) + " values" : std::string(kindOf(row))));
      std::vector<double> vals;
      for (std::size_t k = 0; k < np; ++k) vals.push_back(r.number(row[k], "the value of " + st.parameters[k].path));
      st.runs.push_back(std::move(vals));
    }
  } else {
    if (!doc["samples"]) r.fail(dn, "design random: missing field 'samples' (the number of runs)");
    if (!doc["seed"]) r.fail(dn, "design random: missing field 'seed' (a whole number, the same seed gives the same runs)");
    const std::size_t n = r.count(doc["samples"], "samples", kMaxRuns);
    const YAML::Node sn = doc["seed"];
    unsigned long long seed = 0;
    {
      const std::string t = sn.IsScalar() ? sn.Scalar() : std::string();
      const auto res = std::from_chars(t.data(), t.data() + t.size(), seed);
      if (!sn.IsScalar() || sn.Tag() == "!" || t.empty() || res.ec != std::errc() || res.ptr != t.data() + t.size())
        r.fail(sn, "seed must be a whole number from 0 to 18446744073709551615, got " +
                       (sn.IsScalar() ? "'" + shown(t) + "'" : std::string(kindOf(sn))));
    }
    // mt19937_64's sequence is fixed by the standard; the transforms are ours (the standard's
    // distributions differ between libraries): u in (0, 1) from 53 bits, Box-Muller for normal
    std::mt19937_64 gen(seed);
    const auto unit = [&gen] { return (static_cast<double>(gen() >> 11) + 0.5) * 0x1.0p-53; };
    st.runs.assign(n, std::vector<double>(np));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < np; ++k) {
        const Dist& d = dists[k];
        if (!d.normal) {
          st.runs[i][k] = std::clamp(d.a + (d.b - d.a) * unit(), d.a, d.b);
        } else {
          const double u1 = unit(), u2 = unit();
          st.runs[i][k] = d.a + d.b * (std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2));
        }
      }
  }

  // the outputs
  if (const YAML::Node on = doc["outputs"]) {
    if (!on.IsSequence()) r.fail(r.at(doc, "outputs"), "outputs must be a list, got " + std::string(kindOf(on)));
    const auto column = [&](const YAML::Node& n, Output& o) {
      o.column = r.text(n, "column");
      o.mark = r.markOf(n);
      if (!findColumn(base, o.column, o.body, o.field))
        r.fail(n, "column '" + shown(o.column) + "' is not a result column of " + st.model_file +
                      " (" + fieldList(base) + ")");
    };
    for (const YAML::Node& e : on) {
      if (!e.IsMap()) r.fail(e, "an output is a mapping ({column: ..., at: [...]}, {column: ..., max: true}, {final: [...]}), got " + std::string(kindOf(e)));
      if (e["final"]) {
        r.checkKeys(e, "output", {"final"});
        const YAML::Node f = e["final"];
        const std::vector<YAML::Node> cols = f.IsSequence() ? std::vector<YAML::Node>(f.begin(), f.end()) : std::vector<YAML::Node>{f};
        if (f.IsSequence() && f.size() == 0) r.fail(r.at(e, "final"), "final: a list of columns, none given");
        for (const YAML::Node& c : cols) {
          Output o;
          o.kind = Output::final;
          column(c, o);
          st.outputs.push_back(o);
        }
        continue;
      }
      r.checkKeys(e, "output", {"column", "at", "max", "min"});
      if (!e["column"]) r.fail(e, "output: missing field 'column' (or give final: [...])");
      const int kinds = (e["at"] ? 1 : 0) + (e["max"] ? 1 : 0) + (e["min"] ? 1 : 0);
      if (kinds != 1) r.fail(e, "output: give one of at: [times], max: true, min: true");
      Output o;
      column(e["column"], o);
      if (e["at"]) {
        const YAML::Node a = e["at"];
        const std::vector<YAML::Node> ts = a.IsSequence() ? std::vector<YAML::Node>(a.begin(), a.end()) : std::vector<YAML::Node>{a};
        if (ts.empty()) r.fail(r.at(e, "at"), "at: a list of times, none given");
        for (const YAML::Node& tn : ts) {
          Output ot = o;
          ot.kind = Output::at;
          ot.t = r.number(tn, "at");
          ot.t_text = tn.Scalar();
          if (!(ot.t >= 0.0 && ot.t <= st.t_end))
            r.fail(tn, "at: t = " + shown(ot.t_text) + " is outside the run, [0, " + fmt17(st.t_end) + "] s");
          st.outputs.push_back(ot);
        }
      } else {
        const char* k = e["max"] ? "max" : "min";
        const YAML::Node f = e[k];
        if (!f.IsScalar() || f.Scalar() != "true") r.fail(r.at(e, k), std::string(k) + " must be true");
        o.kind = e["max"] ? Output::max : Output::min;
        st.outputs.push_back(o);
      }
      if (st.outputs.size() > kMaxOutputs) r.fail(e, "at most " + std::to_string(kMaxOutputs) + " outputs");
    }
  }
  if (st.outputs.size() > kMaxOutputs) r.fail(doc["outputs"], "at most " + std::to_string(kMaxOutputs) + " outputs");
  return st;
}

std::string runModelText(const Study& s, std::size_t i) {
  YAML::Node doc = YAML::Load(s.base_text);  // a document of the run's own: nothing shared
  std::string err;
  for (std::size_t k = 0; k < s.parameters.size(); ++k) {
    std::vector<PathStep> steps = s.parameters[k].steps;
    YAML::Node target = follow(doc, steps, err, false);
    if (!err.empty()) throw std::runtime_error(s.parameters[k].path + ": " + err);
    target = shortest(s.runs[i][k]);
  }
  return emit(doc);
}

RunResult runStudy(const Study& s, std::size_t i) {
  RunResult res;
  res.values.assign(outputColumns(s), std::numeric_limits<double>::quiet_NaN());
  const auto t0 = std::chrono::steady_clock::now();
  const auto done = [&] {
    res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.error = oneLine(res.error);
    if (!res.ok) std::fill(res.values.begin(), res.values.end(), std::numeric_limits<double>::quiet_NaN());
    return res;
  };
  try {
    Model model = io::readModelString(runModelText(s, i), s.model_file + " (run " + std::to_string(i) + ")");
    checkRunSettings(model.settings);
    model.validate();
    System sys(model);
    const RedundancyReport rep = removeRedundantConstraints(sys);
    if (!rep.singular.empty()) throw AssemblyError("initial conditions: " + rep.singular);
    SolverOptions so;
    so.ordering = model.settings.ordering;
    auto solver = makeLinearSolver(model.settings.solver, sys.model(), so);
    if (const auto* p = dynamic_cast<const PartitionedSolver*>(solver.get()))
      sys.setThreads(p->threads(), p->partition().body_subsystem);
    solver->analyze(sys);
    Simulation sim(sys, *solver, SimulationOptions::fromSettings(model.settings));
    // the columns the outputs read, each once: body * nf + field (nf the quantities of a body,
    // 9 planar, 19 spatial), and the bodies they belong to
    const int nf = output::bodyQuantities(model).size();
    std::vector<int> cols, bodies;
    for (const Output& o : s.outputs) {
      const int c = nf * o.body + o.field;
      if (std::find(cols.begin(), cols.end(), c) == cols.end()) cols.push_back(c);
      if (std::find(bodies.begin(), bodies.end(), o.body) == bodies.end()) bodies.push_back(o.body);
    }
    std::vector<double> times;
    std::vector<std::vector<double>> vals(cols.size());
    // a report's values of the bodies read (output::bodyValues: the numbers skymbd run writes)
    std::vector<double> body_values(bodies.size() * static_cast<std::size_t>(nf));
    std::string overflow;
    const SimulationResult r = sim.run([&](double t, const double* q, const double* qd, const double* qdd, const double*) {
      overflow = nonFiniteState(model, t, q, qd, qdd);
      if (!overflow.empty()) return false;
      times.push_back(t);
      for (std::size_t k = 0; k < bodies.size(); ++k)
        output::bodyValues(model, bodies[k], q, qd, qdd, body_values.data() + k * static_cast<std::size_t>(nf));
      for (std::size_t k = 0; k < cols.size(); ++k) {
        const int b = cols[k] / nf, f = cols[k] % nf;
        const auto slot = static_cast<std::size_t>(std::find(bodies.begin(), bodies.end(), b) - bodies.begin());
        vals[k].push_back(body_values[slot * static_cast<std::size_t>(nf) + static_cast<std::size_t>(f)]);
      }
      return true;
    });
    res.steps = r.stats.steps;
    if (!overflow.empty()) {
      res.error = overflow;
      return done();
    }
    if (!r.ok) {
      res.error = r.error;
      return done();
    }
    if (times.empty()) {
      res.error = "the run reported nothing";
      return done();
    }
    const double tol = 1e-9 * model.settings.report_step;
    std::size_t c = 0;
    for (const Output& o : s.outputs) {
      const auto k = static_cast<std::size_t>(std::find(cols.begin(), cols.end(), nf * o.body + o.field) - cols.begin());
      const std::vector<double>& v = vals[k];
      switch (o.kind) {
        case Output::final: res.values[c++] = v.back(); break;
        case Output::max:
        case Output::min: {
          std::size_t best = 0;
          for (std::size_t j = 1; j < v.size(); ++j)
            if (o.kind == Output::max ? v[j] > v[best] : v[j] < v[best]) best = j;
          res.values[c++] = v[best];
          res.values[c++] = times[best];
          break;
        }
        case Output::at: {
          // the report at t (within 1e-9 report steps) as it is; else linear between the two around t
          const auto up = std::lower_bound(times.begin(), times.end(), o.t);
          std::size_t j = static_cast<std::size_t>(up - times.begin());
          if (j < times.size() && std::abs(times[j] - o.t) <= tol) {
            res.values[c++] = v[j];
          } else if (j > 0 && std::abs(times[j - 1] - o.t) <= tol) {
            res.values[c++] = v[j - 1];
          } else if (j == 0 || j == times.size()) {
            res.error = "output " + o.column + "@" + o.t_text + ": t is outside the run's reports [" + fmt17(times.front()) +
                        ", " + fmt17(times.back()) + "] s";
            return done();
          } else {
            const double w = (o.t - times[j - 1]) / (times[j] - times[j - 1]);
            res.values[c++] = v[j - 1] + (v[j] - v[j - 1]) * w;
          }
          break;
        }
      }
    }
    res.ok = true;
  } catch (const std::bad_alloc&) {
    res.error = "out of memory";
  } catch (const std::exception& e) {
    res.error = e.what();
  } catch (...) {
    res.error = "unknown error";
  }
  return done();
}

std::string tableCsv(const Study& s, const std::vector<RunResult>& results, bool timing) {
  std::string out;
  const std::vector<std::string> h = s.header();
  for (std::size_t k = 0; k < h.size(); ++k) out += (k ? "," : "") + h[k];
  out += timing ? ",wall_s\n" : "\n";
  char b[40];
  for (std::size_t i = 0; i < results.size(); ++i) {
    const RunResult& r = results[i];
    out += std::to_string(i);
    for (double v : s.runs[i]) {
      out += ',';
      out += shortest(v);
    }
    for (double v : r.values) {
      out += ',';
      if (std::isfinite(v)) out += fmt17(v);
    }
    out += ',';
    out += std::to_string(r.steps);
    out += r.ok ? ",ok," : ",failed,";
    if (!r.error.empty()) {  // quoted (RFC 4180): a message may hold commas and quotes
      out += '"';
      for (char ch : r.error) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      out += '"';
    }
    if (timing) {
      std::snprintf(b, sizeof b, ",%.6f", r.wall_seconds);
      out += b;
    }
    out += "\n";
  }
  return out;
}

namespace {
template <class T>
void put(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
T get(const std::string& s, std::size_t& at) {
  T v{};
  if (at + sizeof v > s.size()) throw std::runtime_error("a result sent between processes is cut short");
  std::memcpy(&v, s.data() + at, sizeof v);
  at += sizeof v;
  return v;
}
}  // namespace

std::string serialize(const RunResult& r) {
  std::string s;
  put<std::uint8_t>(s, r.ok ? 1 : 0);
  put<std::int64_t>(s, r.steps);
  put<double>(s, r.wall_seconds);
  put<std::uint64_t>(s, r.values.size());
  for (double v : r.values) put<double>(s, v);
  put<std::uint64_t>(s, r.error.size());
  s += r.error;
  return s;
}

RunResult deserialize(const std::string& bytes) {
  RunResult r;
  std::size_t at = 0;
  r.ok = get<std::uint8_t>(bytes, at) != 0;
  r.steps = get<std::int64_t>(bytes, at);
  r.wall_seconds = get<double>(bytes, at);
  const auto n = get<std::uint64_t>(bytes, at);
  if (n > bytes.size()) throw std::runtime_error("a result sent between processes is damaged");
  for (std::uint64_t k = 0; k < n; ++k) r.values.push_back(get<double>(bytes, at));
  const auto m = get<std::uint64_t>(bytes, at);
  if (at + m > bytes.size()) throw std::runtime_error("a result sent between processes is cut short");
  r.error = bytes.substr(at, m);
  return r;
}

}  // namespace skymbd::study
