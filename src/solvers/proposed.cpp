// The proposed solver (section 3 of the method). With M^-1 block diagonal (STEP 0: per body
// the diagonal of a planar body, diag(1/m I, J^-1) of a spatial one), the augmented system
// reduces to the Schur complement
//     C y = Phi_q M^-1 r1 - r2,   C = Phi_q M^-1 Phi_q^T,   x = M^-1 (r1 - Phi_q^T y),
// of size nc, over every joint and body (solvers/schur.hpp). Joints are ordered by Sloan's
// algorithm on the joint graph, which fixes the skyline envelope once.
#include "solvers/linear_solver.hpp"

#include <numeric>

namespace skymbd {

void ProposedSolver::doAnalyze(const System& sys) {
  std::vector<int> joints(static_cast<std::size_t>(sys.numJoints())), bodies(static_cast<std::size_t>(sys.numBodies()));
  std::iota(joints.begin(), joints.end(), 0);
  std::iota(bodies.begin(), bodies.end(), 0);
  schur_.analyze(sys, joints, bodies, ordering_);
}

std::vector<int> ProposedSolver::rowOfModelRow() const {
  std::vector<int> crow(static_cast<std::size_t>(schur_.rows()), 0);
  for (int c = 0; c < schur_.rows(); ++c) crow[static_cast<std::size_t>(schur_.modelRow(c))] = c;
  return crow;
}

void ProposedSolver::assemble(const System& sys, const Evaluation& ev) {
  touch();
  schur_.assemble(ev, sys.massInverse().data());
}

linalg::FactorStatus ProposedSolver::doFactorize(const System& sys, const Evaluation& ev) {
  return schur_.factorize(ev, sys.massInverse().data());
}

linalg::FactorStatus ProposedSolver::doFactorizeSolve(const System& sys, const Evaluation& ev, const double* r1,
                                                      const double* r2, double* x, double* y) {
  return schur_.factorizeSolve(ev, sys.massInverse().data(), r1, r2, x, y);
}

void ProposedSolver::solve(const System& sys, const Evaluation& ev, const double* r1, const double* r2, double* x,
                           double* y) {
  schur_.solve(ev, sys.massInverse().data(), r1, r2, x, y);
}

bool ProposedSolver::solveZeroFirst(const System& sys, const Evaluation& ev, const double* r2, double* x, double* y) {
  schur_.solveZeroFirst(ev, sys.massInverse().data(), r2, x, y);
  return true;
}

}  // namespace skymbd
