#include "solvers/newton.hpp"

#include "elements/registry.hpp"
#include "linalg/ordering.hpp"
#include "solvers/linear_solver.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>
#include <stdexcept>

namespace skymbd {

namespace {
constexpr int kMaxSlot = 12;  // a load's Jacobian: (body_i, body_j) x velocities (planar 6 x 6, spatial 12 x 12)
using MatE = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxSlot, kMaxSlot>;
}  // namespace

ImplicitNewton::ImplicitNewton(const System& sys)
    : sys_(sys), w_(sys.bodyWidth()), slot_(2 * sys.bodyWidth()) {
  if (w_ != 3 && w_ != 6) throw std::logic_error("ImplicitNewton: bodies of 3 or 6 velocities only");
  const int nj = sys.numJoints();
  const int nl = sys.numLoads();
  const auto slot = static_cast<std::size_t>(slot_);
  // the coordinates each load's K or D reaches, probed at the initial state and at a perturbed
  // one (a spring at rest has no geometric stiffness yet)
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  Evaluation ev = sys.makeEvaluation();
  std::vector<std::array<bool, kMaxSlot>> active(static_cast<std::size_t>(nl));
  for (auto& a : active) a.fill(false);
  std::vector<double> K(slot * slot * static_cast<std::size_t>(nl)), D(K.size());
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int probe = 0; probe < 2; ++probe) {
    if (probe == 1) {
      if (w_ == 3) {
        for (double& v : q) v += 0.1 * u(rng);
      } else {  // along the tangent space, the quaternions kept unit
        std::vector<double> dq(static_cast<std::size_t>(sys.nv()));
        for (double& v : dq) v = 0.1 * u(rng);
        sys.retract(q.data(), dq.data());
      }
      for (double& v : qd) v += u(rng);
    }
    const double *Kp = nullptr, *Dp = nullptr;
    if (w_ == 3) {
      sys.evaluate(0.0, q.data(), qd.data(), System::kForces | System::kForceJacobians, ev);
      Kp = ev.Kload.data(), Dp = ev.Dload.data();
    } else {
      sys.loadJacobiansSpatial(0.0, q.data(), qd.data(), K.data(), D.data());
      Kp = K.data(), Dp = D.data();
    }
    for (int l = 0; l < nl; ++l) {
      const double* Kl = Kp + slot * slot * static_cast<std::size_t>(l);
      const double* Dl = Dp + slot * slot * static_cast<std::size_t>(l);
      for (int r = 0; r < slot_; ++r)
        for (int c = 0; c < slot_; ++c)
          if (Kl[slot_ * r + c] != 0.0 || Dl[slot_ * r + c] != 0.0) active[l][r] = active[l][c] = true;
    }
  }
  for (int l = 0; l < nl; ++l) {
    const int b[2] = {sys.loadBody(l, 0), sys.loadBody(l, 1)};
    ForceRows f{};
    f.load = l;
    for (int s = 0; s < 2; ++s) {
      if (b[s] < 0) {
        for (int c = 0; c < w_; ++c) active[l][w_ * s + c] = false;
        continue;
      }
      f.slot[f.nbody] = s;
      f.body[f.nbody] = b[s];
      ++f.nbody;
    }
    if (f.nbody == 2 && f.body[0] == f.body[1]) throw std::invalid_argument("ImplicitNewton: a load on one body twice");
    for (int k = 0; k < slot_; ++k)
      if (active[l][k]) f.coord[f.rows++] = k;
    if (f.rows > 0) forces_.push_back(f);
  }

  // nodes: the constraint elements, then the force elements with rows; Sloan over the bodies
  // they share
  const int nn = nj + static_cast<int>(forces_.size());
  std::vector<int> rows(static_cast<std::size_t>(nn));
  std::vector<std::vector<int>> on_body(static_cast<std::size_t>(sys.numBodies()));
  for (int j = 0; j < nj; ++j) {
    rows[j] = sys.jointRows(j);
    for (const JointEnd* e = sys.endsBegin(j); e != sys.endsEnd(j); ++e) on_body[e->body].push_back(j);
  }
  for (std::size_t k = 0; k < forces_.size(); ++k) {
    rows[nj + k] = forces_[k].rows;
    for (int s = 0; s < forces_[k].nbody; ++s) on_body[forces_[k].body[s]].push_back(nj + static_cast<int>(k));
  }
  std::vector<std::pair<int, int>> edges;
  for (const auto& nodes : on_body)
    for (std::size_t a = 0; a < nodes.size(); ++a)
      for (std::size_t b = a + 1; b < nodes.size(); ++b) edges.emplace_back(nodes[a], nodes[b]);
  const linalg::Graph g = linalg::Graph::fromEdges(nn, edges);
  const linalg::Ordering order = linalg::sloanOrdering(g);
  C_ = linalg::SkylineMatrix(linalg::envelopeFirstColumns(g, order, rows));
  std::vector<int> node_row(static_cast<std::size_t>(nn));
  int next = 0;
  for (int v : order) {
    node_row[v] = next;
    next += rows[v];
  }
  crow_.assign(static_cast<std::size_t>(sys.nc()), 0);
  for (int j = 0; j < nj; ++j)
    for (int r = 0; r < rows[j]; ++r) crow_[sys.rowStart(j) + r] = node_row[j] + r;

