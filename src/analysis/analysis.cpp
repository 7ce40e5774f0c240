#include "analysis/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

namespace skymbd {

Analyzer::Analyzer(const System& sys, LinearSolver& solver) : sys_(sys), solver_(solver), ev_(sys.makeEvaluation()) {
  const auto nq = static_cast<std::size_t>(sys.nq()), nv = static_cast<std::size_t>(sys.nv()),
             nc = static_cast<std::size_t>(sys.nc());
  r1_.assign(nv, 0.0);
  dz_.assign(nv, 0.0);
  zinit_.assign(nq, 0.0);
  r2_.assign(nc, 0.0);
  dmu_.assign(nc, 0.0);
  mu_.assign(nc, 0.0);
}

void Analyzer::reuseJacobians(bool on) {
  reuse_ = on;
  jac_valid_ = factored_ = false;
  if (on) jac_q_.assign(static_cast<std::size_t>(sys_.nq()), 0.0);
  else std::vector<double>().swap(jac_q_);
}

void Analyzer::evaluate(double t, const double* q, const double* qd, unsigned what) {
  const auto nq = static_cast<std::size_t>(sys_.nq());
  // the same bits of q (memcmp: -0.0 is not 0.0 here), the same t and the same removed rows:
  // the same Jacobian
  if ((what & System::kJacobian) && jac_valid_ && t == jac_t_ && jac_rows_ == sys_.rowsRevision() &&
      std::memcmp(q, jac_q_.data(), nq * sizeof(double)) == 0)
    what &= ~static_cast<unsigned>(System::kJacobian);
  const bool jacobian = (what & System::kJacobian) != 0;
  if (jacobian) jac_valid_ = factored_ = false;
  sys_.evaluate(t, q, qd, what, ev_);
  if (jacobian && reuse_) {
    std::memcpy(jac_q_.data(), q, nq * sizeof(double));
    jac_t_ = t;
    jac_rows_ = sys_.rowsRevision();
    jac_valid_ = true;
  }
}

linalg::FactorStatus Analyzer::hold(const linalg::FactorStatus& st) {
  factor_st_ = st;
  factor_rev_ = solver_.revision();
  factored_ = st.ok();
  return st;
}

linalg::FactorStatus Analyzer::factorize() {
  return holdsFactorization() ? factor_st_ : hold(solver_.factorize(sys_, ev_));
}

NewtonResult Analyzer::position(double t, double* q, double tol, int max_iter, bool only_if_violated) {
  const int nq = sys_.nq(), nv = sys_.nv(), nc = sys_.nc();
  NewtonResult res;
  // spatial models: every quaternion unit before the projection (an integration step leaves
  // them off by its truncation error); the corrections keep them so (System::retract)
  sys_.normalizeOrientations(q);
  std::copy(q, q + nq, zinit_.begin());
  std::fill(mu_.begin(), mu_.end(), 0.0);
  double last_step = HUGE_VAL, last_residual = HUGE_VAL;
  // below this residual no correction is made at all
  const double floor = 1e-6 * tol;
  for (int it = 0;; ++it) {
    evaluate(t, q, nullptr, System::kPhi | System::kJacobian);
    // over the rows not removed as redundant: the removed ones cannot be corrected, and where
    // the redundancy is consistent they hold with the rest (the callers check them)
    res.residual = sys_.maxViolation(ev_, &res.worst_joint, true);
    res.iterations = it;
    if (!std::isfinite(res.residual)) {
      res.flag = NewtonResult::Flag::not_converged;
      return res;
    }
    // only_if_violated: nothing to do where every row holds to tol at Z_init, the rows removed as
    // redundant too (they hold with the rest only where the rest is corrected)
    if (res.residual <= floor || (it > 0 && res.residual <= tol && last_step <= tol) ||
        (it == 0 && only_if_violated && res.residual <= tol && sys_.maxViolation(ev_) <= tol)) {
      res.flag = NewtonResult::Flag::converged;
      return res;
    }
    if (it >= max_iter) {
      res.flag = NewtonResult::Flag::not_converged;
      return res;
    }
    // Eq. 9 drops the curvature term (Phi_q^T mu)_q of the exact Newton matrix, so far from the
    // manifold the iteration can stall; when |Phi| has not halved, restart the projection from
    // the current point (Z_init = Z, mu = 0: the next step is the mass-weighted minimum-norm
    // Newton step, which converges quadratically near the manifold)
    if (res.residual > 0.5 * last_residual) {
      std::copy(q, q + nq, zinit_.begin());
      std::fill(mu_.begin(), mu_.end(), 0.0);
      ++res.restarts;
    }
    last_residual = res.residual;
    res.factor = factorize();
    if (!res.factor.ok()) {
      res.flag = NewtonResult::Flag::singular;
      return res;
    }
    // Eq. 10: R1 = -(M (Z - Z_init) + Phi_q^T mu), R2 = -Phi; Z - Z_init in the tangent space
    // (spatial: the rotation vectors from Z_init's orientations, in body axes), in dz_ for now
    sys_.positionDifference(q, zinit_.data(), dz_.data());
    sys_.multiplyMass(dz_.data(), r1_.data());
    sys_.addJacobianTranspose(ev_, mu_.data(), r1_.data());
    for (int i = 0; i < nv; ++i) r1_[i] = -r1_[i];
    for (int i = 0; i < nc; ++i) r2_[i] = -ev_.Phi[i];
    solver_.solve(sys_, ev_, r1_.data(), r2_.data(), dz_.data(), dmu_.data());
    // Eq. 11: Z (+) dZ
    last_step = 0.0;
    for (int i = 0; i < nv; ++i) last_step = std::max(last_step, std::abs(dz_[i]));
    sys_.retract(q, dz_.data());
    for (int i = 0; i < nc; ++i) mu_[i] += dmu_[i];
  }
}

NewtonResult Analyzer::assemble(double t, double* q, double rel_tol, int max_iter) {
  const auto scaleOf = [&] { return coordinateScale(q, sys_.nq()); };
  NewtonResult r;
  int iterations = 0;
  for (int pass = 0; pass < 4; ++pass) {
    r = position(t, q, rel_tol * scaleOf(), max_iter);
    iterations += r.iterations;
    if (!r.ok() || r.residual <= rel_tol * scaleOf()) break;
  }
  r.iterations = iterations;
  if (r.ok() && !(r.residual <= rel_tol * scaleOf())) {
    r.flag = NewtonResult::Flag::not_converged;
    r.off_scale = true;
  }
  return r;
}

linalg::FactorStatus Analyzer::velocity(double t, const double* q, double* qd) {
  const int nc = sys_.nc();
  evaluate(t, q, nullptr, System::kJacobian | System::kPhiT);
  const linalg::FactorStatus st = factorize();
  if (!st.ok()) return st;
  // Eq. 13: R1' = M Y_init, R2' = -Phi_t
  sys_.multiplyMass(qd, r1_.data());
  for (int i = 0; i < nc; ++i) r2_[i] = -ev_.Phi_t[i];
  solver_.solve(sys_, ev_, r1_.data(), r2_.data(), qd, dmu_.data());  // mu' unused
  return st;
}

linalg::FactorStatus Analyzer::acceleration(double t, const double* q, const double* qd, double* qdd, double* lambda) {
  // STEP 1: Q and gamma; Jacobian
  evaluate(t, q, qd, System::kJacobian | System::kGamma | System::kForces);
  // the position analysis' step buffers take what the caller does not want
  double* x = qdd ? qdd : dz_.data();
  double* y = lambda ? lambda : dmu_.data();
  // a factorisation still held is reused; a new one comes with its solve (factorizeSolve: the
  // same results in fewer passes)
  const bool held = holdsFactorization();
  const linalg::FactorStatus st =
      held ? factor_st_ : hold(solver_.factorizeSolve(sys_, ev_, ev_.Q.data(), ev_.gamma.data(), x, y));
  if (!st.ok()) return st;
  if (held) solver_.solve(sys_, ev_, ev_.Q.data(), ev_.gamma.data(), x, y);
  if (sys_.dimension() == 3) {
    // refinement of the constraint rows: r2 = gamma - Phi_q x, solved with r1 = 0, (dx, dy) into
    // the position analysis' zinit_ and mu_, free here. The rows of M x + Phi_q^T y = Q hold to
    // the rounding of x = M^-1 (Q - Phi_q^T y) by construction; the error of y, from C's
    // squared conditioning, shows in r2 (with r1 too the steps and results agree to 1e-12 in
    // positions on the thin rods of spatial_chain7 at tol 1e-12, session 11)
    const int nv = sys_.nv(), nc = sys_.nc();
    sys_.multiplyJacobian(ev_, x, r2_.data());
    for (int i = 0; i < nc; ++i) r2_[i] = ev_.gamma[i] - r2_[i];
    if (!solver_.solveZeroFirst(sys_, ev_, r2_.data(), zinit_.data(), mu_.data())) {
      std::fill(r1_.begin(), r1_.begin() + nv, 0.0);
      solver_.solve(sys_, ev_, r1_.data(), r2_.data(), zinit_.data(), mu_.data());
    }
    for (int i = 0; i < nv; ++i) x[i] += zinit_[i];
    for (int i = 0; i < nc; ++i) y[i] += mu_[i];
  }
  return st;
}

void Analyzer::residuals(double t, const double* q, const double* qd, double& pos, double& vel, int* worst_joint) {
  evaluate(t, q, qd, System::kPhi | System::kJacobian | System::kPhiT);
  pos = sys_.maxViolation(ev_, worst_joint);
  sys_.multiplyJacobian(ev_, qd, dmu_.data());
  vel = 0.0;
  for (int i = 0; i < sys_.nc(); ++i) vel = std::max(vel, std::abs(dmu_[i] + ev_.Phi_t[i]));
}

std::string Analyzer::describeFailure(const NewtonResult& r) const {
  std::ostringstream os;
  switch (r.flag) {
    case NewtonResult::Flag::converged: return "converged";
    case NewtonResult::Flag::not_converged:
      os << "position analysis did not converge: |Phi| = " << r.residual << " after " << r.iterations
         << " iterations";
      break;
    case NewtonResult::Flag::singular:
      if (r.factor.code == linalg::FactorStatus::Code::not_finite)
        os << "position analysis: the constraint matrix is not finite (" << r.factor.message()
           << "): the model's numbers overflow";
      else
        os << "position analysis hit a singular constraint matrix (" << r.factor.message() << "): " << zeroPivotCause();
      break;
  }
  // the joint of the largest residual says where a non-converged analysis stands; for a singular
  // matrix the joint of the failed row is the one to name
  if (r.worst_joint >= 0 && r.flag == NewtonResult::Flag::not_converged)
    os << ", worst joint '" << sys_.jointName(r.worst_joint) << "'";
  if (r.flag == NewtonResult::Flag::singular) os << describeJointOfRow(r.factor);
  return os.str();
}

std::string Analyzer::zeroPivotCause() const {
  // masses and inertias (in their own units) many orders apart make C numerically singular
  // without any redundancy: say so when that is likely
  const std::vector<double>& m = sys_.massDiag();
  double lo = HUGE_VAL, hi = 0.0;
  for (double v : m) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!m.empty() && hi > 1e12 * lo) {
    std::ostringstream os;
    os << "masses and inertias span " << hi / lo << " (" << lo << " to " << hi
       << "): beyond what double precision separates, or a singular configuration or redundant joints";
    return os.str();
  }
  return "a singular configuration (links in line: a locked, dead-centre or change point) or redundant joints";
}

int Analyzer::constraintRow(int solver_row) const {
  // rows of the augmented matrix past nv are constraint rows
  int row = solver_row;
  if (solver_.matrixSize() == sys_.nv() + sys_.nc()) row -= sys_.nv();
  return row >= 0 && row < sys_.nc() ? row : -1;
}

std::string Analyzer::describeJointOfRow(const linalg::FactorStatus& st) const {
  // the joint owning the failed row
  const int row = constraintRow(st.pivot);
  if (row < 0) return {};
  for (int j = 0; j < sys_.numJoints(); ++j)
    if (row >= sys_.rowStart(j) && row < sys_.rowStart(j + 1))
      return ", at joint '" + sys_.jointName(j) + "' (" + sys_.jointTypeName(j) + ")";
  return {};
}

std::string Analyzer::describeFailure(const linalg::FactorStatus& st) const {
  std::string s = st.message();
  if (st.code == linalg::FactorStatus::Code::zero_pivot) s += ": " + zeroPivotCause();
  if (st.code == linalg::FactorStatus::Code::not_finite) s += ": the model's numbers overflow";
  return s + describeJointOfRow(st);
}

}  // namespace skymbd
