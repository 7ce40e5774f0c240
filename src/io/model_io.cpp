#include "io/model_io.hpp"

#include "elements/registry.hpp"
#include "elements/spatial/joints.hpp"
#include "integrate/integrator.hpp"
#include "io/rods.hpp"
#include "io/yaml_tree.hpp"
#include "model/name_index.hpp"
#include "model/text.hpp"

#include <omp.h>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>
#include <type_traits>
#include <unordered_map>
#include <vector>

namespace skymbd::io {

namespace {

using yaml::Node;

// the schema's names
const char* const kSolvers[] = {"proposed", "conventional", "partitioned"};
const char* const kOrderings[] = {"natural", "sloan", "rcm", "shuffled"};
constexpr double kMaxReports = Settings::kMaxReports;
const char* const kStrTag = "tag:yaml.org,2002:str";  // !!str

std::string num(double v);  // shortest text that reads back to the same double (below)
// a computed value in a message: 6 significant digits
std::string num6(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
void writeSettings(const Settings& s, std::ostream& os);   // (below)
void writeSpatialYaml(const Model& m, std::ostream& os);  // (below)
void writeSubsystems(const Model& m, std::ostream& os);

// user text inside a message: one line, printable, not too long
std::string shown(const std::string& s, std::size_t max_len = 60) { return printable(s, max_len); }
std::string shown(std::string_view s, std::size_t max_len = 60) { return printable(std::string(s), max_len); }

// a message that is sure to be a single printable line
std::string oneLine(const std::string& s) { return shown(s, 400); }

// "did you mean 'x'? " for the closest of the names, when close enough (namesLike)
template <class Names>
std::string suggestion(const std::string& word, const Names& names) {
  const std::vector<std::string> like = namesLike(word, std::vector<std::string>(std::begin(names), std::end(names)), 1);
  return like.empty() ? std::string() : "did you mean '" + like[0] + "'? ";
}

template <class Names>
std::string listOf(const Names& names) {
  std::string list;
  for (const char* a : names) list += (list.empty() ? "" : ", ") + std::string(a);
  return list;
}

template <class Names>
bool isOneOf(std::string_view s, const Names& names) {
  for (const char* a : names)
    if (s == a) return true;
  return false;
}

const char* kindOf(const Node& n) {
  if (n.IsMap()) return "a mapping";
  if (n.IsSequence()) return "a list";
  if (n.IsNull()) return "nothing";
  return "a single value";
}

// the names of a list of the model (bodies, joints) to their indices
template <class T>
class NameMap {
 public:
  explicit NameMap(const std::vector<T>& items) : items_(items) {}
  void reserve(std::size_t n) { index_.reserve(n); }
  /// False when the name is there already.
  bool emplace(std::string_view name, int i) { return index_.insert(name, i, nameOf()) < 0; }
  /// -1 when the name is not there
  int find(std::string_view name) const { return index_.find(name, nameOf()); }
  bool count(std::string_view name) const { return find(name) >= 0; }
  /// NameIndex::prefetch of items[k]'s name (none past the end)
  void prefetch(std::size_t k) const {
    if (k < items_.size()) index_.prefetch(items_[k].name);
  }

 private:
  auto nameOf() const {
    return [this](int i) -> const std::string& { return items_[static_cast<std::size_t>(i)].name; };
  }
  const std::vector<T>& items_;
  NameIndex index_;
};

// the name of a list element, for messages before its fields are checked: "kind 'name'", or
// kind alone when the element has no name (yet)
std::string nameOf(const Node& map) {
  const Node n = map["name"];
  return n && n.IsScalar() ? shown(n.Scalar(), 40) : std::string();
}
std::string named(const char* kind, const Node& map) {
  const std::string n = nameOf(map);
  return n.empty() ? std::string(kind) : std::string(kind) + " '" + n + "'";
}

// what a message calls an element ("body 'crank'"), put together only when a message is: a model
// of a million links names two million elements and says nothing of most of them. A text given
// as such, "kind 'name'" of a name read already (shown()), or named(kind, map) of a list element
// whose name is not read yet. It refers to what it names: a Label lives no longer than they.
class Label {
 public:
  Label(const std::string& text) : text_(&text) {}  // NOLINT(google-explicit-constructor): any text is a label
  Label(std::string&&) = delete;                      // (it would refer to a temporary)
  Label(const char* text) : kind_(text) {}           // NOLINT(google-explicit-constructor)
  Label(const char* kind, const std::string& name) : kind_(kind), name_(&name) {}
  Label(const char* kind, const Node& map) : kind_(kind), map_(map), of_map_(true) {}
  std::string str() const {
    if (text_) return *text_;
    if (of_map_) return named(kind_, map_);
    if (!name_) return kind_;
    return std::string(kind_) + " '" + shown(*name_) + "'";
  }

 private:
  const std::string* text_ = nullptr;
  const char* kind_ = nullptr;
  const std::string* name_ = nullptr;
  Node map_;
  bool of_map_ = false;
};
std::string operator+(const Label& w, const char* s) { return w.str() + s; }

// what a message calls a value ("body 'b' field 'position' x"), put together only when a message
// is (a model of a million links has ten million values)
struct What {
  const Label& base;
  const char* key = nullptr;     // " field 'key'"
  const char* suffix = nullptr;  // " x", " y"
  std::string str() const {
    std::string s = base.str();
    if (key) s += std::string(" field '") + key + "'";
    if (suffix) s += suffix;
    return s;
  }
};
std::string operator+(const What& w, const char* s) { return w.str() + s; }

// The spatial element types of a model file (docs/model-format.md, "Spatial models"), in the
// order of their enums: names, aliases, and the fields beyond name, type, body_i and body_j (a
// joint) or name and type (a load).
struct SpatialJointSchema {
  JointType3 type;
  const char* name;
  std::vector<const char*> aliases;
  std::vector<const char*> fields;
};
const SpatialJointSchema kSpatialJoints[] = {
    {JointType3::spherical, "spherical", {}, {"point_i", "point_j"}},
    {JointType3::revolute, "revolute", {"pin", "hinge"}, {"point_i", "point_j", "axis_i", "axis_j", "ref_i", "ref_j"}},
    {JointType3::universal, "universal", {"cardan", "hooke"}, {"point_i", "point_j", "axis_i", "axis_j"}},
    {JointType3::cylindrical, "cylindrical", {}, {"point_i", "point_j", "axis_i", "axis_j"}},
    {JointType3::translational, "translational", {"prismatic", "slider"},
     {"point_i", "point_j", "axis_i", "axis_j", "ref_i", "ref_j"}},
    {JointType3::fixed, "fixed", {"weld"}, {"point_i", "point_j", "axis_i", "axis_j", "ref_i", "ref_j"}},
    {JointType3::distance, "distance", {"rod"}, {"point_i", "point_j", "distance"}},
};
struct SpatialLoadSchema {
  LoadType3 type;
  const char* name;
  std::vector<const char*> fields;
};
const SpatialLoadSchema kSpatialLoads[] = {
    {LoadType3::force, "force", {"body", "point", "force", "frame"}},
    {LoadType3::torque, "torque", {"body", "torque", "frame"}},
    {LoadType3::spring_damper, "spring_damper",
     {"body_i", "point_i", "body_j", "point_j", "stiffness", "free_length", "damping", "actuator"}},
    {LoadType3::rotational_spring_damper, "rotational_spring_damper",
     {"joint", "stiffness", "free_angle", "damping", "actuator"}},
};
const char* spatialJointName(JointType3 t) {
  for (const SpatialJointSchema& s : kSpatialJoints)
    if (s.type == t) return s.name;
  return "?";
}
const char* spatialLoadName(LoadType3 t) {
  for (const SpatialLoadSchema& s : kSpatialLoads)
    if (s.type == t) return s.name;
  return "?";
}

// elements::spatial::completeGeometry, but a vector that is complete already (unit, a reference
// normal to its axis) to 1e-12 is kept bit for bit: a model written and read back is the same
// (completing a completed reference moved it by 1.4e-15, 50 ulps, on an axis given as
// [0, 8, 1]: fuzz/findings/model_reader/spatial-ref-reorthogonalised-50-ulps.yaml)
void completeKeepingBits(JointGeometry3& g) {
  JointGeometry3 c = g;
  elements::spatial::completeGeometry(c);
  const auto keep = [](Vec3& done, const Vec3& given) {
    if ((done - given).cwiseAbs().maxCoeff() <= 1e-12) done = given;
  };
  keep(c.axis_i, g.axis_i);
  keep(c.axis_j, g.axis_j);
  keep(c.ref_i, g.ref_i);
  keep(c.ref_j, g.ref_j);
  g = c;
}

// reads one YAML document into a Model, keeping the place of every element
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}  // one string for every mark

  SourceMark markOf(const Node& n) const {
    const yaml::Mark m = n.mark();
    return {file_, m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1};
  }
  [[noreturn]] void fail(const Node& n, const std::string& msg) const { throw ModelError(markOf(n), oneLine(msg)); }

  // the key node of map[key] (yaml-cpp marks an empty value at the next token, so errors
  // about a value that is not there point at its key)
  Node keyOf(const Node& map, const char* key) const {
    for (const auto& kv : map)
      if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.first;
    return map;
  }
  // where a value is, or its key when the value is empty
  Node at(const Node& map, const char* key) const {
    const Node n = map[key];
    return n.IsNull() ? keyOf(map, key) : n;
  }

