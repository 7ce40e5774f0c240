// Small models shared by the tests.
#pragma once

#include "elements/spatial/joints.hpp"
#include "model/model.hpp"

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace skymbd::fixtures {

inline Body rod(const char* name, double L, Vec2 centre, double angle) {
  Body b;
  b.name = name;
  b.mass = L;
  b.inertia = L * L * L / 12.0;
  b.position = centre;
  b.angle = angle;
  return b;
}

inline Joint joint(const char* name, JointType type, int bi, Vec2 pi, int bj, Vec2 pj) {
  Joint j;
  j.name = name;
  j.type = type;
  j.body_i = bi;
  j.point_i = pi;
  j.body_j = bj;
  j.point_j = pj;
  return j;
}

/// Every joint type, each body end on a body and on the ground, plus loads of both kinds.
/// Not assembled: for checks of derivatives at arbitrary states.
inline Model allJointTypes() {
  Model m;
  m.name = "alltypes";
  m.bodies = {rod("a", 1.0, {0.5, 0.0}, 0.1), rod("b", 2.0, {1.7, 0.4}, -0.3), rod("c", 1.5, {2.9, 0.2}, 0.7),
              rod("d", 0.8, {0.0, -1.0}, 1.2)};
  m.joints.push_back(joint("R0", JointType::revolute, kGround, {0.0, 0.0}, 0, {-0.5, 0.0}));
  Joint t = joint("T1", JointType::translational, 0, {0.3, 0.1}, 1, {-0.4, 0.2});
  t.axis_i = Vec2(0.6, 0.8);
  t.angle = -0.4;
  m.joints.push_back(t);
  Joint f = joint("F2", JointType::fixed, 1, {1.0, 0.0}, 2, {-0.75, 0.1});
  f.angle = 1.0;
  m.joints.push_back(f);
  Joint tg = joint("T3", JointType::translational, kGround, {0.0, -1.0}, 3, {0.1, 0.0});
  tg.axis_i = Vec2(1.0, 0.0);
  tg.angle = 1.2;
  m.joints.push_back(tg);
  Joint fg = joint("F4", JointType::fixed, 2, {0.5, 0.0}, kGround, {4.0, 1.0});
  m.joints.push_back(fg);
  Load p;
  p.name = "push";
  p.type = LoadType::force;
  p.body = 1;
  p.point = Vec2(0.3, -0.2);
  p.force_x = TimeFunction(2.0);
  p.force_y = TimeFunction(-1.0);
  m.loads.push_back(p);
  Load pb = p;
  pb.name = "push_body";
  pb.body = 2;
  pb.body_frame = true;
  m.loads.push_back(pb);
  Load tq;
  tq.name = "twist";
  tq.type = LoadType::torque;
  tq.body = 0;
  tq.torque = TimeFunction(1.5);
  m.loads.push_back(tq);
  return m;
}

/// A slider-crank: crank pinned to the ground, rod, slider on a translational joint along x.
/// Consistent at the initial state, one degree of freedom.
inline Model sliderCrank(double crank_angle = 0.9) {
  const double r = 0.5, l = 1.5;
  const Vec2 B(r * std::cos(crank_angle), r * std::sin(crank_angle));
  const double cx = B.x() + std::sqrt(l * l - B.y() * B.y());
  const Vec2 C(cx, 0.0);
  Model m;
  m.name = "slider_crank";
  m.bodies = {rod("crank", r, 0.5 * B, crank_angle), rod("rod", l, 0.5 * (B + C), std::atan2(C.y() - B.y(), C.x() - B.x())),
              rod("slider", 0.4, C, 0.0)};
  m.bodies[2].inertia = 0.01;
  m.bodies[0].angular_velocity = 3.0;
  m.joints.push_back(joint("O", JointType::revolute, kGround, {0.0, 0.0}, 0, {-r / 2, 0.0}));
  m.joints.push_back(joint("B", JointType::revolute, 0, {r / 2, 0.0}, 1, {-l / 2, 0.0}));
  m.joints.push_back(joint("C", JointType::revolute, 1, {l / 2, 0.0}, 2, {0.0, 0.0}));
  Joint s = joint("S", JointType::translational, kGround, {0.0, 0.0}, 2, {0.0, 0.0});
  s.axis_i = Vec2(1.0, 0.0);
  s.angle = 0.0;
  m.joints.push_back(s);
  return m;
}

/// The slider-crank with a spring-damper from its slider to the ground point (-0.5, 0)
/// (k = 80 N/m, c = 1.5 N s/m, free length 1.8 m).
inline Model sliderCrankWithShock() {
  Model m = sliderCrank();
  Load s;
  s.name = "shock";
  s.type = LoadType::spring_damper;
  s.body = 2;  // the slider
  s.body_j = kGround;
  s.point_j = Vec2(-0.5, 0.0);
  s.stiffness = 80.0;
  s.damping = 1.5;
  s.free_length = 1.8;
  m.loads.push_back(s);
  return m;
}

/// A seeded random vector in [-a, a].
inline std::vector<double> randomVector(std::mt19937_64& rng, int n, double a) {
  std::uniform_real_distribution<double> u(-a, a);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (auto& x : v) x = u(rng);
  return v;
}

/// prefix followed by k (not "b" + to_string: GCC 12 warns falsely of -Wrestrict there)
inline std::string numbered(const char* prefix, int k) {
  std::string s = prefix;
  s += std::to_string(k);
  return s;
}

// ---- spatial models (dimension 3) ----------------------------------------------------------

inline Vec3 randomVec3(std::mt19937& g, double s = 1.0) {
  std::uniform_real_distribution<double> u(-s, s);
  return Vec3(u(g), u(g), u(g));
}
inline Quat randomQuat(std::mt19937& g) {
  std::normal_distribution<double> n;
  Quat p(n(g), n(g), n(g), n(g));
  return p / p.norm();
}

/// A body of mass `mass` at a random state: the inertia of a box of random sides turned by a
/// random rotation (physical, not diagonal), random position, orientation and velocities.
inline Body3 randomBody3(std::mt19937& g, const std::string& name, double mass) {
  namespace sp = elements::spatial;
  Body3 body;
  body.name = name;
  body.mass = mass;
  const Vec3 side = Vec3(0.2, 0.3, 0.5) + randomVec3(g, 0.1);
  const double mb = body.mass;
  const Vec3 I(mb * (side.y() * side.y() + side.z() * side.z()) / 12, mb * (side.x() * side.x() + side.z() * side.z()) / 12,
               mb * (side.x() * side.x() + side.y() * side.y()) / 12);
  const Mat3 R = sp::rotationMatrix(randomQuat(g));
  body.inertia = R * I.asDiagonal() * R.transpose();
  body.position = randomVec3(g);
  body.orientation = randomQuat(g);
  body.velocity = randomVec3(g);
  body.angular_velocity = randomVec3(g, 2.0);
  return body;
}

/// A spatial joint of random geometry (completed: unit axes, references normal to them).
inline Joint3 randomJoint3(std::mt19937& g, const std::string& name, JointType3 type, int body_i, int body_j) {
  Joint3 j;
  j.name = name;
  j.type = type;
  j.body_i = body_i;
  j.body_j = body_j;
  j.geometry.point_i = randomVec3(g, 0.5);
  j.geometry.point_j = randomVec3(g, 0.5);
  j.geometry.axis_i = randomVec3(g).normalized();
  j.geometry.axis_j = randomVec3(g).normalized();
  j.geometry.ref_i = randomVec3(g);
  j.geometry.ref_j = randomVec3(g);
  j.geometry.distance = 0.7;
  elements::spatial::completeGeometry(j.geometry);
  return j;
}

/// Three bodies, every spatial joint type, both drivers and every load type. Not assembled (the
/// derivatives hold anywhere), and with 30 rows on 18 velocities not of full rank.
inline Model spatialEveryElement(std::mt19937& g) {
  Model m;
  m.dimension = 3;
  m.name = "every";
  m.spatial.gravity = Vec3(0.3, -9.81, 0.2);
  for (int b = 0; b < 3; ++b) m.spatial.bodies.push_back(randomBody3(g, numbered("b", b), 1.0 + b));
  const JointType3 types[] = {JointType3::spherical,   JointType3::revolute, JointType3::universal,
                              JointType3::cylindrical, JointType3::translational, JointType3::fixed,
                              JointType3::distance};
  int k = 0;
  for (JointType3 t : types) {
    int bi = k % 3 == 0 ? kGround : (k % 3) - 1;
    const int bj = (k + 1) % 3;
    if (bi == bj) bi = kGround;
    m.spatial.joints.push_back(randomJoint3(g, numbered("j", k), t, bi, bj));
    ++k;
  }
  Driver3 d1;
  d1.name = "turn";
  d1.joint = 1;  // revolute
  d1.position = TimeFunction::parse("0.3 + 0.5 * sin(2 * t)");
  Driver3 d2;
  d2.name = "slide";
  d2.joint = 4;  // translational
  d2.position = TimeFunction::parse("0.1 * t * t");
  m.spatial.drivers = {d1, d2};
  Load3 f;
  f.name = "push";
  f.type = LoadType3::force;
  f.body = 0;
  f.point = Vec3(0.1, 0.2, -0.3);
  f.force[0] = TimeFunction(1.0), f.force[1] = TimeFunction(-2.0), f.force[2] = TimeFunction(0.5);
  Load3 tq;
  tq.name = "twist";
  tq.type = LoadType3::torque;
  tq.body = 2;
  tq.body_frame = true;
  tq.torque[0] = TimeFunction(0.2), tq.torque[1] = TimeFunction(0.0), tq.torque[2] = TimeFunction(-0.4);
  Load3 s;
  s.name = "spring";
  s.type = LoadType3::spring_damper;
  s.body = 0;
  s.body_j = 1;
  s.point = Vec3(0.2, 0.0, 0.1);
  s.point_j = Vec3(-0.1, 0.3, 0.0);
  s.stiffness = 50.0;
  s.damping = 2.0;
  Load3 r;
  r.name = "coil";
  r.type = LoadType3::rotational_spring_damper;
  r.joint = 1;
  r.stiffness = 7.0;
  r.damping = 0.5;
  r.free_angle = 0.2;
  m.spatial.loads = {f, tq, s, r};
  return m;
}

/// A spatial model's revolute joints each given a rotational spring-damper S1, S2, ... (stiffness
/// k, damping c, free at the initial angle).
inline void addRotationalSpringDampers(Model& m, double k, double c) {
  for (std::size_t j = 0; j < m.spatial.joints.size(); ++j) {
    Load3 l;
    l.name = std::string("S").append(std::to_string(j + 1));
    l.type = LoadType3::rotational_spring_damper;
    l.joint = static_cast<int>(j);
    l.stiffness = k;
    l.damping = c;
    m.spatial.loads.push_back(l);
  }
}

}  // namespace skymbd::fixtures
