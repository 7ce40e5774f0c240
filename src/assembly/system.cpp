#include "assembly/system.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace skymbd {

namespace {

// planar kinematics of one body (the ground: r = 0, phi = 0, at rest)
struct Frame {
  Vec2 r = Vec2::Zero();
  Vec2 rd = Vec2::Zero();
  double c = 1.0, s = 0.0, w = 0.0;
  Vec2 A(const Vec2& v) const { return {c * v.x() - s * v.y(), s * v.x() + c * v.y()}; }
  Vec2 B(const Vec2& v) const { return {-s * v.x() - c * v.y(), c * v.x() - s * v.y()}; }  // dA/dphi v
};

Frame frameOf(int body, const double* q, const double* qd) {
  Frame f;
  if (body == kGround) return f;
  const double* qb = q + 3 * body;
  f.r = Vec2(qb[0], qb[1]);
  f.c = std::cos(qb[2]);
  f.s = std::sin(qb[2]);
  if (qd) {
    const double* vb = qd + 3 * body;
    f.rd = Vec2(vb[0], vb[1]);
    f.w = vb[2];
  }
  return f;
}

inline double phiOf(int body, const double* q) { return body == kGround ? 0.0 : q[3 * body + 2]; }

// one row of a joint's Jacobian with respect to one body
inline void setRow(double* blk, int row, double dx, double dy, double dphi) {
  blk[3 * row + 0] = dx;
  blk[3 * row + 1] = dy;
  blk[3 * row + 2] = dphi;
}

}  // namespace

System::System(Model model_in) : model_(std::move(model_in)) {
  const Model& model = model_;
  model_.validate();
  nb_ = static_cast<int>(model.bodies.size());
  const int nj = static_cast<int>(model.joints.size());
  row0_.assign(static_cast<std::size_t>(nj) + 1, 0);
  end0_.assign(static_cast<std::size_t>(nj) + 1, 0);
  body_ends_.assign(static_cast<std::size_t>(nb_), {});
  for (int j = 0; j < nj; ++j) {
    const Joint& jt = model.joints[j];
    const int rows = skymbd::jointRows(jt.type);
    row0_[j + 1] = row0_[j] + rows;
    for (int e = 0; e < 2; ++e) {
      const int b = e == 0 ? jt.body_i : jt.body_j;
      if (b == kGround) continue;
      body_ends_[b].push_back(static_cast<int>(ends_.size()));
      ends_.push_back({j, e, b, rows, jac_size_});
      jac_size_ += static_cast<std::size_t>(3 * rows);
    }
    end0_[j + 1] = static_cast<int>(ends_.size());
  }
  nc_ = row0_[nj];
  m_.resize(static_cast<std::size_t>(nq()));
  m_inv_.resize(static_cast<std::size_t>(nq()));
  for (int b = 0; b < nb_; ++b) {
    const Body& body = model.bodies[b];
    m_[3 * b] = m_[3 * b + 1] = body.mass;
    m_[3 * b + 2] = body.inertia;
    m_inv_[3 * b] = m_inv_[3 * b + 1] = 1.0 / body.mass;
    m_inv_[3 * b + 2] = 1.0 / body.inertia;
  }
}

Evaluation System::makeEvaluation() const {
  Evaluation ev;
  ev.Phi.assign(static_cast<std::size_t>(nc_), 0.0);
  ev.Phi_t.assign(static_cast<std::size_t>(nc_), 0.0);
  ev.gamma.assign(static_cast<std::size_t>(nc_), 0.0);
  ev.Q.assign(static_cast<std::size_t>(nq()), 0.0);
  ev.jac.assign(jac_size_, 0.0);
  return ev;
}

void System::initialState(std::vector<double>& q, std::vector<double>& qd) const {
  q.assign(static_cast<std::size_t>(nq()), 0.0);
  qd.assign(static_cast<std::size_t>(nq()), 0.0);
  for (int b = 0; b < nb_; ++b) {
    const Body& body = model_.bodies[b];
    q[3 * b] = body.position.x();
    q[3 * b + 1] = body.position.y();
    q[3 * b + 2] = body.angle;
    qd[3 * b] = body.velocity.x();
    qd[3 * b + 1] = body.velocity.y();
    qd[3 * b + 2] = body.angular_velocity;
  }
}

