// System for spatial models (Model::dimension 3; issue 14): the layout of the spatial constraint
// and force elements, and their evaluation, in the planar System's arrays (rows, ends, blocks,
// load slots), with blocks rows x 6 against v_b = (r', w' in body axes) and 7 position
// coordinates per body (src/elements/spatial/frame.hpp). The element equations are those of
// src/elements/spatial/{joints,forces}.hpp.
#include "assembly/system.hpp"

#include "elements/spatial/forces.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>

namespace skymbd {

namespace sp = elements::spatial;

namespace {
constexpr int kQ = sp::kPosCoords;  // 7
constexpr int kV = sp::kVelCoords;  // 6
// constraint kinds: the joint types in JointType3's order, then the two drivers
constexpr int kRevoluteDriver = 7, kTranslationalDriver = 8;
constexpr int kRows3[] = {sp::Spherical::kRows,     sp::Revolute::kRows, sp::Universal::kRows,
                          sp::Cylindrical::kRows,   sp::Translational::kRows, sp::Fixed::kRows,
                          sp::Distance::kRows,      1,                   1};
constexpr int kPointRows3[] = {sp::Spherical::kPointRows,   sp::Revolute::kPointRows,      sp::Universal::kPointRows,
                               sp::Cylindrical::kPointRows, sp::Translational::kPointRows, sp::Fixed::kPointRows,
                               sp::Distance::kPointRows,    sp::RevoluteDriver::kPointRows,
                               sp::TranslationalDriver::kPointRows};
constexpr const char* kNames3[] = {"spherical", "revolute",        "universal",           "cylindrical", "translational",
                                   "fixed",     "distance",        "revolute driver",     "translational driver"};

std::invalid_argument bad(const std::string& what) { return std::invalid_argument("spatial model: " + what); }

// the rotational spring-damper's data from its revolute joint
sp::RotationalSpringDamper::Data rotationalData(const SpatialModel& sm, const Load3& l, double t) {
  sp::RotationalSpringDamper::Data d;
  d.joint = sm.joints[static_cast<std::size_t>(l.joint)].geometry;
  d.stiffness = l.stiffness;
  d.damping = l.damping;
  d.free_angle = l.free_angle.value_or(0.0);
  d.actuator = l.actuator.value(t);
  return d;
}

// the two bodies a load acts on (kGround where none)
void loadBodies(const SpatialModel& sm, const Load3& l, int body[2]) {
  switch (l.type) {
    case LoadType3::force:
    case LoadType3::torque: body[0] = l.body, body[1] = kGround; break;
    case LoadType3::spring_damper: body[0] = l.body, body[1] = l.body_j; break;
    case LoadType3::rotational_spring_damper: {
      const Joint3& j = sm.joints[static_cast<std::size_t>(l.joint)];
      body[0] = j.body_i, body[1] = j.body_j;
      break;
    }
  }
}

// one load at (t, q, qd) into the views; f[k] set up for its bodies
template <class F>
void withLoad(const SpatialModel& sm, const Load3& l, double t, F&& f) {
  switch (l.type) {
    case LoadType3::force: {
      sp::PointForce::Data d;
      d.point = l.point;
      d.force = Vec3(l.force[0].value(t), l.force[1].value(t), l.force[2].value(t));
      d.body_frame = l.body_frame;
      f(sp::PointForce{}, d);
      break;
    }
    case LoadType3::torque: {
      sp::Torque::Data d;
      d.torque = Vec3(l.torque[0].value(t), l.torque[1].value(t), l.torque[2].value(t));
      d.body_frame = l.body_frame;
      f(sp::Torque{}, d);
      break;
    }
    case LoadType3::spring_damper: {
      sp::SpringDamper::Data d;
      d.point_i = l.point;
      d.point_j = l.point_j;
      d.stiffness = l.stiffness;
      d.damping = l.damping;
      d.free_length = l.free_length.value_or(0.0);
      d.actuator = l.actuator.value(t);
      f(sp::SpringDamper{}, d);
      break;
    }
    case LoadType3::rotational_spring_damper: f(sp::RotationalSpringDamper{}, rotationalData(sm, l, t)); break;
  }
}
}  // namespace

const char* System::spatialTypeName(int kind) { return kNames3[kind]; }

void System::layoutSpatial() {
  model_.validate();  // the spatial checks (model.cpp); those below guard the layout itself
  const SpatialModel& sm = model_.spatial;
  kq_ = kQ;
  kw_ = kV;
  nb_ = static_cast<int>(sm.bodies.size());
  if (nb_ == 0) throw bad("no bodies");
  const auto checkBody = [&](int b, const std::string& who) {
    if (b != kGround && (b < 0 || b >= nb_)) throw bad(who + ": body index " + std::to_string(b) + " out of range");
  };
  applied_.assign(static_cast<std::size_t>(kV * nb_), 0.0);
  const int nj = static_cast<int>(sm.joints.size()), nd = static_cast<int>(sm.drivers.size());
  row0_.assign(static_cast<std::size_t>(nj + nd) + 1, 0);
  end0_.assign(static_cast<std::size_t>(nj + nd) + 1, 0);
  elems3_.resize(static_cast<std::size_t>(nj + nd));
  point_rows_.assign(static_cast<std::size_t>(nj + nd), 0);
  for (int c = 0; c < nj + nd; ++c) {
    Element3& el = elems3_[c];
    if (c < nj) {
      const Joint3& jt = sm.joints[c];
      el.kind = static_cast<int>(jt.type);
      el.index = c;
      el.body[0] = jt.body_i, el.body[1] = jt.body_j;
      checkBody(jt.body_i, "joint '" + jt.name + "'");
      checkBody(jt.body_j, "joint '" + jt.name + "'");
    } else {
      const Driver3& d = sm.drivers[c - nj];
      if (d.joint < 0 || d.joint >= nj) throw bad("driver '" + d.name + "': joint index out of range");
      const Joint3& jt = sm.joints[d.joint];
      if (jt.type != JointType3::revolute && jt.type != JointType3::translational)
        throw bad("driver '" + d.name + "': joint '" + jt.name + "' is neither revolute nor translational");
      el.kind = jt.type == JointType3::revolute ? kRevoluteDriver : kTranslationalDriver;
      el.index = c - nj;
      el.body[0] = jt.body_i, el.body[1] = jt.body_j;
    }
    const int rows = kRows3[el.kind];
    point_rows_[c] = static_cast<std::int8_t>(kPointRows3[el.kind]);
    row0_[c + 1] = row0_[c] + rows;
    for (int e = 0; e < 2; ++e) {
      const int b = el.body[e];
      el.jac[e] = kNoBlock;
      if (b == kGround) continue;
      if (jac_size_ + static_cast<std::size_t>(kV * rows) >= kNoJac)
        throw bad("model too large: a Jacobian of 2^32 entries or more");
      el.jac[e] = jac_size_;
      ends_.push_back({c, static_cast<std::int16_t>(e), static_cast<std::int16_t>(rows), b,
                       static_cast<std::uint32_t>(jac_size_)});
      jac_size_ += static_cast<std::size_t>(kV * rows);
    }
    end0_[c + 1] = static_cast<int>(ends_.size());
  }
  nc_ = row0_[nj + nd];
  ends_.shrink_to_fit();  // as the planar layout's
  layoutBodyEnds();
  // loads: two slots of 6 each, summed per body in model order
  std::vector<std::vector<int>> body_slots(static_cast<std::size_t>(nb_));
  for (std::size_t l = 0; l < sm.loads.size(); ++l) {
    const Load3& ld = sm.loads[l];
    if (ld.type == LoadType3::rotational_spring_damper) {
      if (ld.joint < 0 || ld.joint >= nj || sm.joints[ld.joint].type != JointType3::revolute)
        throw bad("load '" + ld.name + "': needs a revolute joint");
    }
    LoadSlot s;
    loadBodies(sm, ld, s.body);
    s.nbody = 2;
    for (int k = 0; k < 2; ++k) {
      checkBody(s.body[k], "load '" + ld.name + "'");
      if (s.body[k] != kGround) body_slots[s.body[k]].push_back(static_cast<int>(2 * kV * l + kV * k));
    }
    loads_.push_back(s);
  }
  slot0_.assign(1, 0);
  for (const auto& sl : body_slots) {
    slots_.insert(slots_.end(), sl.begin(), sl.end());
    slot0_.push_back(static_cast<int>(slots_.size()));
  }
  completeSpatialLoads();
  // M_b = diag(m I, J), J symmetric positive definite in body axes: its inverse once
  mass_.resize(static_cast<std::size_t>(nb_));
  inertia_.resize(9 * static_cast<std::size_t>(nb_));
  inertia_inv_.resize(9 * static_cast<std::size_t>(nb_));
  for (int b = 0; b < nb_; ++b) {
    const Body3& body = sm.bodies[b];
    if (!(body.mass > 0.0) || !std::isfinite(body.mass)) throw bad("body '" + body.name + "': mass must be > 0");
    const Eigen::LLT<Mat3> llt(body.inertia);
    if (llt.info() != Eigen::Success || !body.inertia.allFinite() || !body.inertia.isApprox(body.inertia.transpose()))
      throw bad("body '" + body.name + "': inertia must be symmetric positive definite");
    const Mat3 inv = llt.solve(Mat3::Identity());
    mass_[b] = body.mass;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        inertia_[9 * b + 3 * r + c] = body.inertia(r, c);
        inertia_inv_[9 * b + 3 * r + c] = 0.5 * (inv(r, c) + inv(c, r));
      }
  }
  // the diagonal of M, and M^-1 per body as the solvers take it (massInverse)
  m_.resize(static_cast<std::size_t>(kV * nb_));
  minv_blocks_.resize(12 * static_cast<std::size_t>(nb_));
  for (int b = 0; b < nb_; ++b) {
    for (int k = 0; k < 3; ++k) {
      m_[kV * b + k] = mass_[b];
      m_[kV * b + 3 + k] = inertia_[9 * b + 4 * k];
      minv_blocks_[12 * b + k] = 1.0 / mass_[b];
    }
    std::copy(inertia_inv_.begin() + 9 * b, inertia_inv_.begin() + 9 * b + 9, minv_blocks_.begin() + 12 * b + 3);
  }
}

