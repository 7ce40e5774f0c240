// Hot paths allocate nothing: every analysis and every integrator right-hand side and
// projection, after the structure is built, runs without a call to operator new.
#include "analysis/simulation.hpp"
#include "io/ladder.hpp"
#include "io/model_io.hpp"
#include "partition/partition.hpp"
#include "solvers/partitioned.hpp"
#include "test_models.hpp"

#include <gtest/gtest.h>

#include "alloc_counter.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace skymbd;

using skymbd::testing_alloc::Counting;

TEST(Counting, SeesAnAllocation) {
  Counting c;
  auto* v = new std::vector<double>(100);
  const long n = c.count();
  delete v;
  EXPECT_GE(n, 2);
}

class BothSolvers : public ::testing::TestWithParam<const char*> {};

// After a warm-up (first use may size lazily; OpenMP creates its thread pool on the first
// parallel region), the integrator's right-hand side, a projection from off the manifold, and
// the acceleration and velocity analyses run without an allocation.
void expectNoAllocation(const System& sys, LinearSolver& solver, const std::string& what,
                        const SimulationOptions& options = {}) {
  Simulation sim(sys, solver, options);
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  sim.assemble(0.0, q, qd);
  std::vector<double> y(q), ydot(static_cast<std::size_t>(sim.stateSize())), qdd(q.size()),
      lambda(static_cast<std::size_t>(sys.nc()));
  y.insert(y.end(), qd.begin(), qd.end());
  y.resize(static_cast<std::size_t>(sim.stateSize()), 0.0);
  // a state off the manifold, so the projection iterates
  std::vector<double> yoff = y;
  for (std::size_t i = 0; i < yoff.size(); ++i) yoff[i] += 1e-5 * std::sin(1.0 + static_cast<double>(i));
  std::vector<double> ywarm = yoff;
  sim.rhs(0.0, y.data(), ydot.data());
  ASSERT_EQ(sim.project(0.0, ywarm.data()), StepStatus::ok) << what;
  Counting c;
  ASSERT_EQ(sim.rhs(0.0, y.data(), ydot.data()), StepStatus::ok);
  ASSERT_EQ(sim.project(0.0, yoff.data()), StepStatus::ok);
  ASSERT_TRUE(sim.analyzer().acceleration(0.0, q.data(), qd.data(), qdd.data(), lambda.data()).ok());
  ASSERT_TRUE(sim.analyzer().velocity(0.0, q.data(), qd.data()).ok());
  EXPECT_EQ(c.count(), 0) << what;
}

TEST_P(BothSolvers, AnalysesAndIntegratorCallbacksDoNotAllocate) {
  for (const Model& m : {io::makeChain(16), io::makeFourbar(), fixtures::sliderCrank()}) {
    const System sys(m);
    auto solver = makeLinearSolver(GetParam());
    solver->analyze(sys);
    expectNoAllocation(sys, *solver, m.name + " " + GetParam());
  }
}

// Force elements with expressions, springs on two bodies, drivers, and the energy integrals
TEST_P(BothSolvers, ElementsWithExpressionsAndDriversDoNotAllocate) {
  Model m = fixtures::sliderCrankWithShock();
  m.loads[0].actuator = TimeFunction::parse("5*sin(3*t) + step(t, 0, 0, 1, 2)");
  Load r = m.loads[0];
  r.name = "twist";
  r.type = LoadType::rotational_spring_damper;
  r.body = 0;
  r.body_j = 1;
  m.loads.push_back(r);
  Load f;
  f.name = "push";
  f.type = LoadType::force;
  f.body = 1;
  f.body_frame = true;
  f.force_x = TimeFunction::parse("2*cos(t)");
  m.loads.push_back(f);
  Model driven = io::makeFourbar();
  Driver d;
  d.name = "motor";
  d.type = DriverType::joint;
  d.joint = 0;
  d.position = TimeFunction::parse("pi/2 + 2*pi*t + 0.1*sin(t)");
  driven.drivers.push_back(d);
  SimulationOptions energy;
  energy.track_energy = true;
  for (const Model& mm : {m, driven}) {
    const System sys(mm);
    auto solver = makeLinearSolver(GetParam());
    solver->analyze(sys);
    expectNoAllocation(sys, *solver, mm.name + " " + GetParam());
    expectNoAllocation(sys, *solver, mm.name + " with energy " + GetParam(), energy);
  }
}

// A spatial chain with a rotational spring-damper at every joint (generalized-alpha's Newton
// matrix then has load rows: ImplicitNewton with 6-column blocks, the loads' Jacobians by
// System::loadJacobiansSpatial)
Model spatialSpringChain() {
  Model m = io::makeSpatialChain(8, Vec3(0.2, 0.4, 1.0));
  fixtures::addRotationalSpringDampers(m, 1e3, 0.5);
  return m;
}

