// The proposed solver (section 3 of the method). With M^-1 diagonal per body (STEP 0), the
// augmented system reduces to the Schur complement
//     C y = Phi_q M^-1 r1 - r2,   C = Phi_q M^-1 Phi_q^T,   x = M^-1 (r1 - Phi_q^T y),
// of size nc. C is assembled block by block (Eqs. 18-19): the block of joints (a, b) is the sum,
// over the bodies k they share, of Phi_q^{a,k} M_k^-1 (Phi_q^{b,k})^T. Joints are ordered by
// Sloan's algorithm on the joint graph (joints adjacent when they share a body), which fixes
// the skyline envelope once; every evaluation writes straight into the envelope.
#include "solvers/linear_solver.hpp"

#include "linalg/ordering.hpp"

#include <algorithm>
#include <stdexcept>

namespace skymbd {

void ProposedSolver::analyze(const System& sys) {
  const int nj = sys.numJoints();
  // joint graph: an edge for every pair of joints sharing a (non-ground) body
  std::vector<std::pair<int, int>> edges;
  for (int b = 0; b < sys.numBodies(); ++b) {
    const auto& be = sys.bodyEnds(b);
    for (std::size_t p = 0; p < be.size(); ++p)
      for (std::size_t r = p + 1; r < be.size(); ++r) edges.emplace_back(sys.ends()[be[p]].joint, sys.ends()[be[r]].joint);
  }
  const linalg::Graph g = linalg::Graph::fromEdges(nj, edges);
  joint_order_ = linalg::orderingByName(ordering_, g);
  std::vector<int> block(static_cast<std::size_t>(nj));
  for (int j = 0; j < nj; ++j) block[j] = sys.jointRows(j);
  C_ = linalg::SkylineMatrix(linalg::envelopeFirstColumns(g, joint_order_, block));

  // row map: the rows of the k-th joint in order come k-th
  std::vector<int> joint_crow0(static_cast<std::size_t>(nj));
  crow_.assign(static_cast<std::size_t>(sys.nc()), 0);
  int next = 0;
  for (int k = 0; k < nj; ++k) {
    const int j = joint_order_[k];
    joint_crow0[j] = next;
    for (int r = 0; r < block[j]; ++r) crow_[sys.rowStart(j) + r] = next++;
  }

  // products: every ordered pair of blocks on a common body, lower triangle of C
  products_.clear();
  for (int b = 0; b < sys.numBodies(); ++b) {
    const auto& be = sys.bodyEnds(b);
    for (int ia : be)
      for (int ib : be) {
        const JointEnd& ea = sys.ends()[ia];
        const JointEnd& eb = sys.ends()[ib];
        const int ra = joint_crow0[ea.joint], cb = joint_crow0[eb.joint];
        if (ra < cb || (ra == cb && ia != ib)) continue;  // upper part, or a joint's two ends on one body
        products_.push_back({ea.offset, eb.offset, ea.rows, eb.rows, ra, cb, ea.joint == eb.joint});
      }
  }
  W_.assign(sys.jacSize(), 0.0);
  u_.assign(static_cast<std::size_t>(sys.nq()), 0.0);
  rhs_.assign(static_cast<std::size_t>(sys.nc()), 0.0);
}

void ProposedSolver::assemble(const System& sys, const Evaluation& ev) {
  const double* minv = sys.massInvDiag().data();
  // STEP 2: W = Phi_q M^-1, block by block
  for (const JointEnd& e : sys.ends()) {
    const double* J = ev.jac.data() + e.offset;
    double* W = W_.data() + e.offset;
    const double* mi = minv + 3 * e.body;
    for (int r = 0; r < e.rows; ++r)
      for (int c = 0; c < 3; ++c) W[3 * r + c] = J[3 * r + c] * mi[c];
  }
  // STEP 3: C = W Phi_q^T into the envelope (Eqs. 18-19)
  C_.setZero();
  double* Cv = C_.data();
  for (const Product& p : products_) {
    const double* W = W_.data() + p.w_offset;
    const double* J = ev.jac.data() + p.j_offset;
    for (int r = 0; r < p.rows_a; ++r) {
      const int row = p.crow_a + r;
      double* Crow = Cv + C_.pos(row, p.ccol_b);  // C(row, ccol_b + c) = Crow[c]
      const int ncols = p.diagonal ? r + 1 : p.rows_b;
      const double* w = W + 3 * r;
      for (int c = 0; c < ncols; ++c) {
        const double* jb = J + 3 * c;
        Crow[c] += w[0] * jb[0] + w[1] * jb[1] + w[2] * jb[2];
      }
    }
  }
}

linalg::FactorStatus ProposedSolver::factorize(const System& sys, const Evaluation& ev) {
  assemble(sys, ev);
  // STEP 6 (factor part): skyline LDL^T
  linalg::FactorStatus st = C_.factorize();
  if (!st.ok() && st.pivot >= 0) {
    // report the pivot as a model row, not a C row
    for (std::size_t r = 0; r < crow_.size(); ++r)
      if (crow_[r] == st.pivot) {
        st.pivot = static_cast<int>(r);
        break;
      }
  }
  return st;
}

void ProposedSolver::solve(const System& sys, const Evaluation& ev, const double* r1, const double* r2, double* x,
                           double* y) {
  const int nq = sys.nq(), nc = sys.nc();
  const double* minv = sys.massInvDiag().data();
  // STEPs 4-5: rhs = Phi_q M^-1 r1 - r2 (in C order)
  for (int i = 0; i < nq; ++i) u_[i] = minv[i] * r1[i];
  for (int i = 0; i < nc; ++i) rhs_[crow_[i]] = -r2[i];
  for (const JointEnd& e : sys.ends()) {
    const double* J = ev.jac.data() + e.offset;
    const double* ub = u_.data() + 3 * e.body;
    const int r0 = sys.rowStart(e.joint);
    for (int r = 0; r < e.rows; ++r) rhs_[crow_[r0 + r]] += J[3 * r] * ub[0] + J[3 * r + 1] * ub[1] + J[3 * r + 2] * ub[2];
  }
  // STEP 6 (solve part)
  C_.solveInPlace(rhs_.data());
  for (int i = 0; i < nc; ++i) y[i] = rhs_[crow_[i]];
  // STEPs 7-9: x = M^-1 (r1 - Phi_q^T y)
  for (int i = 0; i < nq; ++i) x[i] = r1[i];
  for (const JointEnd& e : sys.ends()) {
    const double* J = ev.jac.data() + e.offset;
    const double* yr = y + sys.rowStart(e.joint);
    double* xb = x + 3 * e.body;
    for (int r = 0; r < e.rows; ++r) {
      xb[0] -= J[3 * r] * yr[r];
      xb[1] -= J[3 * r + 1] * yr[r];
      xb[2] -= J[3 * r + 2] * yr[r];
    }
  }
  for (int i = 0; i < nq; ++i) x[i] *= minv[i];
}

std::vector<std::string> linearSolverNames() { return {"proposed", "conventional"}; }

std::unique_ptr<LinearSolver> makeLinearSolver(std::string_view name, std::string_view ordering) {
  if (name == "proposed") return std::make_unique<ProposedSolver>(std::string(ordering));
  if (name == "conventional") return std::make_unique<ConventionalSolver>();
  throw std::invalid_argument("unknown solver '" + std::string(name) + "' (proposed, conventional)");
}

}  // namespace skymbd
