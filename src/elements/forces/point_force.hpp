// force: a force F(t) at point s of a body, in global axes or in the body's axes (a follower
// force, turning with the body). Q = [F; (B s) . F].
// Conservative (potential -F . r_P) when constant in global axes; otherwise its power F . v_P
// is counted as input.
#pragma once

#include "elements/element.hpp"

namespace skymbd::elements {

struct PointForce {
  static constexpr LoadType kType = LoadType::force;
  static constexpr const char* kName = "force";
  static constexpr int kBodies = 1;
  static constexpr const char* kFields[] = {"body", "point", "force", "frame"};

  static void read(const FieldSource& src, Load& l);
  static void write(const Load& l, FieldSink& out);
  static void validate(const Load& l, const Model& m);

  static bool conservative(const Load& l) { return !l.body_frame && l.force_x.isConstant() && l.force_y.isConstant(); }

  static bool uncountedWork(const Load& l) { return !conservative(l); }

  static void evaluate(const Load& l, const ForceView& v) {
    const Frame& f = *v.f[0];
    const Vec2 Fl = l.forceAt(v.t);
    const Vec2 F = l.body_frame ? f.A(Fl) : Fl;
    const Vec2 Bs = f.B(l.point);
    if (v.what & kWantForces) {
      double* Q = v.Q[0];
      Q[0] = F.x();
      Q[1] = F.y();
      Q[2] = Bs.dot(F);  // moment of F about the centre: (A s) x F
    }
    if (v.what & kWantForceJacobians) {
      for (int k = 0; k < 36; ++k) v.K[k] = v.D[k] = 0.0;
      if (l.body_frame) {
        // F = A f: dF/dphi = B f; the moment (A s) x (A f) = s x f does not change
        const Vec2 BF = f.B(Fl);
        v.K[0 * 6 + 2] = BF.x();
        v.K[1 * 6 + 2] = BF.y();
      } else {
        v.K[2 * 6 + 2] = -f.A(l.point).dot(F);  // d(B s)/dphi = -A s
      }
    }
  }
  static double potential(const Load& l, const Frame* const f[2], double t) {
    if (!conservative(l)) return 0.0;
    return -l.forceAt(t).dot(f[0]->r + f[0]->A(l.point));
  }
  static void power(const Load& l, const Frame* const f[2], double t, double& dissipated, double& input) {
    dissipated = 0.0;
    if (conservative(l)) {
      input = 0.0;
      return;
    }
    const Vec2 Fl = l.forceAt(t);
    input = (l.body_frame ? f[0]->A(Fl) : Fl).dot(f[0]->pointVelocity(l.point));
  }
};

}  // namespace skymbd::elements
