// Factorise + solve of one matrix C = Phi_q M^-1 Phi_q^T, the same numbers in the same (Sloan)
// order, by three LDL^T codes:
//   BM_FactorSolve/skyline/<model>     our SkylineMatrix::factorize + solveInPlace. factorize works
//                                      in place, so every iteration first copies the assembled
//                                      values (profile doubles) and the right-hand side: that copy
//                                      is INCLUDED; BM_FactorSolve/copy_only/<model> times it alone.
//   BM_FactorSolve/eigen_ldlt/<model>  Eigen::SimplicialLDLT<SparseMatrix, Lower, NaturalOrdering>
//                                      on the structural pattern of C (analyzePattern once; the
//                                      timed part is factorize + solve).
//   BM_FactorSolve/cholmod/<model>     CHOLMOD, cholmod_analyze once with the natural ordering
//                                      (nmethods = 1, method[0].ordering = CHOLMOD_NATURAL,
//                                      postorder off); timed: cholmod_factorize + cholmod_solve2
//                                      (workspace reused).
//   BM_SkylineParts/{factorize,solve}/<model>  the skyline's two halves apart (factorize with the
//                                      copy of the values; solveInPlace with the copy of b).
// C is assembled by ProposedSolver::assemble at the rig's assembled state. The sparse libraries
// get the structural pattern of C (every entry of every joint-pair block on a shared body,
// lower triangle), not its numerically nonzero entries; the skyline gets its envelope.
// The set-up solves once with all three and aborts unless the solutions agree to 1e-10
// (max |x - x_skyline| / max |x_skyline|).
#include "fixture.hpp"

#include <benchmark/benchmark.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <cholmod.h>

#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace {

using namespace skymbd;
using namespace skymbd::bench;

/// C of a model, its pattern and a right-hand side, solved once by every code.
struct MatrixCase {
  std::string model;
  linalg::SkylineMatrix C;  // assembled values, never factorised
  int n = 0;
  std::vector<std::pair<int, int>> pattern;  // (row, col), row >= col, in C order, sorted by column
  std::vector<double> b;
  double max_diff_eigen = 0.0, max_diff_cholmod = 0.0;
  bool cholmod_supernodal = false;
  std::size_t nnz_l_cholmod = 0, nnz_l_eigen = 0;
};

Eigen::SparseMatrix<double> toEigen(const MatrixCase& mc) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(mc.pattern.size());
  for (auto [i, j] : mc.pattern) t.emplace_back(i, j, mc.C.at(i, j));
  Eigen::SparseMatrix<double> A(mc.n, mc.n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

/// CHOLMOD state of one matrix: A (lower, stype -1), its symbolic/numeric factor, workspace.
struct Cholmod {
  cholmod_common c;
  cholmod_sparse* A = nullptr;
  cholmod_factor* L = nullptr;
  cholmod_dense *B = nullptr, *X = nullptr, *Y = nullptr, *E = nullptr;

  explicit Cholmod(const MatrixCase& mc) {
    cholmod_start(&c);
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_NATURAL;
    c.postorder = 0;
    A = cholmod_allocate_sparse(mc.n, mc.n, mc.pattern.size(), 1, 1, -1, CHOLMOD_REAL, &c);
    auto* p = static_cast<int*>(A->p);
    auto* ri = static_cast<int*>(A->i);
    auto* x = static_cast<double*>(A->x);
    std::size_t k = 0;
    for (int j = 0; j < mc.n; ++j) {
      p[j] = static_cast<int>(k);
      while (k < mc.pattern.size() && mc.pattern[k].second == j) {
        ri[k] = mc.pattern[k].first;
        x[k] = mc.C.at(mc.pattern[k].first, j);
        ++k;
      }
    }
    p[mc.n] = static_cast<int>(k);
    if (k != mc.pattern.size()) fail(mc.model + ": CHOLMOD pattern is not column-sorted");
    L = cholmod_analyze(A, &c);
    if (!L || c.status != CHOLMOD_OK) fail(mc.model + ": cholmod_analyze failed");
    if (L->ordering != CHOLMOD_NATURAL) fail(mc.model + ": CHOLMOD did not keep the natural ordering");
    B = cholmod_zeros(mc.n, 1, CHOLMOD_REAL, &c);
    std::memcpy(B->x, mc.b.data(), sizeof(double) * static_cast<std::size_t>(mc.n));
  }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
  ~Cholmod() {
    cholmod_free_dense(&B, &c);
    cholmod_free_dense(&X, &c);
    cholmod_free_dense(&Y, &c);
    cholmod_free_dense(&E, &c);
    cholmod_free_factor(&L, &c);
    cholmod_free_sparse(&A, &c);
    cholmod_finish(&c);
  }
  bool factorSolve() {
    if (!cholmod_factorize(A, L, &c) || c.status != CHOLMOD_OK) return false;
    return cholmod_solve2(CHOLMOD_A, L, B, nullptr, &X, nullptr, &Y, &E, &c) != 0;
  }
  const double* x() const { return static_cast<const double*>(X->x); }
};

double maxRelDiff(const std::vector<double>& ref, const double* x) {
  double d = 0.0, s = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    d = std::max(d, std::abs(x[i] - ref[i]));
    s = std::max(s, std::abs(ref[i]));
  }
  return d / s;
}

