// coordinate driver: one coordinate of a body prescribed, q_c(body) = f(t) (1 row)
//     Phi = q_c - f(t),  Phi_t = -f'(t),  gamma = -Phi_tt = f''(t)
#pragma once

#include "elements/element.hpp"

namespace skymbd::elements {

struct CoordinateDriver {
  static constexpr DriverType kType = DriverType::coordinate;
  static constexpr const char* kName = "coordinate";
  static constexpr int kRows = 1;
  static constexpr const char* kFields[] = {"body", "coordinate", "position"};

  static void read(const FieldSource& src, Driver& d);
  static void write(const Driver& d, FieldSink& out);
  static void validate(const Driver& d, const Model& m);

  static void evaluate(const ConstraintElement& e, const ConstraintView& v) {
    const Driver& d = *e.driver;
    double f = 0.0, fd = 0.0, fdd = 0.0;
    if (v.what & (kWantPhi | kWantPhiT | kWantGamma)) d.position.eval(v.t, f, fd, fdd);
    const Frame& fb = *v.f[0];
    if (v.what & kWantPhi) v.Phi[0] = (d.coordinate == 0 ? fb.r.x() : d.coordinate == 1 ? fb.r.y() : fb.phi) - f;
    if ((v.what & kWantJacobian) && v.J[0])
      setRow(v.J[0], 0, d.coordinate == 0 ? 1.0 : 0.0, d.coordinate == 1 ? 1.0 : 0.0, d.coordinate == 2 ? 1.0 : 0.0);
    if (v.what & kWantPhiT) v.Phi_t[0] = -fd;
    if (v.what & kWantGamma) v.gamma[0] = fdd;
  }
};

}  // namespace skymbd::elements