void System::completeSpatialLoads() {
  // a spring's free length and a rotational spring's free angle left unset: their values at the
  // initial state (what a model file's reader fills in, for a model built in code)
  std::vector<double> q, qd;
  initialStateSpatial(q, qd);
  SpatialModel& sm = model_.spatial;
  sp::Frame3 f[2];
  for (std::size_t l = 0; l < sm.loads.size(); ++l) {
    Load3& ld = sm.loads[l];
    for (int k = 0; k < 2; ++k) sp::setFrame3(f[k], loads_[l].body[k], q.data(), nullptr);
    if (ld.type == LoadType3::spring_damper && !ld.free_length) {
      sp::SpringDamper::Data d;
      d.point_i = ld.point, d.point_j = ld.point_j;
      ld.free_length = sp::SpringDamper::geometry(d, f[0], f[1]).l;
    }
    if (ld.type == LoadType3::rotational_spring_damper && !ld.free_angle) {
      const sp::RelativeAngle a = sp::relativeAngle(sm.joints[static_cast<std::size_t>(ld.joint)].geometry, f[0], f[1], 0);
      ld.free_angle = a.angle();
    }
  }
}

void System::initialStateSpatial(std::vector<double>& q, std::vector<double>& qd) const {
  q.assign(static_cast<std::size_t>(nq()), 0.0);
  qd.assign(static_cast<std::size_t>(nv()), 0.0);
  for (int b = 0; b < nb_; ++b) {
    const Body3& body = model_.spatial.bodies[b];
    const Quat p = sp::quatNormalize(body.orientation);
    const Vec3 wb = sp::rotationMatrix(p).transpose() * body.angular_velocity;  // global -> body axes
    for (int k = 0; k < 3; ++k) {
      q[kQ * b + k] = body.position[k];
      qd[kV * b + k] = body.velocity[k];
      qd[kV * b + 3 + k] = wb[k];
    }
    for (int k = 0; k < 4; ++k) q[kQ * b + 3 + k] = p[k];
  }
}

