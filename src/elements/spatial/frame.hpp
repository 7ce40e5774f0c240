// What every spatial element shares (issue 14, phase 1: the element layer only, not yet used by
// System or the solvers): a body's coordinates, its frame at a state, the retraction, the
// quaternion helpers and the row-major layout of a Jacobian block.
//
//   position  q_b = (x, y, z, e0, e1, e2, e3): the centre of mass r in global axes and a unit
//             quaternion p = (e0, e) = (w, x, y, z) (Euler parameters, scalar first);
//             A(p) = (2 e0^2 - 1) I + 2 (e e^T + e0 e~) turns body axes into global axes
//   velocity  v_b = (x', y', z', wx', wy', wz'): r' in global axes and the angular velocity w'
//             in BODY axes (w = A w' in global axes); r-dot = r', p-dot = p (x) (0, w') / 2
//   retract   a position correction dq_b = (dr, dtheta) of 6 numbers: r <- r + dr,
//             p <- p (x) exp(dtheta / 2), dtheta in body axes (the Newton iteration's update)
//   Jacobian  per body an element acts on, a rows x 6 row-major block J_b with respect to v_b
//             (= the derivative of Phi along the retraction): Phi-dot = sum_b J_b v_b + Phi_t,
//             and gamma such that sum_b J_b v_b-dot = gamma along any motion on the constraint:
//             gamma = -(d/dt of sum_b J_b v_b at constant v) - Phi_tt (as in element.hpp)
//   forces    Q_b (6 values): the force in global axes (on the r' entries) and the torque in
//             BODY axes (on the w' entries), so that Q_b . v_b is the power
//   ground    r = 0, p = (1, 0, 0, 0), at rest, no Jacobian block (nullptr)
//
// Along a motion, a body vector s of body b is A s in global axes, its rate w x (A s) =
// A (w' x s), the velocity terms of its second derivative w x (w x (A s)); its derivative along
// the retraction is A (dtheta x s) = -A s~ dtheta.
#pragma once

#include "elements/element.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace skymbd::elements::spatial {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
/// A quaternion (e0, e1, e2, e3), scalar first (not Eigen::Quaterniond, which stores x, y, z, w).
using Quat = Eigen::Vector4d;

/// Position coordinates per body: x, y, z, e0, e1, e2, e3.
inline constexpr int kPosCoords = 7;
/// Velocity coordinates per body (and the width of a Jacobian block): x', y', z', wx', wy', wz'.
inline constexpr int kVelCoords = 6;
/// Up to this many rows per spatial constraint element (fixed: 6).
inline constexpr int kMaxElementRows3 = 6;

// ---- vectors and quaternions -------------------------------------------------------------

