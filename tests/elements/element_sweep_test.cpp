// Every element type of the registry (elements/registry.hpp) through one set of checks, driven by
// the type lists: for k in [0, numJointTypes()), [0, numDriverTypes()), [0, numForceTypes()) a
// recipe builds small models holding that type in several configurations (both ends on bodies,
// either end on the ground, a gear on the ground and on a moving carrier, a joint driver on a
// revolute and on a translational joint, a coordinate driver on x, y and phi, constant and
// time-varying loads, springs with free length, damping and an actuator, on the ground or not).
// A type without a recipe fails the sweep (ADD_FAILURE): none is skipped silently.
//
// The models are not assembled: everything is evaluated through System::evaluate at seeded
// random states (q, qd) and several times t, and compared with central differences (step kH)
// or with the physics of the element written out here:
//   constraints  Jacobian blocks = dPhi/dq; Phi_t = dPhi/dt; gamma = -d/ds (Phi_q qd + Phi_t)
//                along (q + s qd, t + s); d/ds Phi(q + s qd, t + s) = Phi_q qd + Phi_t
//   forces       Q . dq = the element's virtual work; Q = -grad V where the potential accounts for
//                all the work; Kload, Dload = dQ/dq, dQ/dqd of the load's slots; the power
//                Q . qd = -dV/dt - dissipated + input
//   System       threads and body groups give bit-identical results on a model of every type
//   io           writeModelYaml then readModelString evaluates bit-identically.
// Tolerances: kRel times the scale of the quantity compared (1 + the largest magnitude among the
// values involved), see each test.
#include "assembly/system.hpp"
#include "elements/registry.hpp"
#include "io/model_io.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace skymbd;
namespace el = skymbd::elements;

constexpr double kH = 1e-6;    // central-difference step (in q, qd, t and along qd)
constexpr double kRel = 1e-7;  // tolerance relative to the scale of the compared quantity
constexpr unsigned kConstraintParts = System::kPhi | System::kJacobian | System::kPhiT | System::kGamma;
constexpr unsigned kEverything = System::kAll | System::kForceJacobians;
constexpr int kThreadedMin = 512;  // System::kParallelMin: fewer constraint elements run serially
const double kTimes[] = {0.0, 0.85, 2.3};  // away from the ends (0.5, 2) of the step() below

// ---- expressions (parsed once: GiNaC is slow; a copy is independent) ---------------------------

TimeFunction fn(const std::string& text) {
  static std::map<std::string, TimeFunction> cache;
  auto it = cache.find(text);
  if (it == cache.end()) it = cache.emplace(text, TimeFunction::parse(text)).first;
  return it->second;
}
const char* const kExprA = "3*sin(2*t)+t^2";
const char* const kExprB = "0.5*cos(3*t)-0.2*t";
const char* const kExprStep = "step(t, 0.5, 0, 2, 1.2)";

// ---- recipes ---------------------------------------------------------------------------------

struct Case {
  std::string label;
  Model model;
};

constexpr int kBaseBodies = 4;

Model baseModel(const std::string& name) {
  Model m;
  m.name = name;
  m.gravity = Vec2(0.4, -9.81);
  const double mass[kBaseBodies] = {1.3, 0.7, 2.1, 1.6}, inertia[kBaseBodies] = {0.11, 0.05, 0.32, 0.2};
  for (int b = 0; b < kBaseBodies; ++b) {
    Body body;
    body.name = "b" + std::to_string(b);
    body.mass = mass[b];
    body.inertia = inertia[b];
    body.position = Vec2(0.5 * b, 0.1 * b);
    body.angle = 0.2 * b;
    m.bodies.push_back(body);
  }
  return m;
}

std::string bodyLabel(int b) { return b == kGround ? "ground" : "b" + std::to_string(b); }

// a joint with every field set (to values that differ from the defaults and from each other)
Joint makeJoint(const std::string& name, JointType type, int bi, int bj) {
  Joint j;
  j.name = name;
  j.type = type;
  j.body_i = bi;
  j.body_j = bj;
  j.point_i = Vec2(0.35, -0.2);
  j.point_j = Vec2(-0.45, 0.15);
  j.axis_i = Vec2(0.6, 0.8);
  j.angle = 0.4;
  j.distance = 1.3;
  j.ratio = -1.7;
  j.radius = 0.35;
  return j;
}

// the end configurations of a two-body joint: both on bodies, body_i the ground, body_j the ground
const int kEnds[3][2] = {{0, 1}, {kGround, 1}, {2, kGround}};

// models holding joint type t; ADD_FAILURE when there is no recipe for it
std::vector<Case> jointCases(JointType t) {
  const char* name = el::jointType(t).name;
  std::vector<Case> out;
  auto twoBody = [&](const std::string& variant, const std::function<void(Joint&)>& tweak) {
    for (const auto& e : kEnds) {
      Case c{std::string(name) + " " + bodyLabel(e[0]) + "-" + bodyLabel(e[1]) + variant, baseModel(name)};
      Joint j = makeJoint("J", t, e[0], e[1]);
      tweak(j);
      c.model.joints.push_back(j);
      out.push_back(std::move(c));
    }
  };
  switch (t) {
    case JointType::revolute:
    case JointType::fixed:
    case JointType::distance:
      twoBody("", [](Joint&) {});
      break;
    case JointType::translational:
    case JointType::revolute_translational:
    case JointType::point_on_line:
    case JointType::rack_pinion:
      twoBody(", axis (0.6, 0.8)", [](Joint&) {});
      twoBody(", axis (0, -1), radius -0.6, offset -0.25",
              [](Joint& j) { j.axis_i = Vec2(0.0, -1.0), j.radius = -0.6, j.distance = -0.25; });
      break;
    case JointType::gear: {
      // {body_i, body_j, carrier, ratio}: on the ground carrier, on a moving carrier (external and
      // internal), and a gear fixed to the ground (a ring) or body_j the ground, on a moving arm
      const struct {
        int gi, gj, carrier;
        double ratio;
      } gears[] = {{0, 1, kGround, -1.7}, {0, 1, 2, -1.7}, {0, 1, 2, 0.6}, {kGround, 1, 2, 2.5}, {0, kGround, 3, -0.8}};
      for (const auto& g : gears) {
        Case c{std::string(name) + " " + bodyLabel(g.gi) + "-" + bodyLabel(g.gj) + " on " + bodyLabel(g.carrier) +
                   " ratio " + std::to_string(g.ratio),
               baseModel(name)};
        // the revolute joints that pin each gear to the carrier (Gear::validate)
        Joint pi = makeJoint("Pi", JointType::revolute, g.carrier, g.gi);
        Joint pj = makeJoint("Pj", JointType::revolute, g.carrier, g.gj);
        pj.point_i = Vec2(-0.3, 0.5);
        Joint j = makeJoint("J", t, g.gi, g.gj);
        j.carrier = g.carrier;
        j.ratio = g.ratio;
        c.model.joints = {pi, pj, j};
        out.push_back(std::move(c));
      }
      break;
    }
    default:
      ADD_FAILURE() << "element_sweep_test has no recipe for joint type " << static_cast<int>(t) << " ('" << name
                    << "'): add one to jointCases()";
  }
  return out;
}

