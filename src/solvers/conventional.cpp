// The conventional baseline: the augmented matrix [M Phi_q^T; Phi_q 0] of size nv + nc (3 or 6
// velocities per body; a spatial body's mass block is diag(m I, J), J full), assembled densely
// and factorised by Eigen's partial-pivoting LU. The one exception to "no allocation per
// evaluation": above about 25 links Eigen's blocked LU takes its matrix-product
// workspace from the heap (malloc) on every factorisation; this is the baseline, kept as Eigen has it.
#include "solvers/linear_solver.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <unistd.h>

namespace skymbd {

struct ConventionalSolver::Impl {
  Eigen::MatrixXd K;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::VectorXd rhs, sol;
};

ConventionalSolver::ConventionalSolver() : impl_(std::make_unique<Impl>()) {}
ConventionalSolver::~ConventionalSolver() = default;

void ConventionalSolver::doAnalyze(const System& sys) {
  n_ = sys.nv() + sys.nc();
  // the matrix and its LU factors, dense: refused before allocating where they cannot fit
  const double bytes = 2.0 * 8.0 * static_cast<double>(n_) * static_cast<double>(n_);
  const double ram = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  if (ram > 0.0 && bytes > ram) {
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "the conventional solver needs two dense %d x %d matrices (%.3g GB), more than this machine's %.3g GB: "
                  "use the proposed solver",
                  n_, n_, bytes / 1e9, ram / 1e9);
    throw std::invalid_argument(buf);
  }
  impl_->K.setZero(n_, n_);
  impl_->lu = Eigen::PartialPivLU<Eigen::MatrixXd>(n_);
  impl_->rhs.setZero(n_);
  impl_->sol.setZero(n_);
}

linalg::FactorStatus ConventionalSolver::doFactorize(const System& sys, const Evaluation& ev) {
  Eigen::MatrixXd& K = impl_->K;
  const int nv = sys.nv(), w = sys.bodyWidth();
  K.setZero();
  // M: planar its diagonal, spatial the blocks diag(m I, J) (J full, in body axes)
  if (sys.dimension() == 3) {
    for (int b = 0; b < sys.numBodies(); ++b)
      for (int r = 0; r < 3; ++r) {
        K(w * b + r, w * b + r) = sys.bodyMass(b);
        for (int c = 0; c < 3; ++c) K(w * b + 3 + r, w * b + 3 + c) = sys.inertia(b)[3 * r + c];
      }
  } else {
    for (int i = 0; i < nv; ++i) K(i, i) = sys.massDiag()[i];
  }
  for (const JointEnd& e : sys.ends()) {
    const double* J = ev.jac.data() + e.offset;
    const int r0 = nv + sys.rowStart(e.joint);
    for (int r = 0; r < e.rows; ++r)
      for (int c = 0; c < w; ++c) {
        K(r0 + r, w * e.body + c) = J[w * r + c];
        K(w * e.body + c, r0 + r) = J[w * r + c];
      }
  }
  // rows removed as redundant have a zero Jacobian row: -1 on their diagonal gives y = -r2
  for (int r : sys.removedRows()) K(nv + r, nv + r) = -1.0;
  impl_->lu.compute(K);
  // a zero (or non-finite) pivot of U means the augmented matrix is singular
  // each pivot against the largest entry of its row of U, so that scale elsewhere does not matter
  // (rows of U are rows of K permuted: P K = L U)
  const auto& LU = impl_->lu.matrixLU();
  const auto& perm = impl_->lu.permutationP().indices();
  auto rowOfK = [&](int i) {
    for (int k = 0; k < n_; ++k)
      if (perm[k] == i) return k;
    return i;
  };
  linalg::FactorStatus st;
  for (int i = 0; i < n_; ++i) {
    const double d = LU(i, i);
    if (!std::isfinite(d)) return {linalg::FactorStatus::Code::not_finite, rowOfK(i), d};
    const double umax = LU.row(i).tail(n_ - i).cwiseAbs().maxCoeff();
    if (std::abs(d) <= 1e-13 * umax || umax == 0.0)
      return {linalg::FactorStatus::Code::zero_pivot, rowOfK(i), d, 0.0, rowOfK(i)};
  }
  return st;  // no pivot ratio: LU pivots of the augmented matrix do not measure C's (min_row -1)
}

void ConventionalSolver::solve(const System& sys, const Evaluation&, const double* r1, const double* r2, double* x,
                               double* y) {
  const int nv = sys.nv(), nc = sys.nc();
  for (int i = 0; i < nv; ++i) impl_->rhs[i] = r1[i];
  for (int i = 0; i < nc; ++i) impl_->rhs[nv + i] = r2[i];
  impl_->sol.noalias() = impl_->lu.solve(impl_->rhs);
  for (int i = 0; i < nv; ++i) x[i] = impl_->sol[i];
  for (int i = 0; i < nc; ++i) y[i] = impl_->sol[nv + i];
}

}  // namespace skymbd
