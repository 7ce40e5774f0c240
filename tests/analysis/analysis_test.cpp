// Position, velocity and acceleration analyses: the optimality conditions of local
// parametrization (Eqs. 7-8, 12), consistent initial conditions, and the failure messages.
#include "analysis/simulation.hpp"
#include "io/model_io.hpp"
#include "test_models.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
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

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// An analysis at the (t, q) of the Jacobian evaluated last takes that Jacobian and, while the
// solver holds it, its factorisation: what an integration step does (an FSAL stage, then the
// projection there; the velocity analysis where the position analysis ended; rkf45's first
// stage at the projected state). Every result must be the bits of an Analyzer that starts afresh.
TEST_P(Solvers, AnAnalysisAtTheLastJacobiansPointReusesItToTheBit) {
  Model m = io::makeFourbar();
  m.bodies[1].position += Vec2(0.05, -0.04);  // off the manifold: the projection iterates
  System sys(m);
  auto solver = makeLinearSolver(GetParam());
  solver->analyze(sys);
  Analyzer an(sys, *solver);
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  std::mt19937_64 rng(5);
  an.reuseJacobians(true);
  qd = fixtures::randomVector(rng, sys.nq(), 1.0);
  const int nq = sys.nq(), nc = sys.nc();
  const double t = 0.25;
  // the same call on an Analyzer and solver of its own, made for it
  auto fresh = [&](auto&& call) {
    auto s = makeLinearSolver(GetParam());
    s->analyze(sys);
    Analyzer a(sys, *s);
    a.reuseJacobians(true);
    return call(a);
  };
  using Out = std::vector<std::vector<double>>;
  auto accel = [&](const std::vector<double>& qq, const std::vector<double>& vv) {
    return [qq, vv, nq, nc, t](Analyzer& a) {
      std::vector<double> qdd(static_cast<std::size_t>(nq)), lambda(static_cast<std::size_t>(nc));
      EXPECT_TRUE(a.acceleration(t, qq.data(), vv.data(), qdd.data(), lambda.data()).ok());
      return Out{qdd, lambda};
    };
  };
  // 1. the acceleration off the manifold, as an FSAL stage at the end of a step
  const Out a1 = accel(q, qd)(an);
  EXPECT_TRUE(sameBits(a1[0], fresh(accel(q, qd))[0]));
  // 2. the projection from there: its first iteration takes that Jacobian and factorisation
  std::uint64_t rev = solver->revision();
  std::vector<double> qp = q;
  const NewtonResult r = an.position(t, qp.data(), 1e-12, 20);
  ASSERT_TRUE(r.ok());
  ASSERT_GE(r.iterations, 2);
  EXPECT_EQ(solver->revision() - rev, static_cast<std::uint64_t>(r.iterations - 1)) << "one factorisation reused";
  std::vector<double> qf = q;
  const NewtonResult rf = fresh([&](Analyzer& a) { return a.position(t, qf.data(), 1e-12, 20); });
  EXPECT_EQ(rf.iterations, r.iterations);
  EXPECT_TRUE(sameBits(qp, qf));
  // 3. the velocity analysis where the last iteration evaluated Phi_q: the Jacobian reused, one factorisation
  rev = solver->revision();
  std::vector<double> vp = qd, vf = qd;
  ASSERT_TRUE(an.velocity(t, qp.data(), vp.data()).ok());
  EXPECT_EQ(solver->revision() - rev, 1u);
  ASSERT_TRUE(fresh([&](Analyzer& a) { return a.velocity(t, qp.data(), vf.data()); }).ok());
  EXPECT_TRUE(sameBits(vp, vf));
  // 4. the acceleration at the projected state (rkf45's next first stage): nothing factorised
  rev = solver->revision();
  const Out a4 = accel(qp, vp)(an);
  EXPECT_EQ(solver->revision(), rev);
  const Out a4f = fresh(accel(qp, vp));
  EXPECT_TRUE(sameBits(a4[0], a4f[0]));
  EXPECT_TRUE(sameBits(a4[1], a4f[1]));
  // 5. another Analyzer on the same solver factorises elsewhere: this one factorises again
  {
    Analyzer other(sys, *solver);
    (void)accel(q, qd)(other);
  }
  rev = solver->revision();
  const Out a5 = accel(qp, vp)(an);
  EXPECT_EQ(solver->revision() - rev, 1u);
  EXPECT_TRUE(sameBits(a5[0], a4f[0]));
  EXPECT_TRUE(sameBits(a5[1], a4f[1]));
  // 6. the system's removed rows replaced: the Jacobian is evaluated (and factorised) again
  sys.setRemovedRows({});
  rev = solver->revision();
  const Out a6 = accel(qp, vp)(an);
  EXPECT_EQ(solver->revision() - rev, 1u);
  EXPECT_TRUE(sameBits(a6[0], a4f[0]));
  // 7. a different point, if only in a last bit, or in the time: evaluated afresh
  std::vector<double> qn = qp;
  qn[2] = std::nextafter(qn[2], 10.0);
  rev = solver->revision();
  const Out a7 = accel(qn, vp)(an);
  EXPECT_EQ(solver->revision() - rev, 1u);
  EXPECT_TRUE(sameBits(a7[0], fresh(accel(qn, vp))[0]));
  rev = solver->revision();
  std::vector<double> v8 = vp;
  ASSERT_TRUE(an.velocity(t + 1e-3, qn.data(), v8.data()).ok());
  EXPECT_EQ(solver->revision() - rev, 1u);
  // 8. off (the default, and the benchmarks' analyses at one state): every analysis factorises
  an.reuseJacobians(false);
  rev = solver->revision();
  (void)accel(qn, vp)(an);
  (void)accel(qn, vp)(an);
  EXPECT_EQ(solver->revision() - rev, 2u);
}

INSTANTIATE_TEST_SUITE_P(Both, Solvers, ::testing::Values("proposed", "conventional"));

}  // namespace
