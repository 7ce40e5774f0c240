#include "assembly/system.hpp"

#include "elements/registry.hpp"
#include "elements/types.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#if SKYMBD_HAVE_LIBMVEC
#include <immintrin.h>
// glibc's libmvec, x86-64 vector ABI 'b' (SSE2, 2 lanes) and 'd' (AVX2, 4 lanes), at most 4
// ulp from the exact value (3.5 measured for either, against long double, 4 10^6 angles)
extern "C" __m128d _ZGVbN2v_sin(__m128d);
extern "C" __m128d _ZGVbN2v_cos(__m128d);
extern "C" __attribute__((target("avx2"))) __m256d _ZGVdN4v_sin(__m256d);
extern "C" __attribute__((target("avx2"))) __m256d _ZGVdN4v_cos(__m256d);
#endif

namespace skymbd {

namespace {
constexpr int kC = elements::kBodyCoords;  // coordinates per body
constexpr int kLoadSlot = 2 * kC;          // a load's Q on its (up to) two bodies
}  // namespace

using elements::Frame;
using elements::frameOf;

System::System(Model model_in) : model_(std::move(model_in)) {
  const Model& model = model_;
  if (model.dimension == 3) {
    layoutSpatial();
    return;
  }
  model_.validate();           // first: complete() reads the bodies the elements name
  elements::complete(model_);  // the defaults a model file's reader fills in, for a model built in code
  elements::validate(model_);
  nb_ = static_cast<int>(model.bodies.size());
  const int nj = model.numConstraintElements();
  row0_.assign(static_cast<std::size_t>(nj) + 1, 0);
  end0_.assign(static_cast<std::size_t>(nj) + 1, 0);
  elems_.resize(static_cast<std::size_t>(nj));
  for (int j = 0; j < nj; ++j) {
    Element& el = elems_[j];
    el.data = elements::constraintElement(model, j);
    const elements::ConstraintTypeInfo& type = elements::constraintType(model, j);
    el.kind = elements::constraintKind(el.data);
    const int rows = type.rows;
    el.nbody = model.constraintBodies(j, el.body);
    row0_[j + 1] = row0_[j] + rows;
    for (int e = 0; e < el.nbody; ++e) {
      const int b = el.body[e];
      el.jac[e] = kNoJac;
      if (b == kGround) continue;
      if (jac_size_ + static_cast<std::size_t>(kC * rows) >= kNoJac)
        throw std::invalid_argument("model too large: a Jacobian of 2^32 entries or more");
      el.jac[e] = static_cast<std::uint32_t>(jac_size_);
      ends_.push_back({j, static_cast<std::int16_t>(e), static_cast<std::int16_t>(rows), b,
                       static_cast<std::uint32_t>(jac_size_)});
      jac_size_ += static_cast<std::size_t>(kC * rows);
    }
    for (int e = el.nbody; e < elements::kMaxElementBodies; ++e) el.body[e] = kGround, el.jac[e] = kNoJac;
    end0_[j + 1] = static_cast<int>(ends_.size());
  }
  nc_ = row0_[nj];
  ends_.shrink_to_fit();  // grown one by one: up to half of it spare (24 MB at 10^6 links)
  layoutBodyEnds();
  for (int kind = 0, n = 0; n < nj; ++kind) {
    const int begin = static_cast<int>(by_kind_.size());
    for (int j = 0; j < nj; ++j)
      if (elems_[j].kind == kind) by_kind_.push_back(j);
    n = static_cast<int>(by_kind_.size());
    if (n > begin) kind_runs_.push_back({kind, begin, n});
  }
  by_kind_.shrink_to_fit();
  // loads: two slots of 3 each; each body sums its slots in model order
  std::vector<std::vector<int>> body_slots_(static_cast<std::size_t>(nb_));
  for (std::size_t l = 0; l < model.loads.size(); ++l) {
    const Load& ld = model.loads[l];
    LoadSlot s;
    s.nbody = elements::forceType(ld.type).bodies;
    s.body[0] = ld.body;
    s.body[1] = s.nbody == 2 ? ld.body_j : kGround;
    for (int k = 0; k < s.nbody; ++k)
      if (s.body[k] != kGround) body_slots_[s.body[k]].push_back(static_cast<int>(kLoadSlot * l + kC * k));
    loads_.push_back(s);
  }
  slot0_.assign(1, 0);
  for (const auto& sl : body_slots_) {
    slots_.insert(slots_.end(), sl.begin(), sl.end());
    slot0_.push_back(static_cast<int>(slots_.size()));
  }
  gravity_[0] = model.gravity.x();
  gravity_[1] = model.gravity.y();
  m_.resize(static_cast<std::size_t>(nq()));
  m_inv_.resize(static_cast<std::size_t>(nq()));
  for (int b = 0; b < nb_; ++b) {
    const Body& body = model.bodies[b];
    m_[kC * b] = m_[kC * b + 1] = body.mass;
    m_[kC * b + 2] = body.inertia;
    m_inv_[kC * b] = m_inv_[kC * b + 1] = 1.0 / body.mass;
    m_inv_[kC * b + 2] = 1.0 / body.inertia;
  }
}

void System::layoutBodyEnds() {
  // the ends of each body in CSR arrays (a vector per body was an allocation per body: 200 MB at
  // a million links), in model order
  body_end0_.assign(static_cast<std::size_t>(nb_) + 1, 0);
  for (const JointEnd& e : ends_) ++body_end0_[e.body + 1];
  for (int b = 0; b < nb_; ++b) body_end0_[b + 1] += body_end0_[b];
  body_ends_.resize(ends_.size());
  std::vector<int> fill(body_end0_.begin(), body_end0_.end() - 1);
  for (std::size_t k = 0; k < ends_.size(); ++k) body_ends_[fill[ends_[k].body]++] = static_cast<int>(k);
}

std::string System::jointTypeName(int j) const {
  if (dimension() == 3) return spatialTypeName(elems3_[j].kind);
  const int nj = numModelJoints();
  if (j < nj) return elements::jointType(model_.joints[j].type).name;
  return std::string(elements::driverType(model_.drivers[j - nj].type).name) + " driver";
}

int System::jointOfRow(int r) const {
  if (r < 0 || r >= nc_) throw std::out_of_range("System::jointOfRow: row out of range");
  return static_cast<int>(std::upper_bound(row0_.begin(), row0_.end(), r) - row0_.begin()) - 1;
}

void System::removeRows(const std::vector<int>& rows) {
  std::vector<int> all = removed_;
  all.insert(all.end(), rows.begin(), rows.end());
  setRemovedRows(all);
}

void System::setRemovedRows(const std::vector<int>& rows) {
  for (int r : rows)
    if (r < 0 || r >= nc_) throw std::out_of_range("System::removeRows: row out of range");
  ++rows_revision_;
  removed_ = rows;
  std::sort(removed_.begin(), removed_.end());
  removed_.erase(std::unique(removed_.begin(), removed_.end()), removed_.end());
  removed_jac_.clear();
  for (int r : removed_) {
    const int j = jointOfRow(r);
    for (const JointEnd* e = endsBegin(j); e != endsEnd(j); ++e)
      removed_jac_.push_back(e->offset + static_cast<std::size_t>(kw_ * (r - row0_[j])));
  }
}

void System::maskRemovedRows(unsigned what, Evaluation& ev) const {
  if (what & kJacobian)
    for (std::size_t o : removed_jac_) std::fill(ev.jac.data() + o, ev.jac.data() + o + kw_, 0.0);
  for (int r : removed_) {
    if (what & kPhiT) ev.Phi_t[r] = 0.0;
    if (what & kGamma) ev.gamma[r] = 0.0;
  }
}

std::string System::elementLabel(int j) const {
  return std::string(j < numModelJoints() ? "joint '" : "driver '") + jointName(j) + "'";
}

Evaluation System::makeEvaluation() const {
  Evaluation ev;
  ev.Phi.assign(static_cast<std::size_t>(nc_), 0.0);
  ev.Phi_t.assign(static_cast<std::size_t>(nc_), 0.0);
  ev.gamma.assign(static_cast<std::size_t>(nc_), 0.0);
  ev.Q.assign(static_cast<std::size_t>(nv()), 0.0);
  ev.jac.assign(jac_size_, 0.0);
  if (dimension() == 3) {  // 2 x 6 per load; no load Jacobians yet, no planar rotations
    ev.Qload.assign(12 * loads_.size(), 0.0);
    return ev;
  }
  ev.Qload.assign(kLoadSlot * loads_.size(), 0.0);
  ev.Kload.assign(kLoadSlot * kLoadSlot * loads_.size(), 0.0);
  ev.Dload.assign(kLoadSlot * kLoadSlot * loads_.size(), 0.0);
  ev.rot.assign(2 * static_cast<std::size_t>(nb_), 0.0);
  return ev;
}

void System::initialState(std::vector<double>& q, std::vector<double>& qd) const {
  if (dimension() == 3) return initialStateSpatial(q, qd);
  q.assign(static_cast<std::size_t>(nq()), 0.0);
  qd.assign(static_cast<std::size_t>(nq()), 0.0);
  for (int b = 0; b < nb_; ++b) {
    const Body& body = model_.bodies[b];
    q[kC * b] = body.position.x();
    q[kC * b + 1] = body.position.y();
    q[kC * b + 2] = body.angle;
    qd[kC * b] = body.velocity.x();
    qd[kC * b + 1] = body.velocity.y();
    qd[kC * b + 2] = body.angular_velocity;
  }
}

void System::evaluateJoint(int j, double t, const double* q, const double* qd, unsigned what, Evaluation& ev) const {
  elements::withConstraintKind(elems_[j].kind, [&](auto eval) { evaluateJointWith(eval, j, t, q, qd, what, ev); });
}

template <class Eval>
inline void System::evaluateJointWith(const Eval& eval, int j, double t, const double* q, const double* qd,
                                      unsigned what, Evaluation& ev) const {
  const Element& el = elems_[j];
  const int r0 = row0_[j];
  Frame f[elements::kMaxElementBodies] = {Frame(Frame::Uninitialized{}), Frame(Frame::Uninitialized{}),
                                          Frame(Frame::Uninitialized{})};
  elements::ConstraintView v;
  v.what = what;
  v.t = t;
  const auto end = [&](int e) {
    elements::setFrame(f[e], el.body[e], q, qd, ev.rot.data());
    v.f[e] = &f[e];
    v.J[e] = el.jac[e] == kNoJac ? nullptr : ev.jac.data() + el.jac[e];
  };
  // ends 0 and 1 always (past nbody they are the ground), so that the frames' indices are
  // constants and the compiler keeps them in registers
  end(0);
  end(1);
  if (el.nbody > 2) end(2);
  v.Phi = ev.Phi.data() + r0;
  v.Phi_t = ev.Phi_t.data() + r0;
  v.gamma = ev.gamma.data() + r0;
  eval(el.data, v);
}

void System::evaluateLoad(int l, double t, const double* q, const double* qd, unsigned what, Evaluation& ev) const {
  const LoadSlot& s = loads_[l];
  const Load& ld = model_.loads[l];
  Frame f[2] = {Frame(Frame::Uninitialized{}), Frame(Frame::Uninitialized{})};
  elements::ForceView v;
  v.what = what;
  v.t = t;
  for (int k = 0; k < 2; ++k)
    v.Q[k] = k < s.nbody && s.body[k] != kGround ? ev.Qload.data() + kLoadSlot * l + kC * k : nullptr;
  v.K = ev.Kload.data() + kLoadSlot * kLoadSlot * l;
  v.D = ev.Dload.data() + kLoadSlot * kLoadSlot * l;
  elements::evaluateForce(ld, s.body, q, qd, ev.rot.data(), f, v);
}

void System::gatherForces(int b0, int b1, Evaluation& ev) const {
  // gravity first, then the loads on b in model order, on any path and thread count
  const double gx = gravity_[0], gy = gravity_[1];
  static constexpr double kNothing[kC] = {0.0, 0.0, 0.0};  // no applied forces made (x + 0 is x)
  const bool applied = !applied_.empty();
  for (int b = b0; b < b1; ++b) {
    const double m = m_[kC * b];
    double* Q = ev.Q.data() + kC * b;
    const double* A = applied ? applied_.data() + kC * b : kNothing;
    Q[0] = m * gx + A[0];
    Q[1] = m * gy + A[1];
    Q[2] = A[2];
    for (int k = slot0_[b]; k < slot0_[b + 1]; ++k) {
      const double* Ql = ev.Qload.data() + slots_[k];
      Q[0] += Ql[0];
      Q[1] += Ql[1];
      Q[2] += Ql[2];
    }
  }
}

#if SKYMBD_HAVE_LIBMVEC
namespace {
// four bodies at a time where the CPU has AVX2 (3.2 x less time per angle than two at a time
// here: 1.44 against 4.63 ns for a cosine and a sine); a body left over takes all four lanes,
// so that every body's values come from the same function whatever the split of the bodies
// (the AVX2 functions' values differ from the SSE2 ones' in the last bit for about one angle
// in five: a machine without AVX2 gives other bits, of the same accuracy)
__attribute__((target("avx2"))) void rotationsAvx2(int b0, int b1, const double* q, double* rot) {
  int b = b0;
  for (; b + 3 < b1; b += 4) {
    const __m256d phi = _mm256_set_pd(q[kC * (b + 3) + 2], q[kC * (b + 2) + 2], q[kC * (b + 1) + 2], q[kC * b + 2]);
    const __m256d c = _ZGVdN4v_cos(phi), s = _ZGVdN4v_sin(phi);
    const __m256d lo = _mm256_unpacklo_pd(c, s), hi = _mm256_unpackhi_pd(c, s);  // (c0 s0 c2 s2), (c1 s1 c3 s3)
    _mm256_storeu_pd(rot + 2 * b, _mm256_permute2f128_pd(lo, hi, 0x20));
    _mm256_storeu_pd(rot + 2 * b + 4, _mm256_permute2f128_pd(lo, hi, 0x31));
  }
  for (; b < b1; ++b) {
    const __m256d phi = _mm256_set1_pd(q[kC * b + 2]);
    const __m256d cs = _mm256_unpacklo_pd(_ZGVdN4v_cos(phi), _ZGVdN4v_sin(phi));
    _mm_storeu_pd(rot + 2 * b, _mm256_castpd256_pd128(cs));
  }
}
bool haveAvx2() {
  // (glibc's AVX2 functions need FMA too: without it they are two calls of the SSE2 ones)
  static const bool avx2 =
      (__builtin_cpu_init(), __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"));
  return avx2;
}
}  // namespace
#endif

void System::rotations(int b0, int b1, const double* q, double* rot) {
#if SKYMBD_HAVE_LIBMVEC
  if (haveAvx2()) {
    rotationsAvx2(b0, b1, q, rot);
    return;
  }
  // two bodies at a time by glibc's vector functions; a body left over takes both lanes. Each
  // lane is computed on its own, so a body's values do not depend on its neighbour (nor on the
  // threads' split of the bodies)
  int b = b0;
  for (; b + 1 < b1; b += 2) {
    const __m128d phi = _mm_set_pd(q[kC * (b + 1) + 2], q[kC * b + 2]);
    const __m128d c = _ZGVbN2v_cos(phi), s = _ZGVbN2v_sin(phi);
    _mm_storeu_pd(rot + 2 * b, _mm_unpacklo_pd(c, s));
    _mm_storeu_pd(rot + 2 * b + 2, _mm_unpackhi_pd(c, s));
  }
  if (b < b1) {
    const __m128d phi = _mm_set1_pd(q[kC * b + 2]);
    _mm_storeu_pd(rot + 2 * b, _mm_unpacklo_pd(_ZGVbN2v_cos(phi), _ZGVbN2v_sin(phi)));
  }
#else
  for (int b = b0; b < b1; ++b) {
    const double phi = q[kC * b + 2];
    rot[2 * b] = std::cos(phi);
    rot[2 * b + 1] = std::sin(phi);
  }
#endif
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
    // an element goes with the group of its first body that is not the ground
    auto groupOf = [&](const int* bodies, int n_bodies) {
      for (int k = 0; k < n_bodies; ++k)
        if (bodies[k] != kGround) return body_group[bodies[k]];
      return 0;
    };
    // (a spatial model's elements are in elems3_, grouped the same way)
    for (int j = 0; j < numJoints(); ++j) {
      const bool spatial = kw_ != kC;
      groups[spatial ? groupOf(elems3_[j].body, 2) : groupOf(elems_[j].body, elems_[j].nbody)].joints.push_back(j);
    }
    for (std::size_t l = 0; l < loads_.size(); ++l)
      groups[groupOf(loads_[l].body, loads_[l].nbody)].loads.push_back(static_cast<int>(l));
  }
  threads_ = n < 1 ? 1 : n;
  groups_ = std::move(groups);
}

void System::evaluate(double t, const double* q, const double* qd, unsigned what, Evaluation& ev) const {
  if (kw_ != kC) evaluateSpatial(t, q, qd, what, ev);
  else evaluatePlanar(t, q, qd, what, ev);
}

// (a function of its own: with the spatial branch in it, GCC stopped inlining the planar
// elements' evaluation into the loop over kinds, +6 % of an acceleration analysis' instructions)
void System::evaluatePlanar(double t, const double* q, const double* qd, unsigned what, Evaluation& ev) const {
  const int nj = numJoints();
  const int nl = static_cast<int>(loads_.size());
  // each element writes its own rows, blocks and load slots only, each body its own Q (summed
  // from the slots after every load is done): threads split them statically (by group when there
  // are groups). The branch is in C++, not an OpenMP if clause: that still enters the runtime on
  // every call
  if (threads_ > 1 && nj >= kParallelMin && !groups_.empty()) {
    const int ng = static_cast<int>(groups_.size());
#pragma omp parallel num_threads(threads_)
    {
      // every body's rotation before any element (an element may reach a body of another group)
#pragma omp for schedule(static)
      for (int g = 0; g < ng; ++g)
        for (int b : groups_[g].bodies) rotations(b, b + 1, q, ev.rot.data());
#pragma omp for schedule(static)
      for (int g = 0; g < ng; ++g) {
        const Group& gr = groups_[g];
        for (int j : gr.joints) evaluateJoint(j, t, q, qd, what, ev);
        if (what & (kForces | kForceJacobians))
          for (int l : gr.loads) evaluateLoad(l, t, q, qd, what, ev);
      }
      if (what & kForces) {
#pragma omp for schedule(static)
        for (int g = 0; g < ng; ++g)
          for (int b : groups_[g].bodies) gatherForces(b, b + 1, ev);
      }
    }
    if (!removed_.empty()) maskRemovedRows(what, ev);
    return;
  }
  if (threads_ > 1 && nj >= kParallelMin) {
#pragma omp parallel num_threads(threads_)
    {
      // bodies four at a time: the vector functions take four angles (AVX2) or two at a time
#pragma omp for schedule(static)
      for (int p = 0; p < (nb_ + 3) / 4; ++p) rotations(4 * p, std::min(4 * p + 4, nb_), q, ev.rot.data());
#pragma omp for schedule(static)
      for (int j = 0; j < nj; ++j) evaluateJoint(j, t, q, qd, what, ev);
    }
  } else {
    rotations(0, nb_, q, ev.rot.data());
    // kind by kind: one dispatch per kind, not per element
    for (const KindRun& run : kind_runs_)
      elements::withConstraintKind(run.kind, [&](auto eval) {
        for (int k = run.begin; k < run.end; ++k) evaluateJointWith(eval, by_kind_[k], t, q, qd, what, ev);
      });
  }
  if (!removed_.empty()) maskRemovedRows(what, ev);
  if (what & (kForces | kForceJacobians))
    for (int l = 0; l < nl; ++l) evaluateLoad(l, t, q, qd, what, ev);
  if (what & kForces)
    gatherForces(0, nb_, ev);
}

namespace {
// A spatial block of `rows` rows against 6 velocities, its translational columns as
// jointPointRows says (P = 3: rows 0..2 a point's, +-I, the others zero; 0: all zero; -1: any).
// The known zeros are skipped and the remaining terms summed in the order of the general loop,
// so the sums are the same bits (up to the sign of a zero).
// y(r) += J(r, :) . x
template <int P>
inline void addJx6(const double* __restrict J, const double* __restrict x, double* __restrict y, int rows) {
  const double x0 = x[0], x1 = x[1], x2 = x[2], x3 = x[3], x4 = x[4], x5 = x[5];
  for (int r = 0; r < rows; ++r, J += 6) {
    if constexpr (P < 0) y[r] += J[0] * x0 + J[1] * x1 + J[2] * x2 + J[3] * x3 + J[4] * x4 + J[5] * x5;
    else if (r < P) y[r] += J[r] * x[r] + J[3] * x3 + J[4] * x4 + J[5] * x5;
    else y[r] += J[3] * x3 + J[4] * x4 + J[5] * x5;
  }
}
// y += J^T l
template <int P>
inline void addJty6(const double* __restrict J, const double* __restrict l, double* __restrict y, int rows) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0, s4 = 0.0, s5 = 0.0;
  if constexpr (P == 3) s0 = J[0] * l[0], s1 = J[7] * l[1], s2 = J[14] * l[2];
  for (int r = 0; r < rows; ++r) {
    const double* Jr = J + 6 * r;
    const double lr = l[r];
    if constexpr (P < 0) s0 += Jr[0] * lr, s1 += Jr[1] * lr, s2 += Jr[2] * lr;
    s3 += Jr[3] * lr, s4 += Jr[4] * lr, s5 += Jr[5] * lr;
  }
  y[0] += s0, y[1] += s1, y[2] += s2, y[3] += s3, y[4] += s4, y[5] += s5;
}
}  // namespace

