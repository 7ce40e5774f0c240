// The assembled system: Phi, Phi_q (a dense 3-column block per element–body pair), Phi_t,
// gamma and Q at a state (t, q, qd), from the elements of src/elements (their contract:
// elements/element.hpp). Layout (rows, block offsets, incidence, force slots) is computed once
// when the System is built; evaluate() writes into an Evaluation sized once, allocating nothing.
//
// Coordinates: q = (x_b, y_b, phi_b) for every body b in model order (ground excluded), and the
// velocities the same. A spatial model (Model::dimension 3; issue 14) has q_b = (r, p): 7
// positions (the centre of mass and a unit quaternion) and v_b = (r', w' in body axes): 6
// velocities, the width of its Jacobian blocks (src/elements/spatial/frame.hpp); nq() counts
// positions, nv() velocities (equal for planar models). The linear solvers, the analyses, the
// integrators (explicit, generalized-alpha and bdf) take both.
// Rows: the constraint equations of every constraint element — the joints in model order, then
// the drivers. "Joint" below means a constraint element (numJoints() counts the drivers too).
#pragma once

#include "elements/element.hpp"
#include "model/model.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace skymbd {

namespace elements::spatial {
struct Frame3;
}

/// One end of a joint that is not the ground: its Jacobian block Phi_q^{joint, body}.
struct JointEnd {  // 16 bytes (2 10^6 of them at 10^6 links)
  int joint = 0;
  std::int16_t end = 0;     ///< index among the element's bodies (0 body_i, 1 body_j, 2 the carrier)
  std::int16_t rows = 0;    ///< the element's rows (at most 6)
  int body = 0;
  std::uint32_t offset = 0; ///< rows x bodyWidth() block, row-major, in Evaluation::jac (below 2^32: System refuses more)
};

/// Values at one state; buffers sized by System::makeEvaluation().
struct Evaluation {
  std::vector<double> Phi;    ///< (nc) constraint violation
  std::vector<double> Phi_t;  ///< (nc) partial time derivative (drivers; zero for passive joints)
  std::vector<double> gamma;  ///< (nc) acceleration right-hand side, Phi_q qdd = gamma
  std::vector<double> Q;      ///< (nq) generalised applied forces
  std::vector<double> jac;    ///< all Phi_q blocks, see JointEnd::offset
  std::vector<double> Qload;  ///< (6 per load) each load's Q on its body_i, body_j (before the sum into Q)
  std::vector<double> Kload;  ///< (36 per load) dQ/dq of each load over (body_i, body_j), with kForceJacobians
  std::vector<double> Dload;  ///< (36 per load) dQ/dqd of each load
  std::vector<double> rot;    ///< (2 per body) cos, sin of each body's angle, written first by evaluate()
};

class System {
 public:
  explicit System(Model model);
  // the layout points into model_: a copy or a move would point into another System's model
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  const Model& model() const { return model_; }
  int numBodies() const { return nb_; }
  /// 2 (planar) or 3 (spatial).
  int dimension() const { return model_.dimension; }
  /// Position coordinates: 3 per body (x, y, phi), spatial 7 (r, quaternion).
  int nq() const { return kq_ * nb_; }
  /// Velocity coordinates (and of qdd, Q, the solvers' x): 3 per body, spatial 6 (r', w').
  int nv() const { return kw_ * nb_; }
  /// Velocity coordinates per body: the width of a Jacobian block (3 or 6).
  int bodyWidth() const { return kw_; }
  /// Position coordinates per body (3 or 7).
  int bodyPositionWidth() const { return kq_; }
  int nc() const { return nc_; }
  /// Constraint elements: joints, then drivers.
  int numJoints() const { return static_cast<int>(row0_.size()) - 1; }
  int numModelJoints() const {
    return static_cast<int>(model_.dimension == 3 ? model_.spatial.joints.size() : model_.joints.size());
  }
  /// Name and type name of constraint element j (a joint, or a driver past the joints).
  const std::string& jointName(int j) const { return model_.constraintName(j); }
  std::string jointTypeName(int j) const;
  /// "joint 'name'" or "driver 'name'", for messages.
  std::string elementLabel(int j) const;
  /// First row of joint j; rowStart(numJoints()) == nc.
  int rowStart(int j) const { return row0_[j]; }
  int jointRows(int j) const { return row0_[j + 1] - row0_[j]; }
  /// Spatial models: the structure of constraint element j's translational Jacobian columns, its
  /// type's kPointRows (elements/spatial/joints.hpp: 3 when rows 0..2 are a point's, +I for
  /// body i and -I for body j, and the other rows zero; 0 when every row's are zero); -1
  /// (general) for the other types and for planar models.
  int jointPointRows(int j) const { return point_rows_.empty() ? -1 : point_rows_[static_cast<std::size_t>(j)]; }
  /// Non-ground ends of joint j (0, 1 or 2 entries, in order i then j).
  const JointEnd* endsBegin(int j) const { return ends_.data() + end0_[j]; }
  const JointEnd* endsEnd(int j) const { return ends_.data() + end0_[j + 1]; }
  const std::vector<JointEnd>& ends() const { return ends_; }
  /// Indices into ends() of every block that touches body b.
  std::span<const int> bodyEnds(int b) const {
    return {body_ends_.data() + body_end0_[b], static_cast<std::size_t>(body_end0_[b + 1] - body_end0_[b])};
  }
  std::size_t jacSize() const { return jac_size_; }
  /// Constraint element owning row r.
  int jointOfRow(int r) const;

