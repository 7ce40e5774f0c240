// rack_pinion: the pinion body_j (centre P_j, pitch radius) rolls without slip on the pitch line
// of the rack body_i (through P_i along axis_i) (1 row)
//     Phi = (A_i a) . d + radius (phi_j - phi_i) - offset
// the slide of the pinion's centre along the rack against its turning relative to the rack.
// radius > 0 for a pinion on the left of the axis (the side axis_i turned by +90 degrees points
// to), < 0 on the right. offset: by default the initial one. The distance of the pinion from the
// line is not held by this joint (the pinion's bearing and the rack's guide do that).
#pragma once

#include "elements/joints/line.hpp"

namespace skymbd::elements {

struct RackPinion {
  static constexpr JointType kType = JointType::rack_pinion;
  static constexpr const char* kName = "rack_pinion";
  static constexpr const char* kAliases[] = {"rack_and_pinion"};
  static constexpr int kRows = 1;
  static constexpr const char* kFields[] = {"point_i", "point_j", "axis", "radius", "offset"};

  static void read(const FieldSource& src, Joint& j) {
    j.point_i = src.vec2("point_i", true, Vec2::Zero());
    j.point_j = src.vec2("point_j", false, Vec2::Zero());
    j.axis_i = src.axis("axis", true, Vec2::UnitX());
    j.radius = src.number("radius", true, 0.0);
    if (!(j.radius != 0.0)) src.fail("radius", "the pinion radius must not be zero");
    const Model& m = src.model();
    const double phi_i = initialAngle(m, j.body_i);
    const Vec2 u(std::cos(phi_i) * j.axis_i.x() - std::sin(phi_i) * j.axis_i.y(),
                 std::sin(phi_i) * j.axis_i.x() + std::cos(phi_i) * j.axis_i.y());
    const Vec2 d = initialPoint(m, j.body_j, j.point_j) - initialPoint(m, j.body_i, j.point_i);
    j.distance = src.number("offset", false, u.dot(d) + j.radius * (initialAngle(m, j.body_j) - phi_i));
  }
  static void write(const Joint& j, FieldSink& out) {
    out.vec2("point_i", j.point_i);
    out.vec2("point_j", j.point_j);
    out.vec2("axis", j.axis_i);
    out.number("radius", j.radius);
    out.number("offset", j.distance);
  }
  static void validate(const Joint& j, const Model&);

  static void evaluate(const Joint& jt, const ConstraintView& v) {
    const LineCoordinate c = lineCoordinate(*v.f[0], *v.f[1], jt.point_i, jt.point_j, jt.axis_i, v.what);
    const double r = jt.radius;
    if (v.what & kWantPhi) v.Phi[0] = c.value + r * (v.f[1]->phi - v.f[0]->phi) - jt.distance;
    if (v.what & kWantJacobian)
      setRow(v.J[0], 0, c.ji[0], c.ji[1], c.ji[2] - r), setRow(v.J[1], 0, c.jj[0], c.jj[1], c.jj[2] + r);
    if (v.what & kWantGamma) v.gamma[0] = c.gamma;
    if (v.what & kWantPhiT) v.Phi_t[0] = 0.0;
  }
};

}  // namespace skymbd::elements
