// BM_Partitioned/<K>/<threads>/<N>: one acceleration analysis (Analyzer::acceleration: evaluate
// Jacobian, gamma and Q, factorise, solve) of chainN with the partitioned solver (section 4 of the
// method) on an automatic METIS partition into K subsystems (partitionAutomatic(model, K)),
// PartitionedSolver(p, threads), and System::setThreads(threads, p.body_subsystem) on the System
// it runs on (the evaluation is part of the analysis and parallelises the same way, each
// subsystem's joints on the thread that factorises it), as `skymbd run` does.
// BM_PartitionedRef/proposed/<threads>/<N>: the same analysis with the proposed solver (one
// Schur complement over the whole chain), System::setThreads(threads): threads = 1 is
// BM_Acceleration/proposed, threads = 2 parallelises the evaluation only.
//
// State: the one of BM_Acceleration (fixture.hpp: initial positions assembled by Newton-Raphson,
// a random velocity projected by the velocity analysis), copied from the proposed rig.
//
// Set-up checks (abort on failure), with err = max |a - b| / max(1, max |b|):
// - err(qdd partitioned, qdd proposed) <= tol(N) = max(1e-10, 4 floor(N)), where floor(N) =
//   err(qdd proposed with RCM order, qdd proposed with Sloan order): the rounding noise of the
//   proposed solver itself when only its elimination order changes. C of a chain has a condition
//   number growing like N^2 and the floor passes 1e-10 at N ~ 30000 (4.2e-10 there, 2.7e-9 at
//   N = 100000), so a fixed 1e-10 cannot hold for any two elimination orders there; tol(N) is
//   1e-10 for N <= 3000 and barely above it at N = 10000 (docs/performance.md, "Partitioned
//   solver");
// - the partitioned solution's own residuals (backward error, independent of the conditioning):
//   max |Phi_q qdd - gamma| <= 1e-10 max(1, |gamma|, |qdd|, |M^-1 Phi_q^T lambda|) and
//   max |M qdd + Phi_q^T lambda - Q| <= 1e-10 max(1, |Q|, |Phi_q^T lambda|).
//   qdd = M^-1 (Q - Phi_q^T lambda) is a difference of terms of size |M^-1 Phi_q^T lambda|
//   (the joint forces near the top of chain100000 are ~1e6 N), so that is its rounding scale:
//   the proposed solver's own res reaches 1e-10 of max(1, |gamma|, |qdd|) at N = 100000.
// lambda is compared the same way and reported (err_lambda), not checked.
//
// Every benchmark here reports wall time (UseRealTime: parallel speed-up is about wall time) and
// the process CPU time of all its threads (MeasureProcessCPUTime), so cpu / real is the number of
// cores the analysis kept busy (OpenMP workers that spin while waiting count as busy).
//
// Counters: links = N; K; threads; S = size of the interface matrix (0 for proposed);
// err_qdd, err_lambda = the relative differences to proposed (Sloan) from the set-up; tol = tol(N);
// res = max |Phi_q qdd - gamma| / max(1, |gamma|, |qdd|, |M^-1 Phi_q^T lambda|) of this solver's
// solution;
// dbits_1t = max |qdd - qdd of the same partition on 1 thread| (expected 0: the solver sums in a
// fixed order); per_link = wall time per iteration / N.
#include "fixture.hpp"

#include "partition/partition.hpp"
#include "solvers/partitioned.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