void System::retract(double* q, const double* dq) const {
  if (kw_ == 3) {
    for (int i = 0; i < nq(); ++i) q[i] += dq[i];
    return;
  }
  for (int b = 0; b < nb_; ++b) sp::retract(q + kQ * b, dq + kV * b, q + kQ * b);
}

void System::positionRate(const double* q, const double* v, double* qdot) const {
  if (kw_ == 3) {
    std::copy(v, v + nv(), qdot);
    return;
  }
  for (int b = 0; b < nb_; ++b) {
    for (int k = 0; k < 3; ++k) qdot[kQ * b + k] = v[kV * b + k];
    sp::quaternionRate(q + kQ * b + 3, v + kV * b + 3, qdot + kQ * b + 3);
  }
}

void System::multiplyMass(const double* v, double* out) const {
  if (kw_ == 3) {
    for (int i = 0; i < nv(); ++i) out[i] = m_[i] * v[i];
    return;
  }
  for (int b = 0; b < nb_; ++b) {
    const double* x = v + kV * b;
    double* y = out + kV * b;
    const double* J = inertia_.data() + 9 * b;
    for (int k = 0; k < 3; ++k) {
      y[k] = mass_[b] * x[k];
      y[3 + k] = J[3 * k] * x[3] + J[3 * k + 1] * x[4] + J[3 * k + 2] * x[5];
    }
  }
}

