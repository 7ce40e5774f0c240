// Small models shared by the tests.
#pragma once

#include "model/model.hpp"

#include <cmath>
#include <random>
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

}  // namespace skymbd::fixtures
