// Spatial constraint primitives, joints and joint drivers (issue 14; System evaluates them:
// system_spatial.cpp). Conventions in frame.hpp: Jacobian blocks with respect to v_b = (r', w' in body
// axes), gamma = -(d/dt sum_b J_b v_b at constant v) - Phi_tt, so sum_b J_b v_b-dot = gamma.
//
// Notation (all in global axes at the state): body k has r_k, A_k, w_k = A_k w'_k; a body vector
// a' of body k is a = A_k a', with a-dot = w_k x a and the velocity terms of a-ddot
// w_k x (w_k x a). A row with Phi-dot = c_ri . r'_i + c_wi . w_i + c_rj . r'_j + c_wj . w_j has
// the blocks J_i = [c_ri^T, (A_i^T c_wi)^T], J_j = [c_rj^T, (A_j^T c_wj)^T].
// s_i = A_i s'_i, s_j = A_j s'_j (the joint points P_i, P_j), d = r_j + s_j - r_i - s_i (P_i to P_j).
//
// The primitives (Haug, Computer-Aided Kinematics and Dynamics of Mechanical Systems, ch. 9),
// the joints are made of:
//   dot-1      Phi = a_i . a_j  (two body vectors perpendicular)                      1 row
//              c_wi = a_i x a_j, c_wj = -c_wi;
//              gamma = -(a_j . w_i x (w_i x a_i) + a_i . w_j x (w_j x a_j) + 2 (w_i x a_i) . (w_j x a_j))
//   dot-2      Phi = a_i . d    (P_j in the plane through P_i normal to a_i)          1 row
//              c_ri = -a_i, c_wi = a_i x (d + s_i), c_rj = a_i, c_wj = s_j x a_i;
//              gamma = -(d . w_i x (w_i x a_i) + 2 (w_i x a_i) . d-dot + a_i . d-ddot_v),
//              d-ddot_v = w_j x (w_j x s_j) - w_i x (w_i x s_i)
//   spherical  Phi = r_i + s_i - r_j - s_j (the sign of the planar revolute)          3 rows
//              J_i = [I, row k: s'_i x (row k of A_i)], J_j = -[I, row k: s'_j x (row k of A_j)];
//              gamma = -w_i x (w_i x s_i) + w_j x (w_j x s_j)
//   distance   Phi = (d . d - L^2) / (2 L) (|d| - L to first order, as the planar one)  1 row
//              c_ri = -d/L, c_wi = (d x s_i)/L, c_rj = d/L, c_wj = (s_j x d)/L;
//              gamma = -(d-dot . d-dot + d . d-ddot_v) / L
//
// Joint geometry (JointGeometry3, body axes): the points P_i, P_j; the unit joint axes h'_i, h'_j;
// unit reference vectors f'_i, f'_j perpendicular to them (completeGeometry makes them so), and
// g'_i = h'_i x f'_i, so that (f_i, g_i, h_i) is a right-handed orthonormal basis of body i.
// The joints (the rows in this order):
//   spherical      spherical                                                          3
//   revolute       spherical; dot-1 (f_i, h_j), dot-1 (g_i, h_j): h_j parallel to h_i     5
//   universal      spherical; dot-1 (h_i, h_j): the two axes of the cross                  4
//   cylindrical    dot-2 (f_i, d), dot-2 (g_i, d): P_j on the line through P_i along h_i;
//                  dot-1 (f_i, h_j), dot-1 (g_i, h_j)                                      4
//   translational  cylindrical; dot-1 (g_i, f_j): no rotation about the axis (f_j = f_i)  5
//   fixed          spherical; dot-1 (f_i, h_j), dot-1 (g_i, h_j), dot-1 (g_i, f_j)         6
//   distance       distance (axes and references unused)                                 1
// The translational (r') columns of a joint's Jacobian blocks, declared by each type as
// kPointRows so that the solvers skip the products they know (SchurComplement, System's
// Jacobian products): 3 when rows 0..2 are a spherical point's (+I for body i, -I for body j)
// and every other row's are zero; 0 when every row's are zero (a function of the orientations
// alone); kGeneralTranslation otherwise. tests/elements/spatial_elements_test.cpp checks each
// type's declaration against its evaluated Jacobian, entry by entry.
// Units: the point, dot-2 and distance rows are lengths; the dot-1 rows are dimensionless
// (cosines of angles near pi/2: an angle in radians to first order), as the planar angle rows.
// Assembled: P_j = P_i (+ a slide along h_i), h_j = h_i (universal: h_j normal to h_i),
// f_j = f_i (translational, fixed) or f_i turned by the angle theta about h_i (revolute).
//
// The relative angle of a revolute (the revolute driver, the rotational spring-damper): theta of
// body j about h_i, from f_i to f_j: cos theta = C = f_i . f_j, sin theta = S = g_i . f_j.
//   revolute driver       Phi = S cos f - C sin f  (= sin(theta - f) when f_j is normal to h_i)
//                         f = f(t), given as (f, f', f''); unique solution theta = f near it
//                         (theta = f + pi is the other root) and dPhi/dtheta = cos(theta - f) = 1
//                         there, so its multiplier is the driving torque about the axis. As Phi
//                         depends on t through cos f and sin f, Phi_t = -f' (S sin f + C cos f)
//                         (= -f' on the constraint) and
//                         gamma = gamma_S cos f - gamma_C sin f + 2 f' (S-dot sin f + C-dot cos f)
//                                 + f'' (S sin f + C cos f) + f'^2 (S cos f - C sin f)
//                         (= gamma_S cos f - gamma_C sin f + f'' on the constraint, theta-dot = f').
//   translational driver  Phi = h_i . d - f(t): the slide of P_j along the axis (dot-2 (h_i, d));
//                         Phi_t = -f', gamma = gamma_dot2 + f''.
#pragma once