MatrixCase& matrixCase(const std::string& model) {
  static std::map<std::string, std::unique_ptr<MatrixCase>> cache;
  auto& slot = cache[model];
  if (slot) return *slot;
  slot = std::make_unique<MatrixCase>();
  MatrixCase& mc = *slot;
  mc.model = model;
  Rig& r = rig(model, "proposed");
  auto& ps = dynamic_cast<ProposedSolver&>(*r.solver);
  Evaluation ev = r.sys.makeEvaluation();
  r.sys.evaluate(0.0, r.q.data(), r.qd.data(), System::kJacobian, ev);
  ps.assemble(r.sys, ev);
  mc.C = ps.matrix();
  mc.n = mc.C.size();
  // structural pattern of C: blocks (a, b), a == b or a, b adjacent in the joint graph
  const linalg::Graph g = jointGraph(r.sys);
  const auto& crow = ps.rowOfModelRow();
  for (int a = 0; a < g.size(); ++a) {
    std::vector<int> js{a};
    for (int k = g.start[a]; k < g.start[a + 1]; ++k) js.push_back(g.adj[k]);
    for (int b : js)
      for (int ra = r.sys.rowStart(a); ra < r.sys.rowStart(a + 1); ++ra)
        for (int rb = r.sys.rowStart(b); rb < r.sys.rowStart(b + 1); ++rb) {
          const int i = crow[ra], j = crow[rb];
          if (i >= j) mc.pattern.emplace_back(i, j);
        }
  }
  std::sort(mc.pattern.begin(), mc.pattern.end(), [](auto x, auto y) { return x.second != y.second ? x.second < y.second : x.first < y.first; });
  mc.pattern.erase(std::unique(mc.pattern.begin(), mc.pattern.end()), mc.pattern.end());
  // the envelope holds nothing outside the pattern (sanity of the pattern)
  {
    std::vector<char> in(mc.C.profile(), 0);
    for (auto [i, j] : mc.pattern) {
      if (!mc.C.inEnvelope(i, j)) fail(model + ": pattern entry outside the skyline envelope");
      in[mc.C.pos(i, j)] = 1;
    }
    for (std::size_t p = 0; p < mc.C.profile(); ++p)
      if (!in[p] && mc.C.data()[p] != 0.0) fail(model + ": nonzero envelope entry outside the structural pattern");
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  mc.b.resize(static_cast<std::size_t>(mc.n));
  for (double& v : mc.b) v = u(rng);

  // reference: skyline
  linalg::SkylineMatrix F = mc.C;
  const auto st = F.factorize();
  if (!st.ok()) fail(model + ": skyline factorisation failed: " + st.message());
  std::vector<double> xs = mc.b;
  F.solveInPlace(xs.data());
  // Eigen
  {
    const Eigen::SparseMatrix<double> A = toEigen(mc);
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt;
    ldlt.analyzePattern(A);
    ldlt.factorize(A);
    if (ldlt.info() != Eigen::Success) fail(model + ": Eigen SimplicialLDLT failed");
    const Eigen::Map<const Eigen::VectorXd> bb(mc.b.data(), mc.n);
    const Eigen::VectorXd x = ldlt.solve(bb);
    mc.max_diff_eigen = maxRelDiff(xs, x.data());
    mc.nnz_l_eigen = static_cast<std::size_t>(ldlt.matrixL().nestedExpression().nonZeros());
  }
  // CHOLMOD
  {
    Cholmod ch(mc);
    if (!ch.factorSolve()) fail(model + ": CHOLMOD factorize/solve failed");
    mc.max_diff_cholmod = maxRelDiff(xs, ch.x());
    mc.cholmod_supernodal = ch.L->is_super;
    mc.nnz_l_cholmod = static_cast<std::size_t>(ch.c.lnz);
  }
  std::fprintf(stderr, "%s: n = %d, profile %zu, pattern nnz %zu; max rel diff vs skyline: Eigen %.2e, CHOLMOD %.2e (%s)\n",
               model.c_str(), mc.n, mc.C.profile(), mc.pattern.size(), mc.max_diff_eigen, mc.max_diff_cholmod,
               mc.cholmod_supernodal ? "supernodal" : "simplicial");
  if (!(mc.max_diff_eigen <= 1e-10) || !(mc.max_diff_cholmod <= 1e-10))
    fail(model + ": the three solutions do not agree to 1e-10");
  return mc;
}

void setCounters(benchmark::State& state, const MatrixCase& mc) {
  state.counters["n"] = mc.n;
  state.counters["profile"] = static_cast<double>(mc.C.profile());
  state.counters["pattern_nnz"] = static_cast<double>(mc.pattern.size());
}

void skylineBench(benchmark::State& state, const std::string& model) {
  MatrixCase& mc = matrixCase(model);
  linalg::SkylineMatrix F = mc.C;
  std::vector<double> x(mc.b.size());
  const std::size_t np = mc.C.profile();
  for (auto _ : state) {
    std::memcpy(F.data(), mc.C.data(), np * sizeof(double));
    std::memcpy(x.data(), mc.b.data(), x.size() * sizeof(double));
    const auto st = F.factorize();
    benchmark::DoNotOptimize(st);
    F.solveInPlace(x.data());
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, mc);
}

// The parts of BM_FactorSolve/skyline apart: factorize alone (with the copy of the values) and
// solveInPlace alone (with the copy of the right-hand side), to see where the time goes.
void skylineFactorBench(benchmark::State& state, const std::string& model) {
  MatrixCase& mc = matrixCase(model);
  linalg::SkylineMatrix F = mc.C;
  const std::size_t np = mc.C.profile();
  for (auto _ : state) {
    std::memcpy(F.data(), mc.C.data(), np * sizeof(double));
    const auto st = F.factorize();
    benchmark::DoNotOptimize(st);
    benchmark::ClobberMemory();
  }
  setCounters(state, mc);
}

void skylineSolveBench(benchmark::State& state, const std::string& model) {
  MatrixCase& mc = matrixCase(model);
  linalg::SkylineMatrix F = mc.C;
  if (!F.factorize().ok()) fail(model + ": skyline factorisation failed");
  std::vector<double> x(mc.b.size());
  for (auto _ : state) {
    std::memcpy(x.data(), mc.b.data(), x.size() * sizeof(double));
    F.solveInPlace(x.data());
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, mc);
}

void copyBench(benchmark::State& state, const std::string& model) {
  MatrixCase& mc = matrixCase(model);
  linalg::SkylineMatrix F = mc.C;
  std::vector<double> x(mc.b.size());
  const std::size_t np = mc.C.profile();
  for (auto _ : state) {
    std::memcpy(F.data(), mc.C.data(), np * sizeof(double));
    std::memcpy(x.data(), mc.b.data(), x.size() * sizeof(double));
    benchmark::DoNotOptimize(F.data());
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, mc);
}

void eigenBench(benchmark::State& state, const std::string& model) {
  MatrixCase& mc = matrixCase(model);
  const Eigen::SparseMatrix<double> A = toEigen(mc);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt;
  ldlt.analyzePattern(A);
  const Eigen::Map<const Eigen::VectorXd> b(mc.b.data(), mc.n);
  Eigen::VectorXd x(mc.n);
  for (auto _ : state) {
    ldlt.factorize(A);
    x = ldlt.solve(b);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  if (ldlt.info() != Eigen::Success) fail(model + ": Eigen factorisation failed in the timed loop");
  setCounters(state, mc);
  state.counters["nnz_L"] = static_cast<double>(mc.nnz_l_eigen);
  state.counters["max_rel_diff"] = mc.max_diff_eigen;
}

void cholmodBench(benchmark::State& state, const std::string& model) {
  MatrixCase& mc = matrixCase(model);
  Cholmod ch(mc);
  bool ok = true;
  for (auto _ : state) {
    ok = ch.factorSolve() && ok;
    benchmark::DoNotOptimize(ch.X->x);
    benchmark::ClobberMemory();
  }
  if (!ok) fail(model + ": CHOLMOD failed in the timed loop");
  setCounters(state, mc);
  state.counters["nnz_L"] = static_cast<double>(mc.nnz_l_cholmod);
  state.counters["supernodal"] = mc.cholmod_supernodal ? 1 : 0;
  state.counters["max_rel_diff"] = mc.max_diff_cholmod;
}

const bool registered = [] {
  for (const std::string m : {"chain7", "chain512", "chain4096", "ladder"}) {
    benchmark::RegisterBenchmark(("BM_FactorSolve/skyline/" + m).c_str(), skylineBench, m)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_FactorSolve/eigen_ldlt/" + m).c_str(), eigenBench, m)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_FactorSolve/cholmod/" + m).c_str(), cholmodBench, m)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_FactorSolve/copy_only/" + m).c_str(), copyBench, m)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_SkylineParts/factorize/" + m).c_str(), skylineFactorBench, m)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_SkylineParts/solve/" + m).c_str(), skylineSolveBench, m)->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
