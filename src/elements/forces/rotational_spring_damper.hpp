// rotational_spring_damper: between body_i and body_j (either may be the ground)
//     moment m = k (phi_j - phi_i - free_angle) + c (w_j - w_i) + actuator(t)
// resists the relative rotation: -m acts on body_j and +m on body_i. Potential
// k (phi_j - phi_i - free_angle)^2 / 2; dissipated power c (w_j - w_i)^2; the actuator supplies
// -actuator (w_j - w_i).
#pragma once

#include "elements/element.hpp"

namespace skymbd::elements {

struct RotationalSpringDamper {
  static constexpr LoadType kType = LoadType::rotational_spring_damper;
  static constexpr const char* kName = "rotational_spring_damper";
  static constexpr int kBodies = 2;
  static constexpr const char* kFields[] = {"body_i", "body_j", "stiffness", "free_angle", "damping", "actuator"};

  static void read(const FieldSource& src, Load& l);
  /// The free_angle left unset: its value at the model's initial state.
  static void complete(const Model& m, Load& l);
  static void write(const Load& l, FieldSink& out);
  static void validate(const Load& l, const Model& m);

  static bool uncountedWork(const Load& l) { return l.damping != 0.0 || !(l.actuator.isConstant() && l.actuator.value(0.0) == 0.0); }

  static void evaluate(const Load& el, const ForceView& v) {
    const Frame& fi = *v.f[0];
    const Frame& fj = *v.f[1];
    const double m = el.stiffness * (fj.phi - fi.phi - *el.free_angle) + el.damping * (fj.w - fi.w) + el.actuator.value(v.t);
    if (v.what & kWantForces) {
      if (v.Q[0]) v.Q[0][0] = v.Q[0][1] = 0.0, v.Q[0][2] = m;
      if (v.Q[1]) v.Q[1][0] = v.Q[1][1] = 0.0, v.Q[1][2] = -m;
    }
    if (v.what & kWantForceJacobians) {
      for (int k = 0; k < 36; ++k) v.K[k] = v.D[k] = 0.0;
      const double k = el.stiffness, c = el.damping;
      v.K[2 * 6 + 2] = -k, v.K[2 * 6 + 5] = k, v.K[5 * 6 + 2] = k, v.K[5 * 6 + 5] = -k;
      v.D[2 * 6 + 2] = -c, v.D[2 * 6 + 5] = c, v.D[5 * 6 + 2] = c, v.D[5 * 6 + 5] = -c;
    }
  }
  static double potential(const Load& el, const Frame* const f[2], double) {
    const double s = f[1]->phi - f[0]->phi - *el.free_angle;
    return 0.5 * el.stiffness * s * s;
  }
  static void power(const Load& el, const Frame* const f[2], double t, double& dissipated, double& input) {
    const double wr = f[1]->w - f[0]->w;
    dissipated = el.damping * wr * wr;
    input = -el.actuator.value(t) * wr;
  }
};

}  // namespace skymbd::elements