namespace {

using namespace skymbd;
using namespace skymbd::bench;

double maxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

double maxDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// max |a - b| / max(1, max |b|)
double relDiff(const std::vector<double>& a, const std::vector<double>& b) {
  return maxDiff(a, b) / std::max(1.0, maxAbs(b));
}

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

// relDiff(qdd of the proposed solver with RCM order, with Sloan order) at the rig's state, cached
double orderingFloor(const Rig& ref) {
  static std::map<std::string, double> cache;
  const std::string& key = ref.sys.model().name;
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  System sys(ref.sys.model());
  auto solver = makeLinearSolver("proposed", "rcm");
  solver->analyze(sys);
  Analyzer an(sys, *solver);
  std::vector<double> qdd(ref.q.size()), lambda(static_cast<std::size_t>(sys.nc()));
  const auto st = an.acceleration(0.0, ref.q.data(), ref.qd.data(), qdd.data(), lambda.data());
  if (!st.ok()) fail(key + " proposed (rcm): acceleration analysis failed: " + st.message());
  return cache[key] = relDiff(qdd, ref.qdd);
}

// A System with its own thread count, a solver (K = 0: proposed; K >= 1: partitioned into K) and
// an Analyzer, at the state of the proposed rig of the same model.
struct Setup {
  Setup(const Rig& ref, int k, int threads_) : sys(ref.sys.model()), K(k), threads(threads_) {
    if (K == 0) {
      sys.setThreads(threads);
      solver = makeLinearSolver("proposed", "sloan");
    } else {
      auto p = std::make_unique<PartitionedSolver>(partitionAutomatic(sys.model(), K), threads);
      if (p->partition().count() != K) fail(name() + ": partition has " + std::to_string(p->partition().count()) + " subsystems");
      sys.setThreads(threads, p->partition().body_subsystem);
      solver = std::move(p);
    }
    solver->analyze(sys);
    an = std::make_unique<Analyzer>(sys, *solver);
    q = ref.q;
    qd = ref.qd;
    qdd.assign(q.size(), 0.0);
    lambda.assign(static_cast<std::size_t>(sys.nc()), 0.0);
    const auto st = an->acceleration(0.0, q.data(), qd.data(), qdd.data(), lambda.data());
    if (!st.ok()) fail(name() + ": acceleration analysis failed: " + st.message());
    err_qdd = relDiff(qdd, ref.qdd);
    err_lambda = relDiff(lambda, ref.lambda);
    tol = std::max(1e-10, 4.0 * orderingFloor(ref));
    if (!(err_qdd <= tol))
      fail(name() + ": qdd differs from the proposed solver's by " + sci(err_qdd) + " (relative), tolerance " + sci(tol));
    // backward error of this solution, both block rows of the augmented system
    const Evaluation& ev = an->evaluation();
    std::vector<double> r2(static_cast<std::size_t>(sys.nc())), r1(q.size(), 0.0);
    sys.multiplyJacobian(ev, qdd.data(), r2.data());
    double e2 = 0.0;
    for (int i = 0; i < sys.nc(); ++i) e2 = std::max(e2, std::abs(r2[i] - ev.gamma[i]));
    sys.addJacobianTranspose(ev, lambda.data(), r1.data());
    double minv_force = 0.0;  // |M^-1 Phi_q^T lambda|
    for (int i = 0; i < sys.nq(); ++i) minv_force = std::max(minv_force, std::abs(sys.massInvDiag()[i] * r1[i]));
    res = e2 / std::max({1.0, maxAbs(ev.gamma), maxAbs(qdd), minv_force});
    const double s1 = std::max({1.0, maxAbs(ev.Q), maxAbs(r1)});
    double e1 = 0.0;
    for (int i = 0; i < sys.nq(); ++i) e1 = std::max(e1, std::abs(sys.massDiag()[i] * qdd[i] + r1[i] - ev.Q[i]));
    if (!(res <= 1e-10) || !(e1 <= 1e-10 * s1))
      fail(name() + ": residuals |Phi_q qdd - gamma| = " + sci(res) + " (relative), |M qdd + Phi_q^T lambda - Q| = " +
           sci(e1 / s1) + " (relative)");
  }
  Setup(const Setup&) = delete;
  Setup& operator=(const Setup&) = delete;

  std::string name() const {
    return sys.model().name + (K == 0 ? " proposed" : " partitioned K=" + std::to_string(K)) + " threads=" +
           std::to_string(threads);
  }