  // every key a plain name, none twice, all among keys; a key that other types of the element
  // take (others) is said not to apply to this one (kind)
  template <class Keys>
  void checkFields(const Node& map, const Label& what, const Keys& keys,
                   const std::vector<const char*>& others = {}, const std::string& kind = {}) const {
    // the keys seen, by their place in keys (a bit each: no allocation per element; a model of
    // a million links checks two million mappings)
    const std::size_t nkeys = std::size(keys);
    std::uint64_t seen = 0;
    std::vector<bool> seen_more(nkeys > 64 ? nkeys - 64 : 0);
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, what + ": a field name must be a plain word, got " + kindOf(kv.first));
      const std::string_view k = kv.first.Scalar();
      std::size_t at = 0;
      for (const char* a : keys) {
        if (k == a) break;
        ++at;
      }
      if (at == nkeys) {
        if (isOneOf(k, others))
          fail(kv.first, what + ": field '" + shown(k) + "' does not apply to " + kind + " (its fields: " + listOf(keys) + ")");
        fail(kv.first, what + ": unknown field '" + shown(k) + "' (" + suggestion(std::string(k), keys) +
                           "expected one of: " + listOf(keys) + ")");
      }
      const bool twice = at < 64 ? (seen >> at) & 1u : static_cast<bool>(seen_more[at - 64]);
      if (twice) fail(kv.first, what + ": field '" + std::string(k) + "' is given twice");
      if (at < 64) seen |= std::uint64_t{1} << at;
      else seen_more[at - 64] = true;
    }
  }

  // n's number; a null is reported at place_key of place (at place itself without a key)
  double number(const Node& n, const What& what, const Node& place, const char* place_key = nullptr) const {
    if (n.IsNull()) fail(place_key ? keyOf(place, place_key) : place, what + " has no value (a number is expected)");
    if (!n.IsScalar()) fail(n, what + " must be a number, got " + kindOf(n));
    // a quoted scalar is a string (yaml-cpp tags it "!"), as the documentation says, and so is
    // one tagged !!str
    if (n.Tag() == "!") fail(n, what + " must be a plain number, got the quoted text '" + shown(n.Scalar()) + "'");
    if (n.Tag() == kStrTag) fail(n, what + " must be a plain number, got the text (tagged !!str) '" + shown(n.Scalar()) + "'");
    // plain decimal numbers without yaml-cpp's stream conversion (an istringstream per value);
    // anything else (+1, .inf, 0x10, errors) takes that conversion and its messages
    const std::string_view t = n.Scalar();
    double v = 0.0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc() && end == t.data() + t.size() && !t.empty() && std::isfinite(v)) return v;
    try {
      v = YAML::Node(std::string(t)).as<double>();
    } catch (const YAML::Exception&) {
      // a number too large for a double reads as an error, not as infinity
      char* stop = nullptr;
      errno = 0;
      const std::string ts(t);
      const double x = std::strtod(ts.c_str(), &stop);
      if (!t.empty() && stop == ts.c_str() + ts.size() && errno == ERANGE && std::abs(x) > 1.0)
        fail(n, what + " is out of range, got '" + shown(t) + "'");
      fail(n, what + " must be a number, got '" + shown(t) + "'");
    }
    if (!std::isfinite(v)) fail(n, what + " must be finite, got '" + shown(n.Scalar()) + "'");
    return v;
  }
  double number(const Node& map, const char* key, const Label& what, bool required, double dflt) const {
    const Node n = map[key];
    if (!n) {
      if (required) fail(map, what + ": missing field '" + key + "'");
      return dflt;
    }
    return number(n, What{what, key}, map, key);
  }
  Vec2 vec2(const Node& map, const char* key, const Label& what, bool required, Vec2 dflt) const {
    const Node n = map[key];
    if (!n) {
      if (required) fail(map, what + ": missing field '" + key + "'");
      return dflt;
    }
    const What w{what, key};
    if (n.IsNull()) fail(keyOf(map, key), w + " has no value (a list of two numbers [x, y] is expected)");
    if (!n.IsSequence()) fail(n, w + " must be a list of two numbers [x, y], got " + kindOf(n));
    if (n.size() != 2)
      fail(n, w + " must be a list of two numbers [x, y], got " + std::to_string(n.size()) +
                  (n.size() == 1 ? " number" : " numbers"));
    return Vec2(number(n[0], What{what, key, " x"}, n), number(n[1], What{what, key, " y"}, n));
  }
  std::string text(const Node& map, const char* key, const Label& what, bool required,
                   const std::string& dflt = {}) const {
    const Node n = map[key];
    if (!n) {
      if (required) fail(map, what + ": missing field '" + key + "'");
      return dflt;
    }
    const What w{what, key};
    if (n.IsNull()) fail(keyOf(map, key), w + " has no value");
    if (!n.IsScalar()) fail(n, w + " must be a name, got " + kindOf(n));
    if (n.Scalar().empty()) fail(n, w + " must be a non-empty name");
    return std::string(n.Scalar());
  }
  template <class Names>
  std::string choice(const Node& map, const char* key, const Label& what, bool required,
                     const std::string& dflt, const Names& names) const {
    const std::string v = text(map, key, what, required, dflt);
    if (map[key] && !isOneOf(v, names))
      fail(map[key], what + ": unknown " + key + " '" + shown(v) + "' (" + suggestion(v, names) +
                         "expected one of: " + listOf(names) + ")");
    return v;
  }
  // a section given with no value ("joints:", "joints: ~"): an error, as every field without a
  // value is (an empty section is written [] or {})
  [[noreturn]] void emptySection(const Node& root, const char* key) const {
    const bool map = std::strcmp(key, "simulation") == 0;
    fail(keyOf(root, key), std::string("'") + key + "' has no value (" + (map ? "a mapping" : "a list") +
                               " is expected; write " + (map ? "{}" : "[]") + " for none, or leave the section out)");
  }
  using BodyIndex = NameMap<Body>;  // body name -> index (not the ground)
  using JointIndex = NameMap<Joint>;
  static int findBody(const BodyIndex& index, std::string_view name) {
    if (name == "ground") return kGround;
    const int b = index.find(name);
    return b < 0 ? -2 : b;
  }
  int bodyRef(const Model& m, const BodyIndex& index, const Node& map, const char* key,
              const Label& what) const {
    const std::string name = text(map, key, what, true);
    const int b = findBody(index, name);
    if (b == -2) {
      std::string known = "ground";
      for (const Body& body : m.bodies) known += ", " + body.name;
      if (known.size() > 200) known = known.substr(0, 200) + "...";
      fail(map[key], what + ": unknown body '" + shown(name) + "' in '" + key + "' (the bodies are: " + known + ")");
    }
    return b;
  }
  // a number, or an expression of t in a string
  TimeFunction function(const Node& n, const What& what, const Node& place, const char* place_key = nullptr) const {
    if (n.IsNull())
      fail(place_key ? keyOf(place, place_key) : place, what + " has no value (a number or an expression of t is expected)");
    if (!n.IsScalar()) fail(n, what + " must be a number or an expression of t, got " + kindOf(n));
    const std::string_view t = n.Scalar();
    double v = 0.0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc() && end == t.data() + t.size() && !t.empty() && std::isfinite(v)) return TimeFunction(v);
    try {
      TimeFunction f = TimeFunction::parse(std::string(t));
      // a constant that is exact for GiNaC but too large for a double (10^400, exp(1000))
      if (f.isConstant() && !std::isfinite(f.value(0.0)))
        fail(n, what + ": expression '" + shown(t) + "' is a constant too large for a double");
      return f;
    } catch (const ExpressionError& e) {
      // the column inside the text, when the scalar sits on one line as written
      SourceMark mk = markOf(n);
      const bool quoted = n.Tag() == "!";
      if (t.find('\n') == std::string::npos) mk.column += e.column() - 1 + (quoted ? 1 : 0);
      throw ModelError(mk, oneLine(what + ": " + e.what()));
    }
  }
  TimeFunction function(const Node& map, const char* key, const Label& what, bool required, double dflt) const {
    const Node n = map[key];
    if (!n) {
      if (required) fail(map, what + ": missing field '" + key + "'");
      return TimeFunction(dflt);
    }
    return function(n, What{what, key}, map, key);
  }

  // an element's fields, as its read() asks for them (elements/element.hpp)
  class Fields final : public elements::FieldSource {
   public:
    // (what outlives the Fields: a temporary of the element's read call)
    Fields(const Reader& r, const Node& map, const Label& what, const Model& m, const BodyIndex& bodies,
           const JointIndex& joints)
        : r_(r), map_(map), what_(what), m_(m), bodies_(bodies), joints_(joints) {}
    const Model& model() const override { return m_; }
    bool has(const char* key) const override { return static_cast<bool>(map_[key]); }
    double number(const char* key, bool required, double fallback) const override {
      return r_.number(map_, key, what_, required, fallback);
    }
    Vec2 vec2(const char* key, bool required, const Vec2& fallback) const override {
      return r_.vec2(map_, key, what_, required, fallback);
    }
    int body(const char* key, bool required, int fallback) const override {
      if (!map_[key]) {
        if (required) r_.fail(map_, what_ + ": missing field '" + key + "'");
        return fallback;
      }
      return r_.bodyRef(m_, bodies_, map_, key, what_);
    }
    int joint(const char* key) const override {
      const std::string name = r_.text(map_, key, what_, true);
      const int j = joints_.find(name);
      if (j < 0) r_.fail(map_[key], what_ + ": unknown joint '" + shown(name) + "' in '" + key + "'");
      return j;
    }
    TimeFunction function(const char* key, bool required, double fallback) const override {
      return r_.function(map_, key, what_, required, fallback);
    }
    void functions2(const char* key, bool required, TimeFunction& x, TimeFunction& y) const override {
      const Node n = map_[key];
      if (!n) {
        if (required) r_.fail(map_, what_ + ": missing field '" + key + "'");
        return;
      }
      const std::string w = what_ + " field '" + std::string(key) + "'";
      if (n.IsNull()) r_.fail(r_.keyOf(map_, key), w + " has no value (a list of two numbers or expressions [x, y] is expected)");
      if (!n.IsSequence() || n.size() != 2)
        r_.fail(n, w + " must be a list of two numbers or expressions of t [x, y], got " +
                       (n.IsSequence() ? std::to_string(n.size()) + " values" : std::string(kindOf(n))));
      x = r_.function(n[0], What{what_, key, " x"}, n);
      y = r_.function(n[1], What{what_, key, " y"}, n);
    }
    int choice(const char* key, bool required, int fallback, const char* const* words) const override {
      std::vector<const char*> names;
      for (const char* const* w = words; *w; ++w) names.push_back(*w);
      if (!map_[key]) {
        if (required) r_.fail(map_, what_ + ": missing field '" + key + "'");
        return fallback;
      }
      const std::string v = r_.choice(map_, key, what_, required, names[static_cast<std::size_t>(fallback)], names);
      return static_cast<int>(std::find_if(names.begin(), names.end(), [&](const char* n) { return v == n; }) - names.begin());
    }
    [[noreturn]] void fail(const char* key, const std::string& message) const override {
      const Node n = map_[key];
      r_.fail(n ? (n.IsNull() ? r_.keyOf(map_, key) : n) : map_, what_ + ": " + message);
    }

   private:
    const Reader& r_;
    const Node& map_;
    const Label& what_;
    const Model& m_;
    const BodyIndex& bodies_;
    const JointIndex& joints_;
  };

  // ---- spatial models (`dimension: 3`; docs/model-format.md, "Spatial models") ---------------

  // the top-level `dimension`: 2 (planar, the default) or 3 (spatial)
  int dimensionOf(const Node& root) const {
    const Node n = root["dimension"];
    if (!n) return 2;
    static const std::string model = "model";
    const double d = number(n, What{model, "dimension"}, root, "dimension");
    if (d != 2.0 && d != 3.0)
      fail(n, "model field 'dimension' must be 2 (a planar model) or 3 (a spatial model), got " + shown(n.Scalar()));
    return d == 3.0 ? 3 : 2;
  }

  // a list of three numbers [x, y, z]
  Vec3 vec3(const Node& map, const char* key, const Label& what, bool required, const Vec3& dflt) const {
    const Node n = map[key];
    if (!n) {
      if (required) fail(map, what + ": missing field '" + key + "'");
      return dflt;
    }
    const What w{what, key};
    if (n.IsNull()) fail(keyOf(map, key), w + " has no value (a list of three numbers [x, y, z] is expected)");
    if (!n.IsSequence()) fail(n, w + " must be a list of three numbers [x, y, z], got " + kindOf(n));
    if (n.size() != 3)
      fail(n, w + " must be a list of three numbers [x, y, z], got " + std::to_string(n.size()) +
                  (n.size() == 1 ? " number" : " numbers"));
    return Vec3(number(n[0], What{what, key, " x"}, n), number(n[1], What{what, key, " y"}, n),
                number(n[2], What{what, key, " z"}, n));
  }
  // a unit vector: a vector already unit to 1e-15 is kept bit for bit (so that what the writer
  // wrote reads back the same), any other is normalised (a is not zero)
  static Vec3 unit(const Vec3& a) {
    if (std::abs(a.norm() - 1.0) <= 1e-15) return a;
    return (a / a.cwiseAbs().maxCoeff()).normalized();  // (no overflow in the norm)
  }
  // a direction: a nonzero vector, normalised
  Vec3 direction(const Node& map, const char* key, const Label& what, bool required, const Vec3& dflt) const {
    const Vec3 a = vec3(map, key, what, required, dflt);
    if (!map[key]) return a;
    if (!(a.cwiseAbs().maxCoeff() > 0.0)) fail(map[key], what + ": " + key + " must be a nonzero vector, got [0, 0, 0]");
    return unit(a);
  }
  // three numbers or expressions of t [x, y, z]
  void functions3(const Node& map, const char* key, const Label& what, bool required, TimeFunction (&out)[3]) const {
    const Node n = map[key];
    if (!n) {
      if (required) fail(map, what + ": missing field '" + key + "'");
      return;
    }
    const What w{what, key};
    if (n.IsNull()) fail(keyOf(map, key), w + " has no value (a list of three numbers or expressions [x, y, z] is expected)");
    if (!n.IsSequence() || n.size() != 3)
      fail(n, w + " must be a list of three numbers or expressions of t [x, y, z], got " +
                  (n.IsSequence() ? std::to_string(n.size()) + " values" : std::string(kindOf(n))));
    static const char* const axes[] = {" x", " y", " z"};
    for (int k = 0; k < 3; ++k) out[k] = function(n[k], What{what, key, axes[k]}, n);
  }

  // checkFields for a spatial element, after a look for the fields only planar elements have
  // (each with what to write instead)
  struct PlanarOnly {
    const char* key;
    const char* instead;
  };
  void checkSpatialFields(const Node& map, const Label& what, const std::vector<const char*>& keys,
                          const std::vector<const char*>& others, const std::string& kind,
                          const std::vector<PlanarOnly>& planar) const {
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) break;  // checkFields says so
      const std::string_view k = kv.first.Scalar();
      if (isOneOf(k, keys) || isOneOf(k, others)) continue;
      for (const PlanarOnly& p : planar)
        if (k == p.key)
          fail(kv.first, what + ": field '" + std::string(k) + "' belongs to planar models (dimension: 2); " + p.instead);
    }
    checkFields(map, what, keys, others, kind);
  }

  using Body3Index = NameMap<Body3>;
  using Joint3Index = NameMap<Joint3>;
  int bodyRef3(const Model& m, const Body3Index& index, const Node& map, const char* key, const Label& what) const {
    const std::string name = text(map, key, what, true);
    if (name == "ground") return kGround;
    const int b = index.find(name);
    if (b < 0) {
      std::string known = "ground";
      for (const Body3& body : m.spatial.bodies) known += ", " + body.name;
      if (known.size() > 200) known = known.substr(0, 200) + "...";
      fail(map[key], what + ": unknown body '" + shown(name) + "' in '" + key + "' (the bodies are: " + known + ")");
    }
    return b;
  }
  static std::string bodyName3(const Model& m, int b) {
    return b == kGround ? std::string("ground") : m.spatial.bodies[static_cast<std::size_t>(b)].name;
  }
  // a body's position and rotation matrix at the model's initial state (the ground: 0, I)
  static void initialFrame(const Model& m, int b, Vec3& r, Mat3& A) {
    if (b == kGround) {
      r = Vec3::Zero();
      A = Mat3::Identity();
    } else {
      const Body3& body = m.spatial.bodies[static_cast<std::size_t>(b)];
      r = body.position;
      A = elements::spatial::rotationMatrix(body.orientation);
    }
  }

  // inertia: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (the entries of the matrix) or the principal
  // [Ixx, Iyy, Izz]: symmetric positive definite, its principal moments a triangle
  Mat3 inertia3(const Node& b, const Label& w) const {
    const Node n = b["inertia"];
    if (!n) fail(b, w + ": missing field 'inertia'");
    const What wi{w, "inertia"};
    const std::string shape = "a list of six numbers [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or of three [Ixx, Iyy, Izz] (principal axes)";
    if (n.IsNull()) fail(keyOf(b, "inertia"), wi + " has no value (" + shape + " is expected)");
    if (!n.IsSequence()) fail(n, wi + " must be " + shape + ", got " + kindOf(n));
    const std::size_t count = n.size();
    if (count != 3 && count != 6)
      fail(n, wi + " must be " + shape + ", got " + std::to_string(count) + (count == 1 ? " number" : " numbers"));
    static const char* const names[] = {" Ixx", " Iyy", " Izz", " Ixy", " Ixz", " Iyz"};
    double v[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    for (std::size_t k = 0; k < count; ++k) v[k] = number(n[k], What{w, "inertia", names[k]}, n);
    Mat3 J;
    J << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
    if (count == 3) {
      static const char* const diag[] = {"Ixx", "Iyy", "Izz"};
      for (int k = 0; k < 3; ++k)
        if (!(v[k] > 0.0))
          fail(n[k], w + ": inertia is not positive definite: " + diag[k] + " = " + shown(n[k].Scalar()) +
                         " (the principal moments must be positive)");
      for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, c = (k + 2) % 3;  // the sum of two against the third, k
        const int lo = std::min(a, c), hi = std::max(a, c);
        if (v[lo] + v[hi] < v[k] * (1.0 - 1e-9))
          fail(n, w + ": inertia violates the triangle inequality " + diag[lo] + " + " + diag[hi] + " >= " + diag[k] + " (" +
                      num(v[lo]) + " + " + num(v[hi]) + " < " + num(v[k]) + "): no rigid body has these principal moments");
      }
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> es(J, Eigen::EigenvaluesOnly);
    const Vec3 ev = es.eigenvalues();  // ascending
    const std::string moments = num6(ev[0]) + ", " + num6(ev[1]) + ", " + num6(ev[2]);
    if (es.info() != Eigen::Success || !ev.allFinite())
      fail(n, w + ": inertia has no finite principal moments (its numbers are too large)");
    if (!(ev[0] > 0.0) || !std::isfinite(1.0 / ev[0]))
      fail(n, w + ": inertia is not positive definite (its principal moments are " + moments + ")");
    if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-9))
      fail(n, w + ": inertia violates the triangle inequality of its principal moments I1 + I2 >= I3 (" + moments +
                  "): no rigid body has them");
    return J;
  }

  // orientation: a quaternion [w, x, y, z] or {axis: [x, y, z], angle: a}
  Quat orientation3(const Node& b, const Label& w) const {
    const Node n = b["orientation"];
    if (!n) return Quat(1.0, 0.0, 0.0, 0.0);
    const What wo{w, "orientation"};
    const std::string shape = "a unit quaternion [w, x, y, z] or {axis: [x, y, z], angle: a}";
    if (n.IsNull()) fail(keyOf(b, "orientation"), wo + " has no value (" + shape + " is expected)");
    if (n.IsSequence()) {
      if (n.size() != 4)
        fail(n, wo + " must be a quaternion of four numbers [w, x, y, z] (or {axis: [x, y, z], angle: a}), got " +
                    std::to_string(n.size()) + (n.size() == 1 ? " number" : " numbers"));
      static const char* const names[] = {" w", " x", " y", " z"};
      Quat q;
      for (int k = 0; k < 4; ++k) q[k] = number(n[k], What{w, "orientation", names[k]}, n);
      const double norm = q.norm();
      if (!(std::abs(norm - 1.0) <= 1e-6))
        fail(n, wo + " must be a unit quaternion [w, x, y, z], but its norm is " + num(norm) +
                    " (one within 1e-6 of 1 is normalised)");
      return std::abs(norm - 1.0) <= 1e-15 ? q : Quat(q / norm);
    }
    if (n.IsMap()) {
      const std::string wa = w + " orientation";
      static const char* const fields[] = {"axis", "angle"};
      checkFields(n, wa, fields);
      const Vec3 axis = vec3(n, "axis", wa, true, Vec3::Zero());
      if (!(axis.cwiseAbs().maxCoeff() > 0.0)) fail(n["axis"], wa + ": the axis must be a nonzero vector, got [0, 0, 0]");
      const double angle = number(n, "angle", wa, true, 0.0);
      return elements::spatial::quatFromAxisAngle(unit(axis), angle);
    }
    fail(n, wo + " must be " + shape + ", got " + kindOf(n));
  }

  void readSpatial(const Node& root, Model& m) const {
    SpatialModel& sm = m.spatial;
    sm.gravity = vec3(root, "gravity", "model", false, Vec3(0.0, -9.81, 0.0));

    // bodies
    const Node bodies = root["bodies"];
    if (!bodies) fail(root, "model: missing field 'bodies'");
    if (!bodies.IsSequence()) fail(at(root, "bodies"), std::string("'bodies' must be a list, got ") + kindOf(bodies));
    if (bodies.size() == 0) fail(bodies, "'bodies' is empty: a model needs at least one body");
    Body3Index names(sm.bodies);
    names.reserve(bodies.size());
    sm.bodies.reserve(bodies.size());
    static const std::vector<PlanarOnly> body_planar = {
        {"angle", "a spatial body's attitude is its 'orientation' (a quaternion [w, x, y, z] or {axis: [x, y, z], angle: a})"}};
    const std::vector<const char*> body_fields = {"name",        "mass",     "inertia",         "position",
                                                  "orientation", "velocity", "angular_velocity"};
    for (const auto& b : bodies) {
      if (!b.IsMap()) fail(b, std::string("each body must be a mapping, got ") + kindOf(b));
      checkSpatialFields(b, Label("body", b), body_fields, {}, {}, body_planar);
      Body3 body;
      body.mark = markOf(b);
      body.name = text(b, "name", "body", true);
      const Label w("body", body.name);
      if (body.name == "ground") fail(b["name"], "body name 'ground' is reserved for the ground");
      if (!names.emplace(body.name, static_cast<int>(sm.bodies.size())))
        fail(b, "duplicate body name '" + shown(body.name) + "'");
      body.mass = number(b, "mass", w, true, 0.0);
      if (!(body.mass > 0.0)) fail(b["mass"], w + ": mass must be positive, got " + shown(b["mass"].Scalar()));
      body.inertia = inertia3(b, w);
      body.position = vec3(b, "position", w, true, Vec3::Zero());
      body.orientation = orientation3(b, w);
      body.velocity = vec3(b, "velocity", w, false, Vec3::Zero());
      body.angular_velocity = vec3(b, "angular_velocity", w, false, Vec3::Zero());
      sm.bodies.push_back(std::move(body));
    }

    // joints
    const Node joints = root["joints"];
    if (joints && joints.IsNull()) emptySection(root, "joints");
    if (joints && !joints.IsSequence()) fail(joints, std::string("'joints' must be a list, got ") + kindOf(joints));
    Joint3Index jindex(sm.joints);
    std::vector<const char*> type_names, all_fields, planar_types;
    // each type's fields and name for messages, once (not per joint)
    std::vector<std::vector<const char*>> type_fields;
    std::vector<std::string> type_kinds;
    for (const SpatialJointSchema& t : kSpatialJoints) {
      type_names.push_back(t.name);
      for (const char* a : t.aliases) type_names.push_back(a);
      for (const char* f : t.fields) all_fields.push_back(f);
      type_fields.push_back({"name", "type", "body_i", "body_j"});
      type_fields.back().insert(type_fields.back().end(), t.fields.begin(), t.fields.end());
      type_kinds.push_back(std::string("a spatial ") + t.name + " joint");
    }
    for (int k = 0; k < elements::numJointTypes(); ++k) {
      const elements::ConstraintTypeInfo& info = elements::jointType(static_cast<JointType>(k));
      if (!isOneOf(info.name, type_names)) planar_types.push_back(info.name);
      for (const char* a : info.aliases)
        if (!isOneOf(a, type_names)) planar_types.push_back(a);
    }
    static const std::vector<PlanarOnly> joint_planar = {
        {"axis", "a spatial joint has 'axis_i' (in body i) and 'axis_j' (in body j)"},
        {"angle", "a spatial joint holds the relative attitude its 'ref_i' and 'ref_j' give (by default the initial one)"},
        {"ratio", "gears are planar only"},
        {"carrier", "gears are planar only"},
        {"radius", "racks and pinions are planar only"},
        {"offset", "racks and pinions are planar only"}};
    if (joints && joints.IsSequence()) {
      jindex.reserve(joints.size());
      sm.joints.reserve(joints.size());
      for (const auto& j : joints) {
        if (!j.IsMap()) fail(j, std::string("each joint must be a mapping, got ") + kindOf(j));
        Joint3 jt;
        jt.mark = markOf(j);
        const Label w0("joint", j);
        const std::string type = text(j, "type", w0, true);
        if (isOneOf(type, planar_types))
          fail(j["type"], w0 + ": joint type '" + shown(type) + "' is planar only (dimension: 2); a spatial joint is one of: " +
                              listOf(type_names));
        const SpatialJointSchema* schema = nullptr;
        for (const SpatialJointSchema& t : kSpatialJoints)
          if (type == t.name || isOneOf(type, t.aliases)) schema = &t;
        if (!schema)
          fail(j["type"], w0 + ": unknown joint type '" + shown(type) + "' (" + suggestion(type, type_names) +
                              "expected one of: " + listOf(type_names) + ")");
        jt.type = schema->type;
        const auto t = static_cast<std::size_t>(schema - kSpatialJoints);
        checkSpatialFields(j, w0, type_fields[t], all_fields, type_kinds[t], joint_planar);
        jt.name = text(j, "name", "joint", true);
        const Label w("joint", jt.name);
        if (!jindex.emplace(jt.name, static_cast<int>(sm.joints.size())))
          fail(j, "duplicate joint name '" + shown(jt.name) + "'");
        jt.body_i = bodyRef3(m, names, j, "body_i", w);
        jt.body_j = bodyRef3(m, names, j, "body_j", w);
        if (jt.body_i == jt.body_j)
          fail(j["body_j"], w + " joins body '" + shown(bodyName3(m, jt.body_i)) + "' to itself (body_i and body_j must differ)");
        readJointGeometry(j, w, m, jt);
        sm.joints.push_back(std::move(jt));
      }
    }

    // drivers
    const Node drivers = root["drivers"];
    if (drivers && drivers.IsNull()) emptySection(root, "drivers");
    if (drivers && !drivers.IsSequence()) fail(drivers, std::string("'drivers' must be a list, got ") + kindOf(drivers));
    if (drivers && drivers.IsSequence()) {
      const std::vector<const char*> fields = {"name", "type", "joint", "position"};
      static const std::vector<PlanarOnly> driver_planar = {
          {"body", "a spatial driver drives a revolute or translational 'joint'"},
          {"coordinate", "a spatial driver drives a revolute or translational 'joint'"}};
      static const char* const driver_types[] = {"joint"};
      std::unordered_map<std::string, int> driver_index;
      std::vector<int> driven_by(sm.joints.size(), -1);  // a joint's driver
      for (const auto& d : drivers) {
        if (!d.IsMap()) fail(d, std::string("each driver must be a mapping, got ") + kindOf(d));
        Driver3 dr;
        dr.mark = markOf(d);
        const Label w0("driver", d);
        checkSpatialFields(d, w0, fields, {}, {}, driver_planar);
        if (d["type"]) {
          const std::string type = text(d, "type", w0, true);
          if (type == "coordinate")
            fail(d["type"], w0 + ": coordinate drivers are planar only (dimension: 2); a spatial driver drives a revolute "
                                 "or translational joint (type: joint, or leave 'type' out)");
          choice(d, "type", w0, true, "joint", driver_types);
        }
        dr.name = text(d, "name", "driver", true);
        const Label w("driver", dr.name);
        if (jindex.count(dr.name) || !driver_index.emplace(dr.name, 0).second)
          fail(d, "duplicate name '" + shown(dr.name) + "' (joints and drivers share one set of names)");
        dr.joint = jointRef3(jindex, d, "joint", w);
        const Joint3& jt = sm.joints[static_cast<std::size_t>(dr.joint)];
        if (jt.type != JointType3::revolute && jt.type != JointType3::translational)
          fail(d["joint"], w + ": a joint driver needs a revolute or translational joint, and '" + shown(jt.name) + "' is " +
                               spatialJointName(jt.type));
        dr.position = function(d, "position", w, true, 0.0);
        // a driver needs f' and f'' (Phi_t, gamma)
        if (const std::string why = dr.position.derivativesError(); !why.empty()) fail(d["position"], w + ": " + why);
        int& first = driven_by[static_cast<std::size_t>(dr.joint)];
        if (first >= 0)
          fail(d, w + " drives what driver '" + shown(sm.drivers[static_cast<std::size_t>(first)].name) +
                      "' drives already (redundant drivers)");
        first = static_cast<int>(sm.drivers.size());
        sm.drivers.push_back(std::move(dr));
      }
    }

    // forces
    const Node forces = root["forces"];
    if (forces && forces.IsNull()) emptySection(root, "forces");
    if (forces && !forces.IsSequence()) fail(forces, std::string("'forces' must be a list, got ") + kindOf(forces));
    if (forces && forces.IsSequence()) {
      std::vector<const char*> force_names, all_force_fields;
      for (const SpatialLoadSchema& t : kSpatialLoads) {
        force_names.push_back(t.name);
        for (const char* f : t.fields) all_force_fields.push_back(f);
      }
      for (const auto& f : forces) {
        if (!f.IsMap()) fail(f, std::string("each force must be a mapping, got ") + kindOf(f));
        Load3 l;
        l.mark = markOf(f);
        const Label w0("force", f);
        const std::string type = text(f, "type", w0, true);
        const SpatialLoadSchema* schema = nullptr;
        for (const SpatialLoadSchema& t : kSpatialLoads)
          if (type == t.name) schema = &t;
        if (!schema)
          fail(f["type"], w0 + ": unknown load type '" + shown(type) + "' (" + suggestion(type, force_names) +
                              "expected one of: " + listOf(force_names) + ")");
        l.type = schema->type;
        std::vector<const char*> fields = {"name", "type"};
        fields.insert(fields.end(), schema->fields.begin(), schema->fields.end());
        checkSpatialFields(f, w0, fields, all_force_fields, std::string("a load of type ") + schema->name, {});
        l.name = text(f, "name", "force", false, "force" + std::to_string(sm.loads.size() + 1));
        const Label w("force", l.name);
        readLoad3(f, w, m, names, jindex, l);
        sm.loads.push_back(std::move(l));
      }
    }

    // subsystems (for the partitioned solver), as in a planar file
    readSubsystems(root, m, names);
  }

  int jointRef3(const Joint3Index& joints, const Node& map, const char* key, const Label& what) const {
    const std::string name = text(map, key, what, true);
    const int j = joints.find(name);
    if (j < 0) fail(map[key], what + ": unknown joint '" + shown(name) + "' in '" + key + "'");
    return j;
  }

  // a joint's points, axes, references and distance, with their defaults at the initial state
  void readJointGeometry(const Node& j, const Label& w, const Model& m, Joint3& jt) const {
    namespace sp = elements::spatial;
    JointGeometry3& g = jt.geometry;
    const JointType3 t = jt.type;
    Vec3 ri, rj;
    Mat3 Ai, Aj;
    initialFrame(m, jt.body_i, ri, Ai);
    initialFrame(m, jt.body_j, rj, Aj);
    const bool point_j_default = t == JointType3::cylindrical || t == JointType3::translational || t == JointType3::fixed;
    g.point_i = vec3(j, "point_i", w, true, Vec3::Zero());
    // (default: the point of body j at P_i)
    g.point_j = vec3(j, "point_j", w, !point_j_default, Vec3(Aj.transpose() * (ri + Ai * g.point_i - rj)));
    if (t == JointType3::distance) {
      const double initial = (rj + Aj * g.point_j - ri - Ai * g.point_i).norm();
      g.distance = number(j, "distance", w, false, initial);
      if (!(g.distance > 0.0)) fail(j[j["distance"] ? "distance" : "point_j"], w + ": the distance must be positive");
      return;
    }
    if (t == JointType3::spherical) return;
    // the axes: axis_j defaults to axis_i carried into body j at the initial state
    g.axis_i = direction(j, "axis_i", w, t != JointType3::fixed, Vec3::UnitZ());
    const Mat3 Aji = Aj.transpose() * Ai;  // body i's axes to body j's, at the initial state
    if (t == JointType3::universal) {
      g.axis_j = direction(j, "axis_j", w, true, Vec3::Zero());
      const double c = (Ai * g.axis_i).dot(Aj * g.axis_j);
      if (!(std::abs(c) <= 1e-6))
        fail(j["axis_j"], w + ": the axes of a universal joint (the two axes of its cross) must be normal to each other at "
                              "the initial state, but axis_i . axis_j = " + num6(c) + " in global axes");
    } else {
      g.axis_j = direction(j, "axis_j", w, false, unit(Aji * g.axis_i));
    }
    // the references: ref_i defaults to perpendicularTo(axis_i), ref_j to ref_i carried into body j
    // (the joint's angle is then 0 at the initial state)
    const auto reference = [&](const char* key, const char* axis_key, const Vec3& axis, const Vec3& dflt) {
      if (!j[key]) return dflt;
      const Vec3 f = direction(j, key, w, true, Vec3::Zero());
      if (!(f.cross(axis).norm() > 1e-6))
        fail(j[key], w + ": " + key + " must not be parallel to " + axis_key +
                         " (it gives the zero of the joint's angle, in the plane normal to the axis)");
      return f;
    };
    g.ref_i = reference("ref_i", "axis_i", g.axis_i, sp::perpendicularTo(g.axis_i));
    g.ref_j = reference("ref_j", "axis_j", g.axis_j, Vec3(Aji * g.ref_i));
    completeKeepingBits(g);
  }

  void readLoad3(const Node& f, const Label& w, const Model& m, const Body3Index& names, const Joint3Index& joints,
                 Load3& l) const {
    namespace sp = elements::spatial;
    static const char* const frames[] = {"global", "body"};
    const auto frame = [&] { return choice(f, "frame", w, false, "global", frames) == "body"; };
    const auto nonNegative = [&](const char* key, double v) {
      if (!(v >= 0.0)) fail(f[key], w + ": " + key + " must not be negative");
    };
    switch (l.type) {
      case LoadType3::force:
      case LoadType3::torque: {
        l.body = bodyRef3(m, names, f, "body", w);
        if (l.body == kGround) fail(f["body"], w + ": a load cannot act on the ground");
        if (l.type == LoadType3::force) {
          l.point = vec3(f, "point", w, false, Vec3::Zero());
          functions3(f, "force", w, true, l.force);
        } else {
          functions3(f, "torque", w, true, l.torque);
        }
        l.body_frame = frame();
        return;
      }
      case LoadType3::spring_damper: {
        l.body = bodyRef3(m, names, f, "body_i", w);
        l.body_j = bodyRef3(m, names, f, "body_j", w);
        if (l.body == l.body_j) fail(f["body_j"], w + ": the spring joins body '" + shown(bodyName3(m, l.body)) + "' to itself");
        l.point = vec3(f, "point_i", w, false, Vec3::Zero());
        l.point_j = vec3(f, "point_j", w, false, Vec3::Zero());
        l.stiffness = number(f, "stiffness", w, false, 0.0);
        l.damping = number(f, "damping", w, false, 0.0);
        Vec3 ri, rj;
        Mat3 Ai, Aj;
        initialFrame(m, l.body, ri, Ai);
        initialFrame(m, l.body_j, rj, Aj);
        l.free_length = number(f, "free_length", w, false, (rj + Aj * l.point_j - ri - Ai * l.point).norm());
        l.actuator = function(f, "actuator", w, false, 0.0);
        nonNegative("stiffness", l.stiffness);
        nonNegative("damping", l.damping);
        nonNegative("free_length", *l.free_length);
        return;
      }
      case LoadType3::rotational_spring_damper: {
        l.joint = jointRef3(joints, f, "joint", w);
        const Joint3& jt = m.spatial.joints[static_cast<std::size_t>(l.joint)];
        if (jt.type != JointType3::revolute)
          fail(f["joint"], w + ": a rotational_spring_damper acts about a revolute joint's axis, and '" + shown(jt.name) +
                               "' is " + spatialJointName(jt.type));
        l.body = jt.body_i;
        l.body_j = jt.body_j;
        l.stiffness = number(f, "stiffness", w, false, 0.0);
        l.damping = number(f, "damping", w, false, 0.0);
        if (f["free_angle"]) {
          l.free_angle = number(f, "free_angle", w, true, 0.0);
        } else {
          sp::Frame3 fi, fj;
          initialFrame(m, jt.body_i, fi.r, fi.A);
          initialFrame(m, jt.body_j, fj.r, fj.A);
          l.free_angle = sp::relativeAngle(jt.geometry, fi, fj, 0).angle();
        }
        l.actuator = function(f, "actuator", w, false, 0.0);
        nonNegative("stiffness", l.stiffness);
        nonNegative("damping", l.damping);
        return;
      }
    }
  }

  // the subsystems section of a planar or a spatial model (bodies: its bodies, names their
  // index): each a name and a non-empty list of bodies, every body in exactly one
  template <class T>
  void readSubsystems(const Node& root, Model& m, const NameMap<T>& names) const {
    const std::vector<T>& bodies = bodiesOf<T>(m);
    const Node subs = root["subsystems"];
    if (subs && subs.IsNull()) emptySection(root, "subsystems");
    if (subs) {
      if (!subs.IsSequence()) fail(at(root, "subsystems"), std::string("'subsystems' must be a list, got ") + kindOf(subs));
      std::vector<int> owner(bodies.size(), -1);
      std::set<std::string> snames;
      for (const auto& sn : subs) {
        if (!sn.IsMap()) fail(sn, std::string("each subsystem must be a mapping, got ") + kindOf(sn));
        static const char* const fields[] = {"name", "bodies"};
        checkFields(sn, "subsystem", fields);
        Subsystem sub;
        sub.mark = markOf(sn);
        sub.name = text(sn, "name", "subsystem", true);
        const Label w("subsystem", sub.name);
        if (!snames.insert(sub.name).second) fail(sn, "duplicate subsystem name '" + shown(sub.name) + "'");
        const Node list = sn["bodies"];
        if (!list) fail(sn, w + ": missing field 'bodies'");
        if (!list.IsSequence() || list.size() == 0) fail(list, w + ": 'bodies' must be a non-empty list of body names");
        for (const auto& bn : list) {
          if (!bn.IsScalar()) fail(bn, w + ": 'bodies' must list body names");
          const int found = names.find(bn.Scalar());
          const int b = bn.Scalar() == "ground" ? kGround : found >= 0 ? found : -2;
          if (b == kGround) fail(bn, w + ": the ground belongs to no subsystem");
          if (b < 0) {
            // a joint's name: said so (a subsystem's joints follow from its bodies)
            bool joint = false;
            for (int c = 0; c < m.numConstraintElements() && !joint; ++c) joint = m.constraintName(c) == bn.Scalar();
            fail(bn, w + ": unknown body '" + shown(bn.Scalar()) + "'" +
                         (joint ? " (it is a joint or driver: a subsystem lists bodies, its joints follow from them)" : ""));
          }
          if (owner[b] == static_cast<int>(m.subsystems.size()))
            fail(bn, w + ": body '" + shown(bn.Scalar()) + "' is listed twice");
          if (owner[b] >= 0)
            fail(bn, "body '" + shown(bn.Scalar()) + "' is in subsystems '" + shown(m.subsystems[owner[b]].name) +
                         "' and '" + shown(sub.name) + "'");
          owner[b] = static_cast<int>(m.subsystems.size());
          sub.bodies.push_back(b);
        }
        m.subsystems.push_back(sub);
      }
      for (std::size_t b = 0; b < owner.size(); ++b)
        if (owner[b] < 0) fail(subs, "body '" + shown(bodies[b].name) + "' is in no subsystem (each body must be in one)");
    }
  }
  template <class T>
  static const std::vector<T>& bodiesOf(const Model& m) {
    if constexpr (std::is_same_v<T, Body3>) return m.spatial.bodies;
    else return m.bodies;
  }

  // one body but the uniqueness of its name (unique(name), called where it is checked)
  template <class Unique>
  void readBody(const Node& b, Body& body, Unique&& unique) const {
    if (!b.IsMap()) fail(b, std::string("each body must be a mapping, got ") + kindOf(b));
    static const char* const fields[] = {"name", "mass", "inertia", "position", "angle", "velocity", "angular_velocity"};
    checkFields(b, Label("body", b), fields);
    body.mark = markOf(b);
    body.name = text(b, "name", "body", true);
    const Label w("body", body.name);
    if (body.name == "ground") fail(b["name"], "body name 'ground' is reserved for the ground");
    unique(body.name);
    body.mass = number(b, "mass", w, true, 0.0);
    if (!(body.mass > 0.0)) fail(b["mass"], w + ": mass must be positive, got " + shown(b["mass"].Scalar()));
    body.inertia = number(b, "inertia", w, true, 0.0);
    if (!(body.inertia > 0.0)) fail(b["inertia"], w + ": inertia must be positive, got " + shown(b["inertia"].Scalar()));
    body.position = vec2(b, "position", w, true, Vec2::Zero());
    body.angle = number(b, "angle", w, false, 0.0);
    body.velocity = vec2(b, "velocity", w, false, Vec2::Zero());
    body.angular_velocity = number(b, "angular_velocity", w, false, 0.0);
  }

  // A long list (bodies, joints) read on this process's threads (OpenMP; OMP_NUM_THREADS), item
  // k into out[k] by read(reader, item, out[k]), each thread on a slice of the list, with a
  // Reader and a read slot of its own (yaml::Tree::setReadSlot); all but the names' uniqueness,
  // the only thing an item checks against the others (readNamedList does that after, in order).
  // False, and out empty, when the list is short, there is one thread, or any item failed: the
  // caller then reads the list on one thread, which reports the first error in the file's order.
  // What it reads is the same either way, and so is every message: with no item failing, the
  // first one the single thread would report is the first name not unique, at the same item.
  template <class T, class Read>
  bool readInParallel(const Node& list, std::vector<T>& out, Read&& read) const {
    constexpr std::size_t kMinItems = 20000;  // below, starting the threads costs more than it saves
    const std::size_t n = list.size();
    const int threads = std::min(omp_get_max_threads(), yaml::Tree::kReadSlots);
    if (n < kMinItems || threads < 2) return false;
    out.clear();
    out.resize(n);
    std::atomic<bool> failed{false};
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num(), nt = omp_get_num_threads();
      const std::size_t lo = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt),
                        hi = n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(nt);
      try {
        // the file's name as a string of this thread's own: every mark shares it, and the marks
        // of two threads would otherwise count one shared reference from two cores
        const Reader local(file_.str());
        yaml::Tree::setReadSlot(t);
        auto it = list.begin();
        for (std::size_t k = 0; k < lo; ++k) ++it;
        for (std::size_t k = lo; k < hi && !failed.load(std::memory_order_relaxed); ++k, ++it) read(local, *it, out[k]);
      } catch (...) {
        failed.store(true, std::memory_order_relaxed);
      }
      yaml::Tree::setReadSlot(0);
    }
    if (failed.load()) {
      out.clear();
      out.shrink_to_fit();
      return false;
    }
    return true;
  }

  // A list of named items (bodies, joints) into out: read(reader, item, out_item, unique) reads
  // one, calling unique(name) where its name is to be checked against the ones before it (in
  // index, a NameMap of out). On threads when readInParallel takes the list, the names then
  // checked in order on this thread; else item by item, as the list is.
  template <class T, class Index, class Read>
  void readNamedList(const Node& list, std::vector<T>& out, Index& index, const char* kind, Read&& read) const {
    const auto unique = [&](const Node& item, const std::string& name, std::size_t k) {
      if (!index.emplace(name, static_cast<int>(k))) fail(item, std::string("duplicate ") + kind + " name '" + shown(name) + "'");
    };
    if (readInParallel(list, out, [&](const Reader& r, const Node& item, T& x) { read(r, item, x, [](auto&&...) {}); })) {
      std::size_t k = 0;
      for (const auto& item : list) {
        index.prefetch(k + NameIndex::kPrefetchAhead);
        unique(item, out[k].name, k);
        ++k;
      }
      return;
    }
    out.reserve(list.size());
    for (const auto& item : list) {
      T x;
      read(*this, item, x, [&](const std::string& name) { unique(item, name, out.size()); });
      out.push_back(std::move(x));
    }
  }

  Model read(const Node& root) const {
    Model m;
    m.mark = {file_, 1, 1};
    if (!root.IsMap())
      fail(root, std::string("a model file must be a mapping with 'bodies' and 'joints', got ") + kindOf(root));
    static const char* const top[] = {"dimension", "name", "gravity", "bodies", "joints", "drivers", "forces", "subsystems", "simulation"};
    checkFields(root, "model", top);
    m.dimension = dimensionOf(root);
    m.name = text(root, "name", "model", false, "model");
    if (m.dimension == 3) {
      readSpatial(root, m);
      readSimulation(root, m);
      m.validate();
      return m;
    }
    m.gravity = vec2(root, "gravity", "model", false, Vec2(0.0, -9.81));

    const Node bodies = root["bodies"];
    if (!bodies) fail(root, "model: missing field 'bodies'");
    if (!bodies.IsSequence()) fail(at(root, "bodies"), std::string("'bodies' must be a list, got ") + kindOf(bodies));
    if (bodies.size() == 0) fail(bodies, "'bodies' is empty: a model needs at least one body");
    BodyIndex names(m.bodies);
    // (a list's size is at most its file's bytes)
    names.reserve(bodies.size());
    readNamedList(bodies, m.bodies, names, "body",
                  [](const Reader& r, const Node& b, Body& body, auto&& unique) { r.readBody(b, body, unique); });

    const Node joints = root["joints"];
    if (joints && joints.IsNull()) emptySection(root, "joints");
    if (joints && !joints.IsSequence())
      fail(joints, std::string("'joints' must be a list, got ") + kindOf(joints));
    JointIndex jindex(m.joints);  // joint names (the drivers' below: one name space)
    if (joints && joints.IsSequence()) jindex.reserve(joints.size());
    std::vector<const char*> joint_names, all_joint_fields;
    // each type's fields and name for messages, once (not per joint)
    std::vector<std::vector<const char*>> joint_fields;
    std::vector<std::string> joint_kinds;
    for (int k = 0; k < elements::numJointTypes(); ++k) {
      const elements::ConstraintTypeInfo& info = elements::jointType(static_cast<JointType>(k));
      joint_fields.push_back({"name", "type", "body_i", "body_j"});
      joint_fields.back().insert(joint_fields.back().end(), info.fields.begin(), info.fields.end());
      joint_kinds.push_back(std::string("a ") + info.name + " joint");
      joint_names.push_back(info.name);
      for (const char* a : info.aliases) joint_names.push_back(a);
      for (const char* f : info.fields) all_joint_fields.push_back(f);
    }
    // one joint but the uniqueness of its name (unique(name), called where it is checked)
    const auto readJoint = [&](const Reader& r, const Node& j, Joint& jt, auto&& unique) {
      if (!j.IsMap()) r.fail(j, std::string("each joint must be a mapping, got ") + kindOf(j));
      jt.mark = r.markOf(j);
      const Label w0("joint", j);
      const std::string type = r.text(j, "type", w0, true);
      if (!elements::jointTypeByName(type, jt.type))
        r.fail(j["type"], w0 + ": unknown joint type '" + shown(type) + "' (" + suggestion(type, joint_names) +
                              "expected one of: " + listOf(joint_names) + ")");
      const std::size_t t = static_cast<std::size_t>(jt.type);
      r.checkFields(j, w0, joint_fields[t], all_joint_fields, joint_kinds[t]);
      jt.name = r.text(j, "name", "joint", true);
      const Label w("joint", jt.name);
      unique(jt.name);
      jt.body_i = r.bodyRef(m, names, j, "body_i", w);
      jt.body_j = r.bodyRef(m, names, j, "body_j", w);
      if (jt.body_i == jt.body_j)
        r.fail(j["body_j"], w + " joins body '" + shown(m.bodyName(jt.body_i)) + "' to itself (body_i and body_j must differ)");
      // (a joint reads the bodies, never the joints: jindex is not asked)
      elements::readJoint(Fields(r, j, w, m, names, jindex), jt);
    };
    if (joints && joints.IsSequence()) readNamedList(joints, m.joints, jindex, "joint", readJoint);

    const Node drivers = root["drivers"];
    if (drivers && drivers.IsNull()) emptySection(root, "drivers");
    if (drivers && !drivers.IsSequence())
      fail(drivers, std::string("'drivers' must be a list, got ") + kindOf(drivers));
    if (drivers && drivers.IsSequence()) {
      std::vector<const char*> driver_names, all_driver_fields;
      for (int k = 0; k < elements::numDriverTypes(); ++k) {
        const elements::ConstraintTypeInfo& info = elements::driverType(static_cast<DriverType>(k));
        driver_names.push_back(info.name);
        for (const char* f : info.fields) all_driver_fields.push_back(f);
      }
      std::unordered_map<std::string, int> driver_index;
      std::unordered_map<long long, int> driven_by;  // a coordinate (even) or a joint (odd) -> its first driver
      for (const auto& d : drivers) {
        if (!d.IsMap()) fail(d, std::string("each driver must be a mapping, got ") + kindOf(d));
        Driver dr;
        dr.mark = markOf(d);
        const Label w0("driver", d);
        const std::string type = text(d, "type", w0, true);
        if (!elements::driverTypeByName(type, dr.type))
          fail(d["type"], w0 + ": unknown driver type '" + shown(type) + "' (" + suggestion(type, driver_names) +
                              "expected one of: " + listOf(driver_names) + ")");
        const elements::ConstraintTypeInfo& info = elements::driverType(dr.type);
        std::vector<const char*> fields = {"name", "type"};
        fields.insert(fields.end(), info.fields.begin(), info.fields.end());
        checkFields(d, w0, fields, all_driver_fields, std::string("a ") + info.name + " driver");
        dr.name = text(d, "name", "driver", true);
        const Label w("driver", dr.name);
        if (jindex.count(dr.name) || !driver_index.emplace(dr.name, 0).second)
          fail(d, "duplicate name '" + shown(dr.name) + "' (joints and drivers share one set of names)");
        elements::readDriver(Fields(*this, d, w, m, names, jindex), dr);
        // two drivers on one coordinate or one joint: redundant (a singular matrix at the start);
        // what each drives, hashed (the first driver of each)
        const long long driven = dr.type == DriverType::coordinate ? 2 * (3LL * (dr.body + 1LL) + dr.coordinate)
                                                                   : 2LL * dr.joint + 1;
        const auto [first, fresh] = driven_by.emplace(driven, static_cast<int>(m.drivers.size()));
        if (!fresh)
          fail(d, w + " drives what driver '" + shown(m.drivers[static_cast<std::size_t>(first->second)].name) +
                      "' drives already (redundant drivers)");
        m.drivers.push_back(std::move(dr));
      }
    }

    const Node forces = root["forces"];
    if (forces && forces.IsNull()) emptySection(root, "forces");
    if (forces && !forces.IsSequence())
      fail(forces, std::string("'forces' must be a list, got ") + kindOf(forces));
    if (forces && forces.IsSequence()) {
      std::vector<const char*> force_names, all_force_fields;
      for (int k = 0; k < elements::numForceTypes(); ++k) {
        const elements::ForceTypeInfo& info = elements::forceType(static_cast<LoadType>(k));
        force_names.push_back(info.name);
        for (const char* f : info.fields) all_force_fields.push_back(f);
      }
      for (const auto& f : forces) {
        if (!f.IsMap()) fail(f, std::string("each force must be a mapping, got ") + kindOf(f));
        Load l;
        l.mark = markOf(f);
        const Label w0("force", f);
        const std::string type = text(f, "type", w0, true);
        if (!elements::forceTypeByName(type, l.type))
          fail(f["type"], w0 + ": unknown load type '" + shown(type) + "' (" + suggestion(type, force_names) +
                              "expected one of: " + listOf(force_names) + ")");
        const elements::ForceTypeInfo& info = elements::forceType(l.type);
        std::vector<const char*> fields = {"name", "type"};
        fields.insert(fields.end(), info.fields.begin(), info.fields.end());
        checkFields(f, w0, fields, all_force_fields, std::string("a load of type ") + info.name);
        l.name = text(f, "name", "force", false, "force" + std::to_string(m.loads.size() + 1));
        const Label w("force", l.name);
        info.read(Fields(*this, f, w, m, names, jindex), l);
        m.loads.push_back(std::move(l));
      }
    }

    readSubsystems(root, m, names);

    readSimulation(root, m);
    m.validate();
    elements::validate(m);
    return m;
  }

  // the simulation settings (planar and spatial models alike)
  void readSimulation(const Node& root, Model& m) const {
    const Node sim = root["simulation"];
    if (sim && sim.IsNull()) emptySection(root, "simulation");
    if (sim) {
      if (!sim.IsMap()) fail(sim, std::string("'simulation' must be a mapping, got ") + kindOf(sim));
      static const char* const fields[] = {"t_end",      "report_step", "tol",  "nr_tol", "solver",    "ordering",
                                           "integrator", "error_norm",  "rtol", "atol",   "fixed_step", "projection"};
      checkFields(sim, "simulation", fields);
      Settings& s = m.settings;
      s.t_end = number(sim, "t_end", "simulation", false, s.t_end);
      s.report_step = number(sim, "report_step", "simulation", false, s.report_step);
      s.tol = number(sim, "tol", "simulation", false, s.tol);
      s.nr_tol = number(sim, "nr_tol", "simulation", false, s.nr_tol);
      s.solver = choice(sim, "solver", "simulation", false, s.solver, kSolvers);
      s.ordering = choice(sim, "ordering", "simulation", false, s.ordering, kOrderings);
      s.integrator = choice(sim, "integrator", "simulation", false, s.integrator, kIntegratorNames);
      s.error_norm = choice(sim, "error_norm", "simulation", false, s.error_norm, kErrorNormNames);
      s.rtol = number(sim, "rtol", "simulation", false, s.rtol);
      s.atol = number(sim, "atol", "simulation", false, s.atol);
      s.fixed_step = number(sim, "fixed_step", "simulation", false, s.fixed_step);
      s.projection = choice(sim, "projection", "simulation", false, s.projection, kProjectionNames);
      // 0: the default (rtol = tol, atol = rtol; no fixed step)
      for (const char* k : {"rtol", "atol"}) {
        const double v = k[0] == 'r' ? s.rtol : s.atol;
        if (sim[k] && !(v == 0.0 || (v >= Settings::kMinTol && v < 1.0)))
          fail(sim[k], std::string("simulation: ") + k + " must be 0 (the default) or lie in [" + num(Settings::kMinTol) +
                           " (100 epsilon), 1), got " + shown(sim[k].Scalar()));
      }
      if (sim["fixed_step"] && !(s.fixed_step == 0.0 || (s.fixed_step > 0.0 && s.fixed_step <= s.t_end)))
        fail(sim["fixed_step"], "simulation: fixed_step must be 0 (adaptive steps) or positive and at most t_end (" +
                                    num(s.t_end) + "), got " + shown(sim["fixed_step"].Scalar()));
      if (sim["fixed_step"] && s.fixed_step > 0.0 && s.t_end / s.fixed_step > 1e12)
        fail(sim["fixed_step"], "simulation: t_end / fixed_step exceeds 1e12 steps; raise fixed_step");
      // whether the integrator and the fixed step go together is checked when the run starts,
      // after the command line's options (a file with rk4 may get its --fixed-step there)
      if (!(s.t_end > 0.0)) fail(sim["t_end"], "simulation: t_end must be positive");
      if (!(s.report_step > 0.0)) fail(sim["report_step"], "simulation: report_step must be positive");
      if (!(s.tol > 0.0 && s.tol < 1.0)) fail(sim["tol"], "simulation: tol must lie in (0, 1)");
      if (!(s.nr_tol > 0.0 && s.nr_tol < 1.0)) fail(sim["nr_tol"], "simulation: nr_tol must lie in (0, 1)");
      for (const char* k : {"tol", "nr_tol"})
        if ((k[0] == 't' ? s.tol : s.nr_tol) < Settings::kMinTol)
          fail(sim[k], std::string("simulation: ") + k + " is below what double precision can reach: at least " +
                           num(Settings::kMinTol) + " (100 epsilon), got " + shown(sim[k].Scalar()));
      if (s.t_end / s.report_step > kMaxReports)
        fail(sim["report_step"] ? sim["report_step"] : sim["t_end"],
             "simulation: t_end / report_step exceeds 1e7 report times; raise report_step");
    }
  }

 private:
  FileName file_;
};

