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
    // the generalised constraint force on body_j (end 1), else on body_i (end 0)
    const int want = jt.body_j != kGround ? 1 : 0;
    double g[3] = {0.0, 0.0, 0.0};
    const double* lam = lambda + sys.rowStart(j);
    for (const JointEnd* e = sys.endsBegin(j); e != sys.endsEnd(j); ++e) {
      if (e->end != want) continue;
      const double* J = ev.jac.data() + e->offset;
      for (int r = 0; r < e->rows; ++r)
        for (int c = 0; c < 3; ++c) g[c] -= J[3 * r + c] * lam[r];
    }
    const Vec2 F(g[0], g[1]);
    double* o = out + 3 * j;
    if (want == 1) {
      // moment about P_j: the moment about the centre less that of F applied at P_j
      const elements::Frame f = elements::frameOf(jt.body_j, q, nullptr);
      const Vec2 s = f.A(jt.point_j);
      o[0] = F.x();
      o[1] = F.y();
      o[2] = g[2] - (s.x() * F.y() - s.y() * F.x());
    } else {
      // on the ground: minus the force on body_i, minus its moment about P_j (global)
      const elements::Frame f = elements::frameOf(jt.body_i, q, nullptr);
      const Vec2 arm = f.r - jt.point_j;  // from P_j to body_i's centre
      o[0] = -F.x();
      o[1] = -F.y();
      o[2] = -(g[2] + arm.x() * F.y() - arm.y() * F.x());
    }
  }
  for (int d = nj; d < sys.numJoints(); ++d) out[3 * nj + (d - nj)] = -lambda[sys.rowStart(d)];
}

}  // namespace skymbd
