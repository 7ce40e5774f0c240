// joint driver: the relative coordinate of a revolute or translational joint prescribed (1 row)
//     revolute:       Phi = phi_j - phi_i - f(t)                  (the relative angle)
//     translational:  Phi = (A_i a) . d - f(t)                    (the slide of P_j along the axis)
//     Phi_t = -f'(t), gamma = (the velocity terms of the row) + f''(t)
#pragma once

#include "elements/joints/line.hpp"

namespace skymbd::elements {

struct JointDriver {
  static constexpr DriverType kType = DriverType::joint;
  static constexpr const char* kName = "joint";
  static constexpr int kRows = 1;
  static constexpr const char* kFields[] = {"joint", "position"};

  static void read(const FieldSource& src, Driver& d);
  static void write(const Driver& d, FieldSink& out);
  /// The joint is revolute or translational.
  static void validate(const Driver& d, const Model& m);

  static void evaluate(const ConstraintElement& e, const ConstraintView& v) {
    const Driver& d = *e.driver;
    const Joint& jt = *e.joint;
    double f = 0.0, fd = 0.0, fdd = 0.0;
    if (v.what & (kWantPhi | kWantPhiT | kWantGamma)) d.position.eval(v.t, f, fd, fdd);
    if (jt.type == JointType::revolute) {
      if (v.what & kWantPhi) v.Phi[0] = v.f[1]->phi - v.f[0]->phi - f;
      if (v.what & kWantJacobian) setRow(v.J[0], 0, 0.0, 0.0, -1.0), setRow(v.J[1], 0, 0.0, 0.0, 1.0);
      if (v.what & kWantGamma) v.gamma[0] = fdd;
    } else {
      const LineCoordinate c = lineCoordinate(*v.f[0], *v.f[1], jt.point_i, jt.point_j, jt.axis_i, v.what);
      if (v.what & kWantPhi) v.Phi[0] = c.value - f;
      if (v.what & kWantJacobian) setRow(v.J[0], 0, c.ji[0], c.ji[1], c.ji[2]), setRow(v.J[1], 0, c.jj[0], c.jj[1], c.jj[2]);
      if (v.what & kWantGamma) v.gamma[0] = c.gamma + fdd;
    }
    if (v.what & kWantPhiT) v.Phi_t[0] = -fd;
  }
};

}  // namespace skymbd::elements
