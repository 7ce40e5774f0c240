#include "io/model_io.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

namespace skymbd::io {

namespace {

// reads one YAML document into a Model, keeping the place of every element
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  SourceMark markOf(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return {file_, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0};
  }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& msg) const { throw ModelError(markOf(n), msg); }

  void allowOnly(const YAML::Node& map, const std::string& what, std::initializer_list<const char*> keys) const {
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      bool known = false;
      for (const char* a : keys) known = known || k == a;
      if (!known) {
        std::string list;
        for (const char* a : keys) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(kv.first, what + ": unknown field '" + k + "' (expected one of: " + list + ")");
      }
    }
  }

  double number(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a number");
    double v;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, what + " must be a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(n, what + " must be finite, got '" + n.Scalar() + "'");
    return v;
  }
  double number(const YAML::Node& map, const char* key, const std::string& what, bool required, double dflt) const {
    const YAML::Node n = map[key];
    if (!n) {
      if (required) fail(map, what + ": missing field '" + key + "'");
      return dflt;
    }
    return number(n, what + " field '" + std::string(key) + "'");
  }
  Vec2 vec2(const YAML::Node& map, const char* key, const std::string& what, bool required, Vec2 dflt) const {
    const YAML::Node n = map[key];
    if (!n) {
      if (required) fail(map, what + ": missing field '" + key + "'");
      return dflt;
    }
    const std::string w = what + " field '" + std::string(key) + "'";
    if (!n.IsSequence() || n.size() != 2) fail(n, w + " must be a list of two numbers [x, y]");
    return Vec2(number(n[0], w + " x"), number(n[1], w + " y"));
  }
  std::string text(const YAML::Node& map, const char* key, const std::string& what, bool required,
                   const std::string& dflt = {}) const {
    const YAML::Node n = map[key];
    if (!n) {
      if (required) fail(map, what + ": missing field '" + key + "'");
      return dflt;
    }
    if (!n.IsScalar() || n.Scalar().empty()) fail(n, what + " field '" + std::string(key) + "' must be a non-empty name");
    return n.Scalar();
  }
  int bodyRef(const Model& m, const YAML::Node& map, const char* key, const std::string& what) const {
    const std::string name = text(map, key, what, true);
    const int b = m.findBody(name);
    if (b == -2) fail(map[key], what + ": unknown body '" + name + "'");
    return b;
  }

  Model read(const YAML::Node& root) const {
    Model m;
    m.mark = {file_, 1, 1};
    if (!root.IsMap()) fail(root, "a model file must be a mapping with 'bodies' and 'joints'");
    allowOnly(root, "model", {"name", "gravity", "bodies", "joints", "forces", "simulation"});
    m.name = text(root, "name", "model", false, "model");
    m.gravity = vec2(root, "gravity", "model", false, Vec2(0.0, -9.81));

    const YAML::Node bodies = root["bodies"];
    if (!bodies) fail(root, "model: missing field 'bodies'");
    if (!bodies.IsSequence()) fail(bodies, "'bodies' must be a list");
    std::set<std::string> names;
    for (const auto& b : bodies) {
      if (!b.IsMap()) fail(b, "each body must be a mapping");
      allowOnly(b, "body", {"name", "mass", "inertia", "position", "angle", "velocity", "angular_velocity"});
      Body body;
      body.mark = markOf(b);
      body.name = text(b, "name", "body", true);
      const std::string w = "body '" + body.name + "'";
      if (body.name == "ground") fail(b, "body name 'ground' is reserved for the ground");
      if (!names.insert(body.name).second) fail(b, "duplicate body name '" + body.name + "'");
      body.mass = number(b, "mass", w, true, 0.0);
      if (!(body.mass > 0.0)) fail(b["mass"], w + ": mass must be positive");
      body.inertia = number(b, "inertia", w, true, 0.0);
      if (!(body.inertia > 0.0)) fail(b["inertia"], w + ": inertia must be positive");
      body.position = vec2(b, "position", w, true, Vec2::Zero());
      body.angle = number(b, "angle", w, false, 0.0);
      body.velocity = vec2(b, "velocity", w, false, Vec2::Zero());
      body.angular_velocity = number(b, "angular_velocity", w, false, 0.0);
      m.bodies.push_back(body);
    }

    const YAML::Node joints = root["joints"];
    if (joints && !joints.IsSequence()) fail(joints, "'joints' must be a list");
    std::set<std::string> jnames;
    if (joints)
      for (const auto& j : joints) {
        if (!j.IsMap()) fail(j, "each joint must be a mapping");
        allowOnly(j, "joint", {"name", "type", "body_i", "point_i", "body_j", "point_j", "axis", "angle"});
        Joint jt;
        jt.mark = markOf(j);
        jt.name = text(j, "name", "joint", true);
        const std::string w = "joint '" + jt.name + "'";
        if (!jnames.insert(jt.name).second) fail(j, "duplicate joint name '" + jt.name + "'");
        const std::string type = text(j, "type", w, true);
        if (type == "revolute") jt.type = JointType::revolute;
        else if (type == "translational" || type == "prismatic") jt.type = JointType::translational;
        else if (type == "fixed" || type == "weld") jt.type = JointType::fixed;
        else fail(j["type"], w + ": unknown joint type '" + type + "' (revolute, translational, fixed)");
        jt.body_i = bodyRef(m, j, "body_i", w);
        jt.body_j = bodyRef(m, j, "body_j", w);
        if (jt.body_i == jt.body_j) fail(j, w + " joins body '" + m.bodyName(jt.body_i) + "' to itself");
        jt.point_i = vec2(j, "point_i", w, true, Vec2::Zero());
        jt.point_j = vec2(j, "point_j", w, true, Vec2::Zero());
        if (jt.type == JointType::revolute) {
          if (j["axis"]) fail(j["axis"], w + ": 'axis' applies to translational joints only");
          if (j["angle"]) fail(j["angle"], w + ": 'angle' applies to translational and fixed joints only");
        } else {
          if (jt.type == JointType::translational) {
            const Vec2 a = vec2(j, "axis", w, true, Vec2::UnitX());
            if (!(a.norm() > 1e-12)) fail(j["axis"], w + ": axis must be a nonzero vector");
            jt.axis_i = a.normalized();
          } else if (j["axis"]) {
            fail(j["axis"], w + ": 'axis' applies to translational joints only");
          }
          // the relative angle held: given, or the one of the initial state
          const double phi_i = jt.body_i == kGround ? 0.0 : m.bodies[jt.body_i].angle;
          const double phi_j = jt.body_j == kGround ? 0.0 : m.bodies[jt.body_j].angle;
          jt.angle = number(j, "angle", w, false, phi_j - phi_i);
        }
        m.joints.push_back(jt);
      }

    const YAML::Node forces = root["forces"];
    if (forces && !forces.IsSequence()) fail(forces, "'forces' must be a list");
    if (forces)
      for (const auto& f : forces) {
        if (!f.IsMap()) fail(f, "each force must be a mapping");
        allowOnly(f, "force", {"name", "type", "body", "point", "force", "frame", "torque"});
        Load l;
        l.mark = markOf(f);
        l.name = text(f, "name", "force", false, "force" + std::to_string(m.loads.size() + 1));
        const std::string w = "force '" + l.name + "'";
        const std::string type = text(f, "type", w, true);
        l.body = bodyRef(m, f, "body", w);
        if (l.body == kGround) fail(f["body"], w + ": a load cannot act on the ground");
        if (type == "force") {
          l.type = LoadType::force;
          l.force = vec2(f, "force", w, true, Vec2::Zero());
          l.point = vec2(f, "point", w, false, Vec2::Zero());
          const std::string frame = text(f, "frame", w, false, "global");
          if (frame != "global" && frame != "body") fail(f["frame"], w + ": frame must be 'global' or 'body'");
          l.body_frame = frame == "body";
          if (f["torque"]) fail(f["torque"], w + ": 'torque' belongs to a load of type torque");
        } else if (type == "torque") {
          l.type = LoadType::torque;
          l.torque = number(f, "torque", w, true, 0.0);
          for (const char* k : {"force", "point", "frame"})
            if (f[k]) fail(f[k], w + ": '" + std::string(k) + "' belongs to a load of type force");
        } else {
          fail(f["type"], w + ": unknown load type '" + type + "' (force, torque)");
        }
        m.loads.push_back(l);
      }

    const YAML::Node sim = root["simulation"];
    if (sim) {
      if (!sim.IsMap()) fail(sim, "'simulation' must be a mapping");
      allowOnly(sim, "simulation", {"t_end", "report_step", "tol", "nr_tol", "solver", "ordering"});
      Settings& s = m.settings;
      s.t_end = number(sim, "t_end", "simulation", false, s.t_end);
      s.report_step = number(sim, "report_step", "simulation", false, s.report_step);
      s.tol = number(sim, "tol", "simulation", false, s.tol);
      s.nr_tol = number(sim, "nr_tol", "simulation", false, s.nr_tol);
      s.solver = text(sim, "solver", "simulation", false, s.solver);
      s.ordering = text(sim, "ordering", "simulation", false, s.ordering);
      if (!(s.t_end > 0.0)) fail(sim["t_end"], "simulation: t_end must be positive");
      if (!(s.report_step > 0.0)) fail(sim["report_step"], "simulation: report_step must be positive");
      if (!(s.tol > 0.0 && s.tol < 1.0)) fail(sim["tol"], "simulation: tol must lie in (0, 1)");
      if (!(s.nr_tol > 0.0 && s.nr_tol < 1.0)) fail(sim["nr_tol"], "simulation: nr_tol must lie in (0, 1)");
    }
    m.validate();
    return m;
  }

 private:
  std::string file_;
};

