// Position, velocity and acceleration analyses by local parametrization (section 2 of the
// method), all through one LinearSolver. Buffers are sized once in the constructor.
//
// With reuseJacobians(true) (the Simulation's integration runs), an analysis at the (t, q) of
// the last Jacobian evaluated (the same bits) takes that Jacobian and, while the solver holds it
// (LinearSolver::revision), its factorisation, instead of making them again: the results are
// the same bits. An integration step does so twice: the projection starts where an FSAL
// method's last stage was evaluated (dopri5, bs32), and the velocity analysis runs where the
// position analysis' last iteration evaluated Phi_q; an rkf45 step's first stage runs at the
// projected state. Off by default: repeated analyses at one state (the benchmarks) then each
// do all their work, and the key (a copy of q) takes no memory.
#pragma once

#include "assembly/system.hpp"
#include "solvers/linear_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace skymbd {

/// max(1, |q|_inf): the size of the coordinates, which the position tolerances are relative to
/// (far from the origin rounding alone exceeds an absolute 1e-10).
inline double coordinateScale(const double* q, int n) {
  double s = 1.0;
  for (int i = 0; i < n; ++i) s = std::max(s, std::abs(q[i]));
  return s;
}

/// Outcome of the Newton–Raphson position analysis.
struct NewtonResult {
  enum class Flag { converged, not_converged, singular };
  Flag flag = Flag::converged;
  int iterations = 0;
  int restarts = 0;          ///< times the projection restarted from the current point (stall)
  double residual = 0.0;     ///< max |Phi| at the returned q
  int worst_joint = -1;      ///< joint of that residual
  linalg::FactorStatus factor;
  /// assemble(): Newton converged, but not to the tolerance at the scale the coordinates ended at.
  bool off_scale = false;
  bool ok() const { return flag == Flag::converged; }
};

class Analyzer {
 public:
  Analyzer(const System& sys, LinearSolver& solver);

  /// Position analysis, Eqs. 5-11: q (in: Z_init, out: Z) moved to Phi(Z) = 0 by the smallest
  /// mass-weighted distance (spatial models: in the tangent space, Z = Z_init (+) dZ, the
  /// quaternions made unit first and kept unit). Converged when |Phi|_inf <= tol and the last |dZ|_inf <= tol
  /// (|Phi| over the rows not removed as redundant: System::removeRows).
  /// Where |Phi| fails to halve in an iteration, the projection restarts from the current point.
  /// No correction is made where |Phi| <= 1e-6 tol at Z_init, or, when only_if_violated, where
  /// every row (the removed ones too) holds to tol there.
  NewtonResult position(double t, double* q, double tol, int max_iter, bool only_if_violated = false);
  /// Position analysis held to rel_tol times the size of the coordinates (max(1, |q|_inf)) where
  /// they end up: a body given far away and pulled in by its joints is held to the scale where it
  /// ends (Newton again from there, up to 4 times). The result's residual is |Phi| at q; it is
  /// ok only when that is within rel_tol at the final scale.
  NewtonResult assemble(double t, double* q, double rel_tol, int max_iter);
  /// Velocity analysis, Eqs. 12-13: qd (in: Y_init, out: Y) projected onto Phi_q Y = -Phi_t.
  linalg::FactorStatus velocity(double t, const double* q, double* qd);
  /// Acceleration analysis, Eq. 16 and Eq. 20: qdd and lambda (either may be nullptr). Spatial
  /// models: then one step of iterative refinement on the augmented system (its residual, solved
  /// again with the same factorisation, added), since C = Phi_q M^-1 Phi_q^T squares the
  /// conditioning and a thin body's 1/J (a rod's spin) makes its entries span 10^4 or more: the
  /// rounding left in the accelerations is then the augmented matrix's, not C's (measured: the
  /// 7-link spatial chain at tol 1e-11, whose steps collapsed without it). When the
  /// factorisation fails, qdd (or, with qdd nullptr, nothing of the caller's) may hold M^-1 Q and
  /// lambda is not written.
  linalg::FactorStatus acceleration(double t, const double* q, const double* qd, double* qdd, double* lambda);

  /// Reuse the Jacobian and its factorisation at the same (t, q) (above), or stop doing so.
  void reuseJacobians(bool on);
  bool reusesJacobians() const { return reuse_; }

  /// max |Phi| and max |Phi_q qd + Phi_t| at a state.
  void residuals(double t, const double* q, const double* qd, double& pos, double& vel, int* worst_joint = nullptr);

  const System& system() const { return sys_; }
  LinearSolver& solver() { return solver_; }
  /// Evaluation of the last analysis (Jacobian, gamma, Q there).
  const Evaluation& evaluation() const { return ev_; }
  /// Human-readable list of the joints involved in a failure.
  std::string describeFailure(const NewtonResult& r) const;
  /// A factorisation failure with the joint that owns the failed row, when it names one.
  std::string describeFailure(const linalg::FactorStatus& st) const;
  /// The likely cause of a zero pivot: a singular configuration, redundant joints, or a mass ratio too large.
  std::string zeroPivotCause() const;
  /// The constraint (model) row of a row of the solver's matrix (a FactorStatus pivot or
  /// min_row), or -1 (a row of the augmented matrix's mass block, or none).
  int constraintRow(int solver_row) const;
  /// ", at joint 'name' (type)" for the row of a failed pivot, or nothing.
  std::string describeJointOfRow(const linalg::FactorStatus& st) const;

 private:
  /// ev_ at (t, q, qd) for what: the Jacobian only where ev_ does not hold it at (t, q) already.
  void evaluate(double t, const double* q, const double* qd, unsigned what);
  /// The solver's factorisation of ev_'s Jacobian: made unless the solver still holds it.
  linalg::FactorStatus factorize();
  /// Whether the solver still holds the factorisation made last (of ev_'s Jacobian).
  bool holdsFactorization() const { return factored_ && factor_rev_ == solver_.revision(); }
  /// st, the status of a factorisation just made, recorded as the one held.
  linalg::FactorStatus hold(const linalg::FactorStatus& st);

  const System& sys_;
  LinearSolver& solver_;
  Evaluation ev_;
  // the Jacobian in ev_: at (jac_t_, jac_q_) with the system's removed rows at jac_rows_
  // (jac_valid_ false: none); the solver's factorisation of it, at the solver's revision
  // factor_rev_ (factored_), and its status
  bool reuse_ = false, jac_valid_ = false, factored_ = false;
  double jac_t_ = 0.0;
  std::uint64_t jac_rows_ = 0, factor_rev_ = 0;
  std::vector<double> jac_q_;  // (nq when reuse_)
  linalg::FactorStatus factor_st_;
  // (nv, nq for zinit_, or nc) workspace; dz_ and dmu_ also take the solutions a caller does not want (qdd,
  // lambda, mu'), so the analyses keep six vectors, not eight (a million links: 40 MB)
  std::vector<double> r1_, r2_, dz_, dmu_, mu_, zinit_;
};

}  // namespace skymbd