const char* const kCoordinateNames[] = {"x", "y", "phi"};

std::vector<Case> driverCases(DriverType t) {
  const char* name = el::driverType(t).name;
  std::vector<Case> out;
  switch (t) {
    case DriverType::coordinate: {
      const struct {
        int body, coordinate;
        TimeFunction f;
      } drives[] = {{1, 0, fn(kExprA)}, {1, 1, fn(kExprB)}, {1, 2, fn(kExprStep)}, {0, 2, TimeFunction(0.7)},
                    {3, 0, TimeFunction(-1.25)}};
      for (const auto& d : drives) {
        Case c{std::string(name) + " driver " + kCoordinateNames[d.coordinate] + " of " + bodyLabel(d.body) + " = " +
                   (d.f.isConstant() ? std::to_string(d.f.value(0.0)) : d.f.text()),
               baseModel(name)};
        Driver dr;
        dr.name = "D";
        dr.type = t;
        dr.body = d.body;
        dr.coordinate = d.coordinate;
        dr.position = d.f;
        c.model.drivers.push_back(dr);
        out.push_back(std::move(c));
      }
      break;
    }
    case DriverType::joint: {
      const struct {
        JointType type;
        int bi, bj;
        TimeFunction f;
      } drives[] = {{JointType::revolute, 0, 1, fn(kExprA)},
                    {JointType::revolute, kGround, 1, fn(kExprStep)},
                    {JointType::revolute, 2, kGround, TimeFunction(0.3)},
                    {JointType::translational, 0, 1, fn(kExprB)},
                    {JointType::translational, kGround, 2, fn(kExprA)},
                    {JointType::translational, 1, kGround, TimeFunction(0.25)}};
      for (const auto& d : drives) {
        Case c{std::string(name) + " driver on " + el::jointType(d.type).name + " " + bodyLabel(d.bi) + "-" +
                   bodyLabel(d.bj) + " = " + (d.f.isConstant() ? std::to_string(d.f.value(0.0)) : d.f.text()),
               baseModel(name)};
        c.model.joints.push_back(makeJoint("J", d.type, d.bi, d.bj));
        Driver dr;
        dr.name = "D";
        dr.type = t;
        dr.joint = 0;
        dr.position = d.f;
        c.model.drivers.push_back(dr);
        out.push_back(std::move(c));
      }
      break;
    }
    default:
      ADD_FAILURE() << "element_sweep_test has no recipe for driver type " << static_cast<int>(t) << " ('" << name
                    << "'): add one to driverCases()";
  }
  return out;
}

std::vector<Case> forceCases(LoadType t) {
  const char* name = el::forceType(t).name;
  std::vector<Case> out;
  auto add = [&](const std::string& what, const Load& l) {
    Case c{std::string(name) + " " + what, baseModel(name)};
    c.model.loads.push_back(l);
    c.model.loads.back().name = "L";
    c.model.loads.back().type = t;
    out.push_back(std::move(c));
  };
  switch (t) {
    case LoadType::force: {
      Load l;
      l.body = 1;
      l.point = Vec2(0.3, -0.2);
      l.force_x = TimeFunction(2.0), l.force_y = TimeFunction(-1.0);
      add("constant, global axes", l);
      l.body = 0;
      l.force_x = fn(kExprA), l.force_y = fn(kExprB);
      add("of t, global axes", l);
      l.body = 2;
      l.point = Vec2(-0.4, 0.25);
      l.force_x = TimeFunction(1.2), l.force_y = TimeFunction(0.7);
      l.body_frame = true;
      add("constant, body axes", l);
      l.body = 1;
      l.force_x = fn(kExprB), l.force_y = fn(kExprStep);
      add("of t, body axes", l);
      l.body = 3;
      l.point = Vec2::Zero();
      l.force_x = fn(kExprA), l.force_y = TimeFunction(-0.5);
      l.body_frame = false;
      add("of t at the centre", l);
      break;
    }
    case LoadType::torque: {
      Load l;
      l.body = 1;
      l.torque = TimeFunction(1.5);
      add("constant", l);
      l.body = 0;
      l.torque = fn(kExprA);
      add("of t", l);
      break;
    }
    case LoadType::spring_damper: {
      Load l;
      l.body = 0, l.body_j = 1;
      l.point = Vec2(0.3, -0.1), l.point_j = Vec2(-0.2, 0.4);
      l.stiffness = 40.0, l.free_length = 0.8, l.damping = 3.0, l.actuator = fn(kExprA);
      add("b0-b1, damper and actuator of t", l);
      l.stiffness = 25.0, l.free_length = 1.1, l.damping = 0.0, l.actuator = TimeFunction(0.0);
      add("b0-b1, conservative", l);
      l.body = kGround, l.body_j = 1;
      l.point = Vec2(1.0, -0.5);
      l.stiffness = 30.0, l.free_length = 0.6, l.damping = 1.5, l.actuator = TimeFunction(2.0);
      add("ground-b1, damper, constant actuator", l);
      l.body = 2, l.body_j = kGround;
      l.point = Vec2(0.2, 0.2), l.point_j = Vec2(-1.0, 0.7);
      l.stiffness = 15.0, l.free_length = 0.0, l.damping = 0.0, l.actuator = fn(kExprB);
      add("b2-ground, free length 0, actuator of t", l);
      l.body = 3, l.body_j = 0;
      l.stiffness = 0.0, l.free_length = 0.5, l.damping = 2.5, l.actuator = TimeFunction(0.0);
      add("b3-b0, damper only", l);
      break;
    }
    case LoadType::rotational_spring_damper: {
      Load l;
      l.body = 0, l.body_j = 1;
      l.stiffness = 7.0, l.free_angle = 0.3, l.damping = 0.8, l.actuator = fn(kExprB);
      add("b0-b1, damper and actuator of t", l);
      l.stiffness = 4.0, l.free_angle = -0.5, l.damping = 0.0, l.actuator = TimeFunction(0.0);
      add("b0-b1, conservative", l);
      l.body = kGround, l.body_j = 1;
      l.stiffness = 3.0, l.free_angle = 1.0, l.damping = 0.2, l.actuator = TimeFunction(0.0);
      add("ground-b1, damper", l);
      l.body = 2, l.body_j = kGround;
      l.stiffness = 2.0, l.free_angle = 0.0, l.damping = 0.0, l.actuator = TimeFunction(0.7);
      add("b2-ground, constant actuator", l);
      break;
    }
    default:
      ADD_FAILURE() << "element_sweep_test has no recipe for force type " << static_cast<int>(t) << " ('" << name
                    << "'): add one to forceCases()";
  }
  return out;
}

