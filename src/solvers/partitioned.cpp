#include "solvers/partitioned.hpp"

#include "linalg/ordering.hpp"

#include <omp.h>

#include <algorithm>
#include <map>
#include <stdexcept>

namespace skymbd {

namespace {
constexpr int kC = elements::kBodyCoords;  // velocities per planar body
constexpr int kW = 6;                      // per spatial body
}  // namespace

namespace {
// f(s) for every subsystem, on threads when parallel (a C++ branch: an OpenMP if clause would
// still enter the runtime on every call). The static schedule gives thread t the same
// subsystems in every loop (and the same as System::evaluate's groups), so each subsystem's
// data stays in the cache of the core that works on it.
template <class F>
void forSubsystems(bool parallel, int threads, int K, F&& f) {
  if (parallel) {
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int s = 0; s < K; ++s) f(s);
  } else {
    for (int s = 0; s < K; ++s) f(s);
  }
}
}  // namespace

PartitionedSolver::PartitionedSolver(Partition partition, int threads)
    : partition_(std::move(partition)), threads_(threads > 0 ? threads : omp_get_num_procs()) {}

void PartitionedSolver::doAnalyze(const System& sys) {
  const Model& m = sys.model();
  if (partition_.body_subsystem.size() != static_cast<std::size_t>(sys.numBodies()))
    throw std::invalid_argument("partition does not match the model's bodies");
  for (int s : partition_.body_subsystem)
    if (s < 0 || s >= partition_.count()) throw std::invalid_argument("partition: a body without a subsystem");
  width_ = sys.bodyWidth();
  classes_ = classifyJoints(m, partition_);
  const int K = partition_.count();
  subs_.assign(static_cast<std::size_t>(K), Sub{});

  // interface rows, and the interface-joint graph: joints adjacent when they touch one subsystem
  frow_.clear();
  std::vector<int> irow0;  // first interface row of each interface joint
  std::map<int, std::vector<int>> on_sub;
  for (std::size_t f = 0; f < classes_.interface.size(); ++f) {
    const int j = classes_.interface[f];
    irow0.push_back(static_cast<int>(frow_.size()));
    for (int r = 0; r < sys.jointRows(j); ++r) frow_.push_back(sys.rowStart(j) + r);
    for (const JointEnd* e = sys.endsBegin(j); e != sys.endsEnd(j); ++e) {
      const int s = partition_.body_subsystem[e->body];
      subs_[s].iends.push_back({e->offset, e->body, e->rows, irow0.back()});
      on_sub[s].push_back(static_cast<int>(f));
    }
  }
  const int nf = static_cast<int>(frow_.size());
  std::vector<std::pair<int, int>> edges;
  for (const auto& [s, fs] : on_sub)
    for (std::size_t a = 0; a < fs.size(); ++a)
      for (std::size_t b = a + 1; b < fs.size(); ++b) edges.emplace_back(fs[a], fs[b]);
  const int nfj = static_cast<int>(classes_.interface.size());
  const linalg::Graph g = linalg::Graph::fromEdges(nfj, edges);
  const linalg::Ordering order = linalg::sloanOrdering(g);
  std::vector<int> block(static_cast<std::size_t>(nfj));
  for (int f = 0; f < nfj; ++f) block[f] = sys.jointRows(classes_.interface[f]);
  S_ = linalg::SkylineMatrix(linalg::envelopeFirstColumns(g, order, block));
  srow_.assign(static_cast<std::size_t>(nf), 0);
  int next = 0;
  for (int k = 0; k < nfj; ++k)
    for (int r = 0; r < block[order[k]]; ++r) srow_[irow0[order[k]] + r] = next++;
  s2m_.assign(static_cast<std::size_t>(nf), -1);
  for (int k = 0; k < nf; ++k) s2m_[srow_[k]] = frow_[k];
  // interface rows removed as redundant: an identity row of S
  removed_diag_.clear();
  for (int k = 0; k < nf; ++k)
    if (sys.rowRemoved(frow_[k])) removed_diag_.push_back(srow_[k]);

  // subsystems: bodies, inboard joints, the interface rows that touch them
  std::vector<std::vector<int>> bodies(static_cast<std::size_t>(K));
  for (int b = 0; b < sys.numBodies(); ++b) bodies[partition_.body_subsystem[b]].push_back(b);
  for (int s = 0; s < K; ++s) {
    Sub& sub = subs_[s];
    if (bodies[s].empty()) throw std::invalid_argument("subsystem '" + partition_.names[s] + "' has no bodies");
    // the interface bodies are the tail: their joints go last in C_Si
    std::vector<int> tail;
    for (const InterfaceEnd& e : sub.iends) tail.push_back(e.body);
    std::sort(tail.begin(), tail.end());
    tail.erase(std::unique(tail.begin(), tail.end()), tail.end());
    sub.schur.analyze(sys, classes_.inboard[s], bodies[s], "sloan", tail);
    for (const InterfaceEnd& e : sub.iends)
      for (int r = 0; r < e.rows; ++r) sub.irows.push_back(e.irow0 + r);
    std::sort(sub.irows.begin(), sub.irows.end());
    sub.irows.erase(std::unique(sub.irows.begin(), sub.irows.end()), sub.irows.end());
    sub.s_local.assign(sub.irows.size() * sub.irows.size(), 0.0);
  }
  // small systems: thread start-up and barriers cost more than the subsystems' work
  parallel_ = threads_ > 1 && K > 1 && sys.numBodies() >= kParallelMinBodies;
  g_.assign(static_cast<std::size_t>(nf), 0.0);
  t1_.assign(static_cast<std::size_t>(sys.nv()), 0.0);
  tx_ = t1_;
}