#include "elements/spatial/frame.hpp"

namespace skymbd::elements::spatial {

/// A spatial joint's geometry (model.hpp: what a model file gives), in body axes.
using skymbd::JointGeometry3;

/// A unit vector normal to the unit vector a, chosen deterministically: a x e_k normalised, e_k
/// the first coordinate axis along which a has its smallest component.
inline Vec3 perpendicularTo(const Vec3& a) {
  const Vec3 m = a.cwiseAbs();
  const int k = (m.x() <= m.y() && m.x() <= m.z()) ? 0 : (m.y() <= m.z() ? 1 : 2);
  return a.cross(Vec3::Unit(k)).normalized();
}

/// (f, g) completing the unit axis h to a right-handed orthonormal basis (f, g, h): f is ref
/// made normal to h and unit (perpendicularTo(h) when ref is zero or within 1e-9 of parallel to
/// h), g = h x f.
inline void completeBasis(const Vec3& h, const Vec3& ref, Vec3& f, Vec3& g) {
  const Vec3 n = ref - ref.dot(h) * h;
  const double ln = n.norm();
  f = ln > 1e-9 * ref.norm() && ln > 0.0 ? Vec3(n / ln) : perpendicularTo(h);
  g = h.cross(f);
}

/// Normalises the axes and makes each reference vector unit and normal to its axis (completeBasis).
inline void completeGeometry(JointGeometry3& jg) {
  Vec3 g;
  jg.axis_i.normalize();
  jg.axis_j.normalize();
  completeBasis(jg.axis_i, jg.ref_i, jg.ref_i, g);
  completeBasis(jg.axis_j, jg.ref_j, jg.ref_j, g);
}

// ---- primitives ------------------------------------------------------------------------------

/// One scalar constraint row at a state: its value, the coefficients of r'_i, w_i, r'_j, w_j in
/// its rate (global axes; see the header) and its gamma.
struct Row3 {
  double value = 0.0;
  Vec3 ri = Vec3::Zero(), wi = Vec3::Zero(), rj = Vec3::Zero(), wj = Vec3::Zero();
  double gamma = 0.0;
  /// The row's rate at the frames' velocities (the rate of value at constant t).
  double rate(const Frame3& fi, const Frame3& fj) const { return ri.dot(fi.rd) + wi.dot(fi.w) + rj.dot(fj.rd) + wj.dot(fj.w); }
};

/// Writes r as row `row` of the view: Phi, the two blocks (w_k coefficients into body axes),
/// gamma, Phi_t = 0.
inline void putRow(const Row3& r, const ConstraintView3& v, int row) {
  if (v.what & kWantPhi) v.Phi[row] = r.value;
  if (v.what & kWantJacobian) {
    if (v.J[0]) setRow6(v.J[0], row, r.ri, v.f[0]->toBody(r.wi));
    if (v.J[1]) setRow6(v.J[1], row, r.rj, v.f[1]->toBody(r.wj));
  }
  if (v.what & kWantGamma) v.gamma[row] = r.gamma;
  if (v.what & kWantPhiT) v.Phi_t[row] = 0.0;
}

/// dot-1: a_i . a_j, a_i = A_i a'_i of body i, a_j = A_j a'_j of body j (global axes). The
/// coefficients are set when what asks for the Jacobian, gamma when it asks for gamma.
inline Row3 dot1Row(const Frame3& fi, const Frame3& fj, const Vec3& ai, const Vec3& aj, unsigned what) {
  Row3 out;
  out.value = ai.dot(aj);
  if (what & kWantJacobian) {
    out.wi = ai.cross(aj);
    out.wj = -out.wi;
  }
  if (what & kWantGamma) {
    const Vec3 dai = fi.w.cross(ai), daj = fj.w.cross(aj);
    out.gamma = -(aj.dot(fi.w.cross(dai)) + ai.dot(fj.w.cross(daj)) + 2.0 * dai.dot(daj));
  }
  return out;
}

/// dot-2: a_i . d, a_i = A_i a'_i of body i, si = A_i s'_i, sj = A_j s'_j, d = r_j + sj - r_i - si.
inline Row3 dot2Row(const Frame3& fi, const Frame3& fj, const Vec3& ai, const Vec3& si, const Vec3& sj, const Vec3& d,
                    unsigned what) {
  Row3 out;
  out.value = ai.dot(d);
  if (what & kWantJacobian) {
    out.ri = -ai;
    out.wi = ai.cross(d + si);
    out.rj = ai;
    out.wj = sj.cross(ai);
  }
  if (what & kWantGamma) {
    const Vec3 dai = fi.w.cross(ai);
    const Vec3 dd = fj.rd + fj.w.cross(sj) - fi.rd - fi.w.cross(si);
    const Vec3 ddv = fj.w.cross(fj.w.cross(sj)) - fi.w.cross(fi.w.cross(si));
    out.gamma = -(d.dot(fi.w.cross(dai)) + 2.0 * dai.dot(dd) + ai.dot(ddv));
  }
  return out;
}

/// distance: (d . d - L^2) / (2 L), si = A_i s'_i, sj = A_j s'_j, d = r_j + sj - r_i - si.
inline Row3 distanceRow(const Frame3& fi, const Frame3& fj, const Vec3& si, const Vec3& sj, const Vec3& d, double L,
                        unsigned what) {
  Row3 out;
  out.value = (d.dot(d) - L * L) / (2.0 * L);
  if (what & kWantJacobian) {
    const Vec3 e = d / L;
    out.ri = -e;
    out.wi = e.cross(si);
    out.rj = e;
    out.wj = sj.cross(e);
  }
  if (what & kWantGamma) {
    const Vec3 dd = fj.rd + fj.w.cross(sj) - fi.rd - fi.w.cross(si);
    const Vec3 ddv = fj.w.cross(fj.w.cross(sj)) - fi.w.cross(fi.w.cross(si));
    out.gamma = -(dd.dot(dd) + d.dot(ddv)) / L;
  }
  return out;
}

/// dot-1 as row `row` of the view (a_i, a_j in global axes).
inline void dot1(const Vec3& ai, const Vec3& aj, const ConstraintView3& v, int row) {
  putRow(dot1Row(*v.f[0], *v.f[1], ai, aj, v.what), v, row);
}

/// dot-2 as row `row` of the view.
inline void dot2(const Vec3& ai, const Vec3& si, const Vec3& sj, const Vec3& d, const ConstraintView3& v, int row) {
  putRow(dot2Row(*v.f[0], *v.f[1], ai, si, sj, d, v.what), v, row);
}

/// spherical: rows row .. row + 2 of the view, r_i + A_i s'_i - r_j - A_j s'_j (body points s').
inline void spherical(const Vec3& spi, const Vec3& spj, const ConstraintView3& v, int row) {
  const Frame3& fi = *v.f[0];
  const Frame3& fj = *v.f[1];
  const Vec3 si = times(fi.A, spi), sj = times(fj.A, spj);
  if (v.what & kWantPhi) {
    const Vec3 d = fi.r + si - fj.r - sj;
    for (int k = 0; k < 3; ++k) v.Phi[row + k] = d[k];
  }
  if (v.what & kWantJacobian)
    for (int k = 0; k < 3; ++k) {
      // e_k . (w_i x s_i) = (A_i^T e_k) . (w'_i x s'_i) = (s'_i x A_i^T e_k) . w'_i
      if (v.J[0]) setRow6(v.J[0], row + k, Vec3::Unit(k), spi.cross(fi.A.row(k).transpose()));
      if (v.J[1]) setRow6(v.J[1], row + k, -Vec3::Unit(k), -spj.cross(fj.A.row(k).transpose()));
    }
  if (v.what & kWantGamma) {
    const Vec3 g = fj.w.cross(fj.w.cross(sj)) - fi.w.cross(fi.w.cross(si));
    for (int k = 0; k < 3; ++k) v.gamma[row + k] = g[k];
  }
  if (v.what & kWantPhiT)
    for (int k = 0; k < 3; ++k) v.Phi_t[row + k] = 0.0;
}

/// The joint's vectors in global axes at the view's frames.
struct JointVectors {
  Vec3 si, sj, d;  ///< A_i s'_i, A_j s'_j, r_j + s_j - r_i - s_i
  Vec3 fi, gi, hi; ///< body i's basis (f_i, g_i, h_i)
  Vec3 fj, hj;     ///< f_j, h_j
};
/// The bases' vectors alone (fi, gi, hi, fj, hj; si, sj, d left unset): for the joints whose
/// point rows the spherical primitive writes (jointVectors adds those three).
inline JointVectors axisVectors(const JointGeometry3& jg, const Frame3& fi, const Frame3& fj) {
  JointVectors out;
  out.fi = times(fi.A, jg.ref_i);
  out.hi = times(fi.A, jg.axis_i);
  out.gi = out.hi.cross(out.fi);
  out.fj = times(fj.A, jg.ref_j);
  out.hj = times(fj.A, jg.axis_j);
  return out;
}
inline JointVectors jointVectors(const JointGeometry3& jg, const Frame3& fi, const Frame3& fj) {
  JointVectors out = axisVectors(jg, fi, fj);
  out.si = times(fi.A, jg.point_i);
  out.sj = times(fj.A, jg.point_j);
  out.d = fj.r + out.sj - fi.r - out.si;
  return out;
}

// ---- joints ----------------------------------------------------------------------------------

/// kPointRows of a type whose translational columns are general (see the header).
inline constexpr int kGeneralTranslation = -1;

struct Spherical {
  static constexpr const char* kName = "spherical";
  static constexpr int kRows = 3;
  static constexpr int kPointRows = 3;
  static void evaluate(const JointGeometry3& jg, const ConstraintView3& v) { spherical(jg.point_i, jg.point_j, v, 0); }
};

struct Revolute {
  static constexpr const char* kName = "revolute";
  static constexpr int kRows = 5;
  static constexpr int kPointRows = 3;
  static void evaluate(const JointGeometry3& jg, const ConstraintView3& v) {
    spherical(jg.point_i, jg.point_j, v, 0);
    const JointVectors a = axisVectors(jg, *v.f[0], *v.f[1]);
    dot1(a.fi, a.hj, v, 3);
    dot1(a.gi, a.hj, v, 4);
  }
};

struct Universal {
  static constexpr const char* kName = "universal";
  static constexpr int kRows = 4;
  static constexpr int kPointRows = 3;
  static void evaluate(const JointGeometry3& jg, const ConstraintView3& v) {
    spherical(jg.point_i, jg.point_j, v, 0);
    dot1(v.f[0]->A * jg.axis_i, v.f[1]->A * jg.axis_j, v, 3);
  }
};

struct Cylindrical {
  static constexpr const char* kName = "cylindrical";
  static constexpr int kRows = 4;
  static constexpr int kPointRows = kGeneralTranslation;
  static void evaluate(const JointGeometry3& jg, const ConstraintView3& v) {
    const JointVectors a = jointVectors(jg, *v.f[0], *v.f[1]);
    evaluateRows(a, v);
  }
  /// rows 0..3 (shared with translational)
  static void evaluateRows(const JointVectors& a, const ConstraintView3& v) {
    dot2(a.fi, a.si, a.sj, a.d, v, 0);
    dot2(a.gi, a.si, a.sj, a.d, v, 1);
    dot1(a.fi, a.hj, v, 2);
    dot1(a.gi, a.hj, v, 3);
  }
};

struct Translational {
  static constexpr const char* kName = "translational";
  static constexpr int kRows = 5;
  static constexpr int kPointRows = kGeneralTranslation;
  static void evaluate(const JointGeometry3& jg, const ConstraintView3& v) {
    const JointVectors a = jointVectors(jg, *v.f[0], *v.f[1]);
    Cylindrical::evaluateRows(a, v);
    dot1(a.gi, a.fj, v, 4);
  }
};

struct Fixed {
  static constexpr const char* kName = "fixed";
  static constexpr int kRows = 6;
  static constexpr int kPointRows = 3;
  static void evaluate(const JointGeometry3& jg, const ConstraintView3& v) {
    spherical(jg.point_i, jg.point_j, v, 0);
    const JointVectors a = axisVectors(jg, *v.f[0], *v.f[1]);
    dot1(a.fi, a.hj, v, 3);
    dot1(a.gi, a.hj, v, 4);
    dot1(a.gi, a.fj, v, 5);
  }
};

struct Distance {
  static constexpr const char* kName = "distance";
  static constexpr int kRows = 1;
  static constexpr int kPointRows = kGeneralTranslation;
  static void evaluate(const JointGeometry3& jg, const ConstraintView3& v) {
    const Frame3& fi = *v.f[0];
    const Frame3& fj = *v.f[1];
    const Vec3 si = times(fi.A, jg.point_i), sj = times(fj.A, jg.point_j);
    putRow(distanceRow(fi, fj, si, sj, fj.r + sj - fi.r - si, jg.distance, v.what), v, 0);
  }
};

// ---- the relative angle of a revolute, and the joint drivers -------------------------------

/// S = g_i . f_j = sin theta and C = f_i . f_j = cos theta (dot-1 rows; the coefficients are
/// set when what asks for the Jacobian, gamma when it asks for gamma).
struct RelativeAngle {
  Row3 S, C;
  double angle() const { return std::atan2(S.value, C.value); }
};
inline RelativeAngle relativeAngle(const JointGeometry3& jg, const Frame3& fi, const Frame3& fj, unsigned what) {
  const Vec3 f_i = times(fi.A, jg.ref_i);
  const Vec3 g_i = (times(fi.A, jg.axis_i)).cross(f_i);
  const Vec3 f_j = times(fj.A, jg.ref_j);
  return {dot1Row(fi, fj, g_i, f_j, what), dot1Row(fi, fj, f_i, f_j, what)};
}

/// revolute driver: the relative angle theta (from ref_i to ref_j about axis_i) = f(t),
/// Phi = S cos f - C sin f (see the header). f = (f, f', f'') at the view's t.
struct RevoluteDriver {
  static constexpr const char* kName = "revolute_driver";
  static constexpr int kRows = 1;
  static constexpr int kPointRows = 0;
  static void evaluate(const JointGeometry3& jg, const double f[3], const ConstraintView3& v) {
    const Frame3& fi = *v.f[0];
    const Frame3& fj = *v.f[1];
    // gamma needs the rates of S and C: their coefficients
    const unsigned need = v.what & kWantGamma ? v.what | kWantJacobian : v.what;
    const RelativeAngle a = relativeAngle(jg, fi, fj, need);
    const double c = std::cos(f[0]), s = std::sin(f[0]);
    const double phi = a.S.value * c - a.C.value * s;
    const double dphi = a.S.value * s + a.C.value * c;  // -dPhi/df = cos(theta - f)
    if (v.what & kWantPhi) v.Phi[0] = phi;
    if (v.what & kWantJacobian) {
      if (v.J[0]) setRow6(v.J[0], 0, Vec3::Zero(), fi.toBody(c * a.S.wi - s * a.C.wi));
      if (v.J[1]) setRow6(v.J[1], 0, Vec3::Zero(), fj.toBody(c * a.S.wj - s * a.C.wj));
    }
    if (v.what & kWantPhiT) v.Phi_t[0] = -f[1] * dphi;
    if (v.what & kWantGamma) {
      const double Sd = a.S.rate(fi, fj), Cd = a.C.rate(fi, fj);
      v.gamma[0] = a.S.gamma * c - a.C.gamma * s + 2.0 * f[1] * (Sd * s + Cd * c) + f[2] * dphi + f[1] * f[1] * phi;
    }
  }
};

/// translational driver: the slide of P_j along axis_i, h_i . d = f(t). f = (f, f', f'').
struct TranslationalDriver {
  static constexpr const char* kName = "translational_driver";
  static constexpr int kRows = 1;
  static constexpr int kPointRows = kGeneralTranslation;
  static void evaluate(const JointGeometry3& jg, const double f[3], const ConstraintView3& v) {
    const Frame3& fi = *v.f[0];
    const Frame3& fj = *v.f[1];
    const Vec3 si = times(fi.A, jg.point_i), sj = times(fj.A, jg.point_j);
    Row3 r = dot2Row(fi, fj, times(fi.A, jg.axis_i), si, sj, fj.r + sj - fi.r - si, v.what);
    r.value -= f[0];
    r.gamma += f[2];
    putRow(r, v, 0);
    if (v.what & kWantPhiT) v.Phi_t[0] = -f[1];
  }
};

}  // namespace skymbd::elements::spatial