// Watches one document's events: where its first node is and whether it holds anything.
class DocumentProbe : public YAML::EventHandler {
 public:
  bool any = false;      // a node was seen
  bool content = false;  // a node other than null was seen
  YAML::Mark first;      // the first node

  void reset() { any = content = false; }
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { see(m, false); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { see(m, true); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string&) override { see(m, true); }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    see(m, true);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    see(m, true);
  }
  void OnMapEnd() override {}

 private:
  void see(const YAML::Mark& m, bool c) {
    if (!any) first = m;
    any = true;
    content = content || c;
  }
};

ModelError syntaxError(const std::string& name, const YAML::Mark& m, const std::string& msg) {
  return ModelError({name, m.line >= 0 ? m.line + 1 : 1, m.column >= 0 ? m.column + 1 : 1}, oneLine("not valid YAML: " + msg));
}

// Everything after the first document. A model file holds one document. And yaml-cpp 0.7 stops
// at a stray ',' outside brackets without an error: it reads the same empty document from it
// again and again (YAML::LoadAll then never ends: jbeder/yaml-cpp#1040, #1319). So the documents
// are read one at a time here, and a document that does not move on is an error.
void checkRestOfStream(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentProbe probe;
  int last = -1;
  for (std::size_t k = 0; k < text.size() + 2; ++k) {
    probe.reset();
    if (!parser.HandleNextDocument(probe)) return;
    if (k > 0 && probe.content)
      throw ModelError({name, probe.first.line + 1, probe.first.column + 1},
                       "a second YAML document: a model file holds one model (remove the '---' line before it)");
    if (probe.any && !probe.content) {
      if (probe.first.pos == last) {
        const std::size_t at = static_cast<std::size_t>(std::max(0, probe.first.pos));
        const std::string what = at < text.size() ? "'" + shown(text.substr(at, 1)) + "'" : "end of file";
        throw syntaxError(name, probe.first, "unexpected " + what);
      }
      last = probe.first.pos;
    }
  }
  throw ModelError({name, 1, 1}, "not valid YAML: the parser does not get through the file");
}