// r1 += scale * (row irow of Phi_FJ)^T on the subsystem's bodies
void PartitionedSolver::applyInterfaceRow(const Sub& sub, const Evaluation& ev, int irow, double scale,
                                          double* r1) const {
  if (width_ == kW) {
    for (const InterfaceEnd& e : sub.iends) {
      const int r = irow - e.irow0;
      if (r < 0 || r >= e.rows) continue;
      const double* J = ev.jac.data() + e.jac_offset + kW * r;
      for (int c = 0; c < kW; ++c) r1[kW * e.body + c] += scale * J[c];
    }
    return;
  }
  for (const InterfaceEnd& e : sub.iends) {
    const int r = irow - e.irow0;
    if (r < 0 || r >= e.rows) continue;
    const double* J = ev.jac.data() + e.jac_offset + kC * r;
    for (int c = 0; c < kC; ++c) r1[kC * e.body + c] += scale * J[c];
  }
}

// (row irow of Phi_FJ) . x over the subsystem's bodies
double PartitionedSolver::interfaceRowDot(const Sub& sub, const Evaluation& ev, int irow, const double* x) const {
  double s = 0.0;
  if (width_ == kW) {
    for (const InterfaceEnd& e : sub.iends) {
      const int r = irow - e.irow0;
      if (r < 0 || r >= e.rows) continue;
      const double* J = ev.jac.data() + e.jac_offset + kW * r;
      const double* xb = x + kW * e.body;
      s += J[0] * xb[0] + J[1] * xb[1] + J[2] * xb[2] + J[3] * xb[3] + J[4] * xb[4] + J[5] * xb[5];
    }
    return s;
  }
  for (const InterfaceEnd& e : sub.iends) {
    const int r = irow - e.irow0;
    if (r < 0 || r >= e.rows) continue;
    const double* J = ev.jac.data() + e.jac_offset + kC * r;
    const double* xb = x + kC * e.body;
    s += J[0] * xb[0] + J[1] * xb[1] + J[2] * xb[2];
  }
  return s;
}