void System::multiplyJacobian(const Evaluation& ev, const double* x, double* y) const {
  std::fill(y, y + nc_, 0.0);
  if (kw_ != kC) {
    for (const JointEnd& e : ends_) {
      const double* J = ev.jac.data() + e.offset;
      const double* xb = x + 6 * e.body;
      double* yr = y + row0_[e.joint];
      switch (jointPointRows(e.joint)) {
        case 3: addJx6<3>(J, xb, yr, e.rows); break;
        case 0: addJx6<0>(J, xb, yr, e.rows); break;
        default: addJx6<-1>(J, xb, yr, e.rows); break;
      }
    }
    return;
  }
  for (const JointEnd& e : ends_) {
    const double* J = ev.jac.data() + e.offset;
    const double* xb = x + kC * e.body;
    double* yr = y + row0_[e.joint];
    for (int r = 0; r < e.rows; ++r) yr[r] += J[kC * r] * xb[0] + J[kC * r + 1] * xb[1] + J[kC * r + 2] * xb[2];
  }
}

void System::addJacobianTranspose(const Evaluation& ev, const double* lambda, double* y) const {
  if (kw_ != kC) {
    for (const JointEnd& e : ends_) {
      const double* J = ev.jac.data() + e.offset;
      const double* lr = lambda + row0_[e.joint];
      double* yb = y + 6 * e.body;
      switch (jointPointRows(e.joint)) {
        case 3: addJty6<3>(J, lr, yb, e.rows); break;
        case 0: addJty6<0>(J, lr, yb, e.rows); break;
        default: addJty6<-1>(J, lr, yb, e.rows); break;
      }
    }
    return;
  }
  for (const JointEnd& e : ends_) {
    const double* J = ev.jac.data() + e.offset;
    const double* lr = lambda + row0_[e.joint];
    double* yb = y + kC * e.body;
    for (int r = 0; r < e.rows; ++r) {
      yb[0] += J[kC * r] * lr[r];
      yb[1] += J[kC * r + 1] * lr[r];
      yb[2] += J[kC * r + 2] * lr[r];
    }
  }
}