// the sweeps over the registry's type lists
std::vector<Case> allConstraintCases() {
  std::vector<Case> all;
  for (int k = 0; k < el::numJointTypes(); ++k)
    for (Case& c : jointCases(static_cast<JointType>(k))) all.push_back(std::move(c));
  for (int k = 0; k < el::numDriverTypes(); ++k)
    for (Case& c : driverCases(static_cast<DriverType>(k))) all.push_back(std::move(c));
  return all;
}
std::vector<Case> allForceCases() {
  std::vector<Case> all;
  for (int k = 0; k < el::numForceTypes(); ++k)
    for (Case& c : forceCases(static_cast<LoadType>(k))) all.push_back(std::move(c));
  return all;
}

// ---- the element's physics, written out here --------------------------------------------------

Vec2 rotate(double phi, const Vec2& v) {
  const double c = std::cos(phi), s = std::sin(phi);
  return Vec2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}
// a body point in global axes (the ground: s itself)
Vec2 pointAt(const std::vector<double>& q, int body, const Vec2& s) {
  if (body == kGround) return s;
  return Vec2(q[3 * body], q[3 * body + 1]) + rotate(q[3 * body + 2], s);
}
double angleAt(const std::vector<double>& v, int body) { return body == kGround ? 0.0 : v[3 * body + 2]; }
std::vector<double> moved(const std::vector<double>& q, const std::vector<double>& dq, double a) {
  std::vector<double> out = q;
  for (std::size_t i = 0; i < q.size(); ++i) out[i] += a * dq[i];
  return out;
}

/// True when referenceVirtualWork knows the physics of type t.
bool hasReference(LoadType t) {
  switch (t) {
    case LoadType::force:
    case LoadType::torque:
    case LoadType::spring_damper:
    case LoadType::rotational_spring_damper:
      return true;
    default:
      return false;
  }
}

/// The virtual work of load l at (t, q, qd) for the virtual displacement dq, from the documented
/// physics of its type (the point displacements by central differences of the positions).
double referenceVirtualWork(const Load& l, double t, const std::vector<double>& q, const std::vector<double>& qd,
                            const std::vector<double>& dq) {
  const std::vector<double> qp = moved(q, dq, kH), qm = moved(q, dq, -kH);
  switch (l.type) {
    case LoadType::force: {  // F . d r_P, F turning with the body in body axes
      Vec2 F(l.force_x.value(t), l.force_y.value(t));
      if (l.body_frame) F = rotate(angleAt(q, l.body), F);
      return F.dot(pointAt(qp, l.body, l.point) - pointAt(qm, l.body, l.point)) / (2 * kH);
    }
    case LoadType::torque:  // tau dphi
      return l.torque.value(t) * (angleAt(qp, l.body) - angleAt(qm, l.body)) / (2 * kH);
    case LoadType::spring_damper: {  // tension f = k (len - len0) + c len' + actuator pulls the points together
      auto length = [&](const std::vector<double>& qq) {
        return (pointAt(qq, l.body_j, l.point_j) - pointAt(qq, l.body, l.point)).norm();
      };
      const double rate = (length(moved(q, qd, kH)) - length(moved(q, qd, -kH))) / (2 * kH);
      const double f = l.stiffness * (length(q) - *l.free_length) + l.damping * rate + l.actuator.value(t);
      return -f * (length(qp) - length(qm)) / (2 * kH);
    }
    case LoadType::rotational_spring_damper: {  // moment m = k (rel - rel0) + c rel' + actuator resists rel
      auto rel = [&](const std::vector<double>& v) { return angleAt(v, l.body_j) - angleAt(v, l.body); };
      const double m = l.stiffness * (rel(q) - *l.free_angle) + l.damping * rel(qd) + l.actuator.value(t);
      return -m * (rel(qp) - rel(qm)) / (2 * kH);
    }
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

// the bodies of a load's two slots (the second the ground for one-body types)
void loadBodies(const Load& l, int out[2]) {
  out[0] = l.body;
  out[1] = el::forceType(l.type).bodies == 2 ? l.body_j : kGround;
}

el::Frame frameAt(const std::vector<double>& q, const std::vector<double>* qd, int body) {
  el::Frame f;
  if (body == kGround) return f;
  f.r = Vec2(q[3 * body], q[3 * body + 1]);
  f.phi = q[3 * body + 2];
  f.c = std::cos(f.phi);
  f.s = std::sin(f.phi);
  if (qd) f.rd = Vec2((*qd)[3 * body], (*qd)[3 * body + 1]), f.w = (*qd)[3 * body + 2];
  return f;
}
double elementPotential(const Load& l, double t, const std::vector<double>& q) {
  int b[2];
  loadBodies(l, b);
  const el::Frame f[2] = {frameAt(q, nullptr, b[0]), frameAt(q, nullptr, b[1])};
  const el::Frame* fp[2] = {&f[0], &f[1]};
  return el::forceType(l.type).potential(l, fp, t);
}
double gravityPotential(const Model& m, const std::vector<double>& q) {
  double v = 0.0;
  for (std::size_t b = 0; b < m.bodies.size(); ++b)
    v -= m.bodies[b].mass * (m.gravity.x() * q[3 * b] + m.gravity.y() * q[3 * b + 1]);
  return v;
}

// ---- states and comparisons ----------------------------------------------------------------

struct State {
  std::vector<double> q, qd;
  double t;
};

// springs whose length is near 0 (direction undefined there) are no place for differences
bool springsClear(const Model& m, const std::vector<double>& q) {
  for (const Load& l : m.loads)
    if (l.type == LoadType::spring_damper && (pointAt(q, l.body_j, l.point_j) - pointAt(q, l.body, l.point)).norm() < 0.2)
      return false;
  return true;
}

// two random states per time of kTimes: positions in [-2, 2], angles in [-3, 3], velocities in
// [-3, 3] (all nonzero)
std::vector<State> drawStates(const Model& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-2.0, 2.0), ang(-3.0, 3.0), vel(-3.0, 3.0);
  const std::size_t nq = 3 * m.bodies.size();
  std::vector<State> out;
  for (double t : kTimes)
    for (int k = 0; k < 2; ++k) {
      State s{std::vector<double>(nq), std::vector<double>(nq), t};
      do {
        for (std::size_t i = 0; i < nq; ++i) s.q[i] = i % 3 == 2 ? ang(rng) : pos(rng);
      } while (!springsClear(m, s.q));
      for (double& v : s.qd) v = vel(rng);
      out.push_back(std::move(s));
    }
  return out;
}

/// The worst of many comparisons |got - want| <= tol, reported once (with its place).
class Worst {
 public:
  explicit Worst(std::string what) : what_(std::move(what)) {}
  void add(double got, double want, double tol, const std::function<std::string()>& where) {
    ++count_;
    const double err = std::abs(got - want);
    const double ratio = std::isnan(err) ? HUGE_VAL : err / tol;
    if (ratio > ratio_) ratio_ = ratio, got_ = got, want_ = want, tol_ = tol, where_ = where();
  }
  ~Worst() {
    EXPECT_GT(count_, 0) << what_ << ": nothing compared";
    EXPECT_LE(ratio_, 1.0) << what_ << ": worst at " << where_ << ": got " << got_ << ", expected " << want_
                           << ", |difference| " << std::abs(got_ - want_) << " > tolerance " << tol_ << " ("
                           << count_ << " values compared)";
  }

 private:
  std::string what_;
  long count_ = 0;
  double ratio_ = 0.0, got_ = 0.0, want_ = 0.0, tol_ = 0.0;
  std::string where_;
};

std::string at(const State& s, int k) {
  std::ostringstream os;
  os << "state " << k << " (t = " << s.t << ")";
  return os.str();
}

// dense Phi_q (nc x nq) from the blocks
std::vector<double> denseJacobian(const System& sys, const Evaluation& ev) {
  std::vector<double> J(static_cast<std::size_t>(sys.nc() * sys.nq()), 0.0);
  for (const JointEnd& e : sys.ends())
    for (int r = 0; r < e.rows; ++r)
      for (int c = 0; c < 3; ++c) J[(sys.rowStart(e.joint) + r) * sys.nq() + 3 * e.body + c] += ev.jac[e.offset + 3 * r + c];
  return J;
}
// Phi_q qd + Phi_t, from the blocks (not System::multiplyJacobian)
std::vector<double> velocityOfPhi(const System& sys, const Evaluation& ev, const std::vector<double>& qd) {
  std::vector<double> v = ev.Phi_t;
  for (const JointEnd& e : sys.ends())
    for (int r = 0; r < e.rows; ++r)
      for (int c = 0; c < 3; ++c) v[sys.rowStart(e.joint) + r] += ev.jac[e.offset + 3 * r + c] * qd[3 * e.body + c];
  return v;
}

// bit for bit, reporting the first difference
void expectBitIdentical(const std::vector<double>& a, const std::vector<double>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  if (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0) return;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0) {
      ADD_FAILURE() << what << " differs first at [" << i << "]: " << a[i] << " vs " << b[i];
      return;
    }
}
void expectSameEvaluation(const Evaluation& a, const Evaluation& b, const std::string& what) {
  expectBitIdentical(a.Phi, b.Phi, what + ": Phi");
  expectBitIdentical(a.Phi_t, b.Phi_t, what + ": Phi_t");
  expectBitIdentical(a.gamma, b.gamma, what + ": gamma");
  expectBitIdentical(a.jac, b.jac, what + ": jac");
  expectBitIdentical(a.Q, b.Q, what + ": Q");
  expectBitIdentical(a.Qload, b.Qload, what + ": Qload");
  expectBitIdentical(a.Kload, b.Kload, what + ": Kload");
  expectBitIdentical(a.Dload, b.Dload, what + ": Dload");
}