/// The cross-product matrix: tilde(a) b = a x b.
inline Mat3 tilde(const Vec3& a) {
  Mat3 m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

/// The quaternion product a (x) b = (a0 b0 - a.b, a0 b + b0 a + a x b).
inline Quat quatProduct(const Quat& a, const Quat& b) {
  return Quat(a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
              a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
              a[0] * b[2] + a[2] * b[0] + a[3] * b[1] - a[1] * b[3],
              a[0] * b[3] + a[3] * b[0] + a[1] * b[2] - a[2] * b[1]);
}

/// The conjugate (e0, -e): the inverse of a unit quaternion.
inline Quat quatConjugate(const Quat& a) { return Quat(a[0], -a[1], -a[2], -a[3]); }

/// a / |a| (a nonzero).
inline Quat quatNormalize(const Quat& a) { return a / a.norm(); }

/// exp(v / 2) = (cos(|v|/2), sin(|v|/2) v/|v|): the unit quaternion of the rotation by the angle
/// |v| about v (a rotation vector); a Taylor series of sin(x/2)/x near |v| = 0.
inline Quat quatExp(const Vec3& v) {
  const double x = v.norm();
  const double s = x < 1e-4 ? 0.5 - x * x / 48.0 : std::sin(0.5 * x) / x;
  return Quat(std::cos(0.5 * x), s * v.x(), s * v.y(), s * v.z());
}

/// The rotation vector v (|v| <= pi) with quatExp(v) = +-p, p unit: the inverse of quatExp.
inline Vec3 quatLog(const Quat& p) {
  const double sign = p[0] < 0.0 ? -1.0 : 1.0;
  const double e0 = sign * p[0];
  const Vec3 e = sign * p.tail<3>();
  const double s = e.norm();
  // angle / s = 2 atan2(s, e0) / s, by its series 2/e0 (1 - s^2 / (3 e0^2)) near s = 0
  const double k = s < 1e-6 ? 2.0 / e0 * (1.0 - s * s / (3.0 * e0 * e0)) : 2.0 * std::atan2(s, e0) / s;
  return k * e;
}

/// The unit quaternion of the rotation by angle about the unit vector axis (right-handed).
inline Quat quatFromAxisAngle(const Vec3& axis, double angle) {
  const double s = std::sin(0.5 * angle);
  return Quat(std::cos(0.5 * angle), s * axis.x(), s * axis.y(), s * axis.z());
}

/// A(p) = (2 e0^2 - 1) I + 2 (e e^T + e0 e~), body axes -> global axes (p unit).
inline Mat3 rotationMatrix(const Quat& p) {
  const double e0 = p[0], e1 = p[1], e2 = p[2], e3 = p[3];
  Mat3 A;
  A << 2.0 * (e0 * e0 + e1 * e1) - 1.0, 2.0 * (e1 * e2 - e0 * e3), 2.0 * (e1 * e3 + e0 * e2),
      2.0 * (e1 * e2 + e0 * e3), 2.0 * (e0 * e0 + e2 * e2) - 1.0, 2.0 * (e2 * e3 - e0 * e1),
      2.0 * (e1 * e3 - e0 * e2), 2.0 * (e2 * e3 + e0 * e1), 2.0 * (e0 * e0 + e3 * e3) - 1.0;
  return A;
}

/// A v, the sums in the order of Eigen's 3 x 3 product (rows 0 and 1 two at a time, row 2 by
/// itself from its last term), in scalars: Eigen's packed loads of A's column pairs, right after
/// A was stored element by element (rotationMatrix, a frame set up per joint end), are
/// store-to-load forwardings that fail, the top stall of the spatial evaluation.
inline Vec3 times(const Mat3& A, const Vec3& v) {
  const double v0 = v[0], v1 = v[1], v2 = v[2];
  return Vec3((A(0, 0) * v0 + A(0, 1) * v1) + A(0, 2) * v2, (A(1, 0) * v0 + A(1, 1) * v1) + A(1, 2) * v2,
              (A(2, 2) * v2 + A(2, 1) * v1) + A(2, 0) * v0);
}

/// The unit quaternion p with A(p) = A (a rotation matrix), e0 >= 0 (Shepperd's method: the
/// largest of 4 e0^2, 4 e1^2, 4 e2^2, 4 e3^2 is taken from the diagonal, the others from it).
inline Quat quatFromRotationMatrix(const Mat3& A) {
  const double tr = A.trace();
  Quat p;
  if (tr >= A(0, 0) && tr >= A(1, 1) && tr >= A(2, 2)) {
    const double e0 = 0.5 * std::sqrt(1.0 + tr), k = 0.25 / e0;
    p = Quat(e0, k * (A(2, 1) - A(1, 2)), k * (A(0, 2) - A(2, 0)), k * (A(1, 0) - A(0, 1)));
  } else if (A(0, 0) >= A(1, 1) && A(0, 0) >= A(2, 2)) {
    const double e1 = 0.5 * std::sqrt(1.0 + 2.0 * A(0, 0) - tr), k = 0.25 / e1;
    p = Quat(k * (A(2, 1) - A(1, 2)), e1, k * (A(0, 1) + A(1, 0)), k * (A(0, 2) + A(2, 0)));
  } else if (A(1, 1) >= A(2, 2)) {
    const double e2 = 0.5 * std::sqrt(1.0 + 2.0 * A(1, 1) - tr), k = 0.25 / e2;
    p = Quat(k * (A(0, 2) - A(2, 0)), k * (A(0, 1) + A(1, 0)), e2, k * (A(1, 2) + A(2, 1)));
  } else {
    const double e3 = 0.5 * std::sqrt(1.0 + 2.0 * A(2, 2) - tr), k = 0.25 / e3;
    p = Quat(k * (A(1, 0) - A(0, 1)), k * (A(0, 2) + A(2, 0)), k * (A(1, 2) + A(2, 1)), e3);
  }
  if (p[0] < 0.0) p = -p;
  return quatNormalize(p);
}

/// p-dot = p (x) (0, w') / 2: the rate of the quaternion p (4 values) for the body-axis angular
/// velocity w' (3 values).
inline void quaternionRate(const double* p, const double* wb, double* pdot) {
  const Quat r = 0.5 * quatProduct(Quat(p[0], p[1], p[2], p[3]), Quat(0.0, wb[0], wb[1], wb[2]));
  pdot[0] = r[0], pdot[1] = r[1], pdot[2] = r[2], pdot[3] = r[3];
}

/// The retraction: out = q (+) dq, r + dr and p (x) exp(dtheta / 2) (dtheta in body axes),
/// normalised (a product of unit quaternions is unit up to rounding: the norm does not drift
/// over many corrections). q7, out7: 7 values; dq6: 6 values; out7 may be q7.
inline void retract(const double* q7, const double* dq6, double* out7) {
  const Quat p = quatNormalize(quatProduct(Quat(q7[3], q7[4], q7[5], q7[6]), quatExp(Vec3(dq6[3], dq6[4], dq6[5]))));
  for (int k = 0; k < 3; ++k) out7[k] = q7[k] + dq6[k];
  for (int k = 0; k < 4; ++k) out7[3 + k] = p[k];
}

// ---- a body's frame ------------------------------------------------------------------------

/// Spatial kinematics of one body at a state (the ground: r = 0, p = (1, 0, 0, 0), at rest).
struct Frame3 {
  Vec3 r = Vec3::Zero();   ///< centre of mass, global axes
  Vec3 rd = Vec3::Zero();  ///< r', global axes
  Quat p = Quat(1.0, 0.0, 0.0, 0.0);
  Mat3 A = Mat3::Identity();  ///< A(p): body -> global
  Vec3 wb = Vec3::Zero();  ///< w', body axes
  Vec3 w = Vec3::Zero();   ///< w = A w', global axes
  struct Uninitialized {};
  Frame3() = default;
  /// Storage to be filled by setBodyFrame3.
  explicit Frame3(Uninitialized) : r(), rd(), p(), A(), wb(), w() {}
  /// A s: a body vector in global axes.
  Vec3 global(const Vec3& s) const { return times(A, s); }
  /// A^T u: a global vector in body axes.
  Vec3 toBody(const Vec3& u) const { return A.transpose() * u; }
  /// Velocity of the body point s (body axes): r' + w x (A s).
  Vec3 pointVelocity(const Vec3& s) const { return rd + w.cross(times(A, s)); }
};

/// Fills f with the frame of a body (not the ground) from its coordinates q7 and its velocities
/// v6 (nullptr: at rest). p is used as it is: unit (retract keeps it so).
inline void setBodyFrame3(Frame3& f, const double* q7, const double* v6) {
  f.r = Vec3(q7[0], q7[1], q7[2]);
  f.p = Quat(q7[3], q7[4], q7[5], q7[6]);
  f.A = rotationMatrix(f.p);
  if (v6) {
    f.rd = Vec3(v6[0], v6[1], v6[2]);
    f.wb = Vec3(v6[3], v6[4], v6[5]);
    f.w = times(f.A, f.wb);
  } else {
    f.rd = f.wb = f.w = Vec3::Zero();
  }
}

/// Fills f with the frame of body (or the ground) at (q, v): q holds kPosCoords values per
/// body, v kVelCoords values per body or nullptr (at rest).
inline void setFrame3(Frame3& f, int body, const double* q, const double* v) {
  if (body == kGround) {
    f = Frame3();
    return;
  }
  setBodyFrame3(f, q + kPosCoords * body, v ? v + kVelCoords * body : nullptr);
}

/// One row of a Jacobian block with respect to one body's v_b (nullptr: the ground, or not wanted).
inline void setRow6(double* blk, int row, double x, double y, double z, double wx, double wy, double wz) {
  if (!blk) return;
  double* b = blk + kVelCoords * row;
  b[0] = x, b[1] = y, b[2] = z, b[3] = wx, b[4] = wy, b[5] = wz;
}
/// The same from the coefficients of r' (global axes) and of w' (body axes).
inline void setRow6(double* blk, int row, const Vec3& dr, const Vec3& dwb) {
  setRow6(blk, row, dr.x(), dr.y(), dr.z(), dwb.x(), dwb.y(), dwb.z());
}

// ---- the views an element writes into ----------------------------------------------------------

/// Where a spatial constraint element writes at one state (ConstraintView with blocks of
/// rows x 6): its rows of Phi, Phi_t, gamma, and a rows x kVelCoords row-major Jacobian block per
/// body (J[k] nullptr: body k is the ground, or the Jacobian is not wanted).
struct ConstraintView3 {
  unsigned what = 0;  ///< kWant* bits of element.hpp
  double t = 0.0;
  const Frame3* f[2] = {nullptr, nullptr};
  double* Phi = nullptr;
  double* Phi_t = nullptr;
  double* gamma = nullptr;
  double* J[2] = {nullptr, nullptr};
};

/// Where a spatial force element writes: Q per body, 6 values (force in global axes, torque in
/// body axes), written, not added; nullptr for the ground.
struct ForceView3 {
  unsigned what = 0;  ///< kWantForces
  double t = 0.0;
  const Frame3* f[2] = {nullptr, nullptr};
  double* Q[2] = {nullptr, nullptr};
};

}  // namespace skymbd::elements::spatial
