// Every joint type and load through one set of checks: Jacobian against central differences of
// Phi, gamma against a difference of Phi_q(q) qd along qd, Q against the virtual work of the
// loads, Phi_q x and Phi_q^T y using the same blocks.
#include "assembly/system.hpp"
#include "test_models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using namespace skymbd;
using skymbd::fixtures::randomVector;

// dense Phi_q (nc x nq) from the blocks
std::vector<double> denseJacobian(const System& sys, const Evaluation& ev) {
  std::vector<double> J(static_cast<std::size_t>(sys.nc() * sys.nq()), 0.0);
  for (const JointEnd& e : sys.ends())
    for (int r = 0; r < e.rows; ++r)
      for (int c = 0; c < 3; ++c) J[(sys.rowStart(e.joint) + r) * sys.nq() + 3 * e.body + c] += ev.jac[e.offset + 3 * r + c];
  return J;
}

class AllJointTypes : public ::testing::Test {
 protected:
  System sys{fixtures::allJointTypes()};
  std::mt19937_64 rng{2026};
};

TEST_F(AllJointTypes, JacobianMatchesCentralDifferencesOfPhi) {
  Evaluation ev = sys.makeEvaluation(), ep = sys.makeEvaluation(), em = sys.makeEvaluation();
  const int nq = sys.nq(), nc = sys.nc();
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> q = randomVector(rng, nq, 2.0);
    sys.evaluate(0.0, q.data(), nullptr, System::kJacobian, ev);
    const std::vector<double> J = denseJacobian(sys, ev);
    const double h = 1e-6;
    for (int c = 0; c < nq; ++c) {
      std::vector<double> qp = q, qm = q;
      qp[c] += h;
      qm[c] -= h;
      sys.evaluate(0.0, qp.data(), nullptr, System::kPhi, ep);
      sys.evaluate(0.0, qm.data(), nullptr, System::kPhi, em);
      for (int r = 0; r < nc; ++r) EXPECT_NEAR(J[r * nq + c], (ep.Phi[r] - em.Phi[r]) / (2 * h), 1e-8) << "row " << r << " col " << c;
    }
  }
}

TEST_F(AllJointTypes, GammaIsMinusTheVelocityDerivativeOfPhiqQd) {
  // gamma = -(Phi_q qd)_q qd for scleronomic joints: difference Phi_q qd along q + s qd
  Evaluation ev = sys.makeEvaluation(), ep = sys.makeEvaluation(), em = sys.makeEvaluation();
  const int nq = sys.nq(), nc = sys.nc();
  std::vector<double> vp(static_cast<std::size_t>(nc)), vm(static_cast<std::size_t>(nc));
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> q = randomVector(rng, nq, 2.0), qd = randomVector(rng, nq, 3.0);
    sys.evaluate(0.0, q.data(), qd.data(), System::kGamma, ev);
    const double h = 1e-6;
    std::vector<double> qp = q, qm = q;
    for (int i = 0; i < nq; ++i) qp[i] += h * qd[i], qm[i] -= h * qd[i];
    sys.evaluate(0.0, qp.data(), nullptr, System::kJacobian, ep);
    sys.evaluate(0.0, qm.data(), nullptr, System::kJacobian, em);
    sys.multiplyJacobian(ep, qd.data(), vp.data());
    sys.multiplyJacobian(em, qd.data(), vm.data());
    for (int r = 0; r < nc; ++r) EXPECT_NEAR(ev.gamma[r], -(vp[r] - vm[r]) / (2 * h), 1e-6 * (1 + std::abs(ev.gamma[r]))) << "row " << r;
  }
}

