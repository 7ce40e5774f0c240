// distance (a massless rod with pins at both ends): |r_Pj - r_Pi| = L (1 row)
//     Phi = (d . d - L^2) / (2 L),  d = r_j + A_j s_j - r_i - A_i s_i
// (|d| - L to first order, so that the row is a length like the others; smooth at d = 0)
#pragma once

#include "elements/element.hpp"

namespace skymbd::elements {

struct Distance {
  static constexpr JointType kType = JointType::distance;
  static constexpr const char* kName = "distance";
  static constexpr const char* kAliases[] = {"rod"};
  static constexpr int kRows = 1;
  static constexpr const char* kFields[] = {"point_i", "point_j", "distance"};

  static void read(const FieldSource& src, Joint& j) {
    j.point_i = src.vec2("point_i", true, Vec2::Zero());
    j.point_j = src.vec2("point_j", true, Vec2::Zero());
    const Model& m = src.model();
    j.distance = src.number("distance", false,
                            (initialPoint(m, j.body_j, j.point_j) - initialPoint(m, j.body_i, j.point_i)).norm());
    if (!(j.distance > 0.0)) src.fail(src.has("distance") ? "distance" : "point_j", "the distance must be positive");
  }
  static void write(const Joint& j, FieldSink& out) {
    out.vec2("point_i", j.point_i);
    out.vec2("point_j", j.point_j);
    out.number("distance", j.distance);
  }
  static void validate(const Joint& j, const Model&);

  static void evaluate(const Joint& jt, const ConstraintView& v) {
    const Frame& fi = *v.f[0];
    const Frame& fj = *v.f[1];
    const double L = jt.distance;
    const Vec2 Ai_si = fi.A(jt.point_i), Aj_sj = fj.A(jt.point_j);
    const Vec2 d = fj.r + Aj_sj - fi.r - Ai_si;
    if (v.what & kWantPhi) v.Phi[0] = (d.dot(d) - L * L) / (2.0 * L);
    if (v.what & kWantJacobian) {
      const Vec2 e = d / L;
      setRow(v.J[0], 0, -e.x(), -e.y(), -e.dot(fi.B(jt.point_i)));
      setRow(v.J[1], 0, e.x(), e.y(), e.dot(fj.B(jt.point_j)));
    }
    if (v.what & kWantGamma) {
      const Vec2 dd = fj.pointVelocity(jt.point_j) - fi.pointVelocity(jt.point_i);
      v.gamma[0] = -(dd.dot(dd) - d.dot(Aj_sj * (fj.w * fj.w) - Ai_si * (fi.w * fi.w))) / L;
    }
    if (v.what & kWantPhiT) v.Phi_t[0] = 0.0;
  }
};

}  // namespace skymbd::elements