// True when nothing but white space, comments, closing brackets and '...' lines follows the last
// node of the document YAML::Load returned: the parser then read the whole file, and the second
// pass of checkRestOfStream (as long as the first: the scanner dominates both) has nothing to
// find. Conservative: whatever it does not recognise after that node (a ',' or any other text,
// '---', block scalars, anchors, tags) sends the file through the full check.
// (not inlined: inlined into parse(), GCC 12 warns falsely of -Wfree-nonheap-object on its stack)
[[gnu::noinline]] bool restIsEmpty(const std::string& text, const yaml::Node& root) {
  // the node that starts last
  int last = -1;
  bool last_scalar = false;
  std::vector<yaml::Node> stack{root};
  while (!stack.empty()) {
    const yaml::Node n = stack.back();
    stack.pop_back();
    const int pos = n.mark().pos;
    if (pos < 0) return false;
    if (pos > last) last = pos, last_scalar = n.IsScalar();
    if (n.IsMap()) {
      for (const auto& kv : n) {
        stack.push_back(kv.first);
        stack.push_back(kv.second);
      }
    } else if (n.IsSequence()) {
      for (const auto& e : n) stack.push_back(e);
    }
  }
  if (!last_scalar) return false;
  const std::size_t size = text.size();
  std::size_t i = static_cast<std::size_t>(last);
  if (i >= size) return false;
  // skip that scalar
  const char c0 = text[i];
  if (c0 == '"' || c0 == '\'') {
    for (++i; i < size; ++i) {
      if (c0 == '"' && text[i] == '\\') {
        ++i;
      } else if (text[i] == c0) {
        if (c0 == '\'' && i + 1 < size && text[i + 1] == '\'') {
          ++i;
        } else {
          break;
        }
      }
    }
    if (i >= size) return false;
    ++i;
  } else {
    if (c0 == '|' || c0 == '>' || c0 == '&' || c0 == '*' || c0 == '!') return false;
    while (i < size && text[i] != '\n' && text[i] != '\r' && text[i] != ',' && text[i] != ']' && text[i] != '}' &&
           !(text[i] == '#' && i > 0 && (text[i - 1] == ' ' || text[i - 1] == '\t')))
      ++i;
  }
  // then only blanks, comments, closing brackets and document-end lines
  while (i < size) {
    const char c = text[i];
    if (c == '\n' || c == ' ' || c == '\t' || c == ']' || c == '}') {
      ++i;
    } else if (c == '\r' && i + 1 < size && text[i + 1] == '\n') {
      i += 2;
    } else if (c == '#') {
      while (i < size && text[i] != '\n') ++i;
    } else if ((i == 0 || text[i - 1] == '\n') && text.compare(i, 3, "...") == 0 &&
               (i + 3 == size || text[i + 3] == ' ' || text[i + 3] == '\t' || text[i + 3] == '\n' ||
                text.compare(i + 3, 2, "\r\n") == 0)) {
      i += 3;
    } else {
      return false;
    }
  }
  return true;
}

