// revolute: point P_i of body i coincides with point P_j of body j (2 rows)
//     Phi = r_i + A_i s_i - r_j - A_j s_j
#pragma once

#include "elements/element.hpp"

namespace skymbd::elements {

struct Revolute {
  static constexpr JointType kType = JointType::revolute;
  static constexpr const char* kName = "revolute";
  static constexpr const char* kAliases[] = {"pin"};
  static constexpr int kRows = 2;
  static constexpr const char* kFields[] = {"point_i", "point_j"};

  static void read(const FieldSource& src, Joint& j) {
    j.point_i = src.vec2("point_i", true, Vec2::Zero());
    j.point_j = src.vec2("point_j", true, Vec2::Zero());
  }
  static void write(const Joint& j, FieldSink& out) {
    out.vec2("point_i", j.point_i);
    out.vec2("point_j", j.point_j);
  }
  static void validate(const Joint&, const Model&) {}

  /// rows r0, r0 + 1 of point coincidence (shared with fixed)
  static void evaluatePoints(const Joint& jt, const ConstraintView& v) {
    const Frame& fi = *v.f[0];
    const Frame& fj = *v.f[1];
    const Vec2 Ai_si = fi.A(jt.point_i), Aj_sj = fj.A(jt.point_j);
    if (v.what & kWantPhi) {
      const Vec2 d = fi.r + Ai_si - fj.r - Aj_sj;
      v.Phi[0] = d.x();
      v.Phi[1] = d.y();
    }
    if (v.what & kWantJacobian) {
      const Vec2 Bi_si = fi.B(jt.point_i), Bj_sj = fj.B(jt.point_j);
      setRow(v.J[0], 0, 1.0, 0.0, Bi_si.x()), setRow(v.J[0], 1, 0.0, 1.0, Bi_si.y());
      setRow(v.J[1], 0, -1.0, 0.0, -Bj_sj.x()), setRow(v.J[1], 1, 0.0, -1.0, -Bj_sj.y());
    }
    if (v.what & kWantGamma) {
      // component by component: as Vec2 arithmetic GCC loads A s as one 16-byte vector from
      // the two 8-byte stores it had just made of it, a store-to-load forwarding that fails
      // (about 40 % of a chain's evaluation time went to that stall); the same products, the
      // same bits
      const double wi2 = fi.w * fi.w, wj2 = fj.w * fj.w;
      v.gamma[0] = Ai_si.x() * wi2 - Aj_sj.x() * wj2;
      v.gamma[1] = Ai_si.y() * wi2 - Aj_sj.y() * wj2;
    }
    if (v.what & kWantPhiT) v.Phi_t[0] = v.Phi_t[1] = 0.0;
  }
  static void evaluate(const Joint& jt, const ConstraintView& v) { evaluatePoints(jt, v); }
};

}  // namespace skymbd::elements