void System::evaluateJoint(int j, const double* q, const double* qd, unsigned what, Evaluation& ev) const {
  const Joint& jt = model_.joints[j];
  const int r0 = row0_[j];
  const Frame fi = frameOf(jt.body_i, q, qd);
  const Frame fj = frameOf(jt.body_j, q, qd);
  const Vec2 Ai_si = fi.A(jt.point_i), Aj_sj = fj.A(jt.point_j);
  const Vec2 Bi_si = fi.B(jt.point_i), Bj_sj = fj.B(jt.point_j);
  // Jacobian blocks of this joint (nullptr for the ground)
  double* Ji = nullptr;
  double* Jj = nullptr;
  for (const JointEnd* e = endsBegin(j); e != endsEnd(j); ++e) (e->end == 0 ? Ji : Jj) = ev.jac.data() + e->offset;
  switch (jt.type) {
    case JointType::revolute:
    case JointType::fixed: {
      // point coincidence: Phi = r_i + A_i s_i - r_j - A_j s_j
      if (what & kPhi) {
        const Vec2 d = fi.r + Ai_si - fj.r - Aj_sj;
        ev.Phi[r0] = d.x();
        ev.Phi[r0 + 1] = d.y();
      }
      if (what & kJacobian) {
        if (Ji) setRow(Ji, 0, 1.0, 0.0, Bi_si.x()), setRow(Ji, 1, 0.0, 1.0, Bi_si.y());
        if (Jj) setRow(Jj, 0, -1.0, 0.0, -Bj_sj.x()), setRow(Jj, 1, 0.0, -1.0, -Bj_sj.y());
      }
      if (what & kGamma) {
        const Vec2 g = Ai_si * (fi.w * fi.w) - Aj_sj * (fj.w * fj.w);
        ev.gamma[r0] = g.x();
        ev.gamma[r0 + 1] = g.y();
      }
      if (jt.type == JointType::fixed) {
        // relative rotation: phi_j - phi_i - angle
        if (what & kPhi) ev.Phi[r0 + 2] = phiOf(jt.body_j, q) - phiOf(jt.body_i, q) - jt.angle;
        if (what & kJacobian) {
          if (Ji) setRow(Ji, 2, 0.0, 0.0, -1.0);
          if (Jj) setRow(Jj, 2, 0.0, 0.0, 1.0);
        }
        if (what & kGamma) ev.gamma[r0 + 2] = 0.0;
      }
      break;
    }
    case JointType::translational: {
      // row 0, relative rotation: phi_j - phi_i - angle
      // row 1, P_j on the line: u^T d = 0, u = A_i v (v normal to the axis), d = r_j + A_j s_j - r_i - A_i s_i
      const Vec2 v(-jt.axis_i.y(), jt.axis_i.x());
      const Vec2 u = fi.A(v), Bv = fi.B(v);
      const Vec2 d = fj.r + Aj_sj - fi.r - Ai_si;
      if (what & kPhi) {
        ev.Phi[r0] = phiOf(jt.body_j, q) - phiOf(jt.body_i, q) - jt.angle;
        ev.Phi[r0 + 1] = u.dot(d);
      }
      if (what & kJacobian) {
        if (Ji) setRow(Ji, 0, 0.0, 0.0, -1.0), setRow(Ji, 1, -u.x(), -u.y(), Bv.dot(d) - u.dot(Bi_si));
        if (Jj) setRow(Jj, 0, 0.0, 0.0, 1.0), setRow(Jj, 1, u.x(), u.y(), u.dot(Bj_sj));
      }
      if (what & kGamma) {
        const Vec2 dd = fj.rd + Bj_sj * fj.w - fi.rd - Bi_si * fi.w;
        ev.gamma[r0] = 0.0;
        ev.gamma[r0 + 1] = u.dot(d) * fi.w * fi.w - 2.0 * fi.w * Bv.dot(dd) +
                           u.dot(Aj_sj * (fj.w * fj.w) - Ai_si * (fi.w * fi.w));
      }
      break;
    }
  }
  if (what & kPhiT)
    for (int r = r0; r < row0_[j + 1]; ++r) ev.Phi_t[r] = 0.0;
}

void System::setThreads(int n, const std::vector<int>& body_group) {
  // checked before anything changes: a rejected call leaves the System as it was
  int ng = 0;
  if (!body_group.empty()) {
    if (static_cast<int>(body_group.size()) != nb_) throw std::invalid_argument("System::setThreads: one group per body");
    for (int g : body_group) {
      if (g < 0 || g >= nb_) throw std::invalid_argument("System::setThreads: group index out of [0, bodies)");
      ng = std::max(ng, g + 1);
    }
  }
  std::vector<Group> groups(static_cast<std::size_t>(ng));
  for (int b = 0; b < static_cast<int>(body_group.size()); ++b) groups[body_group[b]].bodies.push_back(b);
  if (ng > 0) {
    for (int j = 0; j < numJoints(); ++j) {
      const Joint& jt = model_.joints[j];
      const int b = jt.body_i != kGround ? jt.body_i : jt.body_j;
      groups[b != kGround ? body_group[b] : 0].joints.push_back(j);
    }
    for (std::size_t l = 0; l < model_.loads.size(); ++l)
      groups[body_group[model_.loads[l].body]].loads.push_back(static_cast<int>(l));
  }
  threads_ = n < 1 ? 1 : n;
  groups_ = std::move(groups);
}

void System::gravityForce(int b, Evaluation& ev) const {
  const double m = model_.bodies[b].mass;
  ev.Q[3 * b] = m * model_.gravity.x();
  ev.Q[3 * b + 1] = m * model_.gravity.y();
  ev.Q[3 * b + 2] = 0.0;
}