// Anchors and aliases, bounded before yaml-cpp builds the tree: an alias inside the node it
// names (a cycle: every walk of the tree would never end) is an error, and so are aliases that
// expand the document beyond kMaxExpandedNodes nodes (nine levels of nine-fold aliases, the
// "billion laughs", would otherwise take the reader's time and memory without bound). yaml-cpp
// shares an aliased node rather than copying it, but everything that walks the tree visits it
// once per alias.
constexpr double kMaxExpandedNodes = 1e7;

class AliasCheck : public YAML::EventHandler {
 public:
  explicit AliasCheck(std::string name) : name_(std::move(name)) {}
  void OnDocumentStart(const YAML::Mark& m) override {
    moved_ = m.pos != last_pos_;
    last_pos_ = m.pos;
  }
  void OnDocumentEnd() override {}
  /// The last document started further on in the text than the one before.
  bool movedOn() const { return moved_; }
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override { leaf(m, a); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t a, const std::string&) override { leaf(m, a); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t a) override {
    for (const Open& o : open_)
      if (o.anchor == a)
        throw ModelError({name_, m.line + 1, m.column + 1}, "an alias inside the node it refers to (a cycle)");
    const double n = a < size_.size() ? size_[a] : 1.0;
    add(m, n);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    start(m, a);
  }
  void OnSequenceEnd() override { end(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    start(m, a);
  }
  void OnMapEnd() override { end(); }

 private:
  struct Open {
    YAML::anchor_t anchor;
    double nodes;  // expanded nodes below and including it
  };
  void add(const YAML::Mark& m, double n) {
    total_ += n;
    if (!open_.empty()) open_.back().nodes += n;
    if (total_ > kMaxExpandedNodes)
      throw ModelError({name_, m.line + 1, m.column + 1},
                       "the aliases expand the document beyond 1e7 nodes (an alias bomb?): write the model out");
  }
  void leaf(const YAML::Mark& m, YAML::anchor_t a) {
    record(a, 1.0);
    add(m, 1.0);
  }
  void start(const YAML::Mark& m, YAML::anchor_t a) {
    add(m, 1.0);
    open_.push_back({a, 1.0});
  }
  void end() {
    const Open o = open_.back();
    open_.pop_back();
    if (!open_.empty()) open_.back().nodes += o.nodes - 1.0;  // its own node was counted at its start
    record(o.anchor, o.nodes);
  }
  void record(YAML::anchor_t a, double n) {
    if (a == YAML::NullAnchor) return;
    if (size_.size() <= a) size_.resize(a + 1, 1.0);
    size_[a] = n;
  }
  std::string name_;
  std::vector<Open> open_;
  std::vector<double> size_;  // expanded nodes of each anchor
  double total_ = 0.0;
  int last_pos_ = -1;
  bool moved_ = true;
};

void checkAliases(const std::string& text, const std::string& name) {
  // no anchor without '&': most files skip the extra pass
  if (text.find('&') == std::string::npos) return;
  std::istringstream in(text);
  YAML::Parser parser(in);
  AliasCheck check(name);
  try {
    // yaml-cpp 0.7 reads the same empty document again and again at a stray ',' (see
    // checkRestOfStream): at most as many documents as the text has bytes, and the syntax error
    // is the reader proper's to report
    for (std::size_t k = 0; k < text.size() + 2 && parser.HandleNextDocument(check); ++k)
      if (k > 0 && !check.movedOn()) return;
  } catch (const YAML::Exception&) {
    // syntax errors are reported by the reader proper, with its messages
  }
}

// The length of the UTF-8 sequence at text[i] (RFC 3629: no overlong forms, no surrogates, nothing
// above U+10FFFF), 0 when it is not one
std::size_t utf8Length(std::string_view text, std::size_t i) {
  const auto at = [&](std::size_t k) { return i + k < text.size() ? static_cast<unsigned char>(text[i + k]) : 0u; };
  const unsigned c = at(0);
  const auto tail = [&](std::size_t k) { return (at(k) & 0xc0u) == 0x80u; };
  if (c < 0x80) return 1;
  if (c >= 0xc2 && c <= 0xdf) return tail(1) ? 2 : 0;
  if (c >= 0xe0 && c <= 0xef) {
    const unsigned lo = c == 0xe0 ? 0xa0 : 0x80, hi = c == 0xed ? 0x9f : 0xbf;
    return at(1) >= lo && at(1) <= hi && tail(2) ? 3 : 0;
  }
  if (c >= 0xf0 && c <= 0xf4) {
    const unsigned lo = c == 0xf0 ? 0x90 : 0x80, hi = c == 0xf4 ? 0x8f : 0xbf;
    return at(1) >= lo && at(1) <= hi && tail(2) && tail(3) ? 4 : 0;
  }
  return 0;
}

// YAML text holds no control characters but tab, line feed and carriage return: the first
// other one (a NUL byte of a binary file, an escape code) is reported where it is (yaml-cpp
// reports a NUL a line later, as an unknown escape). And the text is UTF-8: a byte that is not
// (a Latin-1 letter, a damaged file) is reported where it is too (yaml-cpp takes it into names,
// messages and CSV headers as it is); a UTF-16 or UTF-32 file is named as such.
void checkControlCharacters(std::string_view text, const std::string& name) {
  if (text.compare(0, 2, "\xff\xfe") == 0 || text.compare(0, 2, "\xfe\xff") == 0 ||
      text.compare(0, 4, std::string("\0\0\xfe\xff", 4)) == 0)
    throw ModelError({name, 1, 1}, "the file is UTF-16 or UTF-32 text (it starts with that byte order mark): "
                                   "save it as UTF-8");
  // the line and column of text[at], counted only for a message (a line ends at LF, CR LF or a
  // lone CR, YAML's line breaks; columns count bytes, as yaml-cpp's)
  const auto place = [&](std::size_t at) {
    int line = 1, column = 1;
    for (std::size_t i = 0; i < at; ++i) {
      const char c = text[i];
      if (c == '\n' || (c == '\r' && (i + 1 == text.size() || text[i + 1] != '\n'))) ++line, column = 1;
      else ++column;
    }
    return SourceMark{name, line, column};
  };
  // eight bytes at a time where they are all printable ASCII (0x20 to 0x7e: with the high bit
  // clear, b + 0x60 sets it exactly when b >= 0x20 and b + 1 exactly when b = 0x7f, no carry
  // between bytes), else one byte
  constexpr std::uint64_t kHigh = 0x8080808080808080ull, kOnes = 0x0101010101010101ull;
  for (std::size_t i = 0; i < text.size();) {
    if (i + 8 <= text.size()) {
      std::uint64_t w = 0;
      std::memcpy(&w, text.data() + i, 8);
      if ((w & kHigh) == 0 && ((w + 0x60 * kOnes) & kHigh) == kHigh && ((w + kOnes) & kHigh) == 0) {
        i += 8;
        continue;
      }
    }
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      throw ModelError(place(i), std::string("control character ") + buf +
                                     (c == 0 ? " (a NUL byte: a binary file, not YAML)" : " (not YAML text)"));
    }
    if (c >= 0x80) {
      const std::size_t n = utf8Length(text, i);
      if (n == 0) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\x%02x", c);
        throw ModelError(place(i), std::string("byte ") + buf + " is not UTF-8 text (a model file is UTF-8: save it as such)");
      }
      i += n;
      continue;
    }
    ++i;
  }
}