// The real-time loop: after start() and one warm-up step, Simulation::advance allocates nothing,
// with every integrator (its stages, the projection and the step timing), planar and spatial;
// h alternates between 2 and 1 ms, so that generalized-alpha sets its Newton matrix up anew at
// every step (it keeps it while h stays within 20 %)
TEST_P(BothSolvers, AdvanceDoesNotAllocate) {
  for (const Model& m : {io::makeChain(16), io::makeFourbar(), fixtures::sliderCrankWithShock(), spatialSpringChain()})
    for (const char* method : {"rkf45", "dopri5", "bs32", "rk4", "genalpha"}) {
      const System sys(m);
      auto solver = makeLinearSolver(GetParam());
      solver->analyze(sys);
      SimulationOptions o;
      o.integrator = method;
      o.nr_tol = 1e-10;
      Simulation sim(sys, *solver, o);
      sim.start();
      ASSERT_EQ(sim.advance(1e-3), StepStatus::ok) << sim.lastError();
      const long evals = sim.stepStats().rhs_evals, setups = sim.stepStats().newton_setups;
      Counting c;
      for (int k = 0; k < 50; ++k) ASSERT_EQ(sim.advance(k % 2 ? 1e-3 : 2e-3), StepStatus::ok) << sim.lastError();
      const long n = c.count();
      EXPECT_EQ(n, 0) << m.name << " " << method << " " << GetParam();
      EXPECT_EQ(sim.stepStats().steps, 51);
      EXPECT_GE(sim.stepStats().rhs_evals, evals + 50);  // the steps were taken
      EXPECT_NEAR(sim.time(), 0.076, 1e-12);
      if (std::string(method) == "genalpha") {
        EXPECT_GE(sim.stepStats().newton_setups, setups + 50) << m.name;
      }
    }
}

INSTANTIATE_TEST_SUITE_P(Both, BothSolvers, ::testing::Values("proposed", "conventional"));

// The partitioned solver, serially (chain16, K = 2) and on 2 threads (a 495-body ladder with
// 550 joints, K = 4: enough bodies for the subsystems and enough joints for the grouped
// evaluation to run on threads).
TEST(Partitioned, AnalysesDoNotAllocateSeriallyOrOnThreads) {
  struct Case {
    Model m;
    int K, threads;
  };
  for (const Case& c : {Case{io::makeChain(16), 2, 1}, Case{io::makeLadder(220, 4), 4, 2}}) {
    System sys(c.m);
    if (c.threads > 1) {
      ASSERT_GE(sys.numBodies(), 256) << "the subsystems would run serially";
      ASSERT_GE(sys.numJoints(), 512) << "the evaluation would run serially";
    }
    PartitionedSolver solver(partitionAutomatic(c.m, c.K), c.threads);
    sys.setThreads(c.threads, solver.partition().body_subsystem);
    solver.analyze(sys);
    expectNoAllocation(sys, solver, c.m.name + " K=" + std::to_string(c.K) + " threads=" + std::to_string(c.threads));
  }
}

// Spatial models (6-column blocks, M^-1 per body a 6 x 6 block): the evaluation, every solver's
// factorisation and solve and the acceleration analysis allocate nothing (the other analyses
// and the integrators take planar models only so far)
TEST(Spatial, EvaluationFactorisationSolveAndAccelerationDoNotAllocate) {
  const Model m = io::makeSpatialChain(8, Vec3(0.2, 0.4, 1.0));
  const System sys(m);
  std::vector<std::unique_ptr<LinearSolver>> solvers;
  solvers.push_back(makeLinearSolver("proposed"));
  solvers.push_back(makeLinearSolver("conventional"));
  solvers.push_back(std::make_unique<PartitionedSolver>(partitionAutomatic(m, 2), 1));
  for (auto& solver : solvers) {
    solver->analyze(sys);
    Analyzer an(sys, *solver);
    Evaluation ev = sys.makeEvaluation();
    std::vector<double> q, qd;
    sys.initialState(q, qd);
    const std::vector<double> r1(static_cast<std::size_t>(sys.nv()), 1.0), r2(static_cast<std::size_t>(sys.nc()), 0.5);
    std::vector<double> x(r1.size()), y(r2.size());
    const auto once = [&] {
      sys.evaluate(0.0, q.data(), qd.data(), System::kAll, ev);
      ASSERT_TRUE(solver->factorize(sys, ev).ok());
      solver->solve(sys, ev, r1.data(), r2.data(), x.data(), y.data());
      ASSERT_TRUE(an.acceleration(0.0, q.data(), qd.data(), x.data(), y.data()).ok());
    };
    once();
    Counting c;
    once();
    EXPECT_EQ(c.count(), 0) << solver->name();
  }
}

}  // namespace