  /// Removes constraint rows found redundant (analysis/redundancy.hpp): from then on evaluate()
  /// writes zero Jacobian rows, Phi_t and gamma for them, so the solvers (which read
  /// removedRows() in analyze(): call this first) put an identity row in their place and their
  /// multipliers are 0. Phi keeps the true value, so the residuals still check that the rows
  /// removed hold. Rows already removed stay removed; rows are model rows in [0, nc).
  void removeRows(const std::vector<int>& rows);
  /// Replaces the set of removed rows (empty: none), e.g. to test rows with and without.
  void setRemovedRows(const std::vector<int>& rows);
  /// The removed rows, ascending.
  const std::vector<int>& removedRows() const { return removed_; }
  /// Changes with every removeRows() and setRemovedRows(): the Jacobian evaluate() writes at a
  /// given q is the same while it stays.
  std::uint64_t rowsRevision() const { return rows_revision_; }
  bool rowRemoved(int r) const { return !removed_.empty() && std::binary_search(removed_.begin(), removed_.end(), r); }

  /// Spatial: the mass of body b, its inertia J about the centre of mass in body axes and J^-1
  /// (9 values each, row-major): M_b = diag(m I, J), constant.
  double bodyMass(int b) const { return mass_[b]; }
  const double* inertia(int b) const { return inertia_.data() + 9 * b; }
  const double* inertiaInverse(int b) const { return inertia_inv_.data() + 9 * b; }
  /// q (+) dq: the positions moved by a correction of nv() values (planar: q + dq; spatial: r +
  /// dr and p (x) exp(dtheta / 2) per body, so that every quaternion stays unit).
  void retract(double* q, const double* dq) const;
  /// q-dot at (q, v): planar v itself; spatial r' and p-dot = p (x) (0, w') / 2 per body.
  void positionRate(const double* q, const double* v, double* qdot) const;
  /// Spatial: every quaternion of q made unit (planar: nothing).
  void normalizeOrientations(double* q) const;

  /// Diagonal of M (nv): planar (m, m, I) per body, spatial (m, m, m, Jxx, Jyy, Jzz).
  const std::vector<double>& massDiag() const { return m_; }
  /// Diagonal of M^-1 (STEP 0), (nq): planar models only (empty for spatial ones).
  const std::vector<double>& massInvDiag() const { return m_inv_; }
  /// M^-1 per body, as the solvers' kernels take it: planar the diagonal (3 values per body,
  /// massInvDiag()), spatial 12 values per body: 1/m three times, then J^-1 row-major.
  const std::vector<double>& massInverse() const { return kw_ == 3 ? m_inv_ : minv_blocks_; }
  /// Values per body in massInverse(): 3 or 12.
  int massInverseWidth() const { return kw_ == 3 ? 3 : 12; }
  /// out = M v (nv values each; out must not alias v).
  void multiplyMass(const double* v, double* out) const;
  /// out = M^-1 v (nv values each; out must not alias v).
  void multiplyMassInverse(const double* v, double* out) const;
  /// The force elements (loads) and the bodies each acts on (k = 0, 1; kGround where it has no
  /// second body, or acts on the ground).
  int numLoads() const { return static_cast<int>(loads_.size()); }
  int loadBody(int l, int k) const { return loads_[l].body[k]; }
  /// Spatial: each load's stiffness and damping, dQ_l/d(dq) along retract and dQ_l/dv at
  /// (t, q, qd) (qd nullptr: at rest), by differences of that load alone (K central, D one-sided
  /// of a unit step where Q is affine in v; along what its type declares Q depends on, the
  /// other entries zero: elements/spatial/forces.hpp): 144 values each in K and D, row-major
  /// 12 x 12 over (loadBody(l, 0)'s 6 velocities, loadBody(l, 1)'s 6), zero for the ground's.
  /// The implicit methods' Newton matrix takes them (the spatial loads have no analytic
  /// Jacobians); allocates nothing.
  void loadJacobiansSpatial(double t, const double* q, const double* qd, double* K, double* D) const;
  /// The tangent difference dq (nv) with q0 (+) dq = q (retract): planar q - q0; spatial r - r0
  /// and the body-axis rotation vector 2 log(p0* (x) p) per body (|angle| <= pi).
  void positionDifference(const double* q, const double* q0, double* dq) const;