Model parse(std::string_view text, const std::string& name) {
  checkControlCharacters(text, name);
  // the files skymbd writes take the fast scanner, the rest yaml-cpp's parser (io/yaml_tree.hpp),
  // which reads from a std::string of its own (the tree's scalars point into it)
  std::string owned;
  yaml::Tree tree;
  if (!yaml::fastTree(text, tree)) {
    owned.assign(text);
    checkAliases(owned, name);
    try {
      yaml::buildTree(owned, tree);
      if (!restIsEmpty(owned, tree.root())) checkRestOfStream(owned, name);
    } catch (const YAML::DeepRecursion& e) {
      throw syntaxError(name, e.mark, "nested too deeply");
    } catch (const YAML::Exception& e) {
      throw syntaxError(name, e.mark, e.msg);
    }
  }
  const yaml::Node root = tree.root();
  if (!root || root.IsNull()) throw ModelError({name, 1, 1}, "the file is empty (no model in it)");
  try {
    return Reader(name).read(root);
  } catch (const YAML::Exception& e) {
    throw ModelError({name, e.mark.line >= 0 ? e.mark.line + 1 : 1, e.mark.column >= 0 ? e.mark.column + 1 : 1},
                     oneLine(e.msg));
  }
}

// shortest text that reads back to the same double
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string vec(const Vec2& v) { return "[" + num(v.x()) + ", " + num(v.y()) + "]"; }
std::string vec(const Vec3& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

// a name as a YAML scalar that reads back as the same text: plain when that is safe, else quoted
std::string yamlName(const std::string& s) {
  bool plain = !s.empty() && s != "null" && s != "Null" && s != "NULL" && s != "~";
  for (std::size_t i = 0; i < s.size() && plain; ++i) {
    const char c = s[i];
    plain = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || (i > 0 && (c == '.' || c == '-'));
  }
  if (plain) return s;
  std::string q = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      q += '\\';
      q += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789abcdef";
      q += "\\x";
      q += hex[c >> 4];
      q += hex[c & 15];
    } else {
      q += static_cast<char>(c);
    }
  }
  return q + "\"";
}