// ---- the sweep itself: every type has a recipe ------------------------------------------------

TEST(ElementSweep, EveryRegisteredTypeHasRecipesThatHoldIt) {
  ASSERT_GT(el::numJointTypes(), 0);
  ASSERT_GT(el::numDriverTypes(), 0);
  ASSERT_GT(el::numForceTypes(), 0);
  for (int k = 0; k < el::numJointTypes(); ++k) {
    const auto t = static_cast<JointType>(k);
    const std::vector<Case> cases = jointCases(t);
    EXPECT_GE(cases.size(), 3u) << "joint type " << el::jointType(t).name;
    for (const Case& c : cases) {
      EXPECT_TRUE(std::any_of(c.model.joints.begin(), c.model.joints.end(), [&](const Joint& j) { return j.type == t; }))
          << c.label;
      EXPECT_NO_THROW(System{c.model}) << c.label;
    }
  }
  for (int k = 0; k < el::numDriverTypes(); ++k) {
    const auto t = static_cast<DriverType>(k);
    const std::vector<Case> cases = driverCases(t);
    EXPECT_GE(cases.size(), 3u) << "driver type " << el::driverType(t).name;
    for (const Case& c : cases) {
      EXPECT_TRUE(std::any_of(c.model.drivers.begin(), c.model.drivers.end(), [&](const Driver& d) { return d.type == t; }))
          << c.label;
      EXPECT_NO_THROW(System{c.model}) << c.label;
    }
  }
  for (int k = 0; k < el::numForceTypes(); ++k) {
    const auto t = static_cast<LoadType>(k);
    const std::vector<Case> cases = forceCases(t);
    EXPECT_GE(cases.size(), 2u) << "force type " << el::forceType(t).name;
    EXPECT_TRUE(hasReference(t)) << "element_sweep_test has no reference physics for force type " << k << " ('"
                                 << el::forceType(t).name << "'): add it to referenceVirtualWork()";
    for (const Case& c : cases) {
      EXPECT_TRUE(std::any_of(c.model.loads.begin(), c.model.loads.end(), [&](const Load& l) { return l.type == t; }))
          << c.label;
      EXPECT_NO_THROW(System{c.model}) << c.label;
    }
  }
}

// ---- constraints ------------------------------------------------------------------------------

