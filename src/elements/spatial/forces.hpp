// Spatial force elements and the body terms (issue 14; System evaluates them: system_spatial.cpp).
// Q_b is 6 values: the force F in global axes (on the r' entries) and the torque in BODY axes
// (on the w' entries), so that Q_b . v_b is the power and Q_b . dq_b the virtual work along the
// retraction. A force F (global axes) at the body point s' (body axes) gives
//     Q = [F; s' x (A^T F)]      (the moment (A s') x F about the centre, in body axes).
// Time functions are the model's business: a force, torque or actuator is given by its value
// at the view's t. dQ/dq and dQ/dv are not provided (System::loadJacobiansSpatial differences
// Q along what kMovesWith and kRatesWith declare).
//
//   gravity          Q = [m g; 0], potential -m g . r
//   gyroscopic       Q = [0; -w' x (J w')] (J the inertia about the centre, body axes): the
//                    body's equations are M v-dot = Q with M = diag(m I, J)
//   kinetic energy   T = m |r'|^2 / 2 + w'^T J w' / 2
//   force            F at s', constant in global axes (potential -F . (r + A s')) or in body
//                    axes (a follower force: F = A F', Q = [A F'; s' x F'], no potential; its
//                    power F . v_P is input)
//   torque           tau in global axes (Q = [0; A^T tau]) or in body axes (Q = [0; tau']);
//                    no potential: the work of a constant torque on a spatial body depends on
//                    the path (rotations do not commute), so its power tau . w is input
//   spring_damper    between P_i and P_j: d = r_j + A_j s'_j - r_i - A_i s'_i, l = |d|,
//                    e = d / l (0 at l = 0), l' = e . d-dot; tension f = k (l - l0) + c l' +
//                    actuator pulls the points together: F_j = -f e at P_j, F_i = +f e at P_i.
//                    Potential k (l - l0)^2 / 2, dissipated c l'^2, the actuator supplies
//                    -actuator l'
//   rotational_spring_damper  on the relative angle theta of a revolute (joints.hpp: from f_i to
//                    f_j about h_i, theta = atan2(S, C)): delta = theta - theta0 wrapped into
//                    (-pi, pi], theta-dot = (C S-dot - S C-dot) / (S^2 + C^2),
//                    moment m = k delta + c theta-dot + actuator, Q_b = -m d theta-dot / d v_b
//                    (on an assembled revolute: -m h on body j, +m h on body i, in their body
//                    axes; theta is undefined where f_j is along h_i, S = C = 0, and
//                    S^2 + C^2 = 1 on an assembled revolute). Potential k delta^2 / 2 (for
//                    |theta - theta0| < pi: it jumps where delta wraps), dissipated
//                    c theta-dot^2, the actuator supplies -actuator theta-dot
#pragma once

#include "elements/spatial/joints.hpp"

