// Position, velocity and acceleration analyses: the optimality conditions of local
// parametrization (Eqs. 7-8, 12), consistent initial conditions, and the failure messages.
#include "analysis/simulation.hpp"
#include "io/model_io.hpp"
#include "test_models.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <random>

namespace {

using namespace skymbd;

Eigen::MatrixXd denseJacobian(const System& sys, const Evaluation& ev) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(sys.nc(), sys.nq());
  for (const JointEnd& e : sys.ends())
    for (int r = 0; r < e.rows; ++r)
      for (int c = 0; c < 3; ++c) J(sys.rowStart(e.joint) + r, 3 * e.body + c) += ev.jac[e.offset + 3 * r + c];
  return J;
}

// |component of M v in the tangent space| : zero when M v is in the range of Phi_q^T
double tangentPart(const System& sys, const Eigen::VectorXd& Mv, const Eigen::MatrixXd& J) {
  const Eigen::MatrixXd N = Eigen::FullPivLU<Eigen::MatrixXd>(J).kernel();
  if (N.cols() == 0) return 0.0;
  (void)sys;
  return (N.transpose() * Mv).lpNorm<Eigen::Infinity>();
}

class Solvers : public ::testing::TestWithParam<const char*> {};

TEST_P(Solvers, FourbarWithCouplerFivePercentOffAssemblesToTheNearestConsistentState) {
  Model m = io::makeFourbar();
  // move the coupler by 5% of its length and turn it by 5% of a radian
  m.bodies[1].position += Vec2(0.15, -0.15);
  m.bodies[1].angle *= 1.05;
  const System sys(m);
  auto solver = makeLinearSolver(GetParam());
  solver->analyze(sys);
  Simulation sim(sys, *solver, {});
  std::vector<double> q, qd, q0;
  sys.initialState(q, qd);
  q0 = q;
  const int it = sim.assemble(0.0, q, qd);
  EXPECT_GT(it, 1);
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), nullptr, System::kPhi | System::kJacobian, ev);
  EXPECT_LT(sys.maxViolation(ev), 1e-10);
  // Eq. 7 at the solution: M (Z - Z_init) = -Phi_q^T mu, no component along the manifold
  Eigen::VectorXd Mdz(sys.nq());
  for (int i = 0; i < sys.nq(); ++i) Mdz[i] = sys.massDiag()[i] * (q[i] - q0[i]);
  EXPECT_LT(tangentPart(sys, Mdz, denseJacobian(sys, ev)), 1e-8);
  // still the open assembly: the crank stays near 90 degrees
  EXPECT_NEAR(q[2], m.bodies[0].angle, 0.3);
}

TEST_P(Solvers, VelocityAnalysisIsTheMassWeightedProjection) {
  const System sys(io::makeChain(7));
  auto solver = makeLinearSolver(GetParam());
  solver->analyze(sys);
  Analyzer an(sys, *solver);
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  std::mt19937_64 rng(3);
  const auto qd0 = fixtures::randomVector(rng, sys.nq(), 1.0);
  qd = qd0;
  ASSERT_TRUE(an.velocity(0.0, q.data(), qd.data()).ok());
  double pos, vel;
  an.residuals(0.0, q.data(), qd.data(), pos, vel);
  EXPECT_LT(vel, 1e-13);
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), nullptr, System::kJacobian, ev);
  Eigen::VectorXd Mdv(sys.nq());
  for (int i = 0; i < sys.nq(); ++i) Mdv[i] = sys.massDiag()[i] * (qd[i] - qd0[i]);
  EXPECT_LT(tangentPart(sys, Mdv, denseJacobian(sys, ev)), 1e-12);
}

TEST_P(Solvers, AccelerationsSatisfyTheConstraintsAndNewtonEuler) {
  const System sys(fixtures::sliderCrank());
  auto solver = makeLinearSolver(GetParam());
  solver->analyze(sys);
  Analyzer an(sys, *solver);
  std::vector<double> q, qd, qdd(sys.nq()), lambda(sys.nc());
  sys.initialState(q, qd);
  ASSERT_TRUE(an.acceleration(0.0, q.data(), qd.data(), qdd.data(), lambda.data()).ok());
  const Evaluation& ev = an.evaluation();
  const Eigen::MatrixXd J = denseJacobian(sys, ev);
  Eigen::Map<Eigen::VectorXd> a(qdd.data(), sys.nq()), l(lambda.data(), sys.nc());
  // Phi_q qdd = gamma and M qdd + Phi_q^T lambda = Q
  EXPECT_LT((J * a - Eigen::Map<const Eigen::VectorXd>(ev.gamma.data(), sys.nc())).lpNorm<Eigen::Infinity>(), 1e-11);
  Eigen::VectorXd res = J.transpose() * l - Eigen::Map<const Eigen::VectorXd>(ev.Q.data(), sys.nq());
  for (int i = 0; i < sys.nq(); ++i) res[i] += sys.massDiag()[i] * a[i];
  EXPECT_LT(res.lpNorm<Eigen::Infinity>(), 1e-11);
}

TEST_P(Solvers, ImpossibleClosureFailsWithTheResidualAndAJoint) {
  Model m = io::makeFourbar();
  m.joints[3].point_j = Vec2(10.0, 0.0);  // ground pivots 10 m apart: the loop cannot close
  const System sys(m);
  auto solver = makeLinearSolver(GetParam());
  solver->analyze(sys);
  Simulation sim(sys, *solver, {});
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  try {
    sim.assemble(0.0, q, qd);
    FAIL() << "assembled an impossible loop";
  } catch (const AssemblyError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("|Phi| ="), std::string::npos) << what;
    EXPECT_NE(what.find("joint '"), std::string::npos) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(Both, Solvers, ::testing::Values("proposed", "conventional"));

}  // namespace