linalg::FactorStatus PartitionedSolver::doFactorize(const System& sys, const Evaluation& ev) {
  const double* minv = sys.massInverse().data();
  const int K = partition_.count();
  // STEP 0 per subsystem, and its share of S = Phi_FJ M̄^-1 Phi_FJ^T (STEPs 2-3)
  forSubsystems(parallel_, threads_, K, [&](int s) {
    Sub& sub = subs_[s];
    sub.status = sub.schur.factorize(ev, minv);
    if (!sub.status.ok()) return;
    const std::size_t n = sub.irows.size();
    for (std::size_t a = 0; a < n; ++a) {
      // M̄_Si^-1 [Phi_FJ,a^T; 0] at the interface bodies: from the tail of C_Si alone
      for (int b : sub.schur.tailBodies())
        for (int c = width_ * b; c < width_ * b + width_; ++c) t1_[c] = 0.0;
      applyInterfaceRow(sub, ev, sub.irows[a], 1.0, t1_.data());
      sub.schur.solveTail(ev, minv, t1_.data(), tx_.data());
      for (std::size_t b = 0; b < n; ++b) sub.s_local[a * n + b] = interfaceRowDot(sub, ev, sub.irows[b], tx_.data());
    }
  });
  // the closest to singular over the subsystems and S (each a Gram matrix, rows as model rows)
  double min_ratio = 1.0;
  int min_row = -1;
  for (int s = 0; s < K; ++s) {
    if (!subs_[s].status.ok()) return subs_[s].status;
    if (subs_[s].status.min_row >= 0 && subs_[s].status.min_ratio < min_ratio)
      min_ratio = subs_[s].status.min_ratio, min_row = subs_[s].status.min_row;
  }
  // S: the subsystems' shares added in subsystem order
  S_.setZero();
  for (int s = 0; s < K; ++s) {
    const Sub& sub = subs_[s];
    const std::size_t n = sub.irows.size();
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        const int i = srow_[sub.irows[a]], j = srow_[sub.irows[b]];
        if (i >= j) S_.at(i, j) += sub.s_local[a * n + b];
      }
  }
  for (int i : removed_diag_) S_.at(i, i) = 1.0;
  linalg::FactorStatus st = S_.factorize();
  // S rows as model rows
  if (!st.ok() && st.pivot >= 0) st.pivot = st.min_row = s2m_[st.pivot];
  if (st.ok()) {
    if (st.min_row >= 0 && st.min_ratio < min_ratio) min_ratio = st.min_ratio, min_row = s2m_[st.min_row];
    st.min_ratio = min_ratio;
    st.min_row = min_row;
  }
  return st;
}

void PartitionedSolver::solve(const System& sys, const Evaluation& ev, const double* r1, const double* r2, double* x,
                              double* y) {
  const double* minv = sys.massInverse().data();
  const int K = partition_.count();
  // M̄^-1 r̄ per subsystem with lambda_FJ = 0: final where the interface does not reach; where
  // it does, x at the interface bodies only (the forward sweep is kept for the second half)
  forSubsystems(parallel_, threads_, K, [&](int s) {
    Sub& sub = subs_[s];
    if (sub.irows.empty()) sub.schur.solve(ev, minv, r1, r2, x, y);
    else sub.schur.solveBegin(ev, minv, r1, r2, x);
  });
  // STEPs 4-6: S lambda_FJ = Phi_FJ M̄^-1 r̄ - r2_FJ
  const int nf = static_cast<int>(frow_.size());
  for (int k = 0; k < nf; ++k) g_[srow_[k]] = -r2[frow_[k]];
  for (int s = 0; s < K; ++s)
    for (int k : subs_[s].irows) g_[srow_[k]] += interfaceRowDot(subs_[s], ev, k, x);
  S_.solveInPlace(g_.data());
  for (int k = 0; k < nf; ++k) y[frow_[k]] = g_[srow_[k]];
  // STEPs 7-9: M̄^-1 (r̄ - Phi_FJ^T lambda_FJ) per subsystem: r̄ changed at the interface bodies only
  forSubsystems(parallel_, threads_, K, [&](int s) {
    Sub& sub = subs_[s];
    if (sub.irows.empty()) return;  // untouched by the interface: already final
    for (int b : sub.schur.tailBodies())
      for (int c = width_ * b; c < width_ * b + width_; ++c) t1_[c] = r1[c];
    for (int k : sub.irows) applyInterfaceRow(sub, ev, k, -g_[srow_[k]], t1_.data());
    sub.schur.solveFinish(ev, minv, t1_.data(), r2, x, y);
  });
}

}  // namespace skymbd