void System::multiplyMassInverse(const double* v, double* out) const {
  if (kw_ == 3) {
    for (int i = 0; i < nv(); ++i) out[i] = m_inv_[i] * v[i];
    return;
  }
  for (int b = 0; b < nb_; ++b) {
    const double* x = v + kV * b;
    double* y = out + kV * b;
    const double* Mi = minv_blocks_.data() + 12 * b;
    for (int k = 0; k < 3; ++k) {
      y[k] = Mi[k] * x[k];
      y[3 + k] = Mi[3 + 3 * k] * x[3] + Mi[4 + 3 * k] * x[4] + Mi[5 + 3 * k] * x[5];
    }
  }
}

void System::positionDifference(const double* q, const double* q0, double* dq) const {
  if (kw_ == 3) {
    for (int i = 0; i < nq(); ++i) dq[i] = q[i] - q0[i];
    return;
  }
  for (int b = 0; b < nb_; ++b) {
    const double* x = q + kQ * b;
    const double* x0 = q0 + kQ * b;
    for (int k = 0; k < 3; ++k) dq[kV * b + k] = x[k] - x0[k];
    const Vec3 th = sp::quatLog(
        sp::quatProduct(sp::quatConjugate(Quat(x0[3], x0[4], x0[5], x0[6])), Quat(x[3], x[4], x[5], x[6])));
    for (int k = 0; k < 3; ++k) dq[kV * b + 3 + k] = th[k];
  }
}

void System::normalizeOrientations(double* q) const {
  if (kw_ == 3) return;
  for (int b = 0; b < nb_; ++b) {
    double* p = q + kQ * b + 3;
    const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]);
    if (n > 0.0)
      for (int k = 0; k < 4; ++k) p[k] /= n;
  }
}

namespace {
// two frames' storage for the element loops, one per thread (setFrame3 fills them before each use)
struct FramePair {
  sp::Frame3 f[2] = {sp::Frame3(sp::Frame3::Uninitialized{}), sp::Frame3(sp::Frame3::Uninitialized{})};
};
}  // namespace

// one spatial constraint element: its rows of Phi, Phi_t, gamma and its Jacobian blocks
inline void System::evaluateJoint3(int c, double t, const double* q, const double* qd, unsigned what,
                                   Evaluation& ev, sp::Frame3* f) const {
  const SpatialModel& sm = model_.spatial;
  const Element3& el = elems3_[c];
  sp::ConstraintView3 v;
  v.what = what;
  v.t = t;
  for (int e = 0; e < 2; ++e) {
    sp::setFrame3(f[e], el.body[e], q, qd);
    v.f[e] = &f[e];
    v.J[e] = el.jac[e] == kNoBlock ? nullptr : ev.jac.data() + el.jac[e];
  }
  v.Phi = ev.Phi.data() + row0_[c];
  v.Phi_t = ev.Phi_t.data() + row0_[c];
  v.gamma = ev.gamma.data() + row0_[c];
  if (el.kind >= kRevoluteDriver) {
    const Driver3& d = sm.drivers[el.index];
    double fn[3] = {0.0, 0.0, 0.0};
    d.position.eval(t, fn[0], fn[1], fn[2]);
    const JointGeometry3& g = sm.joints[d.joint].geometry;
    if (el.kind == kRevoluteDriver) sp::RevoluteDriver::evaluate(g, fn, v);
    else sp::TranslationalDriver::evaluate(g, fn, v);
    return;
  }
  const JointGeometry3& g = sm.joints[el.index].geometry;
  switch (static_cast<JointType3>(el.kind)) {
    case JointType3::spherical: sp::Spherical::evaluate(g, v); break;
    case JointType3::revolute: sp::Revolute::evaluate(g, v); break;
    case JointType3::universal: sp::Universal::evaluate(g, v); break;
    case JointType3::cylindrical: sp::Cylindrical::evaluate(g, v); break;
    case JointType3::translational: sp::Translational::evaluate(g, v); break;
    case JointType3::fixed: sp::Fixed::evaluate(g, v); break;
    case JointType3::distance: sp::Distance::evaluate(g, v); break;
  }
}