// The blocks: one per element end that is not the ground (in the element's body order), rows x 3
// each, disjoint, filling jac; and dense Phi_q from them equals central differences of Phi in
// every coordinate (columns of bodies the element does not touch included: their FD is 0).
// Tolerance kRel (1 + max(|Phi_r|, max_c |Phi_q[r][c]|)) per row r.
TEST(ElementSweep, JacobianBlocksAreCentralDifferencesOfPhi) {
  std::mt19937_64 rng(101);
  for (const Case& c : allConstraintCases()) {
    SCOPED_TRACE(c.label);
    const System sys(c.model);
    const Model& m = sys.model();
    // layout: the ground has no block
    std::size_t total = 0;
    std::vector<std::pair<std::size_t, std::size_t>> spans;
    for (int j = 0; j < sys.numJoints(); ++j) {
      int bodies[el::kMaxElementBodies];
      const int n = m.constraintBodies(j, bodies);
      std::vector<std::pair<int, int>> want;  // (end, body)
      for (int e = 0; e < n; ++e)
        if (bodies[e] != kGround) want.emplace_back(e, bodies[e]);
      std::vector<std::pair<int, int>> got;
      for (const JointEnd* e = sys.endsBegin(j); e != sys.endsEnd(j); ++e) {
        got.emplace_back(e->end, e->body);
        EXPECT_EQ(e->joint, j);
        EXPECT_EQ(e->rows, sys.jointRows(j));
        EXPECT_GE(e->body, 0);
        spans.emplace_back(e->offset, e->offset + 3 * static_cast<std::size_t>(e->rows));
        total += 3 * static_cast<std::size_t>(e->rows);
      }
      EXPECT_EQ(got, want) << "the ends of " << sys.jointName(j);
      EXPECT_EQ(sys.jointRows(j), el::constraintType(m, j).rows);
    }
    EXPECT_EQ(total, sys.jacSize());
    std::sort(spans.begin(), spans.end());
    for (std::size_t k = 0; k < spans.size(); ++k) {
      EXPECT_LE(spans[k].second, sys.jacSize());
      if (k > 0) {
        EXPECT_LE(spans[k - 1].second, spans[k].first) << "blocks overlap";
      }
    }

    Worst worst("Phi_q against central differences of Phi");
    Evaluation ev = sys.makeEvaluation(), ep = sys.makeEvaluation(), em = sys.makeEvaluation();
    const int nq = sys.nq(), nc = sys.nc();
    const std::vector<State> states = drawStates(m, rng);
    for (std::size_t k = 0; k < states.size(); ++k) {
      const State& s = states[k];
      sys.evaluate(s.t, s.q.data(), s.qd.data(), System::kPhi | System::kJacobian, ev);
      const std::vector<double> J = denseJacobian(sys, ev);
      std::vector<double> scale(static_cast<std::size_t>(nc));
      for (int r = 0; r < nc; ++r) {
        scale[r] = std::abs(ev.Phi[r]);
        for (int col = 0; col < nq; ++col) scale[r] = std::max(scale[r], std::abs(J[r * nq + col]));
        scale[r] += 1.0;
      }
      for (int col = 0; col < nq; ++col) {
        std::vector<double> qp = s.q, qm = s.q;
        qp[col] += kH;
        qm[col] -= kH;
        sys.evaluate(s.t, qp.data(), s.qd.data(), System::kPhi, ep);
        sys.evaluate(s.t, qm.data(), s.qd.data(), System::kPhi, em);
        for (int r = 0; r < nc; ++r)
          worst.add(J[r * nq + col], (ep.Phi[r] - em.Phi[r]) / (2 * kH), kRel * scale[r], [&] {
            return at(s, static_cast<int>(k)) + " row " + std::to_string(r) + " column " + std::to_string(col);
          });
      }
    }
  }
}

// Phi_t = (Phi(t + h) - Phi(t - h)) / 2h at fixed q. Tolerance kRel (1 + max(|Phi_t|, |Phi|)).
TEST(ElementSweep, PhiTIsTheCentralDifferenceOfPhiInT) {
  std::mt19937_64 rng(202);
  for (const Case& c : allConstraintCases()) {
    SCOPED_TRACE(c.label);
    const System sys(c.model);
    Worst worst("Phi_t against d Phi / dt");
    Evaluation ev = sys.makeEvaluation(), ep = sys.makeEvaluation(), em = sys.makeEvaluation();
    const std::vector<State> states = drawStates(sys.model(), rng);
    for (std::size_t k = 0; k < states.size(); ++k) {
      const State& s = states[k];
      sys.evaluate(s.t, s.q.data(), s.qd.data(), System::kPhi | System::kPhiT, ev);
      sys.evaluate(s.t + kH, s.q.data(), s.qd.data(), System::kPhi, ep);
      sys.evaluate(s.t - kH, s.q.data(), s.qd.data(), System::kPhi, em);
      for (int r = 0; r < sys.nc(); ++r)
        worst.add(ev.Phi_t[r], (ep.Phi[r] - em.Phi[r]) / (2 * kH),
                  kRel * (1.0 + std::max(std::abs(ev.Phi_t[r]), std::abs(ev.Phi[r]))),
                  [&] { return at(s, static_cast<int>(k)) + " row " + std::to_string(r); });
    }
  }
}

// The exact acceleration equation Phi_q qdd = gamma: along q(s) = q + s qd, t + s (qdd = 0),
// gamma = -d/ds (Phi_q(q(s), t + s) qd + Phi_t(q(s), t + s)) at s = 0, by a central difference.
// Tolerance kRel (1 + max(|gamma|, |Phi_q qd + Phi_t|)).
TEST(ElementSweep, GammaIsMinusTheDerivativeOfTheVelocityEquationAlongTheMotion) {
  std::mt19937_64 rng(303);
  for (const Case& c : allConstraintCases()) {
    SCOPED_TRACE(c.label);
    const System sys(c.model);
    Worst worst("gamma against -d/ds (Phi_q qd + Phi_t)");
    Evaluation ev = sys.makeEvaluation(), ep = sys.makeEvaluation(), em = sys.makeEvaluation();
    const std::vector<State> states = drawStates(sys.model(), rng);
    for (std::size_t k = 0; k < states.size(); ++k) {
      const State& s = states[k];
      sys.evaluate(s.t, s.q.data(), s.qd.data(), kConstraintParts, ev);
      const std::vector<double> v0 = velocityOfPhi(sys, ev, s.qd);
      const std::vector<double> qp = moved(s.q, s.qd, kH), qm = moved(s.q, s.qd, -kH);
      sys.evaluate(s.t + kH, qp.data(), s.qd.data(), System::kJacobian | System::kPhiT, ep);
      sys.evaluate(s.t - kH, qm.data(), s.qd.data(), System::kJacobian | System::kPhiT, em);
      const std::vector<double> vp = velocityOfPhi(sys, ep, s.qd), vm = velocityOfPhi(sys, em, s.qd);
      for (int r = 0; r < sys.nc(); ++r)
        worst.add(ev.gamma[r], -(vp[r] - vm[r]) / (2 * kH),
                  kRel * (1.0 + std::max(std::abs(ev.gamma[r]), std::abs(v0[r]))),
                  [&] { return at(s, static_cast<int>(k)) + " row " + std::to_string(r); });
    }
  }
}

