// Building blocks of the generated models (makeFourbar, makeLadder): uniform rods and revolute
// joints between them.
#pragma once

#include "model/model.hpp"

#include <cmath>
#include <string>

namespace skymbd::io {

/// A uniform rod of linear density 1 kg/m from p to q, of length L (given, so that a model keeps
/// its exact nominal lengths): m = L, J = m L^2 / 12, centre at the midpoint, angle along p -> q.
inline Body uniformRod(std::string name, const Vec2& p, const Vec2& q, double L) {
  Body b;
  b.name = std::move(name);
  b.mass = L;
  b.inertia = L * L * L / 12.0;
  b.position = 0.5 * (p + q);
  b.angle = std::atan2(q.y() - p.y(), q.x() - p.x());
  return b;
}

/// A revolute joint at point pi of body bi and point pj of body bj (body frames; kGround: global).
inline Joint revoluteJoint(std::string name, int bi, const Vec2& pi, int bj, const Vec2& pj) {
  Joint j;
  j.name = std::move(name);
  j.type = JointType::revolute;
  j.body_i = bi;
  j.point_i = pi;
  j.body_j = bj;
  j.point_j = pj;
  return j;
}

}  // namespace skymbd::io