  // the blocks of [Phi_q; G] per body
  body_blocks_.assign(static_cast<std::size_t>(sys.numBodies()), {});
  std::size_t w = 0;
  auto add = [&](const Block& b) {
    body_blocks_[b.body].push_back(static_cast<int>(blocks_.size()));
    blocks_.push_back(b);
    w += static_cast<std::size_t>(w_ * b.rows);
  };
  for (int j = 0; j < nj; ++j)
    for (const JointEnd* e = sys.endsBegin(j); e != sys.endsEnd(j); ++e) add({e->body, e->rows, node_row[j], false, e->offset});
  std::size_t goff = 0;
  for (std::size_t k = 0; k < forces_.size(); ++k) {
    ForceRows& f = forces_[k];
    f.crow = node_row[nj + k];
    for (int s = 0; s < f.nbody; ++s) {
      f.block[s] = blocks_.size();
      add({f.body[s], f.rows, f.crow, true, goff});
      goff += static_cast<std::size_t>(w_ * f.rows);
    }
  }
  G_.assign(goff, 0.0);
  W_.assign(w, 0.0);
  wofs_.clear();
  for (std::size_t k = 0, o = 0; k < blocks_.size(); o += static_cast<std::size_t>(w_ * blocks_[k].rows), ++k) wofs_.push_back(o);
  r1_.assign(static_cast<std::size_t>(sys.nv()), 0.0);
  u_ = r1_;
  acc_ = r1_;
  rhs_.assign(static_cast<std::size_t>(C_.size()), 0.0);
  r2_.assign(static_cast<std::size_t>(sys.nc()), 0.0);
}

linalg::FactorStatus ImplicitNewton::setup(const Evaluation& ev, double c_d, double c_k, const double* Kload,
                                           const double* Dload) {
  // G of each force element: the positive eigenpairs of the symmetric part of
  // E = -(gamma D + gamma^2 K) over its active coordinates
  const int kSlot = slot_, kC = w_;
  if (!Kload) Kload = ev.Kload.data();
  if (!Dload) Dload = ev.Dload.data();
  MatE E;
  Eigen::SelfAdjointEigenSolver<MatE> eig(kSlot);
  for (const ForceRows& f : forces_) {
    const double* K = Kload + kSlot * kSlot * f.load;
    const double* D = Dload + kSlot * kSlot * f.load;
    const int n = f.rows;
    E.resize(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const int i = f.coord[a], j = f.coord[b];
        const double eij = -(c_d * D[kSlot * i + j] + c_k * K[kSlot * i + j]);
        const double eji = -(c_d * D[kSlot * j + i] + c_k * K[kSlot * j + i]);
        E(a, b) = 0.5 * (eij + eji);
      }
    eig.compute(E);
    for (int s = 0; s < f.nbody; ++s) {
      double* Gb = G_.data() + blocks_[f.block[s]].offset;
      for (int r = 0; r < n * kC; ++r) Gb[r] = 0.0;
    }
    const bool ok = eig.info() == Eigen::Success;
    for (int k = 0; k < n && ok; ++k) {
      const double lambda = eig.eigenvalues()(k);
      if (!(lambda > 0.0) || !std::isfinite(lambda)) continue;
      const double sq = std::sqrt(lambda);
      for (int a = 0; a < n; ++a) {
        const int coord = f.coord[a], slot = coord / kC, c = coord % kC;
        for (int s = 0; s < f.nbody; ++s)
          if (f.slot[s] == slot) G_[blocks_[f.block[s]].offset + static_cast<std::size_t>(kC * k + c)] = sq * eig.eigenvectors()(a, k);
      }
    }
  }
  // W = block M^-1 (spatial: the rotational part times J^-1, symmetric), then C_ext body by
  // body: every pair of blocks on it
  const double* m_inv = sys_.massInverse().data();
  const int mw = sys_.massInverseWidth();
  for (std::size_t k = 0; k < blocks_.size(); ++k) {
    const Block& b = blocks_[k];
    const double* J = values(ev, b);
    double* W = W_.data() + wofs_[k];
    const double* mi = m_inv + mw * b.body;
    for (int r = 0; r < b.rows; ++r) {
      const double* j = J + kC * r;
      double* wr = W + kC * r;
      for (int c = 0; c < 3; ++c) wr[c] = j[c] * mi[c];
      if (kC == 6)
        for (int c = 0; c < 3; ++c) wr[3 + c] = j[3] * mi[3 + c] + j[4] * mi[6 + c] + j[5] * mi[9 + c];
    }
  }
  C_.setZero();
  for (const std::vector<int>& on : body_blocks_)
    for (std::size_t x = 0; x < on.size(); ++x) {
      const Block& P = blocks_[on[x]];
      const double* WP = W_.data() + wofs_[on[x]];
      for (std::size_t y = x; y < on.size(); ++y) {
        const Block& Q = blocks_[on[y]];
        const double* JQ = values(ev, Q);
        for (int r = 0; r < P.rows; ++r)
          for (int s = 0; s < Q.rows; ++s) {
            const int i = P.crow + r, j = Q.crow + s;
            if (x == y && j > i) continue;
            const double* wr = WP + kC * r;
            const double* jq = JQ + kC * s;
            double v = wr[0] * jq[0] + wr[1] * jq[1] + wr[2] * jq[2];
            if (kC == 6) v += wr[3] * jq[3] + wr[4] * jq[4] + wr[5] * jq[5];
            if (i >= j)
              C_.at(i, j) += v;
            else
              C_.at(j, i) += v;
          }
      }
    }
  for (const ForceRows& f : forces_)
    for (int r = 0; r < f.rows; ++r) C_.at(f.crow + r, f.crow + r) += 1.0;
  for (int r : sys_.removedRows()) C_.at(crow_[r], crow_[r]) = 1.0;
  return C_.factorize();
}