// d/ds Phi(q + s qd, t + s) at s = 0 equals Phi_q qd + Phi_t (the velocity equation).
// Tolerance kRel (1 + max(|Phi_q qd + Phi_t|, |Phi|)).
TEST(ElementSweep, PhiQTimesQdPlusPhiTIsTheRateOfPhiAlongTheMotion) {
  std::mt19937_64 rng(404);
  for (const Case& c : allConstraintCases()) {
    SCOPED_TRACE(c.label);
    const System sys(c.model);
    Worst worst("Phi_q qd + Phi_t against d/ds Phi(q + s qd, t + s)");
    Evaluation ev = sys.makeEvaluation(), ep = sys.makeEvaluation(), em = sys.makeEvaluation();
    const std::vector<State> states = drawStates(sys.model(), rng);
    for (std::size_t k = 0; k < states.size(); ++k) {
      const State& s = states[k];
      sys.evaluate(s.t, s.q.data(), s.qd.data(), kConstraintParts, ev);
      const std::vector<double> v0 = velocityOfPhi(sys, ev, s.qd);
      const std::vector<double> qp = moved(s.q, s.qd, kH), qm = moved(s.q, s.qd, -kH);
      sys.evaluate(s.t + kH, qp.data(), s.qd.data(), System::kPhi, ep);
      sys.evaluate(s.t - kH, qm.data(), s.qd.data(), System::kPhi, em);
      for (int r = 0; r < sys.nc(); ++r)
        worst.add(v0[r], (ep.Phi[r] - em.Phi[r]) / (2 * kH), kRel * (1.0 + std::max(std::abs(v0[r]), std::abs(ev.Phi[r]))),
                  [&] { return at(s, static_cast<int>(k)) + " row " + std::to_string(r); });
    }
  }
}

// ---- forces -----------------------------------------------------------------------------------

// Q - m g . dq (every coordinate: dq = e_c) equals the virtual work of the element computed
// here from its documented physics (referenceVirtualWork), and Q - m g is the sum of the load's
// slots Qload on each body (0 elsewhere). Tolerance kRel (1 + max_c |Q_c - m g_c|).
TEST(ElementSweep, GeneralisedForcesAreTheVirtualWorkOfTheElement) {
  std::mt19937_64 rng(505);
  for (const Case& c : allForceCases()) {
    SCOPED_TRACE(c.label);
    const System sys(c.model);
    const Model& m = sys.model();
    bool known = true;
    for (const Load& l : m.loads)
      if (!hasReference(l.type)) {
        known = false;
        ADD_FAILURE() << "no reference physics for " << el::forceType(l.type).name;
      }
    if (!known) continue;
    Worst worst("Q against the virtual work of the element"), slots("Q - m g against the sum of the load slots");
    Evaluation ev = sys.makeEvaluation();
    const int nq = sys.nq();
    const std::vector<State> states = drawStates(m, rng);
    for (std::size_t k = 0; k < states.size(); ++k) {
      const State& s = states[k];
      sys.evaluate(s.t, s.q.data(), s.qd.data(), System::kForces, ev);
      std::vector<double> applied(static_cast<std::size_t>(nq)), summed(static_cast<std::size_t>(nq), 0.0);
      double scale = 1.0;
      for (int i = 0; i < nq; ++i) {
        const Body& b = m.bodies[i / 3];
        applied[i] = ev.Q[i] - (i % 3 == 2 ? 0.0 : b.mass * m.gravity[i % 3]);
        scale = std::max(scale, 1.0 + std::abs(applied[i]));
      }
      for (std::size_t l = 0; l < m.loads.size(); ++l) {
        int b[2];
        loadBodies(m.loads[l], b);
        for (int a = 0; a < 2; ++a)
          if (b[a] != kGround)
            for (int i = 0; i < 3; ++i) summed[3 * b[a] + i] += ev.Qload[6 * l + 3 * a + i];
      }
      for (int i = 0; i < nq; ++i) {
        std::vector<double> dq(static_cast<std::size_t>(nq), 0.0);
        dq[i] = 1.0;
        double work = 0.0;
        for (const Load& l : m.loads) work += referenceVirtualWork(l, s.t, s.q, s.qd, dq);
        worst.add(applied[i], work, kRel * scale, [&] { return at(s, static_cast<int>(k)) + " coordinate " + std::to_string(i); });
        slots.add(applied[i], summed[i], 1e-12 * scale, [&] { return at(s, static_cast<int>(k)) + " coordinate " + std::to_string(i); });
      }
    }
  }
}

// Where the potential accounts for all the work (ForceTypeInfo::uncountedWork false: constant
// forces in global axes, constant torques, springs without damper and actuator), Q - m g =
// -grad (System::potentialEnergy - gravity's part) by central differences, and the element's
// power() reports nothing dissipated or supplied. Tolerance kRel (1 + max_c |Q_c - m g_c|).
TEST(ElementSweep, ConservativeForcesAreMinusTheGradientOfThePotential) {
  std::mt19937_64 rng(606);
  std::vector<int> conservative(static_cast<std::size_t>(el::numForceTypes()), 0);
  for (const Case& c : allForceCases()) {
    const System sys(c.model);
    const Model& m = sys.model();
    if (sys.hasUncountedWork()) continue;
    SCOPED_TRACE(c.label);
    for (const Load& l : m.loads) ++conservative[static_cast<std::size_t>(l.type)];
    Worst worst("Q - m g against -grad V"), power("dissipated and supplied power of a conservative load");
    Evaluation ev = sys.makeEvaluation();
    const int nq = sys.nq();
    const std::vector<State> states = drawStates(m, rng);
    for (std::size_t k = 0; k < states.size(); ++k) {
      const State& s = states[k];
      sys.evaluate(s.t, s.q.data(), s.qd.data(), System::kForces, ev);
      double scale = 1.0;
      std::vector<double> applied(static_cast<std::size_t>(nq));
      for (int i = 0; i < nq; ++i) {
        applied[i] = ev.Q[i] - (i % 3 == 2 ? 0.0 : m.bodies[i / 3].mass * m.gravity[i % 3]);
        scale = std::max(scale, 1.0 + std::abs(applied[i]));
      }
      auto V = [&](const std::vector<double>& q) { return sys.potentialEnergy(s.t, q.data()) - gravityPotential(m, q); };
      for (int i = 0; i < nq; ++i) {
        std::vector<double> qp = s.q, qm = s.q;
        qp[i] += kH;
        qm[i] -= kH;
        worst.add(applied[i], -(V(qp) - V(qm)) / (2 * kH), kRel * scale,
                  [&] { return at(s, static_cast<int>(k)) + " coordinate " + std::to_string(i); });
      }
      for (const Load& l : m.loads) {
        int b[2];
        loadBodies(l, b);
        const el::Frame f[2] = {frameAt(s.q, &s.qd, b[0]), frameAt(s.q, &s.qd, b[1])};
        const el::Frame* fp[2] = {&f[0], &f[1]};
        double dissipated = -1.0, input = -1.0;
        el::forceType(l.type).power(l, fp, s.t, dissipated, input);
        power.add(std::abs(dissipated) + std::abs(input), 0.0, kRel * scale, [&] { return at(s, static_cast<int>(k)); });
      }
    }
  }
  // every type of today has a potential; a type that has none (a pure damper) would be exempted here
  for (int k = 0; k < el::numForceTypes(); ++k)
    EXPECT_GT(conservative[k], 0) << "no conservative recipe for force type " << el::forceType(static_cast<LoadType>(k)).name;
}

