// BM_Acceleration/<solver>/<model>: one acceleration analysis (Analyzer::acceleration: evaluate
// Jacobian, gamma and Q, factorise, solve) at an assembled state with a random consistent velocity.
// BM_Acceleration/proposed/springchain<N>: the same on chainN with a rotational spring-damper at
// every joint (force elements on two bodies).
// BM_Acceleration/proposed/spatial-revolute<N>, spatial-spherical<N>: the same on the spatial
// chains of issue 14 (fixture.hpp makeBenchSpatialChain).
// BM_Rkf45Step/<solver>/<model>: one accepted RKF45 step, run by the real integrator
// (the rkf45 Integrator's integrate over [0, h], h = 1e-2 or the largest 1e-2 / 2^k accepted at once: 6 right-hand sides = 6 acceleration analyses, then the
// projection = Newton-Raphson position analysis + velocity analysis), from the same state.
//
// Counters: links = N; per_link = time per iteration / N (seconds, read it as us or ns by the
// suffix); items_per_second = links per second.
#include "fixture.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace {

using namespace skymbd;
using namespace skymbd::bench;

void setCounters(benchmark::State& state, int links) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * links);
  state.counters["links"] = links;
  state.counters["per_link"] =
      benchmark::Counter(links, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void accelerationBench(benchmark::State& state, const std::string& model, const std::string& solver) {
  Rig& r = rig(model, solver);
  Analyzer& an = r.sim->analyzer();
  for (auto _ : state) {
    const auto st = an.acceleration(0.0, r.q.data(), r.qd.data(), r.qdd.data(), r.lambda.data());
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(r.qdd.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, r.sys.numBodies());
  state.counters["matrix"] = r.solver->matrixSize();
}


// BM_AccelerationStage/<stage>/<model>: the stages of one proposed acceleration analysis apart,
// at the rig's state: evaluate (System::evaluate of the Jacobian, gamma and Q), assemble (C
// into the envelope), assemble_factor (the same, then the skyline LDL^T), solve (the solve with
// the factors held: M^-1 Q, Phi_q M^-1 Q - gamma, the three sweeps, qdd), acceleration (the
// analysis whole, as BM_Acceleration). The whole can cost less than its parts: factorise and
// solve run as one pass there (LinearSolver::factorizeSolve).
void stageBench(benchmark::State& state, const std::string& model, const std::string& stage) {
  Rig& r = rig(model, "proposed");
  Analyzer& an = r.sim->analyzer();
  auto* solver = dynamic_cast<ProposedSolver*>(r.solver.get());
  if (!solver) fail("stageBench: not the proposed solver");
  const System& sys = r.sys;
  Evaluation ev = sys.makeEvaluation();
  const unsigned what = System::kJacobian | System::kGamma | System::kForces;
  sys.evaluate(0.0, r.q.data(), r.qd.data(), what, ev);
  if (!solver->factorize(sys, ev).ok()) fail("stageBench: the factorisation failed");
  // (the stage chosen before the timed loop: no string compared in it)
  const int which = stage == "evaluate" ? 0 : stage == "assemble" ? 1 : stage == "assemble_factor" ? 2
                    : stage == "solve"  ? 3
                                        : 4;
  for (auto _ : state) {
    switch (which) {
      case 0: sys.evaluate(0.0, r.q.data(), r.qd.data(), what, ev); break;
      case 1: solver->assemble(sys, ev); break;
      case 2: benchmark::DoNotOptimize(solver->factorize(sys, ev)); break;
      case 3: solver->solve(sys, ev, ev.Q.data(), ev.gamma.data(), r.qdd.data(), r.lambda.data()); break;
      default: benchmark::DoNotOptimize(an.acceleration(0.0, r.q.data(), r.qd.data(), r.qdd.data(), r.lambda.data()));
    }
    benchmark::DoNotOptimize(r.qdd.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, sys.numBodies());
}

// Forwards to a Simulation; on project() first records how many Newton-Raphson iterations the
// position analysis needs for that state (on a copy, same tolerances as Simulation::project).
struct ProjectionProbe final : Integrable {
  explicit ProjectionProbe(Simulation& s) : sim(s) {}
  int stateSize() const override { return sim.stateSize(); }
  StepStatus rhs(double t, const double* y, double* ydot) override { return sim.rhs(t, y, ydot); }
  StepStatus project(double t, double* y) override {
    std::vector<double> q(y, y + stateSize() / 2);
    const SimulationOptions o;
    nr_iters = sim.analyzer().position(t, q.data(), o.nr_tol, o.nr_max_iter).iterations;
    return sim.project(t, y);
  }
  Simulation& sim;
  int nr_iters = -1;
};

std::vector<double> stateVector(const Rig& r) {
  std::vector<double> y(r.q);
  y.insert(y.end(), r.qd.begin(), r.qd.end());
  return y;
}

const auto noReport = [](double, const double*) { return true; };

// The step of a model: the largest h = 1e-2 / 2^k that RKF45 accepts at once from the rig's
// state (one step, 6 right-hand sides, no rejection or failure; chain7 under the paper's
// settings averages h ~ 1e-2), and the Newton-Raphson iterations of its projection. Found once
// per model with the proposed solver (the dynamics do not depend on the solver) and cached.
struct StepChoice {
  double h = 0.0;
  int nr_iters = -1;
};

const StepChoice& stepChoice(const std::string& model) {
  static std::map<std::string, StepChoice> cache;
  auto it = cache.find(model);
  if (it != cache.end()) return it->second;
  Rig& r = rig(model, "proposed");
  const std::vector<double> y0 = stateVector(r);
  IntegratorOptions opt;
  StepChoice c;
  for (c.h = 1e-2;; c.h *= 0.5) {
    if (c.h < 1e-6) fail(model + ": no clean RKF45 step down to h = 1e-6");
    opt.h_initial = c.h;
    ProjectionProbe probe(*r.sim);
    const auto trial = makeIntegrator(probe, opt);
    std::vector<double> y = y0;
    const bool ok = trial->integrate({0.0, c.h}, y, noReport);
    const IntegratorStats& s = trial->stats();
    if (ok && s.steps == 1 && s.rejected == 0 && s.failed == 0 && s.rhs_evals == 6) {
      c.nr_iters = probe.nr_iters;
      break;
    }
  }
  return cache[model] = c;
}

void rkf45Bench(benchmark::State& state, const std::string& model, const std::string& solver) {
  Rig& r = rig(model, solver);
  const StepChoice& c = stepChoice(model);
  const std::vector<double> y0 = stateVector(r);
  std::vector<double> y = y0;
  IntegratorOptions opt;  // the paper's settings: tol 1e-4, error per unit step
  opt.h_initial = c.h;
  const std::vector<double> times{0.0, c.h};
  const auto integrator = makeIntegrator(*r.sim, opt);
  Integrator& rk = *integrator;
  for (auto _ : state) {
    std::copy(y0.begin(), y0.end(), y.begin());
    const bool ok = rk.integrate(times, y, noReport);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, r.sys.numBodies());
  const IntegratorStats& s = rk.stats();
  if (s.steps != 1 || s.rejected != 0 || s.failed != 0 || s.rhs_evals != 6)
    fail(model + " (" + solver + "): the timed RKF45 call was not one clean step");
  state.counters["nr_iters"] = c.nr_iters;
  state.counters["h"] = c.h;
}

const std::vector<int> kProposedN{7, 16, 32, 64, 128, 256, 512, 1024, 4096, 10000};
const std::vector<int> kConventionalN{7, 16, 32, 64, 128, 256, 512, 1024};
const std::vector<int> kConventionalRkfN{7, 16, 32, 64, 128, 256, 512};

// large dense LUs: a fixed small iteration count keeps the run reasonable
void limitIterations(benchmark::internal::Benchmark* b, const std::string& solver, int n, int factorisations) {
  if (solver != "conventional") return;
  // one conventional factorisation: ~90 ms at N = 256, ~0.7 s at 512, ~5.5 s at 1024
  const double seconds = 5.5 * std::pow(n / 1024.0, 3) * factorisations;
  if (seconds > 2.0) b->Iterations(1);
  else if (seconds > 0.5) b->Iterations(2);
}

const bool registered = [] {
  for (const std::string solver : {"proposed", "conventional"}) {
    const auto& ns = solver == "proposed" ? kProposedN : kConventionalN;
    std::vector<std::string> models;
    for (int n : ns) models.push_back("chain" + std::to_string(n));
    models.push_back("fourbar");
    for (const auto& m : models) {
      auto* b = benchmark::RegisterBenchmark(("BM_Acceleration/" + solver + "/" + m).c_str(), accelerationBench, m, solver);
      b->Unit(benchmark::kMicrosecond);
      if (m != "fourbar") limitIterations(b, solver, std::stoi(m.substr(5)), 1);
    }
  }
  for (const std::string m : {"chain7", "chain1024", "fourbar", "spatial-revolute7", "spatial-revolute1024"})
    for (const std::string stage : {"evaluate", "assemble", "assemble_factor", "solve", "acceleration"})
      benchmark::RegisterBenchmark(("BM_AccelerationStage/" + stage + "/" + m).c_str(), stageBench, m, stage)
          ->Unit(benchmark::kMicrosecond);
  // force elements on two bodies: a rotational spring-damper at every joint of chainN
  for (int n : {7, 64, 1024, 10000}) {
    const std::string m = "springchain" + std::to_string(n);
    auto* b = benchmark::RegisterBenchmark(("BM_Acceleration/proposed/" + m).c_str(), accelerationBench, m, "proposed");
    b->Unit(benchmark::kMicrosecond);
    limitIterations(b, "proposed", n, 1);
  }
  // spatial chains (issue 14): revolute joints on turned axes (5 rows each) and spherical ones
  for (const char* kind : {"spatial-revolute", "spatial-spherical"})
    for (int n : {7, 64, 1024, 10000}) {
      const std::string m = kind + std::to_string(n);
      auto* b = benchmark::RegisterBenchmark(("BM_Acceleration/proposed/" + m).c_str(), accelerationBench, m, "proposed");
      b->Unit(benchmark::kMicrosecond);
      limitIterations(b, "proposed", n, 1);
    }
  for (const std::string solver : {"proposed", "conventional"}) {
    const auto& ns = solver == "proposed" ? kProposedN : kConventionalRkfN;
    std::vector<std::string> models;
    for (int n : ns) models.push_back("chain" + std::to_string(n));
    models.push_back("fourbar");
    for (const auto& m : models) {
      auto* b = benchmark::RegisterBenchmark(("BM_Rkf45Step/" + solver + "/" + m).c_str(), rkf45Bench, m, solver);
      b->Unit(benchmark::kMicrosecond);
      // 6 acceleration analyses + NR position analysis + velocity analysis: >= 8 factorisations
      if (m != "fourbar") limitIterations(b, solver, std::stoi(m.substr(5)), 8);
    }
  }
  return true;
}();

}  // namespace