void ImplicitNewton::addK(const Evaluation& ev, double c, const double* x, double* out) const {
  requirePlanar(sys_, "ImplicitNewton::addK");
  constexpr int kC = 3, kSlot = 6;
  for (const ForceRows& f : forces_) {
    const double* K = ev.Kload.data() + kSlot * kSlot * f.load;
    for (int a = 0; a < f.nbody; ++a)
      for (int r = 0; r < kC; ++r) {
        double s = 0.0;
        for (int b = 0; b < f.nbody; ++b)
          for (int cc = 0; cc < kC; ++cc) s += K[kSlot * (kC * f.slot[a] + r) + kC * f.slot[b] + cc] * x[kC * f.body[b] + cc];
        out[kC * f.body[a] + r] += c * s;
      }
  }
}

void ImplicitNewton::solveKkt(const Evaluation& ev, const double* r1, const double* r2, double* z) {
  const int nv = sys_.nv(), kC = w_;
  sys_.multiplyMassInverse(r1, u_.data());
  double* acc = acc_.data();
  for (int i = 0; i < nv; ++i) acc[i] = r1[i];
  // [Phi_q M^-1 r1 - r2; G M^-1 r1]
  for (double& v : rhs_) v = 0.0;
  for (int r = 0; r < sys_.nc(); ++r) rhs_[crow_[r]] = -r2[r];
  for (const Block& b : blocks_) {
    const double* J = values(ev, b);
    const double* x = u_.data() + kC * b.body;
    for (int r = 0; r < b.rows; ++r) {
      const double* row = J + kC * r;
      double v = row[0] * x[0] + row[1] * x[1] + row[2] * x[2];
      if (kC == 6) v += row[3] * x[3] + row[4] * x[4] + row[5] * x[5];
      rhs_[b.crow + r] += v;
    }
  }
  C_.solveInPlace(rhs_.data());
  // z = M^-1 (r1 - [Phi_q; G]^T [mu; nu])
  for (const Block& b : blocks_) {
    const double* J = values(ev, b);
    double* ab = acc + kC * b.body;
    for (int r = 0; r < b.rows; ++r) {
      const double y = rhs_[b.crow + r];
      for (int c = 0; c < kC; ++c) ab[c] -= J[kC * r + c] * y;
    }
  }
  sys_.multiplyMassInverse(acc, z);
}

void ImplicitNewton::solve(const Evaluation& ev, double gamma, const double* bq, const double* bv, double* xq, double* xv) {
  requirePlanar(sys_, "ImplicitNewton::solve");
  const int nq = sys_.nq();
  const double* m = sys_.massDiag().data();
  // r1 = M b_v + gamma K b_q, r2 = Phi_q b_v
  for (int i = 0; i < nq; ++i) r1_[i] = m[i] * bv[i];
  addK(ev, gamma, bq, r1_.data());
  sys_.multiplyJacobian(ev, bv, r2_.data());
  solveKkt(ev, r1_.data(), r2_.data(), xv);
  for (int i = 0; i < nq; ++i) xq[i] = bq[i] + gamma * xv[i];
}

}  // namespace skymbd
