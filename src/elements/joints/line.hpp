// A body point on a line of another body, the kinematics shared by translational,
// revolute_translational, point_on_line, rack_pinion and the translational driver:
//     Phi = u . d,   u = A_i v (a direction v of body i), d = r_j + A_j s_j - r_i - A_i s_i,
// the component along u of the vector from P_i to P_j.
#pragma once

#include "elements/element.hpp"

namespace skymbd::elements {

struct LineCoordinate {
  double value;   ///< u . d
  double ji[3];   ///< d value / d q_i
  double jj[3];   ///< d value / d q_j
  double gamma;   ///< -(d/dt of the Jacobian) qd: the velocity terms of the acceleration equation
};

inline LineCoordinate lineCoordinate(const Frame& fi, const Frame& fj, const Vec2& si, const Vec2& sj, const Vec2& v,
                                     unsigned what) {
  LineCoordinate out{};
  const Vec2 Ai_si = fi.A(si), Aj_sj = fj.A(sj);
  const Vec2 u = fi.A(v), Bv = fi.B(v);
  const Vec2 d = fj.r + Aj_sj - fi.r - Ai_si;
  out.value = u.dot(d);
  if (what & kWantJacobian) {
    const Vec2 Bi_si = fi.B(si), Bj_sj = fj.B(sj);
    out.ji[0] = -u.x(), out.ji[1] = -u.y(), out.ji[2] = Bv.dot(d) - u.dot(Bi_si);
    out.jj[0] = u.x(), out.jj[1] = u.y(), out.jj[2] = u.dot(Bj_sj);
  }
  if (what & kWantGamma) {
    const Vec2 dd = fj.rd + fj.B(sj) * fj.w - fi.rd - fi.B(si) * fi.w;
    out.gamma = out.value * fi.w * fi.w - 2.0 * fi.w * Bv.dot(dd) + u.dot(Aj_sj * (fj.w * fj.w) - Ai_si * (fi.w * fi.w));
  }
  return out;
}

/// The normal of a direction: v turned by +90 degrees.
inline Vec2 normalOf(const Vec2& v) { return Vec2(-v.y(), v.x()); }

}  // namespace skymbd::elements
