// torque: a torque tau(t) on a body, counter-clockwise positive. Q = [0; 0; tau].
// Conservative (potential -tau phi) when constant; otherwise its power tau w is input.
#pragma once

#include "elements/element.hpp"

namespace skymbd::elements {

struct Torque {
  static constexpr LoadType kType = LoadType::torque;
  static constexpr const char* kName = "torque";
  static constexpr int kBodies = 1;
  static constexpr const char* kFields[] = {"body", "torque"};

  static void read(const FieldSource& src, Load& l);
  static void write(const Load& l, FieldSink& out);
  static void validate(const Load& l, const Model& m);

  static bool conservative(const Load& l) { return l.torque.isConstant(); }

  static bool uncountedWork(const Load& l) { return !conservative(l); }

  static void evaluate(const Load& l, const ForceView& v) {
    if (v.what & kWantForces) {
      double* Q = v.Q[0];
      Q[0] = Q[1] = 0.0;
      Q[2] = l.torque.value(v.t);
    }
    if (v.what & kWantForceJacobians)
      for (int k = 0; k < 36; ++k) v.K[k] = v.D[k] = 0.0;
  }
  static double potential(const Load& l, const Frame* const f[2], double t) {
    return conservative(l) ? -l.torque.value(t) * f[0]->phi : 0.0;
  }
  static void power(const Load& l, const Frame* const f[2], double t, double& dissipated, double& input) {
    dissipated = 0.0;
    input = conservative(l) ? 0.0 : l.torque.value(t) * f[0]->w;
  }
};

}  // namespace skymbd::elements