  System sys;
  int K, threads;
  std::unique_ptr<LinearSolver> solver;
  std::unique_ptr<Analyzer> an;
  std::vector<double> q, qd, qdd, lambda;
  double err_qdd = 0.0, err_lambda = 0.0, tol = 0.0, res = 0.0;
};

// cached by (N, K, threads), built on first use
Setup& setup(int n, int k, int threads) {
  static std::map<std::tuple<int, int, int>, std::unique_ptr<Setup>> cache;
  auto& slot = cache[{n, k, threads}];
  if (!slot) slot = std::make_unique<Setup>(rig("chain" + std::to_string(n), "proposed"), k, threads);
  return *slot;
}

void analysisBench(benchmark::State& state, int n, int k, int threads) {
  Setup& s = setup(n, k, threads);
  const double dbits = threads == 1 ? 0.0 : maxDiff(s.qdd, setup(n, k, 1).qdd);
  Analyzer& an = *s.an;
  for (auto _ : state) {
    const auto st = an.acceleration(0.0, s.q.data(), s.qd.data(), s.qdd.data(), s.lambda.data());
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(s.qdd.data());
    benchmark::ClobberMemory();
  }
  const int links = s.sys.numBodies();
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * links);
  state.counters["links"] = links;
  state.counters["K"] = k;
  state.counters["threads"] = threads;
  state.counters["S"] = k == 0 ? 0 : s.solver->matrixSize();
  state.counters["err_qdd"] = s.err_qdd;
  state.counters["err_lambda"] = s.err_lambda;
  state.counters["tol"] = s.tol;
  state.counters["res"] = s.res;
  state.counters["dbits_1t"] = dbits;
  state.counters["per_link"] =
      benchmark::Counter(links, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// BM_PhaseSplit/<K or proposed>/<threads>/<N>: the same analysis written out as Analyzer::acceleration
// does it (System::evaluate, LinearSolver::factorize, LinearSolver::solve on an Evaluation of its
// own), with the wall time of each phase accumulated by std::chrono::steady_clock into counters
// evaluate_us, factorize_us, solve_us (per analysis). Shows which phase gains or loses on 2 threads.
void phaseBench(benchmark::State& state, int n, int k, int threads) {
  using clock = std::chrono::steady_clock;
  Setup& s = setup(n, k, threads);
  Evaluation ev = s.sys.makeEvaluation();
  std::vector<double> x(s.qdd.size()), y(s.lambda.size());
  double te = 0.0, tf = 0.0, ts = 0.0;
  for (auto _ : state) {
    const auto t0 = clock::now();
    s.sys.evaluate(0.0, s.q.data(), s.qd.data(), System::kJacobian | System::kGamma | System::kForces, ev);
    const auto t1 = clock::now();
    const auto st = s.solver->factorize(s.sys, ev);
    const auto t2 = clock::now();
    s.solver->solve(s.sys, ev, ev.Q.data(), ev.gamma.data(), x.data(), y.data());
    const auto t3 = clock::now();
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
    te += std::chrono::duration<double, std::micro>(t1 - t0).count();
    tf += std::chrono::duration<double, std::micro>(t2 - t1).count();
    ts += std::chrono::duration<double, std::micro>(t3 - t2).count();
  }
  if (maxDiff(x, s.qdd) != 0.0) fail(s.name() + ": the phase split does not reproduce Analyzer::acceleration");
  const double it = static_cast<double>(state.iterations());
  state.counters["evaluate_us"] = te / it;
  state.counters["factorize_us"] = tf / it;
  state.counters["solve_us"] = ts / it;
  state.counters["K"] = k;
  state.counters["threads"] = threads;
}

const std::vector<int> kN{1000, 3000, 10000, 30000, 100000};
const std::vector<int> kK{1, 2, 4, 8, 16};
const std::vector<int> kThreads{1, 2};

const bool registered = [] {
  // grouped by N, so that everything compared at one N runs close together in time
  for (int n : kN) {
    auto reg = [&](const std::string& name, int k, int t) {
      benchmark::RegisterBenchmark(name.c_str(), analysisBench, n, k, t)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime()
          ->MeasureProcessCPUTime();
    };
    for (int t : kThreads) reg("BM_PartitionedRef/proposed/" + std::to_string(t) + "/" + std::to_string(n), 0, t);
    for (int k : kK)
      for (int t : kThreads)
        reg("BM_Partitioned/" + std::to_string(k) + "/" + std::to_string(t) + "/" + std::to_string(n), k, t);
  }
  for (int n : {10000, 100000})
    for (int k : {0, 2})
      for (int t : kThreads)
        benchmark::RegisterBenchmark(
            ("BM_PhaseSplit/" + (k == 0 ? std::string("proposed") : std::to_string(k)) + "/" + std::to_string(t) + "/" +
             std::to_string(n)).c_str(),
            phaseBench, n, k, t)
            ->Unit(benchmark::kMicrosecond)
            ->UseRealTime()
            ->MeasureProcessCPUTime();
  return true;
}();

}  // namespace
