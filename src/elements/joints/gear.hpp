// gear: two bodies turning on fixed centres of a common carrier c (the ground or a body), each
// pinned to it by a revolute joint (1 row, on 2 or 3 bodies)
//     Phi = (phi_j - phi_c) - ratio (phi_i - phi_c) - angle
// ratio = (phi_j - phi_c)' / (phi_i - phi_c)': -r_i / r_j for external gears (they turn opposite
// ways), +r_i / r_j for a gear inside a ring gear. angle: the offset, by default the initial one.
#pragma once

#include "elements/element.hpp"

namespace skymbd::elements {

struct Gear {
  static constexpr JointType kType = JointType::gear;
  static constexpr const char* kName = "gear";
  static constexpr const char* kAliases[] = {"gear_pair"};
  static constexpr int kRows = 1;
  static constexpr const char* kFields[] = {"carrier", "ratio", "angle"};

  static void read(const FieldSource& src, Joint& j) {
    j.carrier = src.body("carrier", false, kGround);
    j.ratio = src.number("ratio", true, 1.0);
    if (!(j.ratio != 0.0)) src.fail("ratio", "the gear ratio must not be zero");
    if (src.has("angle")) j.angle = src.number("angle", true, 0.0);
  }
  static void complete(const Model& m, Joint& j) {
    const double pc = initialAngle(m, j.carrier);
    if (!j.angle) j.angle = (initialAngle(m, j.body_j) - pc) - j.ratio * (initialAngle(m, j.body_i) - pc);
  }
  static void write(const Joint& j, FieldSink& out) {
    out.body("carrier", j.carrier);
    out.number("ratio", j.ratio);
    if (j.angle) out.number("angle", *j.angle);
  }
  /// The carrier differs from both gears, and a revolute joint pins each gear to it.
  static void validate(const Joint& j, const Model& m);

  static void evaluate(const Joint& jt, const ConstraintView& v) {
    const double n = jt.ratio;
    if (v.what & kWantPhi) {
      const double pc = v.f[2]->phi;
      v.Phi[0] = (v.f[1]->phi - pc) - n * (v.f[0]->phi - pc) - *jt.angle;
    }
    if (v.what & kWantJacobian) {
      setRow(v.J[0], 0, 0.0, 0.0, -n);
      setRow(v.J[1], 0, 0.0, 0.0, 1.0);
      setRow(v.J[2], 0, 0.0, 0.0, n - 1.0);
    }
    if (v.what & kWantGamma) v.gamma[0] = 0.0;
    if (v.what & kWantPhiT) v.Phi_t[0] = 0.0;
  }
};

}  // namespace skymbd::elements
