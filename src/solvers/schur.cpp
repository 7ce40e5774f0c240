#include "solvers/schur.hpp"

#include "linalg/ordering.hpp"

#include <map>
#include <stdexcept>

namespace skymbd {

void SchurComplement::analyze(const System& sys, const std::vector<int>& joints, const std::vector<int>& bodies,
                              std::string_view ordering) {
  bodies_ = bodies;
  const int nj = static_cast<int>(joints.size());
  std::vector<char> in_body(static_cast<std::size_t>(sys.numBodies()), 0);
  for (int b : bodies) in_body[b] = 1;
  // joint graph of the set: joints adjacent when they share a body
  std::map<int, std::vector<int>> on_body;  // body -> local joints
  for (int a = 0; a < nj; ++a)
    for (const JointEnd* e = sys.endsBegin(joints[a]); e != sys.endsEnd(joints[a]); ++e) {
      if (!in_body[e->body]) throw std::invalid_argument("SchurComplement: a joint reaches a body outside the set");
      on_body[e->body].push_back(a);
    }
  std::vector<std::pair<int, int>> edges;
  for (const auto& [b, js] : on_body)
    for (std::size_t p = 0; p < js.size(); ++p)
      for (std::size_t r = p + 1; r < js.size(); ++r) edges.emplace_back(js[p], js[r]);
  const linalg::Graph g = linalg::Graph::fromEdges(nj, edges);
  const linalg::Ordering order = linalg::orderingByName(ordering, g);
  std::vector<int> block(static_cast<std::size_t>(nj));
  for (int a = 0; a < nj; ++a) block[a] = sys.jointRows(joints[a]);
  C_ = linalg::SkylineMatrix(linalg::envelopeFirstColumns(g, order, block));

  // rows: the k-th joint in order takes the next block of C rows
  joint_order_.clear();
  c2m_.clear();
  std::vector<int> crow0(static_cast<std::size_t>(nj));
  for (int k = 0; k < nj; ++k) {
    const int a = order[k];
    joint_order_.push_back(joints[a]);
    crow0[a] = static_cast<int>(c2m_.size());
    for (int r = 0; r < block[a]; ++r) c2m_.push_back(sys.rowStart(joints[a]) + r);
  }

  // ends with their own W blocks; per body, the ends on it
  ends_.clear();
  std::size_t w = 0;
  std::map<int, std::vector<int>> ends_on_body;
  for (int a = 0; a < nj; ++a)
    for (const JointEnd* e = sys.endsBegin(joints[a]); e != sys.endsEnd(joints[a]); ++e) {
      ends_on_body[e->body].push_back(static_cast<int>(ends_.size()));
      ends_.push_back({e->offset, w, e->body, e->rows, crow0[a]});
      w += static_cast<std::size_t>(3 * e->rows);
    }
  W_.assign(w, 0.0);
  rhs_.assign(c2m_.size(), 0.0);

  // products: each ordered pair of blocks on a common body in the lower triangle of C
  products_.clear();
  for (const auto& [b, es] : ends_on_body)
    for (int ia : es)
      for (int ib : es) {
        const End& ea = ends_[ia];
        const End& eb = ends_[ib];
        if (ea.crow0 < eb.crow0 || (ea.crow0 == eb.crow0 && ia != ib)) continue;
        products_.push_back({ea.w_offset, eb.jac_offset, ea.rows, eb.rows, ea.crow0, eb.crow0, ea.crow0 == eb.crow0});
      }
}

void SchurComplement::assemble(const Evaluation& ev, const double* m_inv) {
  // STEP 2: W = Phi_q M^-1, block by block
  for (const End& e : ends_) {
    const double* J = ev.jac.data() + e.jac_offset;
    double* W = W_.data() + e.w_offset;
    const double* mi = m_inv + 3 * e.body;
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
      double* Crow = Cv + C_.pos(p.crow_a + r, p.ccol_b);  // C(row, ccol_b + c) = Crow[c]
      const int ncols = p.diagonal ? r + 1 : p.rows_b;
      const double* wr = W + 3 * r;
      for (int c = 0; c < ncols; ++c) {
        const double* jb = J + 3 * c;
        Crow[c] += wr[0] * jb[0] + wr[1] * jb[1] + wr[2] * jb[2];
      }
    }
  }
}

linalg::FactorStatus SchurComplement::factorize(const Evaluation& ev, const double* m_inv) {
  assemble(ev, m_inv);
  // STEP 6 (factor part): skyline LDL^T
  linalg::FactorStatus st = C_.factorize();
  if (!st.ok() && st.pivot >= 0) st.pivot = c2m_[st.pivot];
  return st;
}

void SchurComplement::solve(const Evaluation& ev, const double* m_inv, const double* r1, const double* r2, double* x,
                            double* y) {
  // x = M^-1 r1 for now
  for (int b : bodies_)
    for (int c = 3 * b; c < 3 * b + 3; ++c) x[c] = m_inv[c] * r1[c];
  // STEPs 4-5: rhs = Phi_q M^-1 r1 - r2
  const int n = C_.size();
  for (int i = 0; i < n; ++i) rhs_[i] = -r2[c2m_[i]];
  for (const End& e : ends_) {
    const double* J = ev.jac.data() + e.jac_offset;
    const double* xb = x + 3 * e.body;
    for (int r = 0; r < e.rows; ++r) rhs_[e.crow0 + r] += J[3 * r] * xb[0] + J[3 * r + 1] * xb[1] + J[3 * r + 2] * xb[2];
  }
  // STEP 6 (solve part)
  C_.solveInPlace(rhs_.data());
  for (int i = 0; i < n; ++i) y[c2m_[i]] = rhs_[i];
  // STEPs 7-9: x -= M^-1 Phi_q^T y
  for (const End& e : ends_) {
    const double* J = ev.jac.data() + e.jac_offset;
    const double* yr = rhs_.data() + e.crow0;
    const double* mi = m_inv + 3 * e.body;
    double* xb = x + 3 * e.body;
    for (int c = 0; c < 3; ++c) {
      double s = 0.0;
      for (int r = 0; r < e.rows; ++r) s += J[3 * r + c] * yr[r];
      xb[c] -= mi[c] * s;
    }
  }
}

}  // namespace skymbd