// a time function: a constant as its number, an expression as a quoted string
std::string functionText(const TimeFunction& f) {
  if (f.isConstant() && f.text().empty()) return num(f.value(0.0));
  if (f.isConstant()) {
    double v = 0.0;
    const std::string& t = f.text();
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec == std::errc() && r.ptr == t.data() + t.size()) return num(v);
  }
  std::string q = yamlName(f.text());
  return q.front() == '"' ? q : "\"" + q + "\"";
}

// an element's fields as ", key: value" in a flow mapping
class Sink final : public elements::FieldSink {
 public:
  Sink(std::ostream& os, const Model& m) : os_(os), m_(m) {}
  void number(const char* key, double v) override { os_ << ", " << key << ": " << num(v); }
  void vec2(const char* key, const Vec2& v) override { os_ << ", " << key << ": " << vec(v); }
  void body(const char* key, int b) override { os_ << ", " << key << ": " << yamlName(m_.bodyName(b)); }
  void joint(const char* key, int j) override { os_ << ", " << key << ": " << yamlName(m_.joints.at(j).name); }
  void function(const char* key, const TimeFunction& f) override { os_ << ", " << key << ": " << fn(f); }
  void functions2(const char* key, const TimeFunction& x, const TimeFunction& y) override {
    os_ << ", " << key << ": [" << fn(x) << ", " << fn(y) << "]";
  }
  void word(const char* key, const char* w) override { os_ << ", " << key << ": " << w; }

 private:
  static std::string fn(const TimeFunction& f) { return functionText(f); }
  std::ostream& os_;
  const Model& m_;
};

}  // namespace

Model readModelFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ModelError({path, 0, 0}, "is a directory, not a model file");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError({path, 0, 0}, std::string("cannot open the file: ") + std::strerror(errno ? errno : ENOENT));
  // read in pieces up to a limit: a device or pipe without end (/dev/zero) is an error, not a
  // memory that grows without bound
  constexpr std::size_t kMaxModelBytes = std::size_t{1} << 29;
  const char* const too_large = "the file is larger than 512 MiB: not a model file this reader takes";
  if (std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) > kMaxModelBytes)
    throw ModelError({path, 0, 0}, too_large);
  // Copied, not mapped: the reader checks the text once and reads its list items again later,
  // so it needs a snapshot (a mapped file truncated meanwhile is a SIGBUS, one rewritten in place
  // changes what was checked already). A regular file's size up front: no doubling copies.
  std::string text;
  if (std::filesystem::is_regular_file(path, ec)) text.reserve(static_cast<std::size_t>(std::filesystem::file_size(path, ec)) + 1);
  std::vector<char> buf(std::size_t{1} << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    text.append(buf.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxModelBytes)
      throw ModelError({path, 0, 0}, too_large);
  }
  if (in.bad()) throw ModelError({path, 0, 0}, "cannot read the file");
  return parse(text, path);
}

Model readModelString(const std::string& text, const std::string& name) { return parse(text, name); }

std::string writeModelYaml(const Model& m) {
  std::ostringstream os;
  writeModelYaml(m, os);
  return os.str();
}

void writeModelYaml(const Model& m, std::ostream& os) {
  if (m.dimension == 3) {
    writeSpatialYaml(m, os);
    return;
  }
  os << "# skymbd model (schema: docs/model-format.md)\n";
  os << "name: " << yamlName(m.name) << "\n";
  os << "gravity: " << vec(m.gravity) << "\n";
  os << "bodies:\n";
  for (const Body& b : m.bodies) {
    os << "  - {name: " << yamlName(b.name) << ", mass: " << num(b.mass) << ", inertia: " << num(b.inertia)
       << ", position: " << vec(b.position) << ", angle: " << num(b.angle);
    if (b.velocity != Vec2::Zero()) os << ", velocity: " << vec(b.velocity);
    if (b.angular_velocity != 0.0) os << ", angular_velocity: " << num(b.angular_velocity);
    os << "}\n";
  }
  os << (m.joints.empty() ? "joints: []\n" : "joints:\n");  // "joints:" alone has no value: an error
  for (const Joint& j : m.joints) {
    os << "  - {name: " << yamlName(j.name) << ", type: " << elements::jointType(j.type).name
       << ", body_i: " << yamlName(m.bodyName(j.body_i)) << ", body_j: " << yamlName(m.bodyName(j.body_j));
    Sink sink(os, m);
    elements::writeJoint(j, sink);
    os << "}\n";
  }
  if (!m.drivers.empty()) {
    os << "drivers:\n";
    for (const Driver& d : m.drivers) {
      os << "  - {name: " << yamlName(d.name) << ", type: " << elements::driverType(d.type).name;
      Sink sink(os, m);
      elements::writeDriver(d, sink);
      os << "}\n";
    }
  }
  if (!m.loads.empty()) {
    os << "forces:\n";
    for (const Load& l : m.loads) {
      os << "  - {name: " << yamlName(l.name) << ", type: " << elements::forceType(l.type).name;
      Sink sink(os, m);
      elements::forceType(l.type).write(l, sink);
      os << "}\n";
    }
  }
  writeSubsystems(m, os);
  writeSettings(m.settings, os);
}