TEST_F(AllJointTypes, JacobianAndTransposeUseTheSameBlocks) {
  Evaluation ev = sys.makeEvaluation();
  const int nq = sys.nq(), nc = sys.nc();
  std::vector<double> q = randomVector(rng, nq, 2.0), x = randomVector(rng, nq, 1.0), y = randomVector(rng, nc, 1.0);
  sys.evaluate(0.0, q.data(), nullptr, System::kJacobian, ev);
  std::vector<double> Jx(static_cast<std::size_t>(nc)), JTy(static_cast<std::size_t>(nq), 0.0);
  sys.multiplyJacobian(ev, x.data(), Jx.data());
  sys.addJacobianTranspose(ev, y.data(), JTy.data());
  // y . (J x) == (J^T y) . x
  double a = 0.0, b = 0.0;
  for (int i = 0; i < nc; ++i) a += y[i] * Jx[i];
  for (int i = 0; i < nq; ++i) b += JTy[i] * x[i];
  EXPECT_NEAR(a, b, 1e-12 * (1 + std::abs(a)));
}

TEST_F(AllJointTypes, GeneralisedForcesEqualTheVirtualWorkOfTheLoads) {
  // Q . dq = sum over loads of F . d r_P + T dphi + m g . d r, by differences of the point positions
  const Model& m = sys.model();
  Evaluation ev = sys.makeEvaluation();
  const int nq = sys.nq();
  std::vector<double> q = randomVector(rng, nq, 2.0);
  sys.evaluate(0.0, q.data(), nullptr, System::kForces, ev);
  auto pointOf = [&](const std::vector<double>& qq, const Load& l) {
    const double* qb = qq.data() + 3 * l.body;
    const double c = std::cos(qb[2]), s = std::sin(qb[2]);
    return Vec2(qb[0] + c * l.point.x() - s * l.point.y(), qb[1] + s * l.point.x() + c * l.point.y());
  };
  for (int c = 0; c < nq; ++c) {
    const double h = 1e-6;
    std::vector<double> qp = q, qm = q;
    qp[c] += h;
    qm[c] -= h;
    double work = 0.0;
    const int b = c / 3;
    if (c % 3 < 2) work += m.bodies[b].mass * m.gravity[c % 3] * 2 * h;
    for (const Load& l : m.loads) {
      if (l.type == LoadType::torque) {
        if (c == 3 * l.body + 2) work += l.torque.value(0.0) * 2 * h;
        continue;
      }
      const double phi = q[3 * l.body + 2];
      const Vec2 Fl = l.forceAt(0.0);
      const Vec2 F = l.body_frame ? Vec2(std::cos(phi) * Fl.x() - std::sin(phi) * Fl.y(),
                                         std::sin(phi) * Fl.x() + std::cos(phi) * Fl.y())
                                  : Fl;
      work += F.dot(pointOf(qp, l) - pointOf(qm, l));
    }
    EXPECT_NEAR(ev.Q[c], work / (2 * h), 1e-8) << "coordinate " << c;
  }
}

TEST(SystemLayout, RowsBlocksAndMassOfTheFourbar) {
  Model m;
  m.bodies = {fixtures::rod("a", 1, {0, 0.5}, 1.5), fixtures::rod("b", 2, {1, 1}, 0.0)};
  m.joints = {fixtures::joint("A", JointType::revolute, kGround, {0, 0}, 0, {-0.5, 0}),
              fixtures::joint("W", JointType::fixed, 0, {0.5, 0}, 1, {-1, 0})};
  const System sys(m);
  EXPECT_EQ(sys.nq(), 6);
  EXPECT_EQ(sys.nc(), 5);
  EXPECT_EQ(sys.rowStart(1), 2);
  EXPECT_EQ(sys.ends().size(), 3u);  // the ground end of A has no block
  EXPECT_EQ(sys.jacSize(), static_cast<std::size_t>(2 * 3 + 3 * 3 + 3 * 3));
  EXPECT_DOUBLE_EQ(sys.massInvDiag()[2], 12.0);
  EXPECT_DOUBLE_EQ(sys.massInvDiag()[5], 12.0 / 8.0);
}

