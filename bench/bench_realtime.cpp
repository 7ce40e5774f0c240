// BM_RealTime/<integrator>/<model>: the fixed-step real-time mode (issue 10). The model's own
// initial state (chains from rest, horizontal), assembled by Simulation::start(); then each
// benchmark iteration is one Simulation::advance(H), H = 1 ms (one step of the method and the
// projection of q and qd, NR tolerance 1e-10), on one core. Every step is timed by its own
// steady_clock reads; the counters:
//   rt_factor          H / (mean wall time of a step): simulated seconds per wall second
//   median_us, p999_us, worst_us, worst_over_median   of the steps' wall times (p999: the
//                      99.9th percentile; on a shared machine the worst is another process's
//                      time slice)
//   max_phi            the largest |Phi| after any step (checked outside the step's clock)
//   minor_faults       page faults (minor, getrusage) over the timed loop: 0 when nothing is
//                      allocated or first touched in it
// The run goes on past the model's t_end (the chains keep swinging), so every iteration count
// Google Benchmark picks is a valid run.
#include "fixture.hpp"

#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>

namespace {

using namespace skymbd;
using namespace skymbd::bench;

long minorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

void realTime(benchmark::State& state, const std::string& method, const std::string& model) {
  constexpr double kH = 1e-3;
  const System sys(modelByName(model));
  auto solver = makeLinearSolver("proposed", "sloan");
  solver->analyze(sys);
  SimulationOptions o;
  o.integrator = method;
  o.fixed_step = kH;
  o.nr_tol = 1e-10;
  Simulation sim(sys, *solver, o);
  sim.start();
  Analyzer& an = sim.analyzer();
  // the steps' times, every page touched before the timed loop
  std::vector<double> seconds(4000000, 0.0);
  std::size_t steps = 0;
  double max_phi = 0.0;
  // a few steps first: the first factorisations touch their memory
  for (int k = 0; k < 3; ++k)
    if (sim.advance(kH) != StepStatus::ok) fail(model + ": " + sim.lastError());
  const long faults0 = minorFaults();
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const StepStatus st = sim.advance(kH);
    const auto t1 = std::chrono::steady_clock::now();
    if (st != StepStatus::ok) fail(model + ": " + sim.lastError());
    if (steps < seconds.size()) seconds[steps++] = std::chrono::duration<double>(t1 - t0).count();
    double pos = 0.0, vel = 0.0;
    an.residuals(sim.time(), sim.q(), sim.qd(), pos, vel);
    max_phi = std::max(max_phi, pos);
  }
  const long faults = minorFaults() - faults0;
  seconds.resize(steps);
  std::sort(seconds.begin(), seconds.end());
  double sum = 0.0;
  for (double s : seconds) sum += s;
  const double median = seconds.empty() ? 0.0 : seconds[seconds.size() / 2];
  const double p999 = seconds.empty() ? 0.0 : seconds[seconds.size() * 999 / 1000];
  const double worst = seconds.empty() ? 0.0 : seconds.back();
  state.counters["rt_factor"] = sum > 0 ? kH * static_cast<double>(seconds.size()) / sum : 0.0;
  state.counters["median_us"] = 1e6 * median;
  state.counters["p999_us"] = 1e6 * p999;
  state.counters["worst_us"] = 1e6 * worst;
  state.counters["worst_over_median"] = median > 0 ? worst / median : 0.0;
  state.counters["max_phi"] = max_phi;
  state.counters["minor_faults"] = static_cast<double>(faults);
  state.counters["links"] = sys.numBodies();
}

const bool registered = [] {
  for (const char* method : {"rk4", "bs32", "dopri5"})
    for (const char* model : {"chain7", "fourbar", "chain64", "chain1024"})
      benchmark::RegisterBenchmark((std::string("BM_RealTime/") + method + "/" + model).c_str(), realTime,
                                   std::string(method), std::string(model))
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
  return true;
}();

}  // namespace
