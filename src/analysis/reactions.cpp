#include "analysis/reactions.hpp"

#include "elements/planar.hpp"
#include "elements/spatial/frame.hpp"

namespace skymbd {

namespace {

namespace sp = elements::spatial;

// spatial: 12 values per joint (the force and torque on body_i about P_i, then on body_j about
// P_j, global axes), then an effort per driver
void computeReactionsSpatial(const System& sys, const Evaluation& ev, const double* q, const double* lambda,
                             double* out) {
  const SpatialModel& sm = sys.model().spatial;
  const int nj = sys.numModelJoints();
  constexpr int kW = sp::kVelCoords;
  for (int j = 0; j < nj; ++j) {
    const Joint3& jt = sm.joints[j];
    const double* lam = lambda + sys.rowStart(j);
    const int body[2] = {jt.body_i, jt.body_j};
    const sp::Vec3 point[2] = {jt.geometry.point_i, jt.geometry.point_j};
    sp::Vec3 P[2], F[2], T[2];
    bool have[2] = {false, false};
    for (int k = 0; k < 2; ++k) {
      sp::Frame3 f;
      sp::setFrame3(f, body[k], q, nullptr);
      P[k] = f.r + f.A * point[k];
      F[k] = T[k] = sp::Vec3::Zero();
    }
    for (const JointEnd* e = sys.endsBegin(j); e != sys.endsEnd(j); ++e) {
      const int k = e->end;
      double g[kW] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
      const double* J = ev.jac.data() + e->offset;
      for (int r = 0; r < e->rows; ++r)
        for (int c = 0; c < kW; ++c) g[c] -= J[kW * r + c] * lam[r];
      sp::Frame3 f;
      sp::setFrame3(f, e->body, q, nullptr);
      F[k] = sp::Vec3(g[0], g[1], g[2]);
      T[k] = f.A * sp::Vec3(g[3], g[4], g[5]) + (f.r - P[k]).cross(F[k]);
      have[k] = true;
    }
    // a ground end: minus the other end's force, its moment moved to the ground's joint point
    for (int k = 0; k < 2; ++k)
      if (!have[k] && have[1 - k]) {
        F[k] = -F[1 - k];
        T[k] = -T[1 - k] - (P[1 - k] - P[k]).cross(F[1 - k]);
      }
    double* o = out + 12 * j;
    for (int k = 0; k < 2; ++k)
      for (int c = 0; c < 3; ++c) {
        o[6 * k + c] = F[k][c];
        o[6 * k + 3 + c] = T[k][c];
      }
  }
  for (int d = nj; d < sys.numJoints(); ++d) out[12 * nj + (d - nj)] = -lambda[sys.rowStart(d)];
}

}  // namespace

std::vector<std::string> reactionColumns(const Model& m) {
  std::vector<std::string> c;
  if (m.dimension == 3) {
    for (const Joint3& j : m.spatial.joints)
      for (const char* end : {".i.", ".j."})
        for (const char* s : {"fx", "fy", "fz", "tx", "ty", "tz"}) c.push_back(j.name + end + s);
    for (const Driver3& d : m.spatial.drivers) c.push_back(d.name + ".effort");
    return c;
  }
  for (const Joint& j : m.joints)
    for (const char* s : {".fx", ".fy", ".tz"}) c.push_back(j.name + s);
  for (const Driver& d : m.drivers) c.push_back(d.name + ".effort");
  return c;
}

void computeReactions(const System& sys, const Evaluation& ev, const double* q, const double* lambda, double* out) {
  if (sys.dimension() == 3) {
    computeReactionsSpatial(sys, ev, q, lambda, out);
    return;
  }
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
