// Whole simulations: closed-form pendulum period, conservation of energy, constraint
// residuals at every report, and the two solvers along the same trajectory.
#include "analysis/simulation.hpp"
#include "io/model_io.hpp"
#include "reference/joint_angle_chain.hpp"
#include "test_models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace {

using namespace skymbd;

struct Trajectory {
  std::vector<double> t;
  std::vector<std::vector<double>> q, qd, qdd;
  SimulationResult result;
};

Trajectory simulate(const Model& m, const char* solver_name, double tol, double t_end, double report_step,
                    double nr_tol = -1.0) {
  const System sys(m);
  auto solver = makeLinearSolver(solver_name);
  solver->analyze(sys);
  SimulationOptions o;
  o.tol = tol;
  o.nr_tol = nr_tol > 0 ? nr_tol : tol;
  o.t_end = t_end;
  o.report_step = report_step;
  Simulation sim(sys, *solver, o);
  Trajectory tr;
  const int nq = sys.nq();
  tr.result = sim.run([&](double t, const double* q, const double* qd, const double* qdd, const double*) {
    tr.t.push_back(t);
    tr.q.emplace_back(q, q + nq);
    tr.qd.emplace_back(qd, qd + nq);
    tr.qdd.emplace_back(qdd, qdd + nq);
    return true;
  });
  return tr;
}

Model pendulum(double amplitude) {
  // one rod L = 1, m = 1 pinned at its end, released at rest `amplitude` from hanging
  Model m;
  m.name = "pendulum";
  const double phi = -std::numbers::pi / 2 + amplitude;
  m.bodies = {fixtures::rod("rod", 1.0, {0.5 * std::cos(phi), 0.5 * std::sin(phi)}, phi)};
  m.bodies[0].mass = 1.0;
  m.bodies[0].inertia = 1.0 / 12.0;
  m.joints = {fixtures::joint("pin", JointType::revolute, kGround, {0, 0}, 0, {-0.5, 0})};
  return m;
}

class BothSolvers : public ::testing::TestWithParam<const char*> {};

TEST_P(BothSolvers, PendulumSmallAmplitudePeriodIsTheClosedForm) {
  const double amp = 1e-3;
  const Trajectory tr = simulate(pendulum(amp), GetParam(), 1e-10, 5.0, 0.01);
  ASSERT_TRUE(tr.result.ok) << tr.result.error;
  // upward crossings of phi = -pi/2, located by cubic Hermite interpolation on (phi, w)
  std::vector<double> crossings;
  for (std::size_t k = 1; k < tr.t.size(); ++k) {
    const double f0 = tr.q[k - 1][2] + std::numbers::pi / 2, f1 = tr.q[k][2] + std::numbers::pi / 2;
    if (!(f0 < 0 && f1 >= 0)) continue;
    const double h = tr.t[k] - tr.t[k - 1], d0 = tr.qd[k - 1][2] * h, d1 = tr.qd[k][2] * h;
    double s = f0 / (f0 - f1);
    for (int it = 0; it < 30; ++it) {  // Newton on the Hermite cubic
      const double s2 = s * s, s3 = s2 * s;
      const double p = (2 * s3 - 3 * s2 + 1) * f0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * f1 + (s3 - s2) * d1;
      const double dp = (6 * s2 - 6 * s) * f0 + (3 * s2 - 4 * s + 1) * d0 + (-6 * s2 + 6 * s) * f1 + (3 * s2 - 2 * s) * d1;
      s -= p / dp;
    }
    crossings.push_back(tr.t[k - 1] + s * h);
  }
  ASSERT_GE(crossings.size(), 2u);
  const double period = (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  const double expected = testref::pendulumSmallAmplitudePeriod(1.0, 1.0 / 12.0, 0.5, 9.81);
  // the amplitude correction (1 + amp^2 / 16) is 6e-8
  EXPECT_NEAR(period / expected, 1.0, 1e-6) << "period " << period << " expected " << expected;
}

TEST_P(BothSolvers, PendulumConservesEnergyAtTightTolerance) {
  const Trajectory tr = simulate(pendulum(2.5), GetParam(), 1e-10, 5.0, 0.05);
  ASSERT_TRUE(tr.result.ok) << tr.result.error;
  // scale: the potential energy swing m g L
  EXPECT_LT(tr.result.max_energy_change / (1.0 * 9.81 * 1.0), 1e-8);
}

TEST_P(BothSolvers, Chain7AndFourbarConserveEnergyAndStayOnTheManifold) {
  for (const Model& m : {io::makeChain(7), io::makeFourbar()}) {
    const double tol = 1e-10;
    const Trajectory tr = simulate(m, GetParam(), tol, 5.0, m.settings.report_step);
    ASSERT_TRUE(tr.result.ok) << tr.result.error;
    EXPECT_EQ(tr.t.size(), m.name == "fourbar" ? 251u : 101u);
    // energy scale: the largest kinetic energy along the run
    const System sys(m);
    double kmax = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) kmax = std::max(kmax, sys.kineticEnergy(tr.qd[k].data()));
    EXPECT_LT(tr.result.max_energy_change / kmax, 1e-7) << m.name;
    EXPECT_LE(tr.result.max_position_residual, tol) << m.name;
    EXPECT_LE(tr.result.max_velocity_residual, 1e-9) << m.name;
  }
}