// Forces applied from outside (a controller: Python's Simulation.applied) exist once asked for:
// before, nothing is applied and Q is the loads' and gravity's alone; after, each body's fx, fy
// and torque add to its Q, and their power counts as input
TEST(SystemLayout, AppliedForcesAreMadeWhenAskedForAndAddToQ) {
  Model m;
  m.gravity = Vec2(0.0, -9.81);
  m.bodies = {fixtures::rod("a", 2, {0, 0.5}, 1.5), fixtures::rod("b", 3, {1, 1}, 0.0)};
  m.joints = {fixtures::joint("A", JointType::revolute, kGround, {0, 0}, 0, {-0.5, 0})};
  System sys(m);
  const System& csys = sys;
  EXPECT_EQ(csys.appliedForces(), nullptr);
  EXPECT_FALSE(sys.hasUncountedWork());
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  qd = {0.1, -0.2, 0.3, 0.4, 0.5, -0.6};
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), qd.data(), System::kForces, ev);
  const std::vector<double> Q0 = ev.Q;
  EXPECT_EQ(Q0, (std::vector<double>{0.0, -2 * 9.81, 0.0, 0.0, -3 * 9.81, 0.0}));
  double d0 = 0.0, in0 = 0.0;
  sys.loadPower(0.0, q.data(), qd.data(), d0, in0);
  EXPECT_EQ(in0, 0.0);

  double* a = sys.appliedForces();
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(csys.appliedForces(), a);
  for (int i = 0; i < sys.nv(); ++i) EXPECT_EQ(a[i], 0.0);
  a[3] = 1.5, a[4] = -2.0, a[5] = 0.25;  // on body b
  EXPECT_TRUE(sys.hasUncountedWork());
  sys.evaluate(0.0, q.data(), qd.data(), System::kForces, ev);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(ev.Q[i], Q0[i]);
  EXPECT_EQ(ev.Q[3], 1.5);
  EXPECT_DOUBLE_EQ(ev.Q[4], -3 * 9.81 - 2.0);
  EXPECT_EQ(ev.Q[5], 0.25);
  double d = 0.0, in = 0.0;
  sys.loadPower(0.0, q.data(), qd.data(), d, in);
  EXPECT_DOUBLE_EQ(in, 1.5 * 0.4 - 2.0 * 0.5 + 0.25 * -0.6);
}

TEST(SystemLayout, ConsistentStatesHaveZeroViolation) {
  const System sys(fixtures::sliderCrank());
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), qd.data(), System::kPhi, ev);
  EXPECT_LT(sys.maxViolation(ev), 1e-15);
  // a known perturbation: moving the slider by 0.01 along y opens joint S by exactly 0.01
  // (and joint C by the same amount)
  q[3 * 2 + 1] += 0.01;
  int worst = -1;
  sys.evaluate(0.0, q.data(), qd.data(), System::kPhi, ev);
  EXPECT_NEAR(sys.maxViolation(ev, &worst), 0.01, 1e-15);
  EXPECT_NEAR(std::abs(ev.Phi[sys.rowStart(3) + 1]), 0.01, 1e-15);
}

}  // namespace