void System::loadForce(const Load& l, const double* q, Evaluation& ev) const {
  double* Qb = ev.Q.data() + 3 * l.body;
  if (l.type == LoadType::torque) {
    Qb[2] += l.torque;
    return;
  }
  const Frame f = frameOf(l.body, q, nullptr);
  const Vec2 F = l.body_frame ? f.A(l.force) : l.force;
  Qb[0] += F.x();
  Qb[1] += F.y();
  Qb[2] += f.B(l.point).dot(F);  // moment of F about the centre: (A s) x F
}

void System::evaluate(double /*t*/, const double* q, const double* qd, unsigned what, Evaluation& ev) const {
  const int nj = numJoints();
  // each joint writes its own rows and blocks only, each body its own Q: threads split them
  // statically (by group when there are groups). Per body, gravity comes first and then its
  // loads in model order, on any path. The branch is in C++, not an OpenMP if clause: that
  // still enters the runtime on every call
  if (threads_ > 1 && nj >= kParallelMin && !groups_.empty()) {
    const int ng = static_cast<int>(groups_.size());
#pragma omp parallel for num_threads(threads_) schedule(static)
    for (int g = 0; g < ng; ++g) {
      const Group& gr = groups_[g];
      for (int j : gr.joints) evaluateJoint(j, q, qd, what, ev);
      if (what & kForces) {
        for (int b : gr.bodies) gravityForce(b, ev);
        for (int l : gr.loads) loadForce(model_.loads[l], q, ev);
      }
    }
    return;
  }
  if (threads_ > 1 && nj >= kParallelMin) {
#pragma omp parallel for num_threads(threads_) schedule(static)
    for (int j = 0; j < nj; ++j) evaluateJoint(j, q, qd, what, ev);
  } else {
    for (int j = 0; j < nj; ++j) evaluateJoint(j, q, qd, what, ev);
  }
  if (what & kForces) {
    for (int b = 0; b < nb_; ++b) gravityForce(b, ev);
    for (const Load& l : model_.loads) loadForce(l, q, ev);
  }
}

void System::multiplyJacobian(const Evaluation& ev, const double* x, double* y) const {
  std::fill(y, y + nc_, 0.0);
  for (const JointEnd& e : ends_) {
    const double* J = ev.jac.data() + e.offset;
    const double* xb = x + 3 * e.body;
    double* yr = y + row0_[e.joint];
    for (int r = 0; r < e.rows; ++r) yr[r] += J[3 * r] * xb[0] + J[3 * r + 1] * xb[1] + J[3 * r + 2] * xb[2];
  }
}

void System::addJacobianTranspose(const Evaluation& ev, const double* lambda, double* y) const {
  for (const JointEnd& e : ends_) {
    const double* J = ev.jac.data() + e.offset;
    const double* lr = lambda + row0_[e.joint];
    double* yb = y + 3 * e.body;
    for (int r = 0; r < e.rows; ++r) {
      yb[0] += J[3 * r] * lr[r];
      yb[1] += J[3 * r + 1] * lr[r];
      yb[2] += J[3 * r + 2] * lr[r];
    }
  }
}

double System::maxViolation(const Evaluation& ev, int* worst_joint) const {
  double worst = 0.0;
  int wj = -1;
  for (int j = 0; j < numJoints(); ++j)
    for (int r = row0_[j]; r < row0_[j + 1]; ++r) {
      const double a = std::abs(ev.Phi[r]);
      if (a > worst || std::isnan(a)) {
        worst = std::isnan(a) ? HUGE_VAL : a;
        wj = j;
      }
    }
  if (worst_joint) *worst_joint = wj;
  return worst;
}

double System::kineticEnergy(const double* qd) const {
  double e = 0.0;
  for (int b = 0; b < nb_; ++b) {
    const double* v = qd + 3 * b;
    e += 0.5 * (m_[3 * b] * (v[0] * v[0] + v[1] * v[1]) + m_[3 * b + 2] * v[2] * v[2]);
  }
  return e;
}

double System::energy(const double* q, const double* qd) const {
  double e = kineticEnergy(qd);
  for (int b = 0; b < nb_; ++b) e -= m_[3 * b] * (model_.gravity.x() * q[3 * b] + model_.gravity.y() * q[3 * b + 1]);
  for (const Load& l : model_.loads) {
    if (l.type == LoadType::torque) {
      e -= l.torque * q[3 * l.body + 2];
    } else if (!l.body_frame) {
      const Frame f = frameOf(l.body, q, nullptr);
      e -= l.force.dot(f.r + f.A(l.point));
    }
  }
  return e;
}

bool System::hasFollowerLoads() const {
  for (const Load& l : model_.loads)
    if (l.type == LoadType::force && l.body_frame) return true;
  return false;
}

}  // namespace skymbd