TEST(Solvers, ProposedAndConventionalAgreeAlongTheTrajectoryForOneSecond) {
  for (const Model& m : {io::makeChain(7), io::makeFourbar(), fixtures::sliderCrank()}) {
    const Trajectory a = simulate(m, "proposed", 1e-10, 1.0, 0.05);
    const Trajectory b = simulate(m, "conventional", 1e-10, 1.0, 0.05);
    ASSERT_TRUE(a.result.ok && b.result.ok);
    ASSERT_EQ(a.t.size(), b.t.size());
    double dq = 0.0, dv = 0.0, da = 0.0, sa = 0.0;
    for (std::size_t k = 0; k < a.t.size(); ++k)
      for (std::size_t i = 0; i < a.q[k].size(); ++i) {
        dq = std::max(dq, std::abs(a.q[k][i] - b.q[k][i]));
        dv = std::max(dv, std::abs(a.qd[k][i] - b.qd[k][i]));
        da = std::max(da, std::abs(a.qdd[k][i] - b.qdd[k][i]));
        sa = std::max(sa, std::abs(b.qdd[k][i]));
      }
    EXPECT_LT(dq, 1e-8) << m.name;
    EXPECT_LT(dv, 1e-8) << m.name;
    EXPECT_LT(da, 1e-8 * std::max(1.0, sa)) << m.name;
  }
}

// Constant loads in global axes and torques have potentials (-F . r_P, -tau phi): with them the
// energy stays constant; a force in body axes does work that energy() leaves out.
TEST(Simulation, PendulumWithConstantLoadsConservesEnergyWithTheirPotentials) {
  Model m = pendulum(1.0);
  Load f;
  f.name = "push";
  f.body = 0;
  f.point = Vec2(0.5, 0.1);
  f.force_x = TimeFunction(3.0);
  f.force_y = TimeFunction(1.5);
  m.loads.push_back(f);
  Load t;
  t.name = "motor";
  t.type = LoadType::torque;
  t.body = 0;
  t.torque = TimeFunction(-2.0);  // against the push: the pendulum swings instead of running away
  m.loads.push_back(t);
  const System sys(m);
  EXPECT_FALSE(sys.hasUncountedWork());
  const Trajectory tr = simulate(m, "proposed", 1e-10, 5.0, 0.05);
  ASSERT_TRUE(tr.result.ok) << tr.result.error;
  double kmax = 0.0;
  for (const auto& v : tr.qd) kmax = std::max(kmax, sys.kineticEnergy(v.data()));
  ASSERT_GT(kmax, 1.0) << "the loads must move it";
  EXPECT_LT(tr.result.max_energy_change / kmax, 1e-8);

  // the same push in body axes: no potential, and the energy is seen to change
  m.loads[0].body_frame = true;
  const System follower(m);
  EXPECT_TRUE(follower.hasUncountedWork());
  const Trajectory tf = simulate(m, "proposed", 1e-8, 2.0, 0.05);
  ASSERT_TRUE(tf.result.ok) << tf.result.error;
  EXPECT_GT(tf.result.max_energy_change, 1e-3);
}

TEST(Simulation, SliderCrankConservesEnergyWithTranslationalJoint) {
  const Trajectory tr = simulate(fixtures::sliderCrank(), "proposed", 1e-10, 5.0, 0.05);
  ASSERT_TRUE(tr.result.ok) << tr.result.error;
  EXPECT_LT(tr.result.max_energy_change, 1e-7 * std::max(1.0, std::abs(tr.result.energy_initial)));
  // the slider stays on its line without turning
  for (const auto& q : tr.q) {
    EXPECT_NEAR(q[3 * 2 + 1], 0.0, 1e-10);
    EXPECT_NEAR(q[3 * 2 + 2], 0.0, 1e-10);
  }
}

TEST(Simulation, ReportTimesAreExactAndIncludeTheEnd) {
  const Trajectory tr = simulate(io::makeChain(3), "proposed", 1e-6, 1.0, 0.3);
  ASSERT_TRUE(tr.result.ok);
  ASSERT_EQ(tr.t.size(), 5u);  // 0, 0.3, 0.6, 0.9 and the end 1.0
  EXPECT_DOUBLE_EQ(tr.t[1], 0.3);
  EXPECT_DOUBLE_EQ(tr.t.back(), 1.0);
}

TEST(Simulation, ReportStepDoesNotChangeTheSolution) {
  // the same run reported every 0.05 s and every 0.5 s agrees at the common times
  const Trajectory fine = simulate(io::makeChain(5), "proposed", 1e-9, 2.0, 0.05);
  const Trajectory coarse = simulate(io::makeChain(5), "proposed", 1e-9, 2.0, 0.5);
  ASSERT_TRUE(fine.result.ok && coarse.result.ok);
  EXPECT_EQ(fine.result.stats.steps, coarse.result.stats.steps);
  for (std::size_t k = 0; k < coarse.t.size(); ++k)
    for (std::size_t i = 0; i < coarse.q[k].size(); ++i) EXPECT_NEAR(coarse.q[k][i], fine.q[10 * k][i], 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Both, BothSolvers, ::testing::Values("proposed", "conventional"));

}  // namespace
