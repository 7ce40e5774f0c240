// fixed (weld): the points coincide and the relative angle is held (3 rows)
//     Phi = [r_i + A_i s_i - r_j - A_j s_j;  phi_j - phi_i - angle]
#pragma once

#include "elements/joints/revolute.hpp"

namespace skymbd::elements {

struct Fixed {
  static constexpr JointType kType = JointType::fixed;
  static constexpr const char* kName = "fixed";
  static constexpr const char* kAliases[] = {"weld"};
  static constexpr int kRows = 3;
  static constexpr const char* kFields[] = {"point_i", "point_j", "angle"};

  static void read(const FieldSource& src, Joint& j) {
    Revolute::read(src, j);
    if (src.has("angle")) j.angle = src.number("angle", true, 0.0);
  }
  static void complete(const Model& m, Joint& j) {
    if (!j.angle) j.angle = initialAngle(m, j.body_j) - initialAngle(m, j.body_i);
  }
  static void write(const Joint& j, FieldSink& out) {
    Revolute::write(j, out);
    if (j.angle) out.number("angle", *j.angle);
  }
  static void validate(const Joint&, const Model&) {}

  static void evaluate(const Joint& jt, const ConstraintView& v) {
    Revolute::evaluatePoints(jt, v);
    if (v.what & kWantPhi) v.Phi[2] = v.f[1]->phi - v.f[0]->phi - *jt.angle;
    if (v.what & kWantJacobian) setRow(v.J[0], 2, 0.0, 0.0, -1.0), setRow(v.J[1], 2, 0.0, 0.0, 1.0);
    if (v.what & kWantGamma) v.gamma[2] = 0.0;
    if (v.what & kWantPhiT) v.Phi_t[2] = 0.0;
  }
};

}  // namespace skymbd::elements
