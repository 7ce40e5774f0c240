#include "elements/registry.hpp"

#include "elements/types.hpp"

#include <cmath>
#include <tuple>

namespace skymbd::elements {

namespace {

template <class List, std::size_t... I>
constexpr bool inEnumOrder(std::index_sequence<I...>) {
  return ((static_cast<std::size_t>(std::tuple_element_t<I, List>::kType) == I) && ...);
}
template <class List>
constexpr bool inEnumOrder() {
  return inEnumOrder<List>(std::make_index_sequence<std::tuple_size_v<List>>{});
}
static_assert(inEnumOrder<JointTypes>(), "JointTypes must list the joint types in the order of enum JointType");
static_assert(inEnumOrder<DriverTypes>(), "DriverTypes must list the driver types in the order of enum DriverType");
static_assert(inEnumOrder<ForceTypes>(), "ForceTypes must list the force types in the order of enum LoadType");

template <class T>
std::vector<const char*> listOf(const T& arr) {
  return std::vector<const char*>(std::begin(arr), std::end(arr));
}

// an element's fields left unset (a default that depends on the model's initial state) filled in:
// the same rule for a model read from a file and for one built in code (System)
template <class T, class E>
void completeElement(const Model& m, E& e) {
  if constexpr (requires { T::complete(m, e); }) T::complete(m, e);
}
template <class F>
void readForce(const FieldSource& src, Load& l) {
  F::read(src, l);
  completeElement<F>(src.model(), l);
}

template <class J>
void evaluateJoint(const ConstraintElement& e, const ConstraintView& v) {
  J::evaluate(*e.joint, v);
}

template <class J>
ConstraintTypeInfo jointInfo() {
  return {J::kName, listOf(J::kAliases), J::kRows, listOf(J::kFields), &evaluateJoint<J>};
}
template <class D>
ConstraintTypeInfo driverInfo() {
  return {D::kName, {}, D::kRows, listOf(D::kFields), &D::evaluate};
}
template <class F>
ForceTypeInfo forceInfo() {
  return {F::kName, F::kBodies, listOf(F::kFields), &readForce<F>, &F::write, &F::evaluate, &F::potential, &F::power, &F::uncountedWork};
}

const std::vector<ConstraintTypeInfo>& jointTable() {
  static const std::vector<ConstraintTypeInfo> t = []<std::size_t... I>(std::index_sequence<I...>) {
    return std::vector<ConstraintTypeInfo>{jointInfo<std::tuple_element_t<I, JointTypes>>()...};
  }(std::make_index_sequence<std::tuple_size_v<JointTypes>>{});
  return t;
}
const std::vector<ConstraintTypeInfo>& driverTable() {
  static const std::vector<ConstraintTypeInfo> t = []<std::size_t... I>(std::index_sequence<I...>) {
    return std::vector<ConstraintTypeInfo>{driverInfo<std::tuple_element_t<I, DriverTypes>>()...};
  }(std::make_index_sequence<std::tuple_size_v<DriverTypes>>{});
  return t;
}
const std::vector<ForceTypeInfo>& forceTable() {
  static const std::vector<ForceTypeInfo> t = []<std::size_t... I>(std::index_sequence<I...>) {
    return std::vector<ForceTypeInfo>{forceInfo<std::tuple_element_t<I, ForceTypes>>()...};
  }(std::make_index_sequence<std::tuple_size_v<ForceTypes>>{});
  return t;
}

bool byName(const std::string& name, const char* n, const std::vector<const char*>& aliases) {
  if (name == n) return true;
  for (const char* a : aliases)
    if (name == a) return true;
  return false;
}

}  // namespace

int numJointTypes() { return static_cast<int>(jointTable().size()); }
const ConstraintTypeInfo& jointType(JointType t) { return jointTable().at(static_cast<std::size_t>(t)); }
bool jointTypeByName(const std::string& name, JointType& t) {
  for (std::size_t k = 0; k < jointTable().size(); ++k)
    if (byName(name, jointTable()[k].name, jointTable()[k].aliases)) {
      t = static_cast<JointType>(k);
      return true;
    }
  return false;
}
void readJoint(const FieldSource& src, Joint& j) {
  withType<JointTypes>(static_cast<std::size_t>(j.type), [&](auto* type) {
    using T = std::remove_pointer_t<decltype(type)>;
    T::read(src, j);
    completeElement<T>(src.model(), j);
  });
}
void complete(Model& m) {
  for (Joint& j : m.joints)
    withType<JointTypes>(static_cast<std::size_t>(j.type), [&](auto* type) {
      completeElement<std::remove_pointer_t<decltype(type)>>(m, j);
    });
  for (Load& l : m.loads)
    withType<ForceTypes>(static_cast<std::size_t>(l.type), [&](auto* type) {
      completeElement<std::remove_pointer_t<decltype(type)>>(m, l);
    });
}
void writeJoint(const Joint& j, FieldSink& out) {
  withType<JointTypes>(static_cast<std::size_t>(j.type), [&](auto* type) { std::remove_pointer_t<decltype(type)>::write(j, out); });
}

int numDriverTypes() { return static_cast<int>(driverTable().size()); }
const ConstraintTypeInfo& driverType(DriverType t) { return driverTable().at(static_cast<std::size_t>(t)); }
bool driverTypeByName(const std::string& name, DriverType& t) {
  for (std::size_t k = 0; k < driverTable().size(); ++k)
    if (name == driverTable()[k].name) {
      t = static_cast<DriverType>(k);
      return true;
    }
  return false;
}
void readDriver(const FieldSource& src, Driver& d) {
  withType<DriverTypes>(static_cast<std::size_t>(d.type), [&](auto* type) { std::remove_pointer_t<decltype(type)>::read(src, d); });
}
void writeDriver(const Driver& d, FieldSink& out) {
  withType<DriverTypes>(static_cast<std::size_t>(d.type), [&](auto* type) { std::remove_pointer_t<decltype(type)>::write(d, out); });
}

int numForceTypes() { return static_cast<int>(forceTable().size()); }
const ForceTypeInfo& forceType(LoadType t) { return forceTable().at(static_cast<std::size_t>(t)); }
bool forceTypeByName(const std::string& name, LoadType& t) {
  for (std::size_t k = 0; k < forceTable().size(); ++k)
    if (name == forceTable()[k].name) {
      t = static_cast<LoadType>(k);
      return true;
    }
  return false;
}

ConstraintElement constraintElement(const Model& m, int c) {
  const auto nj = static_cast<int>(m.joints.size());
  ConstraintElement e;
  if (c < nj) {
    e.joint = &m.joints[static_cast<std::size_t>(c)];
  } else {
    e.driver = &m.drivers[static_cast<std::size_t>(c - nj)];
    if (e.driver->type == DriverType::joint) e.joint = &m.joints[static_cast<std::size_t>(e.driver->joint)];
  }
  return e;
}

const ConstraintTypeInfo& constraintType(const Model& m, int c) {
  const auto nj = static_cast<int>(m.joints.size());
  return c < nj ? jointType(m.joints[static_cast<std::size_t>(c)].type)
                : driverType(m.drivers[static_cast<std::size_t>(c - nj)].type);
}

void validate(const Model& m) {
  for (const Joint& j : m.joints)
    withType<JointTypes>(static_cast<std::size_t>(j.type), [&](auto* type) { std::remove_pointer_t<decltype(type)>::validate(j, m); });
  for (const Driver& d : m.drivers)
    withType<DriverTypes>(static_cast<std::size_t>(d.type), [&](auto* type) { std::remove_pointer_t<decltype(type)>::validate(d, m); });
  for (const Load& l : m.loads)
    withType<ForceTypes>(static_cast<std::size_t>(l.type), [&](auto* type) { std::remove_pointer_t<decltype(type)>::validate(l, m); });
}

// ---- out-of-line parts of the elements: checks and model-file fields --------------------------

namespace {
void checkUnitAxis(const Joint& j) {
  const double n = j.axis_i.norm();
  if (!(n > 1e-12) || !std::isfinite(n)) throw ModelError(j.mark, "joint '" + j.name + "': axis must be a nonzero vector");
  if (std::abs(n - 1.0) > 1e-12) throw ModelError(j.mark, "joint '" + j.name + "': axis must be a unit vector");
}
bool pinned(const Model& m, int a, int b) {
  for (const Joint& j : m.joints)
    if (j.type == JointType::revolute && ((j.body_i == a && j.body_j == b) || (j.body_i == b && j.body_j == a))) return true;
  return false;
}
}  // namespace

void Translational::validate(const Joint& j, const Model&) { checkUnitAxis(j); }
void PointOnLine::validate(const Joint& j, const Model&) { checkUnitAxis(j); }
void RevoluteTranslational::validate(const Joint& j, const Model&) { checkUnitAxis(j); }
void RackPinion::validate(const Joint& j, const Model&) {
  checkUnitAxis(j);
  if (!(j.radius != 0.0)) throw ModelError(j.mark, "joint '" + j.name + "': the pinion radius must not be zero");
}
void Distance::validate(const Joint& j, const Model&) {
  if (!(j.distance > 0.0)) throw ModelError(j.mark, "joint '" + j.name + "': the distance must be positive");
}
void Gear::validate(const Joint& j, const Model& m) {
  const std::string w = "joint '" + j.name + "'";
  if (!(j.ratio != 0.0)) throw ModelError(j.mark, w + ": the gear ratio must not be zero");
  if (j.carrier == j.body_i || j.carrier == j.body_j)
    throw ModelError(j.mark, w + ": the carrier '" + m.bodyName(j.carrier) + "' must differ from both gears");
  for (int g : {j.body_i, j.body_j})
    if (!pinned(m, g, j.carrier))
      throw ModelError(j.mark, w + ": '" + m.bodyName(g) + "' and the carrier '" + m.bodyName(j.carrier) +
                                   "' have no common carrier: no revolute joint pins '" + m.bodyName(g) + "' to '" +
                                   m.bodyName(j.carrier) + "'");
}

void CoordinateDriver::read(const FieldSource& src, Driver& d) {
  d.body = src.body("body", true, 0);
  if (d.body == kGround) src.fail("body", "a driver cannot move the ground");
  static const char* const words[] = {"x", "y", "phi", nullptr};
  d.coordinate = src.choice("coordinate", true, 0, words);
  d.position = src.function("position", true, 0.0);
  // a driver needs f' and f'' (Phi_t, gamma)
  if (const std::string why = d.position.derivativesError(); !why.empty()) src.fail("position", why);
}
void CoordinateDriver::write(const Driver& d, FieldSink& out) {
  static const char* const words[] = {"x", "y", "phi"};
  out.body("body", d.body);
  out.word("coordinate", words[d.coordinate]);
  out.function("position", d.position);
}
void CoordinateDriver::validate(const Driver& d, const Model&) {
  if (d.body < 0) throw ModelError(d.mark, "driver '" + d.name + "': a driver cannot move the ground");
}

void JointDriver::read(const FieldSource& src, Driver& d) {
  d.joint = src.joint("joint");
  const Joint& j = src.model().joints[d.joint];
  if (j.type != JointType::revolute && j.type != JointType::translational)
    src.fail("joint", "a joint driver needs a revolute or translational joint, and '" + j.name + "' is " +
                          jointType(j.type).name);
  d.position = src.function("position", true, 0.0);
  // a driver needs f' and f'' (Phi_t, gamma)
  if (const std::string why = d.position.derivativesError(); !why.empty()) src.fail("position", why);
}
void JointDriver::write(const Driver& d, FieldSink& out) {
  out.joint("joint", d.joint);
  out.function("position", d.position);
}
void JointDriver::validate(const Driver& d, const Model& m) {
  const Joint& j = m.joints.at(static_cast<std::size_t>(d.joint));
  if (j.type != JointType::revolute && j.type != JointType::translational)
    throw ModelError(d.mark, "driver '" + d.name + "': a joint driver needs a revolute or translational joint, and '" +
                                 j.name + "' is " + jointType(j.type).name);
}

void PointForce::read(const FieldSource& src, Load& l) {
  l.body = src.body("body", true, 0);
  if (l.body == kGround) src.fail("body", "a load cannot act on the ground");
  l.point = src.vec2("point", false, Vec2::Zero());
  src.functions2("force", true, l.force_x, l.force_y);
  static const char* const frames[] = {"global", "body", nullptr};
  l.body_frame = src.choice("frame", false, 0, frames) == 1;
}
void PointForce::write(const Load& l, FieldSink& out) {
  out.body("body", l.body);
  out.vec2("point", l.point);
  out.functions2("force", l.force_x, l.force_y);
  out.word("frame", l.body_frame ? "body" : "global");
}

void PointForce::validate(const Load& l, const Model&) {
  if (l.body < 0) throw ModelError(l.mark, "load '" + l.name + "': a load cannot act on the ground");
}
void Torque::validate(const Load& l, const Model&) {
  if (l.body < 0) throw ModelError(l.mark, "load '" + l.name + "': a load cannot act on the ground");
}

void Torque::read(const FieldSource& src, Load& l) {
  l.body = src.body("body", true, 0);
  if (l.body == kGround) src.fail("body", "a load cannot act on the ground");
  l.torque = src.function("torque", true, 0.0);
}
void Torque::write(const Load& l, FieldSink& out) {
  out.body("body", l.body);
  out.function("torque", l.torque);
}

void SpringDamper::read(const FieldSource& src, Load& l) {
  l.body = src.body("body_i", true, kGround);
  l.body_j = src.body("body_j", true, kGround);
  if (l.body == l.body_j) src.fail("body_j", "the spring joins body '" + src.model().bodyName(l.body) + "' to itself");
  l.point = src.vec2("point_i", false, Vec2::Zero());
  l.point_j = src.vec2("point_j", false, Vec2::Zero());
  l.stiffness = src.number("stiffness", false, 0.0);
  l.damping = src.number("damping", false, 0.0);
  if (src.has("free_length")) l.free_length = src.number("free_length", true, 0.0);
  l.actuator = src.function("actuator", false, 0.0);
  if (!(l.stiffness >= 0.0)) src.fail("stiffness", "stiffness must not be negative");
  if (!(l.damping >= 0.0)) src.fail("damping", "damping must not be negative");
  if (l.free_length && !(*l.free_length >= 0.0)) src.fail("free_length", "free_length must not be negative");
}
void SpringDamper::complete(const Model& m, Load& l) {
  if (!l.free_length) l.free_length = (initialPoint(m, l.body_j, l.point_j) - initialPoint(m, l.body, l.point)).norm();
}
void SpringDamper::write(const Load& l, FieldSink& out) {
  out.body("body_i", l.body);
  out.vec2("point_i", l.point);
  out.body("body_j", l.body_j);
  out.vec2("point_j", l.point_j);
  out.number("stiffness", l.stiffness);
  if (l.free_length) out.number("free_length", *l.free_length);
  out.number("damping", l.damping);
  if (!(l.actuator.isConstant() && l.actuator.value(0.0) == 0.0)) out.function("actuator", l.actuator);
}
void SpringDamper::validate(const Load& l, const Model&) {
  if (l.body == l.body_j) throw ModelError(l.mark, "spring '" + l.name + "' joins a body to itself");
  if (!(l.stiffness >= 0.0) || !(l.damping >= 0.0) || (l.free_length && !(*l.free_length >= 0.0)))
    throw ModelError(l.mark, "spring '" + l.name + "': stiffness, damping and free_length must not be negative");
}

void RotationalSpringDamper::read(const FieldSource& src, Load& l) {
  l.body = src.body("body_i", true, kGround);
  l.body_j = src.body("body_j", true, kGround);
  if (l.body == l.body_j) src.fail("body_j", "the spring joins body '" + src.model().bodyName(l.body) + "' to itself");
  l.stiffness = src.number("stiffness", false, 0.0);
  l.damping = src.number("damping", false, 0.0);
  if (src.has("free_angle")) l.free_angle = src.number("free_angle", true, 0.0);
  l.actuator = src.function("actuator", false, 0.0);
  if (!(l.stiffness >= 0.0)) src.fail("stiffness", "stiffness must not be negative");
  if (!(l.damping >= 0.0)) src.fail("damping", "damping must not be negative");
}
void RotationalSpringDamper::complete(const Model& m, Load& l) {
  if (!l.free_angle) l.free_angle = initialAngle(m, l.body_j) - initialAngle(m, l.body);
}
void RotationalSpringDamper::write(const Load& l, FieldSink& out) {
  out.body("body_i", l.body);
  out.body("body_j", l.body_j);
  out.number("stiffness", l.stiffness);
  if (l.free_angle) out.number("free_angle", *l.free_angle);
  out.number("damping", l.damping);
  if (!(l.actuator.isConstant() && l.actuator.value(0.0) == 0.0)) out.function("actuator", l.actuator);
}
void RotationalSpringDamper::validate(const Load& l, const Model&) {
  if (l.body == l.body_j) throw ModelError(l.mark, "spring '" + l.name + "' joins a body to itself");
  if (!(l.stiffness >= 0.0) || !(l.damping >= 0.0))
    throw ModelError(l.mark, "spring '" + l.name + "': stiffness and damping must not be negative");
}

}  // namespace skymbd::elements