namespace {

// the subsystems section, one line per subsystem (planar and spatial models alike)
void writeSubsystems(const Model& m, std::ostream& os) {
  if (m.subsystems.empty()) return;
  os << "subsystems:\n";
  for (const Subsystem& sub : m.subsystems) {
    os << "  - {name: " << yamlName(sub.name) << ", bodies: [";
    for (std::size_t k = 0; k < sub.bodies.size(); ++k) os << (k ? ", " : "") << yamlName(m.bodyName(sub.bodies[k]));
    os << "]}\n";
  }
}

// the simulation settings, one line (planar and spatial models alike)
void writeSettings(const Settings& s, std::ostream& os) {
  os << "simulation: {t_end: " << num(s.t_end) << ", report_step: " << num(s.report_step) << ", tol: " << num(s.tol)
     << ", nr_tol: " << num(s.nr_tol);
  const Settings defaults;
  if (s.solver != defaults.solver) os << ", solver: " << yamlName(s.solver);
  if (s.ordering != defaults.ordering) os << ", ordering: " << yamlName(s.ordering);
  if (s.integrator != defaults.integrator) os << ", integrator: " << yamlName(s.integrator);
  if (s.error_norm != defaults.error_norm) os << ", error_norm: " << yamlName(s.error_norm);
  if (s.rtol != defaults.rtol) os << ", rtol: " << num(s.rtol);
  if (s.atol != defaults.atol) os << ", atol: " << num(s.atol);
  if (s.fixed_step != defaults.fixed_step) os << ", fixed_step: " << num(s.fixed_step);
  if (s.projection != defaults.projection) os << ", projection: " << yamlName(s.projection);
  os << "}\n";
}

// a spatial model: every field of every element, in the order of the schema's tables
void writeSpatialYaml(const Model& m, std::ostream& os) {
  const SpatialModel& sm = m.spatial;
  const auto body = [&](int b) {
    return yamlName(b == kGround ? std::string("ground") : sm.bodies.at(static_cast<std::size_t>(b)).name);
  };
  os << "# skymbd model (schema: docs/model-format.md, spatial models)\n";
  os << "dimension: 3\n";
  os << "name: " << yamlName(m.name) << "\n";
  os << "gravity: " << vec(sm.gravity) << "\n";
  os << "bodies:\n";
  for (const Body3& b : sm.bodies) {
    const Mat3& J = b.inertia;
    const Quat& p = b.orientation;
    os << "  - {name: " << yamlName(b.name) << ", mass: " << num(b.mass) << ", inertia: [" << num(J(0, 0)) << ", "
       << num(J(1, 1)) << ", " << num(J(2, 2)) << ", " << num(J(0, 1)) << ", " << num(J(0, 2)) << ", " << num(J(1, 2))
       << "], position: " << vec(b.position) << ", orientation: [" << num(p[0]) << ", " << num(p[1]) << ", "
       << num(p[2]) << ", " << num(p[3]) << "], velocity: " << vec(b.velocity)
       << ", angular_velocity: " << vec(b.angular_velocity) << "}\n";
  }
  os << (sm.joints.empty() ? "joints: []\n" : "joints:\n");
  for (const Joint3& j : sm.joints) {
    os << "  - {name: " << yamlName(j.name) << ", type: " << spatialJointName(j.type) << ", body_i: " << body(j.body_i)
       << ", body_j: " << body(j.body_j);
    const JointGeometry3& g = j.geometry;
    for (const SpatialJointSchema& t : kSpatialJoints) {
      if (t.type != j.type) continue;
      for (const std::string_view f : t.fields) {
        os << ", " << f << ": ";
        if (f == "point_i") os << vec(g.point_i);
        else if (f == "point_j") os << vec(g.point_j);
        else if (f == "axis_i") os << vec(g.axis_i);
        else if (f == "axis_j") os << vec(g.axis_j);
        else if (f == "ref_i") os << vec(g.ref_i);
        else if (f == "ref_j") os << vec(g.ref_j);
        else os << num(g.distance);
      }
    }
    os << "}\n";
  }
  if (!sm.drivers.empty()) {
    os << "drivers:\n";
    for (const Driver3& d : sm.drivers)
      os << "  - {name: " << yamlName(d.name) << ", type: joint, joint: "
         << yamlName(sm.joints.at(static_cast<std::size_t>(d.joint)).name) << ", position: " << functionText(d.position)
         << "}\n";
  }
  if (!sm.loads.empty()) {
    os << "forces:\n";
    const auto fns = [](const TimeFunction (&f)[3]) {
      return "[" + functionText(f[0]) + ", " + functionText(f[1]) + ", " + functionText(f[2]) + "]";
    };
    for (const Load3& l : sm.loads) {
      os << "  - {name: " << yamlName(l.name) << ", type: " << spatialLoadName(l.type);
      switch (l.type) {
        case LoadType3::force:
          os << ", body: " << body(l.body) << ", point: " << vec(l.point) << ", force: " << fns(l.force)
             << ", frame: " << (l.body_frame ? "body" : "global");
          break;
        case LoadType3::torque:
          os << ", body: " << body(l.body) << ", torque: " << fns(l.torque) << ", frame: " << (l.body_frame ? "body" : "global");
          break;
        case LoadType3::spring_damper:
          os << ", body_i: " << body(l.body) << ", point_i: " << vec(l.point) << ", body_j: " << body(l.body_j)
             << ", point_j: " << vec(l.point_j) << ", stiffness: " << num(l.stiffness);
          if (l.free_length) os << ", free_length: " << num(*l.free_length);
          os << ", damping: " << num(l.damping) << ", actuator: " << functionText(l.actuator);
          break;
        case LoadType3::rotational_spring_damper:
          os << ", joint: " << yamlName(sm.joints.at(static_cast<std::size_t>(l.joint)).name)
             << ", stiffness: " << num(l.stiffness);
          if (l.free_angle) os << ", free_angle: " << num(*l.free_angle);
          os << ", damping: " << num(l.damping) << ", actuator: " << functionText(l.actuator);
          break;
      }
      os << "}\n";
    }
  }
  writeSubsystems(m, os);
  writeSettings(m.settings, os);
}

}  // namespace

Model makeSpringChain(int n, double k, double c) {
  Model m = makeChain(n);
  m.name = "springchain" + std::to_string(n);
  for (const Joint& j : m.joints) {
    Load l;
    l.name = "k" + j.name;
    l.type = LoadType::rotational_spring_damper;
    l.body = j.body_i;
    l.body_j = j.body_j;
    l.stiffness = k;
    l.damping = c;
    m.loads.push_back(l);
  }
  m.validate();
  return m;
}

Model makeChain(int n) {
  if (n < 1) throw std::invalid_argument("makeChain: N must be at least 1");
  Model m;
  m.name = "chain" + std::to_string(n);
  const double L = 1.0, mass = 1.0;
  for (int i = 1; i <= n; ++i) {
    Body b;
    b.name = "link" + std::to_string(i);
    b.mass = mass;
    b.inertia = mass * L * L / 12.0;
    b.position = Vec2((i - 0.5) * L, 0.0);
    m.bodies.push_back(b);
    Joint j;
    j.name = "J";  // (not "J" + to_string: GCC 12 warns falsely of -Wrestrict there)
    j.name += std::to_string(i);
    j.type = JointType::revolute;
    j.body_i = i == 1 ? kGround : i - 2;
    j.point_i = i == 1 ? Vec2(0.0, 0.0) : Vec2(L / 2, 0.0);
    j.body_j = i - 1;
    j.point_j = Vec2(-L / 2, 0.0);
    m.joints.push_back(j);
  }
  return m;
}

Model makeSpatialChain(int n, Vec3 axis) {
  namespace sp = elements::spatial;
  if (n < 1) throw std::invalid_argument("makeSpatialChain: N must be at least 1");
  if (!axis.allFinite() || !(axis.cwiseAbs().maxCoeff() > 0.0))
    throw std::invalid_argument("makeSpatialChain: the axis must be a finite nonzero vector");
  const Vec3 h = (axis / axis.cwiseAbs().maxCoeff()).normalized();
  Vec3 u = Vec3::UnitX() - h.x() * h;  // the chain's line: +x made normal to the axis
  u = u.norm() > 1e-9 ? Vec3(u.normalized()) : sp::perpendicularTo(h);
  Mat3 R;  // body axes -> global: (u, h x u, h)
  R.col(0) = u;
  R.col(1) = h.cross(u);
  R.col(2) = h;
  const Quat p = sp::quatFromRotationMatrix(R);
  const Mat3 A = sp::rotationMatrix(p);
  Model m;
  m.dimension = 3;
  m.name = "spatial-chain" + std::to_string(n);
  const double L = 1.0, mass = 1.0, radius = 0.01;
  Mat3 J = Mat3::Zero();
  J(0, 0) = mass * radius * radius / 2.0;
  J(1, 1) = J(2, 2) = mass * (3.0 * radius * radius + L * L) / 12.0;
  SpatialModel& sm = m.spatial;
  sm.bodies.reserve(static_cast<std::size_t>(n));
  sm.joints.reserve(static_cast<std::size_t>(n));
  for (int i = 1; i <= n; ++i) {
    Body3 b;
    b.name = "link" + std::to_string(i);
    b.mass = mass;
    b.inertia = J;
    b.position = ((i - 0.5) * L) * u;
    b.orientation = p;
    sm.bodies.push_back(b);
    Joint3 j;
    j.name = "J";  // (as makeChain: GCC 12 warns falsely of -Wrestrict at "J" + to_string)
    j.name += std::to_string(i);
    j.type = JointType3::revolute;
    j.body_i = i == 1 ? kGround : i - 2;
    j.body_j = i - 1;
    JointGeometry3& g = j.geometry;
    g.point_i = i == 1 ? Vec3::Zero() : Vec3(L / 2, 0.0, 0.0);
    g.point_j = Vec3(-L / 2, 0.0, 0.0);
    // the defaults a model file's reader gives: axis_j, ref_j carried from body i at the start
    g.axis_i = i == 1 ? h : Vec3::UnitZ();
    g.axis_j = Vec3::UnitZ();
    g.ref_i = sp::perpendicularTo(g.axis_i);
    g.ref_j = i == 1 ? Vec3(A.transpose() * g.ref_i) : g.ref_i;
    completeKeepingBits(g);
    sm.joints.push_back(j);
  }
  return m;
}

Model makeChain6Split() {
  Model m = makeChain(6);
  m.name = "chain6-split";
  m.subsystems = {{"S1", {0, 1, 2}, {}}, {"S2", {3, 4, 5}, {}}};
  m.settings.solver = "partitioned";
  return m;
}

Model makeFourbar() {
  Model m;
  m.name = "fourbar";
  m.settings.report_step = 0.02;
  const Vec2 A(0.0, 0.0), B(0.0, 1.0), C(2.615062274819819, 2.470186824459459), D(3.0, 0.0);
  // uniform rods of linear density 1 kg/m (io/rods.hpp), at their nominal lengths
  const double Lc = 1.0, Lb = 3.0, Lf = 2.5;
  m.bodies.push_back(uniformRod("crank", A, B, Lc));
  m.bodies.push_back(uniformRod("coupler", B, C, Lb));
  m.bodies.push_back(uniformRod("follower", D, C, Lf));
  m.joints.push_back(revoluteJoint("A", kGround, A, 0, Vec2(-Lc / 2, 0.0)));
  m.joints.push_back(revoluteJoint("B", 0, Vec2(Lc / 2, 0.0), 1, Vec2(-Lb / 2, 0.0)));
  m.joints.push_back(revoluteJoint("C", 1, Vec2(Lb / 2, 0.0), 2, Vec2(Lf / 2, 0.0)));
  m.joints.push_back(revoluteJoint("D", 2, Vec2(-Lf / 2, 0.0), kGround, D));
  return m;
}

}  // namespace skymbd::io