double System::maxViolation(const Evaluation& ev, int* worst_joint, bool skip_removed) const {
  double worst = 0.0;
  int wj = -1;
  const bool skip = skip_removed && !removed_.empty();
  for (int j = 0; j < numJoints(); ++j)
    for (int r = row0_[j]; r < row0_[j + 1]; ++r) {
      if (skip && rowRemoved(r)) continue;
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
  if (dimension() == 3) return kineticEnergySpatial(qd);
  double e = 0.0;
  for (int b = 0; b < nb_; ++b) {
    const double* v = qd + kC * b;
    e += 0.5 * (m_[kC * b] * (v[0] * v[0] + v[1] * v[1]) + m_[kC * b + 2] * v[2] * v[2]);
  }
  return e;
}

double System::potentialEnergy(double t, const double* q) const {
  if (dimension() == 3) return potentialEnergySpatial(t, q);
  double e = 0.0;
  for (int b = 0; b < nb_; ++b) e -= m_[kC * b] * (model_.gravity.x() * q[kC * b] + model_.gravity.y() * q[kC * b + 1]);
  for (std::size_t l = 0; l < loads_.size(); ++l) {
    const Frame f[2] = {frameOf(loads_[l].body[0], q, nullptr), frameOf(loads_[l].body[1], q, nullptr)};
    const Frame* fp[2] = {&f[0], &f[1]};
    e += elements::forceType(model_.loads[l].type).potential(model_.loads[l], fp, t);
  }
  return e;
}

double System::energy(double t, const double* q, const double* qd) const {
  return kineticEnergy(qd) + potentialEnergy(t, q);
}

void System::loadPower(double t, const double* q, const double* qd, double& dissipated, double& input) const {
  if (dimension() == 3) return loadPowerSpatial(t, q, qd, dissipated, input);
  dissipated = input = 0.0;
  for (std::size_t l = 0; l < loads_.size(); ++l) {
    const Frame f[2] = {frameOf(loads_[l].body[0], q, qd), frameOf(loads_[l].body[1], q, qd)};
    const Frame* fp[2] = {&f[0], &f[1]};
    double d = 0.0, in = 0.0;
    elements::forceType(model_.loads[l].type).power(model_.loads[l], fp, t, d, in);
    dissipated += d;
    input += in;
  }
  for (std::size_t i = 0; i < applied_.size(); ++i) input += applied_[i] * qd[i];
}

bool System::hasUncountedWork() const {
  if (dimension() == 3) return uncountedWorkSpatial();
  for (const Load& l : model_.loads)
    if (elements::forceType(l.type).uncountedWork(l)) return true;
  for (double a : applied_)
    if (a != 0.0) return true;
  return !model_.drivers.empty();
}

}  // namespace skymbd
