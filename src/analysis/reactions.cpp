#include "analysis/reactions.hpp"

#include "elements/planar.hpp"

namespace skymbd {

std::vector<std::string> reactionColumns(const Model& m) {
  std::vector<std::string> c;
  for (const Joint& j : m.joints)
    for (const char* s : {".fx", ".fy", ".tz"}) c.push_back(j.name + s);
  for (const Driver& d : m.drivers) c.push_back(d.name + ".effort");
  return c;
}

void computeReactions(const System& sys, const Evaluation& ev, const double* q, const double* lambda, double* out) {
  const Model& m = sys.model();
  const int nj = sys.numModelJoints();
  for (int j = 0; j < nj; ++j) {
    const Joint& jt = m.joints[j];
    const double* lam = lambda + sys.rowStart(j);
    double* o = out + 3 * j;
    // P_j in global axes
    const elements::Frame fj = elements::frameOf(jt.body_j, q, nullptr);
    const Vec2 P = fj.r + fj.A(jt.point_j);
    // the generalised constraint force -(Phi_q^{j,b})^T lambda on each body b of the joint, as a
    // force and a moment about P_j: on body_j itself, or (body_j the ground) minus the sum over
    // the other bodies — the constraint forces of a joint are in equilibrium with the ground's
    const bool on_j = jt.body_j != kGround;
    Vec2 F = Vec2::Zero();
    double tz = 0.0;
    for (const JointEnd* e = sys.endsBegin(j); e != sys.endsEnd(j); ++e) {
      if (on_j && e->body != jt.body_j) continue;
      double g[3] = {0.0, 0.0, 0.0};
      const double* J = ev.jac.data() + e->offset;
      for (int r = 0; r < e->rows; ++r)
        for (int c = 0; c < 3; ++c) g[c] -= J[3 * r + c] * lam[r];
      const Vec2 Fb(g[0], g[1]);
      const Vec2 arm = Vec2(q[3 * e->body], q[3 * e->body + 1]) - P;  // from P_j to the body's centre
      F += Fb;
      tz += g[2] + arm.x() * Fb.y() - arm.y() * Fb.x();
    }
    const double sign = on_j ? 1.0 : -1.0;
    o[0] = sign * F.x();
    o[1] = sign * F.y();
    o[2] = sign * tz;
  }
  for (int d = nj; d < sys.numJoints(); ++d) out[3 * nj + (d - nj)] = -lambda[sys.rowStart(d)];
}

}  // namespace skymbd