// one spatial load: its generalized forces on its two bodies, into its slots of Qload
inline void System::evaluateLoad3(int l, double t, const double* q, const double* qd, Evaluation& ev,
                                  sp::Frame3* f) const {
  const SpatialModel& sm = model_.spatial;
  const LoadSlot& s = loads_[static_cast<std::size_t>(l)];
  sp::ForceView3 v;
  v.what = elements::kWantForces;
  v.t = t;
  for (int k = 0; k < 2; ++k) {
    sp::setFrame3(f[k], s.body[k], q, qd);
    v.f[k] = &f[k];
    v.Q[k] = s.body[k] == kGround ? nullptr : ev.Qload.data() + 2 * kV * l + kV * k;
  }
  withLoad(sm, sm.loads[static_cast<std::size_t>(l)], t, [&](auto type, const auto& data) { decltype(type)::evaluate(data, v); });
}

// Q of the bodies [b0, b1): gravity, the gyroscopic term -w' x (J w'), what is applied from
// outside (its torque given in global axes, so turned into body axes here, at this q: a torque
// that stays fixed in space while the body turns), then its load slots in model order
void System::gatherForces3(int b0, int b1, const double* q, const double* qd, Evaluation& ev) const {
  const Vec3 g = model_.spatial.gravity;
  for (int b = b0; b < b1; ++b) {
    double* Q = ev.Q.data() + kV * b;
    const double m = mass_[b];
    const double* A = applied_.data() + kV * b;
    Vec3 gyro = Vec3::Zero();
    if (qd) {
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(inertia_.data() + 9 * b);
      const Vec3 wb(qd[kV * b + 3], qd[kV * b + 4], qd[kV * b + 5]);
      gyro = -wb.cross(J * wb);
    }
    Vec3 tau(A[3], A[4], A[5]);  // zero (no controller): nothing to turn, the sum below as it was
    if (tau[0] != 0.0 || tau[1] != 0.0 || tau[2] != 0.0) tau = appliedTorqueInBody(q, b);
    for (int k = 0; k < 3; ++k) {
      Q[k] = m * g[k] + A[k];
      Q[3 + k] = gyro[k] + tau[k];
    }
    for (int k = slot0_[b]; k < slot0_[b + 1]; ++k) {
      const double* Ql = ev.Qload.data() + slots_[k];
      for (int i = 0; i < kV; ++i) Q[i] += Ql[i];
    }
  }
}

void System::evaluateSpatial(double t, const double* q, const double* qd, unsigned what, Evaluation& ev) const {
  const int nj = numJoints();
  const int nl = static_cast<int>(loads_.size());
  const bool forces = (what & kForces) != 0;
  // as the planar evaluation: each element writes its own rows and blocks, each load its own
  // slots, each body its own Q (from the slots, after every load): threads split them
  // statically, by group when there are groups, and every sum runs in the order it does on one
  // thread, so the results are the same bits on any number of threads
  if (threads_ > 1 && nj >= kParallelMin && !groups_.empty()) {
    const int ng = static_cast<int>(groups_.size());
#pragma omp parallel num_threads(threads_)
    {
      FramePair fp;
      sp::Frame3* f = fp.f;
#pragma omp for schedule(static)
      for (int gi = 0; gi < ng; ++gi) {
        const Group& gr = groups_[gi];
        for (int j : gr.joints) evaluateJoint3(j, t, q, qd, what, ev, f);
        if (forces)
          for (int l : gr.loads) evaluateLoad3(l, t, q, qd, ev, f);
      }
      if (forces) {
#pragma omp for schedule(static)
        for (int gi = 0; gi < ng; ++gi)
          for (int b : groups_[gi].bodies) gatherForces3(b, b + 1, q, qd, ev);
      }
    }
  } else if (threads_ > 1 && nj >= kParallelMin) {
#pragma omp parallel num_threads(threads_)
    {
      FramePair fp;
      sp::Frame3* f = fp.f;
#pragma omp for schedule(static) nowait
      for (int j = 0; j < nj; ++j) evaluateJoint3(j, t, q, qd, what, ev, f);
      if (forces) {
#pragma omp for schedule(static)
        for (int l = 0; l < nl; ++l) evaluateLoad3(l, t, q, qd, ev, f);
#pragma omp for schedule(static)
        for (int b = 0; b < nb_; ++b) gatherForces3(b, b + 1, q, qd, ev);
      }
    }
  } else {
    FramePair fp;
    sp::Frame3* f = fp.f;
    for (int j = 0; j < nj; ++j) evaluateJoint3(j, t, q, qd, what, ev, f);
    if (forces) {
      for (int l = 0; l < nl; ++l) evaluateLoad3(l, t, q, qd, ev, f);
      gatherForces3(0, nb_, q, qd, ev);
    }
  }
  if (!removed_.empty()) maskRemovedRows(what, ev);
}