// Kload = dQ/dq and Dload = dQ/dqd of each load's slots (6 x 6 over body_i, body_j; only the
// rows and columns of bodies that are not the ground), by central differences of Qload in q and
// in qd. Tolerance kRel (1 + the largest |Qload|, |Kload|, |Dload| entry of the load).
TEST(ElementSweep, ForceJacobiansAreCentralDifferencesOfTheLoadSlots) {
  std::mt19937_64 rng(707);
  for (const Case& c : allForceCases()) {
    SCOPED_TRACE(c.label);
    const System sys(c.model);
    const Model& m = sys.model();
    Worst wk("Kload against dQload/dq"), wd("Dload against dQload/dqd");
    Evaluation ev = sys.makeEvaluation(), ep = sys.makeEvaluation(), em = sys.makeEvaluation();
    const std::vector<State> states = drawStates(m, rng);
    for (std::size_t k = 0; k < states.size(); ++k) {
      const State& s = states[k];
      sys.evaluate(s.t, s.q.data(), s.qd.data(), System::kForces | System::kForceJacobians, ev);
      for (std::size_t l = 0; l < m.loads.size(); ++l) {
        int b[2];
        loadBodies(m.loads[l], b);
        double scale = 0.0;
        for (int a = 0; a < 2; ++a) {
          if (b[a] == kGround) continue;
          for (int i = 0; i < 3; ++i) {
            scale = std::max(scale, std::abs(ev.Qload[6 * l + 3 * a + i]));
            for (int bb = 0; bb < 2; ++bb)
              if (b[bb] != kGround)
                for (int cc = 0; cc < 3; ++cc) {
                  const std::size_t idx = 36 * l + (3 * a + i) * 6 + 3 * bb + cc;
                  scale = std::max({scale, std::abs(ev.Kload[idx]), std::abs(ev.Dload[idx])});
                }
          }
        }
        scale += 1.0;
        for (int bb = 0; bb < 2; ++bb) {
          if (b[bb] == kGround) continue;
          for (int cc = 0; cc < 3; ++cc) {
            const int col = 3 * b[bb] + cc;
            for (int which = 0; which < 2; ++which) {  // 0: in q (Kload), 1: in qd (Dload)
              std::vector<double> xp = which == 0 ? s.q : s.qd, xm = xp;
              xp[col] += kH;
              xm[col] -= kH;
              if (which == 0) {
                sys.evaluate(s.t, xp.data(), s.qd.data(), System::kForces, ep);
                sys.evaluate(s.t, xm.data(), s.qd.data(), System::kForces, em);
              } else {
                sys.evaluate(s.t, s.q.data(), xp.data(), System::kForces, ep);
                sys.evaluate(s.t, s.q.data(), xm.data(), System::kForces, em);
              }
              for (int a = 0; a < 2; ++a) {
                if (b[a] == kGround) continue;
                for (int i = 0; i < 3; ++i) {
                  const std::size_t row = 6 * l + 3 * a + i;
                  const std::size_t at36 = 36 * l + (3 * a + i) * 6 + 3 * bb + cc;
                  const double fd = (ep.Qload[row] - em.Qload[row]) / (2 * kH);
                  (which == 0 ? wk : wd).add(which == 0 ? ev.Kload[at36] : ev.Dload[at36], fd, kRel * scale, [&] {
                    return at(s, static_cast<int>(k)) + " load " + std::to_string(l) + " row " + std::to_string(3 * a + i) +
                           " column " + std::to_string(3 * bb + cc);
                  });
                }
              }
            }
          }
        }
      }
    }
  }
}

// The power of every load: Q . qd (its slots) = -dV/dt - dissipated + input, with V the
// element's potential (forceType().potential, differenced along qd at fixed t) and dissipated,
// input from forceType().power; dissipated >= 0. For time-varying loads V = 0 and input = Q . qd.
// Tolerance kRel (1 + max(|Q . qd|, |dV/dt|, |dissipated|, |input|)).
TEST(ElementSweep, PowerOfEveryLoadIsBalancedByItsPotentialDissipationAndInput) {
  std::mt19937_64 rng(808);
  for (const Case& c : allForceCases()) {
    SCOPED_TRACE(c.label);
    const System sys(c.model);
    const Model& m = sys.model();
    Worst worst("Q . qd against -dV/dt - dissipated + input");
    Evaluation ev = sys.makeEvaluation();
    const std::vector<State> states = drawStates(m, rng);
    for (std::size_t k = 0; k < states.size(); ++k) {
      const State& s = states[k];
      sys.evaluate(s.t, s.q.data(), s.qd.data(), System::kForces, ev);
      for (std::size_t l = 0; l < m.loads.size(); ++l) {
        const Load& ld = m.loads[l];
        int b[2];
        loadBodies(ld, b);
        double p = 0.0;
        for (int a = 0; a < 2; ++a)
          if (b[a] != kGround)
            for (int i = 0; i < 3; ++i) p += ev.Qload[6 * l + 3 * a + i] * s.qd[3 * b[a] + i];
        const double dV =
            (elementPotential(ld, s.t, moved(s.q, s.qd, kH)) - elementPotential(ld, s.t, moved(s.q, s.qd, -kH))) / (2 * kH);
        const el::Frame f[2] = {frameAt(s.q, &s.qd, b[0]), frameAt(s.q, &s.qd, b[1])};
        const el::Frame* fp[2] = {&f[0], &f[1]};
        double dissipated = 0.0, input = 0.0;
        el::forceType(ld.type).power(ld, fp, s.t, dissipated, input);
        EXPECT_GE(dissipated, 0.0) << at(s, static_cast<int>(k));
        const double scale = 1.0 + std::max({std::abs(p), std::abs(dV), std::abs(dissipated), std::abs(input)});
        worst.add(p, -dV - dissipated + input, kRel * scale, [&] { return at(s, static_cast<int>(k)) + " load " + ld.name; });
      }
    }
  }
}