  /// Threads evaluate() may use (OpenMP, over joints and bodies; 1 = serial, the default).
  /// body_group (empty, or a group index >= 0 per body, e.g. a partition's subsystems): then
  /// evaluate() hands out whole groups in a static schedule, a joint going with the group of its
  /// first non-ground body and a load with its body's, so that thread t writes the blocks of the
  /// groups a static OpenMP loop over the groups gives it: the subsystems the partitioned
  /// solver's thread t factorises next, from its own cache. Results do not depend on either.
  void setThreads(int n, const std::vector<int>& body_group = {});
  int threads() const { return threads_; }

  Evaluation makeEvaluation() const;
  /// Initial q and qd from the model.
  void initialState(std::vector<double>& q, std::vector<double>& qd) const;

  enum What : unsigned {
    kPhi = elements::kWantPhi,
    kJacobian = elements::kWantJacobian,
    kPhiT = elements::kWantPhiT,
    kGamma = elements::kWantGamma,
    kForces = elements::kWantForces,
    kForceJacobians = elements::kWantForceJacobians,  ///< Kload, Dload of each load
    kAll = 31,                                        ///< everything but kForceJacobians
  };
  /// Evaluates the requested quantities at (t, q, qd). Allocates nothing.
  void evaluate(double t, const double* q, const double* qd, unsigned what, Evaluation& ev) const;

  /// y = Phi_q x   (x: nv, y: nc).
  void multiplyJacobian(const Evaluation& ev, const double* x, double* y) const;
  /// y += Phi_q^T lambda   (lambda: nc, y: nv).
  void addJacobianTranspose(const Evaluation& ev, const double* lambda, double* y) const;
  /// Largest |Phi| and the joint where it is; skip_removed: over the rows not removed only.
  double maxViolation(const Evaluation& ev, int* worst_joint = nullptr, bool skip_removed = false) const;
  /// Kinetic energy plus every potential: gravity (-m g . r), constant forces in global axes
  /// (-F . r_P), constant torques (-tau phi), springs (k s^2 / 2). Conserved by the exact motion
  /// when no load does other work (hasUncountedWork()).
  double energy(double t, const double* q, const double* qd) const;
  /// The potentials alone.
  double potentialEnergy(double t, const double* q) const;
  /// Kinetic energy alone.
  double kineticEnergy(const double* qd) const;
  /// Power dissipated by the dampers and supplied by the loads that have no potential
  /// (actuators, follower and time-varying loads), at a state.
  void loadPower(double t, const double* q, const double* qd, double& dissipated, double& input) const;
  /// True when some load does work that energy() does not count (dampers, actuators, follower or
  /// time-varying loads): energy() then changes by that work.
  bool hasUncountedWork() const;

  /// Forces applied from outside the model (a controller in the caller's loop: Python's
  /// Simulation.applied): nv values, per body fx, fy [N] at the centre of mass in global axes and
  /// a torque [N m] (spatial: fx, fy, fz and tx, ty, tz, both in global axes; the torque is
  /// turned into body axes, Q's, at every evaluation, so it stays fixed in space while the body
  /// turns), added to Q at every evaluation until changed; zero when built. Their power (F . r'
  /// + tau . w) counts as input (loadPower); while any is nonzero, hasUncountedWork() is true.
  /// Not in the implicit methods' Newton matrix (a modified Newton: a controller's loads are
  /// not what makes a model stiff). Planar models make the nv values at the first call of the
  /// non-const form (before that the const form gives nullptr: nothing applied; 24 MB at 10^6
  /// bodies that a model without a controller never needs); call it before evaluations run on
  /// other threads.
  double* appliedForces() {
    if (applied_.empty()) applied_.assign(static_cast<std::size_t>(nv()), 0.0);
    return applied_.data();
  }
  const double* appliedForces() const { return applied_.empty() ? nullptr : applied_.data(); }

