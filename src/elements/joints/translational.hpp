// translational (prismatic): no relative rotation, and P_j stays on the line through P_i along
// axis_i of body i (2 rows)
//     Phi = [phi_j - phi_i - angle;  (A_i n) . d],  n = axis_i turned by +90 degrees
#pragma once

#include "elements/joints/line.hpp"

namespace skymbd::elements {

struct Translational {
  static constexpr JointType kType = JointType::translational;
  static constexpr const char* kName = "translational";
  static constexpr const char* kAliases[] = {"prismatic"};
  static constexpr int kRows = 2;
  static constexpr const char* kFields[] = {"point_i", "point_j", "axis", "angle"};

  static void read(const FieldSource& src, Joint& j) {
    j.point_i = src.vec2("point_i", true, Vec2::Zero());
    j.point_j = src.vec2("point_j", true, Vec2::Zero());
    j.axis_i = src.axis("axis", true, Vec2::UnitX());
    if (src.has("angle")) j.angle = src.number("angle", true, 0.0);
  }
  static void complete(const Model& m, Joint& j) {
    if (!j.angle) j.angle = initialAngle(m, j.body_j) - initialAngle(m, j.body_i);
  }
  static void write(const Joint& j, FieldSink& out) {
    out.vec2("point_i", j.point_i);
    out.vec2("point_j", j.point_j);
    out.vec2("axis", j.axis_i);
    if (j.angle) out.number("angle", *j.angle);
  }
  static void validate(const Joint& j, const Model&);

  static void evaluate(const Joint& jt, const ConstraintView& v) {
    const LineCoordinate c = lineCoordinate(*v.f[0], *v.f[1], jt.point_i, jt.point_j, normalOf(jt.axis_i), v.what);
    if (v.what & kWantPhi) {
      v.Phi[0] = v.f[1]->phi - v.f[0]->phi - *jt.angle;
      v.Phi[1] = c.value;
    }
    if (v.what & kWantJacobian) {
      setRow(v.J[0], 0, 0.0, 0.0, -1.0), setRow(v.J[0], 1, c.ji[0], c.ji[1], c.ji[2]);
      setRow(v.J[1], 0, 0.0, 0.0, 1.0), setRow(v.J[1], 1, c.jj[0], c.jj[1], c.jj[2]);
    }
    if (v.what & kWantGamma) v.gamma[0] = 0.0, v.gamma[1] = c.gamma;
    if (v.what & kWantPhiT) v.Phi_t[0] = v.Phi_t[1] = 0.0;
  }
};

}  // namespace skymbd::elements