void System::loadJacobiansSpatial(double t, const double* q, const double* qd, double* K, double* D) const {
  const SpatialModel& sm = model_.spatial;
  constexpr int kN = 2 * kV;  // a load's two bodies' velocities
  for (std::size_t l = 0; l < loads_.size(); ++l) {
    const LoadSlot& s = loads_[l];
    double* Kl = K + kN * kN * l;
    double* Dl = D + kN * kN * l;
    std::fill(Kl, Kl + kN * kN, 0.0);
    std::fill(Dl, Dl + kN * kN, 0.0);
    // the two bodies' states, copied: each is moved alone, the load evaluated at its copies
    double qb[2][kQ] = {}, vb[2][kV] = {};
    for (int k = 0; k < 2; ++k) {
      if (s.body[k] == kGround) continue;
      std::copy(q + kQ * s.body[k], q + kQ * (s.body[k] + 1), qb[k]);
      if (qd) std::copy(qd + kV * s.body[k], qd + kV * (s.body[k] + 1), vb[k]);
    }
    const auto generalized = [&](double* out) {  // the load's Q on its two bodies (12 values)
      sp::Frame3 f[2];
      sp::ForceView3 v;
      v.what = elements::kWantForces;
      v.t = t;
      std::fill(out, out + kN, 0.0);
      for (int k = 0; k < 2; ++k) {
        sp::setFrame3(f[k], s.body[k] == kGround ? kGround : 0, qb[k], vb[k]);
        v.f[k] = &f[k];
        v.Q[k] = s.body[k] == kGround ? nullptr : out + kV * k;
      }
      withLoad(sm, sm.loads[l], t, [&](auto type, const auto& data) { decltype(type)::evaluate(data, v); });
    };
    // only along what the type's Q depends on (forces.hpp: kMovesWith, kRatesWith): the other
    // columns would be exact zeros
    unsigned moves = 0, rates = 0;
    bool affine = false;
    withLoad(sm, sm.loads[l], t, [&](auto type, const auto&) {
      moves = decltype(type)::kMovesWith;
      rates = decltype(type)::kRatesWith;
      affine = decltype(type)::kAffineInRates;
    });
    double plus[kN], minus[kN], at[kN];
    bool have_at = false;  // Q at the state itself (for the one-sided differences in v)
    for (int c = 0; c < kN; ++c) {
      const int k = c / kV, i = c % kV;
      if (s.body[k] == kGround) continue;
      const unsigned part = i < 3 ? sp::kTranslation : sp::kRotation;
      // along the retraction: a step of a translation relative to the position's size, of a
      // rotation 1e-6 rad
      if (moves & part) {
        const double hq = i < 3 ? 1e-6 * std::max(1.0, std::abs(qb[k][i])) : 1e-6;
        double keep[kQ], dq[kV] = {};
        std::copy(qb[k], qb[k] + kQ, keep);
        for (const double sign : {1.0, -1.0}) {
          dq[i] = sign * hq;
          sp::retract(keep, dq, qb[k]);
          generalized(sign > 0.0 ? plus : minus);
        }
        std::copy(keep, keep + kQ, qb[k]);
        for (int r = 0; r < kN; ++r) Kl[kN * r + c] = (plus[r] - minus[r]) / (2.0 * hq);
      }
      if (!(rates & part)) continue;
      const double v0 = vb[k][i];
      if (affine) {  // Q affine in v: one difference of a step of the velocity's size, exact but for rounding
        if (!have_at) generalized(at), have_at = true;
        const double hv = std::max(1.0, std::abs(v0));
        vb[k][i] = v0 + hv;
        generalized(plus);
        vb[k][i] = v0;
        for (int r = 0; r < kN; ++r) Dl[kN * r + c] = (plus[r] - at[r]) / hv;
        continue;
      }
      const double hv = 1e-6 * std::max(1.0, std::abs(v0));
      vb[k][i] = v0 + hv;
      generalized(plus);
      vb[k][i] = v0 - hv;
      generalized(minus);
      vb[k][i] = v0;
      for (int r = 0; r < kN; ++r) Dl[kN * r + c] = (plus[r] - minus[r]) / (2.0 * hv);
    }
  }
}