namespace {

// The potential in System::energy is that of the generalised forces: -dV/dq = Q at random
// states (central differences), for gravity, forces in global axes and torques.
TEST(SystemEnergy, PotentialGradientIsMinusTheGeneralisedForces) {
  skymbd::Model m = skymbd::fixtures::allJointTypes();
  m.gravity = skymbd::Vec2(0.7, -9.81);
  for (auto& l : m.loads) l.body_frame = false;
  const skymbd::System sys(m);
  ASSERT_FALSE(sys.hasUncountedWork());
  std::mt19937_64 rng(11);
  skymbd::Evaluation ev = sys.makeEvaluation();
  for (int trial = 0; trial < 5; ++trial) {
    auto q = skymbd::fixtures::randomVector(rng, sys.nq(), 2.0);
    const std::vector<double> zero(static_cast<std::size_t>(sys.nq()), 0.0);
    sys.evaluate(0.0, q.data(), zero.data(), skymbd::System::kForces, ev);
    for (int i = 0; i < sys.nq(); ++i) {
      const double h = 1e-6, qi = q[i];
      q[i] = qi + h;
      const double vp = sys.energy(0.0, q.data(), zero.data());
      q[i] = qi - h;
      const double vm = sys.energy(0.0, q.data(), zero.data());
      q[i] = qi;
      EXPECT_NEAR(-(vp - vm) / (2 * h), ev.Q[i], 1e-7 * std::max(1.0, std::abs(ev.Q[i]))) << "coordinate " << i;
    }
  }
}

TEST(SystemThreads, ParallelEvaluationIsBitIdentical) {
  skymbd::Model m = skymbd::fixtures::allJointTypes();
  // many copies of the all-types set, so the parallel path is taken
  const skymbd::Model one = m;
  for (int c = 1; c < 300; ++c) {
    std::string suffix = std::to_string(c);
    suffix.insert(suffix.begin(), '_');
    const int b0 = static_cast<int>(m.bodies.size());
    for (skymbd::Body b : one.bodies) {
      b.name += suffix;
      m.bodies.push_back(b);
    }
    for (skymbd::Joint j : one.joints) {
      j.name += suffix;
      if (j.body_i != skymbd::kGround) j.body_i += b0;
      if (j.body_j != skymbd::kGround) j.body_j += b0;
      m.joints.push_back(j);
    }
  }
  // two loads on some bodies, so that the order of the sums in Q matters
  for (int b = 0; b < static_cast<int>(m.bodies.size()); b += 7) {
    skymbd::Load f;
    f.name = "f" + std::to_string(b);
    f.body = b;
    f.point = {0.1, -0.2};
    f.force_x = skymbd::TimeFunction(0.3 + b);
    f.force_y = skymbd::TimeFunction(-1.7);
    f.body_frame = b % 2 == 0;
    m.loads.push_back(f);
    skymbd::Load t;
    t.name = "t" + std::to_string(b);
    t.type = skymbd::LoadType::torque;
    t.body = b;
    t.torque = skymbd::TimeFunction(0.1 * b + 0.01);
    m.loads.push_back(t);
  }
  skymbd::System serial(m), parallel(m), grouped(m);
  parallel.setThreads(2);
  // groups as a partition would give them: five groups, bodies scattered over them
  std::vector<int> group(m.bodies.size());
  for (std::size_t b = 0; b < group.size(); ++b) group[b] = static_cast<int>((b * 7919) % 5);
  grouped.setThreads(2, group);
  std::mt19937_64 rng(5);
  const auto q = skymbd::fixtures::randomVector(rng, serial.nq(), 2.0), qd = skymbd::fixtures::randomVector(rng, serial.nq(), 2.0);
  skymbd::Evaluation a = serial.makeEvaluation(), b = parallel.makeEvaluation(), c = grouped.makeEvaluation();
  serial.evaluate(0.0, q.data(), qd.data(), skymbd::System::kAll, a);
  parallel.evaluate(0.0, q.data(), qd.data(), skymbd::System::kAll, b);
  grouped.evaluate(0.0, q.data(), qd.data(), skymbd::System::kAll, c);
  for (const skymbd::Evaluation* e : {&b, &c}) {
    EXPECT_EQ(a.Phi, e->Phi);
    EXPECT_EQ(a.jac, e->jac);
    EXPECT_EQ(a.gamma, e->gamma);
    EXPECT_EQ(a.Q, e->Q);
  }
  // bad groupings are refused and leave the grouping as it was
  EXPECT_THROW(grouped.setThreads(2, std::vector<int>(3, 0)), std::invalid_argument);
  std::vector<int> bad = group;
  bad[4] = -1;
  EXPECT_THROW(grouped.setThreads(2, bad), std::invalid_argument);
  bad[4] = 2000000000;
  EXPECT_THROW(grouped.setThreads(2, bad), std::invalid_argument);
  skymbd::Evaluation d = grouped.makeEvaluation();
  grouped.evaluate(0.0, q.data(), qd.data(), skymbd::System::kAll, d);
  EXPECT_EQ(grouped.threads(), 2);
  EXPECT_EQ(a.jac, d.jac);
  EXPECT_EQ(a.Q, d.Q);
}

}  // namespace