 private:
  void evaluateJoint(int j, double t, const double* q, const double* qd, unsigned what, Evaluation& ev) const;
  template <class Eval>
  void evaluateJointWith(const Eval& eval, int j, double t, const double* q, const double* qd, unsigned what,
                         Evaluation& ev) const;
  void evaluateLoad(int l, double t, const double* q, const double* qd, unsigned what, Evaluation& ev) const;
  void gatherForces(int b0, int b1, Evaluation& ev) const;  // Q of bodies [b0, b1)
  static void rotations(int b0, int b1, const double* q, double* rot);
  void maskRemovedRows(unsigned what, Evaluation& ev) const;
  // spatial models (system_spatial.cpp)
  void layoutBodyEnds();  // body_end0_, body_ends_ from ends_
  void evaluatePlanar(double t, const double* q, const double* qd, unsigned what, Evaluation& ev) const;
  void layoutSpatial();
  void completeSpatialLoads();
  void evaluateSpatial(double t, const double* q, const double* qd, unsigned what, Evaluation& ev) const;
  // (f: two frames of the caller's, storage: the loops keep them out of the per-element work)
  void evaluateJoint3(int c, double t, const double* q, const double* qd, unsigned what, Evaluation& ev,
                      elements::spatial::Frame3* f) const;
  void evaluateLoad3(int l, double t, const double* q, const double* qd, Evaluation& ev, elements::spatial::Frame3* f) const;
  void gatherForces3(int b0, int b1, const double* q, const double* qd, Evaluation& ev) const;  // Q of bodies [b0, b1)
  void initialStateSpatial(std::vector<double>& q, std::vector<double>& qd) const;
  double kineticEnergySpatial(const double* qd) const;
  double potentialEnergySpatial(double t, const double* q) const;
  void loadPowerSpatial(double t, const double* q, const double* qd, double& dissipated, double& input) const;
  bool uncountedWorkSpatial() const;
  Vec3 appliedTorqueInBody(const double* q, int b) const;  // A^T tau of body b's applied torque
  struct Element3 {  // a spatial constraint element, laid out
    int kind;        // kSpatial* below
    int index;       // into SpatialModel::joints or ::drivers
    int body[2];
    std::size_t jac[2];
  };
  std::vector<Element3> elems3_;
  std::vector<std::int8_t> point_rows_;  // spatial: jointPointRows per constraint element; planar: empty
  static const char* spatialTypeName(int kind);
  struct Group {
    std::vector<int> joints, bodies, loads;
  };
  struct Element {  // a constraint element, laid out
    elements::ConstraintElement data;
    int kind;  // elements::constraintKind: the type to dispatch on
    int body[elements::kMaxElementBodies];
    int nbody;
    std::uint32_t jac[elements::kMaxElementBodies];  // block offsets (48 bytes an element); kNoJac for the ground
  };
  static constexpr std::uint32_t kNoJac = UINT32_MAX;
  struct LoadSlot {  // a load, laid out
    int body[2];
    int nbody;
  };
  static constexpr std::size_t kNoBlock = static_cast<std::size_t>(-1);

  Model model_;
  int nb_ = 0;
  int kq_ = 3, kw_ = 3;                      // position and velocity coordinates per body
  std::vector<double> mass_, inertia_, inertia_inv_;  // spatial: per body m, J (9), J^-1 (9)
  int nc_ = 0;
  std::vector<int> row0_;                    // (nj+1) first row of each joint
  std::vector<int> end0_;                    // (nj+1) first entry of each joint in ends_
  std::vector<JointEnd> ends_;               // non-ground joint ends
  std::vector<int> body_end0_, body_ends_;   // CSR (nb + 1, ends): the blocks touching each body, in model order
  std::size_t jac_size_ = 0;
  std::vector<double> m_, m_inv_;            // (nv) diagonal of M, planar: of M^-1
  std::vector<double> minv_blocks_;          // spatial: massInverse(), 12 per body
  std::vector<double> applied_;              // (nv) appliedForces(); planar: empty until asked for
  std::uint64_t rows_revision_ = 0;          // rowsRevision()
  std::vector<Element> elems_;               // (nj + nd)
  struct KindRun {
    int kind, begin, end;  // by_kind_[begin, end) are the elements of this kind
  };
  std::vector<int> by_kind_;                 // the constraint elements grouped by kind, model order within
  std::vector<KindRun> kind_runs_;
  std::vector<LoadSlot> loads_;              // (nl)
  std::vector<int> slot0_, slots_;           // (nb+1), CSR: offsets into Evaluation::Qload of each body's load terms, in model order
  double gravity_[2] = {0.0, 0.0};
  int threads_ = 1;
  std::vector<Group> groups_;                // empty: joints split by index
  std::vector<int> removed_;                 // removed rows, ascending
  std::vector<std::size_t> removed_jac_;     // the kC-wide Jacobian row segments of the removed rows
  static constexpr int kParallelMin = 512;   // fewer joints or bodies: serial
};

}  // namespace skymbd