namespace skymbd::elements::spatial {

/// Q for the force F (global axes) at body point s' (body axes) of the body of frame f.
inline void forceAtPoint(const Frame3& f, const Vec3& sp, const Vec3& F, double* Q) {
  const Vec3 m = sp.cross(f.A.transpose() * F);
  Q[0] = F.x(), Q[1] = F.y(), Q[2] = F.z(), Q[3] = m.x(), Q[4] = m.y(), Q[5] = m.z();
}

// ---- body terms -----------------------------------------------------------------------------

struct Gravity {
  static void evaluate(double mass, const Vec3& g, double* Q) {
    Q[0] = mass * g.x(), Q[1] = mass * g.y(), Q[2] = mass * g.z();
    Q[3] = Q[4] = Q[5] = 0.0;
  }
  static double potential(double mass, const Vec3& g, const Frame3& f) { return -mass * g.dot(f.r); }
};

struct Gyroscopic {
  /// J: the inertia about the centre of mass in body axes.
  static void evaluate(const Mat3& J, const Frame3& f, double* Q) {
    const Vec3 m = -f.wb.cross(J * f.wb);
    Q[0] = Q[1] = Q[2] = 0.0;
    Q[3] = m.x(), Q[4] = m.y(), Q[5] = m.z();
  }
};

inline double kineticEnergy(double mass, const Mat3& J, const Frame3& f) {
  return 0.5 * mass * f.rd.squaredNorm() + 0.5 * f.wb.dot(J * f.wb);
}

// ---- force elements --------------------------------------------------------------------------

/// What a force element's Q depends on, for each of its bodies: kMovesWith its position, kRatesWith
/// its velocity, each a set of kTranslation (r, r') and kRotation (p, w'). Q does not change
/// at all, to the bit, along the others, so that System::loadJacobiansSpatial differences only
/// these (tests/elements/spatial_elements_test.cpp checks each type's declaration).
inline constexpr unsigned kTranslation = 1, kRotation = 2;
// Each type's kAffineInRates: Q is affine in the velocities (a damper's force is linear in its
// rate), so that System::loadJacobiansSpatial takes dQ/dv from one difference of a unit step,
// exact but for rounding (the test checks the second differences).

struct PointForce {
  static constexpr const char* kName = "force";
  static constexpr int kBodies = 1;
  static constexpr unsigned kMovesWith = kRotation, kRatesWith = 0;
  static constexpr bool kAffineInRates = true;
  struct Data {
    Vec3 point = Vec3::Zero();  ///< s', body axes
    Vec3 force = Vec3::Zero();  ///< F (global axes) or F' (body axes) at the view's t
    bool body_frame = false;    ///< F' in body axes: a follower force
  };
  static bool conservative(const Data& d) { return !d.body_frame; }
  static Vec3 globalForce(const Data& d, const Frame3& f) { return d.body_frame ? Vec3(f.A * d.force) : d.force; }
  static void evaluate(const Data& d, const ForceView3& v) {
    if (v.what & kWantForces) forceAtPoint(*v.f[0], d.point, globalForce(d, *v.f[0]), v.Q[0]);
  }
  static double potential(const Data& d, const Frame3* const f[2]) {
    return conservative(d) ? -d.force.dot(f[0]->r + f[0]->A * d.point) : 0.0;
  }
  static void power(const Data& d, const Frame3* const f[2], double& dissipated, double& input) {
    dissipated = 0.0;
    input = conservative(d) ? 0.0 : globalForce(d, *f[0]).dot(f[0]->pointVelocity(d.point));
  }
};

struct Torque {
  static constexpr const char* kName = "torque";
  static constexpr int kBodies = 1;
  static constexpr unsigned kMovesWith = kRotation, kRatesWith = 0;
  static constexpr bool kAffineInRates = true;
  struct Data {
    Vec3 torque = Vec3::Zero();  ///< tau (global axes) or tau' (body axes) at the view's t
    bool body_frame = false;
  };
  static Vec3 bodyTorque(const Data& d, const Frame3& f) { return d.body_frame ? d.torque : Vec3(f.A.transpose() * d.torque); }
  static void evaluate(const Data& d, const ForceView3& v) {
    if (!(v.what & kWantForces)) return;
    const Vec3 m = bodyTorque(d, *v.f[0]);
    double* Q = v.Q[0];
    Q[0] = Q[1] = Q[2] = 0.0;
    Q[3] = m.x(), Q[4] = m.y(), Q[5] = m.z();
  }
  static double potential(const Data&, const Frame3* const[2]) { return 0.0; }
  static void power(const Data& d, const Frame3* const f[2], double& dissipated, double& input) {
    dissipated = 0.0;
    input = bodyTorque(d, *f[0]).dot(f[0]->wb);
  }
};

struct SpringDamper {
  static constexpr const char* kName = "spring_damper";
  static constexpr int kBodies = 2;
  static constexpr unsigned kMovesWith = kTranslation | kRotation, kRatesWith = kTranslation | kRotation;
  static constexpr bool kAffineInRates = true;
  struct Data {
    Vec3 point_i = Vec3::Zero(), point_j = Vec3::Zero();  ///< s'_i, s'_j (body axes)
    double stiffness = 0.0, damping = 0.0, free_length = 0.0;
    double actuator = 0.0;  ///< at the view's t
  };
  struct Geometry {
    Vec3 si, sj, d, dd, e;
    double l, ld;
  };
  static Geometry geometry(const Data& el, const Frame3& fi, const Frame3& fj) {
    Geometry g;
    g.si = fi.A * el.point_i;
    g.sj = fj.A * el.point_j;
    g.d = fj.r + g.sj - fi.r - g.si;
    g.dd = fj.rd + fj.w.cross(g.sj) - fi.rd - fi.w.cross(g.si);
    g.l = g.d.norm();
    g.e = g.l > 0.0 ? Vec3(g.d / g.l) : Vec3::Zero();
    g.ld = g.e.dot(g.dd);
    return g;
  }
  static void evaluate(const Data& el, const ForceView3& v) {
    if (!(v.what & kWantForces)) return;
    const Frame3& fi = *v.f[0];
    const Frame3& fj = *v.f[1];
    const Geometry g = geometry(el, fi, fj);
    const double f = el.stiffness * (g.l - el.free_length) + el.damping * g.ld + el.actuator;
    const Vec3 F = -f * g.e;  // on body j
    if (v.Q[0]) forceAtPoint(fi, el.point_i, -F, v.Q[0]);
    if (v.Q[1]) forceAtPoint(fj, el.point_j, F, v.Q[1]);
  }
  static double potential(const Data& el, const Frame3* const f[2]) {
    const double s = geometry(el, *f[0], *f[1]).l - el.free_length;
    return 0.5 * el.stiffness * s * s;
  }
  static void power(const Data& el, const Frame3* const f[2], double& dissipated, double& input) {
    const Geometry g = geometry(el, *f[0], *f[1]);
    dissipated = el.damping * g.ld * g.ld;
    input = -el.actuator * g.ld;
  }
};

struct RotationalSpringDamper {
  static constexpr const char* kName = "rotational_spring_damper";
  static constexpr int kBodies = 2;
  static constexpr unsigned kMovesWith = kRotation, kRatesWith = kRotation;
  static constexpr bool kAffineInRates = true;
  struct Data {
    JointGeometry3 joint;  ///< axis_i, ref_i, ref_j: the revolute's relative angle
    double stiffness = 0.0, damping = 0.0, free_angle = 0.0;
    double actuator = 0.0;  ///< at the view's t
  };
  /// theta - free_angle wrapped into (-pi, pi].
  static double deflection(const Data& el, const RelativeAngle& a) {
    constexpr double kTwoPi = 6.283185307179586476925286766559;
    double x = std::remainder(a.angle() - el.free_angle, kTwoPi);
    if (x <= -0.5 * kTwoPi) x += kTwoPi;
    return x;
  }
  /// theta-dot and its coefficients (global axes) of w_i and w_j (no r' terms).
  struct Rate {
    double value;
    Vec3 wi, wj;
  };
  static Rate rate(const RelativeAngle& a, const Frame3& fi, const Frame3& fj) {
    const double S = a.S.value, C = a.C.value, n = S * S + C * C;
    Rate r;
    r.wi = (C * a.S.wi - S * a.C.wi) / n;
    r.wj = (C * a.S.wj - S * a.C.wj) / n;
    r.value = r.wi.dot(fi.w) + r.wj.dot(fj.w);
    return r;
  }
  static void evaluate(const Data& el, const ForceView3& v) {
    if (!(v.what & kWantForces)) return;
    const Frame3& fi = *v.f[0];
    const Frame3& fj = *v.f[1];
    const RelativeAngle a = relativeAngle(el.joint, fi, fj, kWantJacobian);
    const Rate r = rate(a, fi, fj);
    const double m = el.stiffness * deflection(el, a) + el.damping * r.value + el.actuator;
    if (v.Q[0]) {
      const Vec3 ti = -m * fi.toBody(r.wi);
      for (int k = 0; k < 3; ++k) v.Q[0][k] = 0.0, v.Q[0][3 + k] = ti[k];
    }
    if (v.Q[1]) {
      const Vec3 tj = -m * fj.toBody(r.wj);
      for (int k = 0; k < 3; ++k) v.Q[1][k] = 0.0, v.Q[1][3 + k] = tj[k];
    }
  }
  static double potential(const Data& el, const Frame3* const f[2]) {
    const double s = deflection(el, relativeAngle(el.joint, *f[0], *f[1], 0));
    return 0.5 * el.stiffness * s * s;
  }
  static void power(const Data& el, const Frame3* const f[2], double& dissipated, double& input) {
    const double w = rate(relativeAngle(el.joint, *f[0], *f[1], kWantJacobian), *f[0], *f[1]).value;
    dissipated = el.damping * w * w;
    input = -el.actuator * w;
  }
};

}  // namespace skymbd::elements::spatial