double System::kineticEnergySpatial(const double* qd) const {
  double e = 0.0;
  for (int b = 0; b < nb_; ++b) {
    const double* v = qd + kV * b;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(inertia_.data() + 9 * b);
    const Vec3 wb(v[3], v[4], v[5]);
    e += 0.5 * (mass_[b] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + wb.dot(J * wb));
  }
  return e;
}

double System::potentialEnergySpatial(double t, const double* q) const {
  const SpatialModel& sm = model_.spatial;
  double e = 0.0;
  for (int b = 0; b < nb_; ++b)
    e -= mass_[b] * (sm.gravity[0] * q[kQ * b] + sm.gravity[1] * q[kQ * b + 1] + sm.gravity[2] * q[kQ * b + 2]);
  sp::Frame3 f[2];
  for (std::size_t l = 0; l < loads_.size(); ++l) {
    for (int k = 0; k < 2; ++k) sp::setFrame3(f[k], loads_[l].body[k], q, nullptr);
    const sp::Frame3* fp[2] = {&f[0], &f[1]};
    withLoad(sm, sm.loads[l], t, [&](auto type, const auto& data) { e += decltype(type)::potential(data, fp); });
  }
  return e;
}

void System::loadPowerSpatial(double t, const double* q, const double* qd, double& dissipated, double& input) const {
  const SpatialModel& sm = model_.spatial;
  dissipated = input = 0.0;
  sp::Frame3 f[2];
  for (std::size_t l = 0; l < loads_.size(); ++l) {
    for (int k = 0; k < 2; ++k) sp::setFrame3(f[k], loads_[l].body[k], q, qd);
    const sp::Frame3* fp[2] = {&f[0], &f[1]};
    withLoad(sm, sm.loads[l], t, [&](auto type, const auto& data) {
      double d = 0.0, in = 0.0;
      decltype(type)::power(data, fp, d, in);
      dissipated += d;
      input += in;
    });
  }
  // the applied forces' power: F . r' + tau . w, w = A w' in global axes as tau is
  for (int b = 0; b < nb_; ++b) {
    const double* A = applied_.data() + kV * b;
    if (A[0] == 0.0 && A[1] == 0.0 && A[2] == 0.0 && A[3] == 0.0 && A[4] == 0.0 && A[5] == 0.0) continue;
    const double* v = qd + kV * b;
    const Vec3 tau = appliedTorqueInBody(q, b);
    input += A[0] * v[0] + A[1] * v[1] + A[2] * v[2] + tau[0] * v[3] + tau[1] * v[4] + tau[2] * v[5];
  }
}

Vec3 System::appliedTorqueInBody(const double* q, int b) const {
  const double* A = applied_.data() + kV * b;
  const double* p = q + kQ * b + 3;
  return sp::rotationMatrix(Quat(p[0], p[1], p[2], p[3])).transpose() * Vec3(A[3], A[4], A[5]);
}

bool System::uncountedWorkSpatial() const {
  const auto varies = [](const TimeFunction& f) { return !(f.isConstant() && f.value(0.0) == 0.0); };
  const auto nonconstant = [](const TimeFunction& f) { return !f.isConstant(); };
  for (const Load3& l : model_.spatial.loads) switch (l.type) {
      case LoadType3::force:
        if (l.body_frame || nonconstant(l.force[0]) || nonconstant(l.force[1]) || nonconstant(l.force[2])) return true;
        break;
      case LoadType3::torque:
        if (varies(l.torque[0]) || varies(l.torque[1]) || varies(l.torque[2])) return true;
        break;
      case LoadType3::spring_damper:
      case LoadType3::rotational_spring_damper:
        if (l.damping != 0.0 || varies(l.actuator)) return true;
        break;
    }
  for (double a : applied_)
    if (a != 0.0) return true;
  return !model_.spatial.drivers.empty();
}

}  // namespace skymbd
