// point_on_line (a pin in a slot): P_j stays on the line through P_i along axis_i of body i,
// body j free to turn (1 row)
//     Phi = (A_i n) . d,  n = axis_i turned by +90 degrees
// revolute_translational (Nikravesh's composite joint, a massless slider pinned to body j): the
// same row at a constant offset, Phi = (A_i n) . d - distance.
#pragma once

#include "elements/joints/line.hpp"

namespace skymbd::elements {

template <bool WithOffset>
struct LineJoint {
  static void read(const FieldSource& src, Joint& j) {
    j.point_i = src.vec2("point_i", true, Vec2::Zero());
    j.point_j = src.vec2("point_j", true, Vec2::Zero());
    j.axis_i = src.axis("axis", true, Vec2::UnitX());
    if (WithOffset) {
      const Model& m = src.model();
      const double phi_i = initialAngle(m, j.body_i);
      const Vec2 n(-std::sin(phi_i) * j.axis_i.x() - std::cos(phi_i) * j.axis_i.y(),
                   std::cos(phi_i) * j.axis_i.x() - std::sin(phi_i) * j.axis_i.y());
      j.distance = src.number("distance", false,
                              n.dot(initialPoint(m, j.body_j, j.point_j) - initialPoint(m, j.body_i, j.point_i)));
    }
  }
  static void write(const Joint& j, FieldSink& out) {
    out.vec2("point_i", j.point_i);
    out.vec2("point_j", j.point_j);
    out.vec2("axis", j.axis_i);
    if (WithOffset) out.number("distance", j.distance);
  }
  static void evaluate(const Joint& jt, const ConstraintView& v) {
    const LineCoordinate c = lineCoordinate(*v.f[0], *v.f[1], jt.point_i, jt.point_j, normalOf(jt.axis_i), v.what);
    if (v.what & kWantPhi) v.Phi[0] = WithOffset ? c.value - jt.distance : c.value;
    if (v.what & kWantJacobian) setRow(v.J[0], 0, c.ji[0], c.ji[1], c.ji[2]), setRow(v.J[1], 0, c.jj[0], c.jj[1], c.jj[2]);
    if (v.what & kWantGamma) v.gamma[0] = c.gamma;
    if (v.what & kWantPhiT) v.Phi_t[0] = 0.0;
  }
};

struct PointOnLine : LineJoint<false> {
  static constexpr JointType kType = JointType::point_on_line;
  static constexpr const char* kName = "point_on_line";
  static constexpr const char* kAliases[] = {"slot"};
  static constexpr int kRows = 1;
  static constexpr const char* kFields[] = {"point_i", "point_j", "axis"};
  static void validate(const Joint& j, const Model&);
};

struct RevoluteTranslational : LineJoint<true> {
  static constexpr JointType kType = JointType::revolute_translational;
  static constexpr const char* kName = "revolute_translational";
  static constexpr const char* kAliases[] = {"pin_slider"};
  static constexpr int kRows = 1;
  static constexpr const char* kFields[] = {"point_i", "point_j", "axis", "distance"};
  static void validate(const Joint& j, const Model&);
};

}  // namespace skymbd::elements