Model parse(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ModelError({name, e.mark.line + 1, e.mark.column + 1}, "not valid YAML: " + e.msg);
  }
  if (!root || root.IsNull()) throw ModelError({name, 1, 1}, "the file is empty");
  try {
    return Reader(name).read(root);
  } catch (const YAML::Exception& e) {
    throw ModelError({name, e.mark.line + 1, e.mark.column + 1}, e.msg);
  }
}

// shortest text that reads back to the same double
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string vec(const Vec2& v) { return "[" + num(v.x()) + ", " + num(v.y()) + "]"; }

}  // namespace

Model readModelFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError({path, 0, 0}, "cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

Model readModelString(const std::string& text, const std::string& name) { return parse(text, name); }

std::string writeModelYaml(const Model& m) {
  std::ostringstream os;
  os << "# skymbd model (schema: docs/model-format.md)\n";
  os << "name: " << m.name << "\n";
  os << "gravity: " << vec(m.gravity) << "\n";
  os << "bodies:\n";
  for (const Body& b : m.bodies) {
    os << "  - {name: " << b.name << ", mass: " << num(b.mass) << ", inertia: " << num(b.inertia)
       << ", position: " << vec(b.position) << ", angle: " << num(b.angle);
    if (b.velocity != Vec2::Zero()) os << ", velocity: " << vec(b.velocity);
    if (b.angular_velocity != 0.0) os << ", angular_velocity: " << num(b.angular_velocity);
    os << "}\n";
  }
  os << "joints:\n";
  for (const Joint& j : m.joints) {
    os << "  - {name: " << j.name << ", type: " << jointTypeName(j.type) << ", body_i: " << m.bodyName(j.body_i)
       << ", point_i: " << vec(j.point_i) << ", body_j: " << m.bodyName(j.body_j) << ", point_j: " << vec(j.point_j);
    if (j.type == JointType::translational) os << ", axis: " << vec(j.axis_i);
    if (j.type != JointType::revolute) os << ", angle: " << num(j.angle);
    os << "}\n";
  }
  if (!m.loads.empty()) {
    os << "forces:\n";
    for (const Load& l : m.loads) {
      os << "  - {name: " << l.name << ", type: " << (l.type == LoadType::force ? "force" : "torque")
         << ", body: " << m.bodyName(l.body);
      if (l.type == LoadType::force)
        os << ", point: " << vec(l.point) << ", force: " << vec(l.force) << ", frame: " << (l.body_frame ? "body" : "global");
      else
        os << ", torque: " << num(l.torque);
      os << "}\n";
    }
  }
  const Settings& s = m.settings;
  os << "simulation: {t_end: " << num(s.t_end) << ", report_step: " << num(s.report_step) << ", tol: " << num(s.tol)
     << ", nr_tol: " << num(s.nr_tol) << "}\n";
  return os.str();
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
    j.name = "J" + std::to_string(i);
    j.type = JointType::revolute;
    j.body_i = i == 1 ? kGround : i - 2;
    j.point_i = i == 1 ? Vec2(0.0, 0.0) : Vec2(L / 2, 0.0);
    j.body_j = i - 1;
    j.point_j = Vec2(-L / 2, 0.0);
    m.joints.push_back(j);
  }
  return m;
}

