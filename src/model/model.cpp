#include "model/model.hpp"

#include "model/name_index.hpp"
#include "model/text.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <set>
#include <sstream>

namespace skymbd {

namespace {
std::string where(const SourceMark& m) {
  std::ostringstream os;
  os << (m.file.empty() ? std::string("<model>") : m.file.str());
  if (m.line > 0) os << ':' << m.line << ':' << m.column;
  return os.str();
}
bool finite2(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
// names become CSV column names and message text: no control characters (tabs, line breaks,
// NUL, escape codes)
void checkName(const SourceMark& mark, const char* kind, const std::string& name) {
  for (unsigned char c : name)
    if (c < 0x20 || c == 0x7f)
      throw ModelError(mark, std::string(kind) + " name '" + printable(name, 60) +
                                 "' holds a control character (names must be printable text)");
}
}  // namespace

ModelError::ModelError(const SourceMark& mark, const std::string& message)
    : std::runtime_error(where(mark) + ": " + message), mark_(mark), detail_(message) {}

int Model::findBody(const std::string& n) const {
  if (n == "ground") return kGround;
  for (int i = 0; i < numBodies(); ++i)
    if (bodyName(i) == n) return i;
  return -2;
}

std::string Model::bodyName(int index) const {
  if (index == kGround) return "ground";
  return dimension == 3 ? spatial.bodies.at(static_cast<std::size_t>(index)).name
                        : bodies.at(static_cast<std::size_t>(index)).name;
}

const std::string& Model::constraintName(int c) const {
  if (dimension == 3) {
    const auto nj = static_cast<int>(spatial.joints.size());
    return c < nj ? spatial.joints.at(static_cast<std::size_t>(c)).name
                  : spatial.drivers.at(static_cast<std::size_t>(c - nj)).name;
  }
  const auto nj = static_cast<int>(joints.size());
  return c < nj ? joints.at(static_cast<std::size_t>(c)).name : drivers.at(static_cast<std::size_t>(c - nj)).name;
}

int Model::constraintBodies(int c, int out[3]) const {
  if (dimension == 3) {
    const auto nj3 = static_cast<int>(spatial.joints.size());
    const Joint3& j = spatial.joints.at(static_cast<std::size_t>(
        c < nj3 ? c : spatial.drivers.at(static_cast<std::size_t>(c - nj3)).joint));
    out[0] = j.body_i;
    out[1] = j.body_j;
    return 2;
  }
  const auto nj = static_cast<int>(joints.size());
  if (c < nj) {
    const Joint& j = joints.at(static_cast<std::size_t>(c));
    out[0] = j.body_i;
    out[1] = j.body_j;
    if (j.type != JointType::gear) return 2;
    out[2] = j.carrier;
    return 3;
  }
  const Driver& d = drivers.at(static_cast<std::size_t>(c - nj));
  if (d.type == DriverType::coordinate) {
    out[0] = d.body;
    return 1;
  }
  return constraintBodies(d.joint, out);
}

namespace {

void validateSettings(const Model& model);  // (below)

const char* const kJointType3Names[] = {"spherical", "revolute", "universal", "cylindrical", "translational", "fixed", "distance"};

// the subsystems (planar and spatial models alike): every body of the nb in exactly one
template <class Name>
void validateSubsystems(const Model& model, int nb, Name&& name) {
  if (!model.subsystems.empty()) {
    std::vector<int> owner(static_cast<std::size_t>(nb), -1);
    std::set<std::string> snames;
    for (std::size_t k = 0; k < model.subsystems.size(); ++k) {
      const Subsystem& sub = model.subsystems[k];
      if (sub.name.empty()) throw ModelError(sub.mark, "subsystem without a name");
      checkName(sub.mark, "subsystem", sub.name);
      if (!snames.insert(sub.name).second) throw ModelError(sub.mark, "duplicate subsystem name '" + sub.name + "'");
      if (sub.bodies.empty()) throw ModelError(sub.mark, "subsystem '" + sub.name + "' has no bodies");
      for (int b : sub.bodies) {
        if (b < 0 || b >= nb) throw ModelError(sub.mark, "subsystem '" + sub.name + "': body out of range");
        if (owner[b] == static_cast<int>(k))
          throw ModelError(sub.mark, "subsystem '" + sub.name + "': body '" + name(b) + "' is listed twice");
        if (owner[b] >= 0)
          throw ModelError(sub.mark, "body '" + name(b) + "' is in subsystems '" + model.subsystems[owner[b]].name +
                                         "' and '" + sub.name + "'");
        owner[b] = static_cast<int>(k);
      }
    }
    for (int b = 0; b < nb; ++b)
      if (owner[b] < 0) throw ModelError(model.subsystems.front().mark, "body '" + name(b) + "' is in no subsystem");
  }
}

// a spatial model (dimension 3): the planar validation's checks, in three dimensions
void validateSpatial(const Model& model) {
  const SourceMark& mark = model.mark;
  const SpatialModel& sm = model.spatial;
  if (!model.bodies.empty() || !model.joints.empty() || !model.loads.empty() || !model.drivers.empty())
    throw ModelError(mark, "a spatial model (dimension 3) holds its bodies and elements in Model::spatial, not in the "
                           "planar lists");
  if (sm.bodies.empty()) throw ModelError(mark, "the model has no bodies");
  const auto bodies = static_cast<int>(sm.bodies.size());
  const auto bodyName = [&](int i) -> const std::string& { return sm.bodies[static_cast<std::size_t>(i)].name; };
  const auto nameOf = [&](int b) { return b == kGround ? std::string("ground") : bodyName(b); };
  NameIndex names;
  names.reserve(sm.bodies.size());
  for (const Body3& b : sm.bodies) {
    if (b.name.empty()) throw ModelError(b.mark, "body without a name");
    checkName(b.mark, "body", b.name);
    if (b.name == "ground") throw ModelError(b.mark, "body name 'ground' is reserved for the ground");
    if (names.insert(b.name, static_cast<int>(&b - sm.bodies.data()), bodyName) >= 0)
      throw ModelError(b.mark, "duplicate body name '" + b.name + "'");
    const std::string w = "body '" + b.name + "'";
    if (!(b.mass > 0.0) || !std::isfinite(b.mass) || !std::isfinite(1.0 / b.mass))
      throw ModelError(b.mark, w + ": mass must be positive and finite (and so must 1 / mass)");
    const Mat3& J = b.inertia;
    if (!J.allFinite()) throw ModelError(b.mark, w + ": inertia must be finite");
    if (!((J - J.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * J.cwiseAbs().maxCoeff()))
      throw ModelError(b.mark, w + ": inertia must be symmetric");
    const Eigen::SelfAdjointEigenSolver<Mat3> es(J, Eigen::EigenvaluesOnly);
    const Vec3 ev = es.eigenvalues();  // ascending
    if (es.info() != Eigen::Success || !ev.allFinite() || !(ev[0] > 0.0) || !std::isfinite(1.0 / ev[0]))
      throw ModelError(b.mark, w + ": inertia is not positive definite");
    if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-9))
      throw ModelError(b.mark, w + ": inertia violates the triangle inequality of its principal moments I1 + I2 >= I3");
    if (!b.position.allFinite() || !b.orientation.allFinite() || !b.velocity.allFinite() || !b.angular_velocity.allFinite())
      throw ModelError(b.mark, w + ": initial state must be finite");
    if (!(std::abs(b.orientation.norm() - 1.0) <= 1e-9))
      throw ModelError(b.mark, w + ": orientation must be a unit quaternion");
  }
  const auto nj = static_cast<int>(sm.joints.size());
  NameIndex jnames;  // joints, then drivers
  jnames.reserve(sm.joints.size() + sm.drivers.size());
  const auto constraintName = [&](int i) -> const std::string& {
    return i < nj ? sm.joints[static_cast<std::size_t>(i)].name : sm.drivers[static_cast<std::size_t>(i - nj)].name;
  };
  const auto inRange = [&](int b) { return b >= kGround && b < bodies; };
  for (const Joint3& j : sm.joints) {
    if (j.name.empty()) throw ModelError(j.mark, "joint without a name");
    checkName(j.mark, "joint", j.name);
    if (jnames.insert(j.name, static_cast<int>(&j - sm.joints.data()), constraintName) >= 0)
      throw ModelError(j.mark, "duplicate joint name '" + j.name + "'");
    const std::string w = "joint '" + j.name + "'";
    const int type = static_cast<int>(j.type);
    if (type < 0 || type > static_cast<int>(JointType3::distance)) throw ModelError(j.mark, w + ": unknown joint type");
    if (!inRange(j.body_i) || !inRange(j.body_j)) throw ModelError(j.mark, w + ": body index out of range");
    if (j.body_i == j.body_j) throw ModelError(j.mark, w + " joins body '" + nameOf(j.body_i) + "' to itself");
    const JointGeometry3& g = j.geometry;
    if (!g.point_i.allFinite() || !g.point_j.allFinite() || !g.axis_i.allFinite() || !g.axis_j.allFinite() ||
        !g.ref_i.allFinite() || !g.ref_j.allFinite() || !std::isfinite(g.distance))
      throw ModelError(j.mark, w + ": values must be finite");
    if (j.type == JointType3::distance) {
      if (!(g.distance > 0.0)) throw ModelError(j.mark, w + ": the distance must be positive");
    } else if (j.type != JointType3::spherical) {
      if (!(g.axis_i.norm() > 0.0) || !(g.axis_j.norm() > 0.0)) throw ModelError(j.mark, w + ": the axes must be nonzero");
    }
  }
  std::vector<int> driven(sm.joints.size(), -1);
  for (const Driver3& d : sm.drivers) {
    if (d.name.empty()) throw ModelError(d.mark, "driver without a name");
    checkName(d.mark, "driver", d.name);
    const int k = static_cast<int>(&d - sm.drivers.data());
    if (jnames.insert(d.name, nj + k, constraintName) >= 0)
      throw ModelError(d.mark, "duplicate joint or driver name '" + d.name + "'");
    const std::string w = "driver '" + d.name + "'";
    if (d.joint < 0 || d.joint >= nj) throw ModelError(d.mark, w + ": joint out of range");
    const Joint3& j = sm.joints[static_cast<std::size_t>(d.joint)];
    if (j.type != JointType3::revolute && j.type != JointType3::translational)
      throw ModelError(d.mark, w + ": a joint driver needs a revolute or translational joint, and '" + j.name + "' is " +
                                   kJointType3Names[static_cast<int>(j.type)]);
    int& first = driven[static_cast<std::size_t>(d.joint)];
    if (first >= 0)
      throw ModelError(d.mark, w + " drives what driver '" + sm.drivers[static_cast<std::size_t>(first)].name +
                                   "' drives already (redundant drivers)");
    first = k;
  }
  for (const Load3& l : sm.loads) {
    checkName(l.mark, "load", l.name);
    const std::string w = "load '" + l.name + "'";
    if (!inRange(l.body) || !inRange(l.body_j)) throw ModelError(l.mark, w + ": body out of range");
    if (!l.point.allFinite() || !l.point_j.allFinite() || !std::isfinite(l.stiffness) || !std::isfinite(l.damping) ||
        (l.free_length && !std::isfinite(*l.free_length)) || (l.free_angle && !std::isfinite(*l.free_angle)))
      throw ModelError(l.mark, w + ": values must be finite");
    if (!(l.stiffness >= 0.0) || !(l.damping >= 0.0) || (l.free_length && !(*l.free_length >= 0.0)))
      throw ModelError(l.mark, w + ": stiffness, damping and free_length must not be negative");
    switch (l.type) {
      case LoadType3::force:
      case LoadType3::torque:
        if (l.body == kGround) throw ModelError(l.mark, w + ": a load cannot act on the ground");
        break;
      case LoadType3::spring_damper:
        if (l.body == l.body_j) throw ModelError(l.mark, "spring '" + l.name + "' joins a body to itself");
        break;
      case LoadType3::rotational_spring_damper:
        if (l.joint < 0 || l.joint >= nj) throw ModelError(l.mark, w + ": joint out of range");
        if (sm.joints[static_cast<std::size_t>(l.joint)].type != JointType3::revolute)
          throw ModelError(l.mark, w + ": a rotational_spring_damper acts about a revolute joint");
        break;
      default:
        throw ModelError(l.mark, w + ": unknown load type");
    }
  }
  validateSubsystems(model, bodies, bodyName);
  if (!sm.gravity.allFinite()) throw ModelError(mark, "gravity must be finite");
}

}  // namespace

void Model::validate() const {
  if (dimension != 2 && dimension != 3) throw ModelError(mark, "dimension must be 2 (planar) or 3 (spatial)");
  if (dimension == 3) {
    validateSpatial(*this);
    validateSettings(*this);
    return;
  }
  if (bodies.empty()) throw ModelError(mark, "the model has no bodies");
  // names hashed (a million bodies: a tree set of them took a second)
  NameIndex names;
  names.reserve(bodies.size());
  const auto bodyName = [&](int i) -> const std::string& { return bodies[static_cast<std::size_t>(i)].name; };
  for (const auto& b : bodies) {
    const std::size_t k = static_cast<std::size_t>(&b - bodies.data());
    if (k + NameIndex::kPrefetchAhead < bodies.size()) names.prefetch(bodies[k + NameIndex::kPrefetchAhead].name);
    if (b.name.empty()) throw ModelError(b.mark, "body without a name");
    checkName(b.mark, "body", b.name);
    if (b.name == "ground") throw ModelError(b.mark, "body name 'ground' is reserved for the ground");
    if (names.insert(b.name, static_cast<int>(&b - bodies.data()), bodyName) >= 0) throw ModelError(b.mark, "duplicate body name '" + b.name + "'");
    if (!(b.mass > 0.0) || !std::isfinite(b.mass) || !std::isfinite(1.0 / b.mass))
      throw ModelError(b.mark, "body '" + b.name + "': mass must be positive and finite (and so must 1 / mass)");
    if (!(b.inertia > 0.0) || !std::isfinite(b.inertia) || !std::isfinite(1.0 / b.inertia))
      throw ModelError(b.mark, "body '" + b.name + "': inertia must be positive and finite (and so must 1 / inertia)");
    if (!finite2(b.position) || !std::isfinite(b.angle) || !finite2(b.velocity) || !std::isfinite(b.angular_velocity))
      throw ModelError(b.mark, "body '" + b.name + "': initial state must be finite");
  }
  NameIndex jnames;  // joints, then drivers
  jnames.reserve(joints.size() + drivers.size());
  const auto constraintName = [&](int i) -> const std::string& { return this->constraintName(i); };
  for (const auto& j : joints) {
    const std::size_t k = static_cast<std::size_t>(&j - joints.data());
    if (k + NameIndex::kPrefetchAhead < joints.size()) jnames.prefetch(joints[k + NameIndex::kPrefetchAhead].name);
    if (j.name.empty()) throw ModelError(j.mark, "joint without a name");
    checkName(j.mark, "joint", j.name);
    if (jnames.insert(j.name, static_cast<int>(&j - joints.data()), constraintName) >= 0) throw ModelError(j.mark, "duplicate joint name '" + j.name + "'");
    const int nb = static_cast<int>(bodies.size());
    if (j.body_i < kGround || j.body_i >= nb || j.body_j < kGround || j.body_j >= nb)
      throw ModelError(j.mark, "joint '" + j.name + "': body index out of range");
    if (j.body_i == j.body_j)
      throw ModelError(j.mark, "joint '" + j.name + "' joins body '" + bodyName(j.body_i) + "' to itself");
    if (!finite2(j.point_i) || !finite2(j.point_j) || (j.angle && !std::isfinite(*j.angle)))
      throw ModelError(j.mark, "joint '" + j.name + "': points and angle must be finite");
    if (j.carrier < kGround || j.carrier >= nb) throw ModelError(j.mark, "joint '" + j.name + "': carrier out of range");
    if (!finite2(j.axis_i) || !std::isfinite(j.distance) || !std::isfinite(j.ratio) || !std::isfinite(j.radius))
      throw ModelError(j.mark, "joint '" + j.name + "': values must be finite");
  }
  for (const auto& d : drivers) {
    if (d.name.empty()) throw ModelError(d.mark, "driver without a name");
    checkName(d.mark, "driver", d.name);
    if (jnames.insert(d.name, static_cast<int>(joints.size() + static_cast<std::size_t>(&d - drivers.data())), constraintName) >= 0)
      throw ModelError(d.mark, "duplicate joint or driver name '" + d.name + "'");
    if (d.type == DriverType::coordinate) {
      if (d.body < 0 || d.body >= static_cast<int>(bodies.size()))
        throw ModelError(d.mark, "driver '" + d.name + "': body out of range");
      if (d.coordinate < 0 || d.coordinate > 2) throw ModelError(d.mark, "driver '" + d.name + "': coordinate out of range");
    } else if (d.joint < 0 || d.joint >= static_cast<int>(joints.size())) {
      throw ModelError(d.mark, "driver '" + d.name + "': joint out of range");
    }
  }
  for (const auto& l : loads) {
    checkName(l.mark, "load", l.name);
    const int nb = static_cast<int>(bodies.size());
    if (l.body < kGround || l.body >= nb || l.body_j < kGround || l.body_j >= nb)
      throw ModelError(l.mark, "load '" + l.name + "': body out of range");
    if (!finite2(l.point) || !finite2(l.point_j) || !std::isfinite(l.stiffness) || !std::isfinite(l.damping) ||
        (l.free_length && !std::isfinite(*l.free_length)) || (l.free_angle && !std::isfinite(*l.free_angle)))
      throw ModelError(l.mark, "load '" + l.name + "': values must be finite");
  }
  validateSubsystems(*this, static_cast<int>(bodies.size()), [this](int b) -> const std::string& { return bodies[b].name; });
  if (!finite2(gravity)) throw ModelError(mark, "gravity must be finite");
  validateSettings(*this);
}

namespace {
// the settings (planar and spatial models alike)
void validateSettings(const Model& model) {
  const SourceMark& mark = model.mark;
  const Settings& s = model.settings;
  if (!(s.t_end > 0.0) || !std::isfinite(s.t_end)) throw ModelError(mark, "t_end must be positive");
  if (!(s.report_step > 0.0) || !std::isfinite(s.report_step)) throw ModelError(mark, "report_step must be positive");
  if (!(s.tol >= Settings::kMinTol) || !(s.tol < 1.0)) throw ModelError(mark, "tol must lie in [2.2e-14, 1)");
  if (!(s.nr_tol >= Settings::kMinTol) || !(s.nr_tol < 1.0)) throw ModelError(mark, "nr_tol must lie in [2.2e-14, 1)");
  if (s.nr_max_iter < 1) throw ModelError(mark, "nr_max_iter must be at least 1");
  if (s.max_steps < 1) throw ModelError(mark, "max_steps must be at least 1");
  if (!(s.rtol == 0.0 || (s.rtol >= Settings::kMinTol && s.rtol < 1.0)))
    throw ModelError(mark, "rtol must lie in [2.2e-14, 1)");
  if (!(s.atol == 0.0 || (s.atol >= Settings::kMinTol && s.atol < 1.0)))
    throw ModelError(mark, "atol must lie in [2.2e-14, 1)");
  if (!(s.fixed_step >= 0.0) || !std::isfinite(s.fixed_step)) throw ModelError(mark, "fixed_step must be positive");
  if (s.fixed_step > s.t_end) throw ModelError(mark, "fixed_step must be at most t_end");
  if (s.fixed_step > 0.0 && s.t_end / s.fixed_step > 1e12) throw ModelError(mark, "t_end / fixed_step exceeds 1e12 steps");
}
}  // namespace

}  // namespace skymbd
