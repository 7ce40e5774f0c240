// spring_damper: a translational spring-damper-actuator between point_i of body_i and point_j of
// body_j (either may be the ground). With d = r_Pj - r_Pi, l = |d|, e = d / l, l' = e . d':
//     tension f = k (l - free_length) + c l' + actuator(t)
// pulls the two points together: F_j = -f e on body j, +f e on body i, Q_k = G_k^T F_k with
// G_k = d r_Pk / d q_k = [I, B_k s_k]. Potential k (l - l0)^2 / 2; dissipated power c l'^2;
// the actuator supplies -actuator l'. At l = 0 the direction is undefined: e = 0 there.
#pragma once

#include "elements/element.hpp"

namespace skymbd::elements {

struct SpringDamper {
  static constexpr LoadType kType = LoadType::spring_damper;
  static constexpr const char* kName = "spring_damper";
  static constexpr int kBodies = 2;
  static constexpr const char* kFields[] = {"body_i", "point_i", "body_j", "point_j", "stiffness",
                                            "free_length", "damping", "actuator"};

  static void read(const FieldSource& src, Load& l);
  /// The free_length left unset: its value at the model's initial state.
  static void complete(const Model& m, Load& l);
  static void write(const Load& l, FieldSink& out);
  static void validate(const Load& l, const Model& m);

  struct Geometry {
    Vec2 d, dd, e;
    double l, ld;
  };
  static Geometry geometry(const Load& el, const Frame& fi, const Frame& fj) {
    Geometry g;
    g.d = fj.r + fj.A(el.point_j) - fi.r - fi.A(el.point);
    g.dd = fj.pointVelocity(el.point_j) - fi.pointVelocity(el.point);
    g.l = g.d.norm();
    g.e = g.l > 0.0 ? Vec2(g.d / g.l) : Vec2::Zero();
    g.ld = g.e.dot(g.dd);
    return g;
  }

  static bool uncountedWork(const Load& l) { return l.damping != 0.0 || !(l.actuator.isConstant() && l.actuator.value(0.0) == 0.0); }

  static void evaluate(const Load& el, const ForceView& v) {
    const Frame& fi = *v.f[0];
    const Frame& fj = *v.f[1];
    const Geometry g = geometry(el, fi, fj);
    const double f = el.stiffness * (g.l - *el.free_length) + el.damping * g.ld + el.actuator.value(v.t);
    const Vec2 F = -f * g.e;  // on body j
    const Vec2 Bi = fi.B(el.point), Bj = fj.B(el.point_j);
    if (v.what & kWantForces) {
      if (v.Q[0]) v.Q[0][0] = -F.x(), v.Q[0][1] = -F.y(), v.Q[0][2] = -Bi.dot(F);
      if (v.Q[1]) v.Q[1][0] = F.x(), v.Q[1][1] = F.y(), v.Q[1][2] = Bj.dot(F);
    }
    if (v.what & kWantForceJacobians) {
      // dF/dd and dF/dd' (2 x 2), then through G_k and the phi-dependence of G_k and of d'
      Eigen::Matrix2d P = Eigen::Matrix2d::Identity() - g.e * g.e.transpose();
      if (g.l > 0.0) P /= g.l;
      else P.setZero();
      const Eigen::Matrix2d dFdd = -g.e * (el.stiffness * g.e.transpose() + el.damping * (P * g.dd).transpose()) - f * P;
      const Eigen::Matrix2d dFdv = -el.damping * g.e * g.e.transpose();
      // G (2 x 3) per body with its sign in d: d depends on +r_Pj, -r_Pi
      Eigen::Matrix<double, 2, 3> G[2];
      G[0] << -1.0, 0.0, -Bi.x(), 0.0, -1.0, -Bi.y();
      G[1] << 1.0, 0.0, Bj.x(), 0.0, 1.0, Bj.y();
      // d d'/d q_k: only through phi_k: d(B s w)/dphi = -A s w
      Eigen::Matrix<double, 2, 3> H[2];
      const Vec2 ai = fi.A(el.point) * fi.w, aj = fj.A(el.point_j) * fj.w;
      H[0] << 0.0, 0.0, ai.x(), 0.0, 0.0, ai.y();
      H[1] << 0.0, 0.0, -aj.x(), 0.0, 0.0, -aj.y();
      Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> K(v.K), D(v.D);
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
          // Q_a = G_a^T F (G_a carries the sign: Q_i = -G_i'^T F with G_i = -G_i')
          K.block<3, 3>(3 * a, 3 * b) = G[a].transpose() * (dFdd * G[b] + dFdv * H[b]);
          D.block<3, 3>(3 * a, 3 * b) = G[a].transpose() * dFdv * G[b];
        }
      // G_a depends on phi_a: d(B s)/dphi = -A s, with the sign of G_a
      K(2, 2) += fi.A(el.point).dot(F);
      K(5, 5) += -fj.A(el.point_j).dot(F);
    }
  }
  static double potential(const Load& el, const Frame* const f[2], double) {
    const double s = geometry(el, *f[0], *f[1]).l - *el.free_length;
    return 0.5 * el.stiffness * s * s;
  }
  static void power(const Load& el, const Frame* const f[2], double t, double& dissipated, double& input) {
    const Geometry g = geometry(el, *f[0], *f[1]);
    dissipated = el.damping * g.ld * g.ld;
    input = -el.actuator.value(t) * g.ld;
  }
};

}  // namespace skymbd::elements