Model makeFourbar() {
  Model m;
  m.name = "fourbar";
  m.settings.report_step = 0.02;
  const Vec2 A(0.0, 0.0), B(0.0, 1.0), C(2.615062274819819, 2.470186824459459), D(3.0, 0.0);
  // uniform rods of linear density 1 kg/m: m = L, J = m L^2 / 12, centre at the midpoint,
  // angle along the rod from its first to its second named point
  auto rod = [&](const char* name, const Vec2& p, const Vec2& q, double L) {
    Body b;
    b.name = name;
    b.mass = L;
    b.inertia = L * L * L / 12.0;
    b.position = 0.5 * (p + q);
    b.angle = std::atan2(q.y() - p.y(), q.x() - p.x());
    m.bodies.push_back(b);
  };
  const double Lc = 1.0, Lb = 3.0, Lf = 2.5;
  rod("crank", A, B, Lc);
  rod("coupler", B, C, Lb);
  rod("follower", D, C, Lf);
  auto joint = [&](const char* name, int bi, Vec2 pi, int bj, Vec2 pj) {
    Joint j;
    j.name = name;
    j.body_i = bi;
    j.point_i = pi;
    j.body_j = bj;
    j.point_j = pj;
    m.joints.push_back(j);
  };
  joint("A", kGround, A, 0, Vec2(-Lc / 2, 0.0));
  joint("B", 0, Vec2(Lc / 2, 0.0), 1, Vec2(-Lb / 2, 0.0));
  joint("C", 1, Vec2(Lb / 2, 0.0), 2, Vec2(Lf / 2, 0.0));
  joint("D", 2, Vec2(-Lf / 2, 0.0), kGround, D);
  return m;
}

}  // namespace skymbd::io