// ---- System: threads ------------------------------------------------------------------------

// appends the elements of part to big, its bodies b mapped to (offset + b) % n_bodies
void appendCase(Model& big, const Model& part, int offset, int n_bodies, const std::string& suffix) {
  auto body = [&](int b) { return b == kGround ? kGround : (offset + b) % n_bodies; };
  const int j0 = static_cast<int>(big.joints.size());
  for (Joint j : part.joints) {
    j.name += suffix;
    j.body_i = body(j.body_i), j.body_j = body(j.body_j), j.carrier = body(j.carrier);
    big.joints.push_back(j);
  }
  for (Driver d : part.drivers) {
    d.name += suffix;
    d.body = body(d.body);
    d.joint += j0;
    big.drivers.push_back(d);
  }
  for (Load l : part.loads) {
    l.name += suffix;
    l.body = body(l.body), l.body_j = body(l.body_j);
    big.loads.push_back(l);
  }
}

// Every recipe of every type, repeated over 600 bodies (consecutive cases share bodies, so that
// several loads sum on one body), plus two-body springs and distance joints between bodies of
// different groups; > 512 constraint elements, so the threaded paths run. Threads (2) with
// blocks of bodies as groups, and without groups, give bit-identical Phi, Phi_t, gamma, jac, Q,
// Qload, Kload, Dload.
TEST(ElementSweep, ThreadedEvaluationOfEveryTypeIsBitIdentical) {
  constexpr int kBodies = 600, kGroupSize = 12;
  Model big = baseModel("big");
  big.bodies.clear();
  for (int b = 0; b < kBodies; ++b) {
    Body body;
    body.name = "B" + std::to_string(b);
    body.mass = 0.5 + 0.1 * (b % 7);
    body.inertia = 0.05 + 0.01 * (b % 5);
    big.bodies.push_back(body);
  }
  std::vector<Case> cases = allConstraintCases();
  for (Case& c : allForceCases()) cases.push_back(std::move(c));
  int offset = 0, copy = 0;
  while (big.numConstraintElements() < 2 * kThreadedMin || offset < kBodies) {
    for (const Case& c : cases) {
      appendCase(big, c.model, offset, kBodies, "_" + std::to_string(copy++));
      offset += 3;
    }
  }
  for (int b = 0; b < kBodies; b += 5) {
    Load l;
    l.name = "cross" + std::to_string(b);
    l.type = LoadType::spring_damper;
    l.body = b, l.body_j = (b + 3 * kGroupSize + 1) % kBodies;
    l.point = Vec2(0.1, -0.3), l.point_j = Vec2(-0.2, 0.1);
    l.stiffness = 20.0 + b % 3, l.free_length = 0.7, l.damping = 1.5, l.actuator = fn(kExprA);
    big.loads.push_back(l);
    Joint j = makeJoint("crossJ" + std::to_string(b), JointType::distance, (b + 7) % kBodies, (b + 2 * kGroupSize) % kBodies);
    big.joints.push_back(j);
  }
  std::vector<int> groups(kBodies);
  for (int b = 0; b < kBodies; ++b) groups[b] = b / kGroupSize;

  const System serial(big);
  ASSERT_GE(serial.numJoints(), kThreadedMin);
  System grouped(big), threaded(big);
  grouped.setThreads(2, groups);
  threaded.setThreads(2);
  std::mt19937_64 rng(909);
  const std::vector<State> states = drawStates(big, rng);
  for (std::size_t k = 0; k < states.size(); ++k) {
    const State& s = states[k];
    Evaluation a = serial.makeEvaluation(), g = grouped.makeEvaluation(), p = threaded.makeEvaluation();
    serial.evaluate(s.t, s.q.data(), s.qd.data(), kEverything, a);
    grouped.evaluate(s.t, s.q.data(), s.qd.data(), kEverything, g);
    threaded.evaluate(s.t, s.q.data(), s.qd.data(), kEverything, p);
    expectSameEvaluation(a, g, "grouped threads, " + at(s, static_cast<int>(k)));
    expectSameEvaluation(a, p, "threads without groups, " + at(s, static_cast<int>(k)));
    // and with a part of the work asked for
    serial.evaluate(s.t, s.q.data(), s.qd.data(), System::kForces | System::kPhi, a);
    grouped.evaluate(s.t, s.q.data(), s.qd.data(), System::kForces | System::kPhi, g);
    expectBitIdentical(a.Q, g.Q, "grouped threads, forces only: Q");
    expectBitIdentical(a.Phi, g.Phi, "grouped threads, forces only: Phi");
  }
}

// ---- io: write and read back ------------------------------------------------------------------

// writeModelYaml then readModelString: the same elements (every field the element uses) — the
// same evaluation bit for bit at random states, and the same text when written again.
TEST(ElementSweep, WrittenAndReadBackModelsEvaluateIdentically) {
  std::mt19937_64 rng(1010);
  std::vector<Case> cases = allConstraintCases();
  for (Case& c : allForceCases()) cases.push_back(std::move(c));
  for (const Case& c : cases) {
    SCOPED_TRACE(c.label);
    const std::string text = io::writeModelYaml(c.model);
    Model back;
    try {
      back = io::readModelString(text, c.label);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "reading back fails: " << e.what() << "\n" << text;
      continue;
    }
    EXPECT_EQ(io::writeModelYaml(back), text);
    ASSERT_EQ(back.joints.size(), c.model.joints.size());
    ASSERT_EQ(back.drivers.size(), c.model.drivers.size());
    ASSERT_EQ(back.loads.size(), c.model.loads.size());
    const System a(c.model), b(back);
    ASSERT_EQ(a.nc(), b.nc());
    ASSERT_EQ(a.jacSize(), b.jacSize());
    const std::vector<State> states = drawStates(c.model, rng);
    for (std::size_t k = 0; k < states.size(); k += 2) {
      const State& s = states[k];
      Evaluation ea = a.makeEvaluation(), eb = b.makeEvaluation();
      a.evaluate(s.t, s.q.data(), s.qd.data(), kEverything, ea);
      b.evaluate(s.t, s.q.data(), s.qd.data(), kEverything, eb);
      expectSameEvaluation(ea, eb, at(s, static_cast<int>(k)) + "\n" + text);
    }
  }
}

}  // namespace
