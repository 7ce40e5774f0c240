// The proposed solver against the conventional one and against dense algebra written here:
// the same KKT solution for every right-hand side, the same C whatever the joint order.
#include "analysis/simulation.hpp"
#include "io/ladder.hpp"
#include "io/model_io.hpp"
#include "solvers/linear_solver.hpp"
#include "test_models.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <random>

#include <unistd.h>

namespace {

using namespace skymbd;
using fixtures::randomVector;

Eigen::MatrixXd denseJacobian(const System& sys, const Evaluation& ev) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(sys.nc(), sys.nq());
  for (const JointEnd& e : sys.ends())
    for (int r = 0; r < e.rows; ++r)
      for (int c = 0; c < 3; ++c) J(sys.rowStart(e.joint) + r, 3 * e.body + c) += ev.jac[e.offset + 3 * r + c];
  return J;
}

// a consistent state near the model's initial one, with random consistent velocities
void randomConsistentState(const System& sys, LinearSolver& solver, std::mt19937_64& rng, std::vector<double>& q,
                           std::vector<double>& qd) {
  Simulation sim(sys, solver, {});
  sys.initialState(q, qd);
  sim.assemble(0.0, q, qd);
  qd = randomVector(rng, sys.nq(), 2.0);
  ASSERT_TRUE(sim.analyzer().velocity(0.0, q.data(), qd.data()).ok());
}

std::vector<Model> models() {
  return {io::makeChain(7), io::makeFourbar(), fixtures::sliderCrank(), io::makeChain(40)};
}

TEST(Solvers, ProposedAndConventionalSolveTheSameKktSystem) {
  std::mt19937_64 rng(11);
  for (const Model& m : models()) {
    const System sys(m);
    auto prop = makeLinearSolver("proposed");
    auto conv = makeLinearSolver("conventional");
    prop->analyze(sys);
    conv->analyze(sys);
    EXPECT_EQ(prop->matrixSize(), sys.nc());
    EXPECT_EQ(conv->matrixSize(), sys.nq() + sys.nc());
    Evaluation ev = sys.makeEvaluation();
    for (int trial = 0; trial < 5; ++trial) {
      std::vector<double> q, qd;
      randomConsistentState(sys, *prop, rng, q, qd);
      // a random (non-consistent) position is fine for the linear algebra too
      if (trial % 2) {
        auto dq = randomVector(rng, sys.nq(), 0.3);
        for (int i = 0; i < sys.nq(); ++i) q[i] += dq[i];
      }
      sys.evaluate(0.0, q.data(), qd.data(), System::kAll, ev);
      ASSERT_TRUE(prop->factorize(sys, ev).ok());
      ASSERT_TRUE(conv->factorize(sys, ev).ok());
      const auto r1 = randomVector(rng, sys.nq(), 5.0), r2 = randomVector(rng, sys.nc(), 5.0);
      std::vector<double> xp(sys.nq()), yp(sys.nc()), xc(sys.nq()), yc(sys.nc());
      prop->solve(sys, ev, r1.data(), r2.data(), xp.data(), yp.data());
      conv->solve(sys, ev, r1.data(), r2.data(), xc.data(), yc.data());
      // the KKT residuals, computed densely here
      const Eigen::MatrixXd J = denseJacobian(sys, ev);
      Eigen::Map<const Eigen::VectorXd> x(xp.data(), sys.nq()), y(yp.data(), sys.nc());
      Eigen::VectorXd M = Eigen::Map<const Eigen::VectorXd>(sys.massDiag().data(), sys.nq());
      const double res1 = (M.cwiseProduct(x) + J.transpose() * y - Eigen::Map<const Eigen::VectorXd>(r1.data(), sys.nq())).lpNorm<Eigen::Infinity>();
      const double res2 = (J * x - Eigen::Map<const Eigen::VectorXd>(r2.data(), sys.nc())).lpNorm<Eigen::Infinity>();
      EXPECT_LT(res1, 1e-9) << m.name;
      EXPECT_LT(res2, 1e-10) << m.name;
      double dx = 0, dy = 0, sx = 0, sy = 0;
      for (int i = 0; i < sys.nq(); ++i) dx = std::max(dx, std::abs(xp[i] - xc[i])), sx = std::max(sx, std::abs(xc[i]));
      for (int i = 0; i < sys.nc(); ++i) dy = std::max(dy, std::abs(yp[i] - yc[i])), sy = std::max(sy, std::abs(yc[i]));
      EXPECT_LT(dx, 1e-10 * (1 + sx)) << m.name;
      EXPECT_LT(dy, 1e-10 * (1 + sy)) << m.name;
    }
  }
}

// factorizeSolve (the acceleration analysis' path: the forward sweep inside the factorisation)
// gives the bits of factorize() then solve(), for every solver and ordering, planar models and
// the ladder's loops, and a later solve() with its factors is the plain one's too
TEST(Solvers, FactorizeSolveIsFactorizeThenSolveToTheBit) {
  std::mt19937_64 rng(23);
  std::vector<Model> ms = models();
  ms.push_back(io::makeLadder(12, 3));
  // spatial: groups of 5 and 6 rows
  ms.push_back(io::makeSpatialChain(9, Vec3(0.3, -0.5, 1.0)));
  ms.push_back(io::makeSpatialChain(5));
  for (const Model& m : ms) {
    const System sys(m);
    for (const std::string name : {"proposed", "conventional"})
      for (const std::string ordering : {"sloan", "natural", "shuffled"}) {
        if (name == "conventional" && ordering != "sloan") continue;
        auto a = makeLinearSolver(name, ordering), b = makeLinearSolver(name, ordering);
        a->analyze(sys);
        b->analyze(sys);
        Evaluation ev = sys.makeEvaluation();
        std::vector<double> q, qd;
        randomConsistentState(sys, *a, rng, q, qd);
        sys.evaluate(0.0, q.data(), qd.data(), System::kAll, ev);
        const auto r1 = randomVector(rng, sys.nv(), 5.0), r2 = randomVector(rng, sys.nc(), 5.0);
        std::vector<double> xa(sys.nv()), ya(sys.nc()), xb(sys.nv()), yb(sys.nc());
        ASSERT_TRUE(a->factorize(sys, ev).ok());
        a->solve(sys, ev, r1.data(), r2.data(), xa.data(), ya.data());
        const std::uint64_t rev = b->revision();
        ASSERT_TRUE(b->factorizeSolve(sys, ev, r1.data(), r2.data(), xb.data(), yb.data()).ok());
        EXPECT_NE(b->revision(), rev);  // a new factorisation
        for (int i = 0; i < sys.nv(); ++i) ASSERT_EQ(xb[i], xa[i]) << m.name << " " << name << " " << ordering;
        for (int i = 0; i < sys.nc(); ++i) ASSERT_EQ(yb[i], ya[i]) << m.name << " " << name << " " << ordering;
        const auto r3 = randomVector(rng, sys.nv(), 1.0);
        a->solve(sys, ev, r3.data(), r2.data(), xa.data(), ya.data());
        b->solve(sys, ev, r3.data(), r2.data(), xb.data(), yb.data());
        for (int i = 0; i < sys.nv(); ++i) ASSERT_EQ(xb[i], xa[i]) << m.name << " " << name;
        for (int i = 0; i < sys.nc(); ++i) ASSERT_EQ(yb[i], ya[i]) << m.name << " " << name;
      }
  }
}

TEST(Solvers, SchurComplementEqualsDenseProductInEveryOrdering) {
  for (const Model& m : models()) {
    const System sys(m);
    std::vector<double> q, qd;
    sys.initialState(q, qd);
    Evaluation ev = sys.makeEvaluation();
    sys.evaluate(0.0, q.data(), qd.data(), System::kJacobian, ev);
    const Eigen::MatrixXd J = denseJacobian(sys, ev);
    const Eigen::MatrixXd C = J * Eigen::Map<const Eigen::VectorXd>(sys.massInvDiag().data(), sys.nq()).asDiagonal() * J.transpose();
    for (const char* order : {"natural", "sloan", "rcm", "shuffled"}) {
      ProposedSolver s(order);
      s.analyze(sys);
      s.assemble(sys, ev);
      const auto& S = s.matrix();
      const auto& crow = s.rowOfModelRow();
      double err = 0.0;
      for (int a = 0; a < sys.nc(); ++a)
        for (int b = 0; b < sys.nc(); ++b) {
          int i = crow[a], j = crow[b];
          if (i < j) std::swap(i, j);
          const double v = S.inEnvelope(i, j) ? S.at(i, j) : 0.0;
          err = std::max(err, std::abs(v - C(a, b)));
        }
      EXPECT_LT(err, 1e-13) << m.name << " " << order;
    }
  }
}

TEST(Solvers, SloanKeepsTheChainEnvelopeBanded) {
  const System sys(io::makeChain(64));
  ProposedSolver sloan("sloan"), shuffled("shuffled"), natural("natural");
  for (auto* s : {&sloan, &shuffled, &natural}) s->analyze(sys);
  EXPECT_EQ(sloan.matrix().profile(), natural.matrix().profile());
  EXPECT_LE(sloan.matrix().bandwidth(), 3);
  EXPECT_GT(shuffled.matrix().profile(), 5 * sloan.matrix().profile());
}

TEST(Solvers, RedundantConstraintsAreASingularMatrixNotANan) {
  // two identical revolute joints: C is singular
  Model m = io::makeChain(2);
  Joint dup = m.joints[1];
  dup.name = "J2copy";
  m.joints.push_back(dup);
  const System sys(m);
  for (const char* name : {"proposed", "conventional"}) {
    auto s = makeLinearSolver(name);
    s->analyze(sys);
    Evaluation ev = sys.makeEvaluation();
    std::vector<double> q, qd;
    sys.initialState(q, qd);
    sys.evaluate(0.0, q.data(), qd.data(), System::kAll, ev);
    const linalg::FactorStatus st = s->factorize(sys, ev);
    EXPECT_FALSE(st.ok()) << name;
    EXPECT_EQ(st.code, linalg::FactorStatus::Code::zero_pivot) << name << ": " << st.message();
  }
}

TEST(Solvers, PivotTestIsRelativeToEachRowNotToTheLargestMass) {
  // two independent pendulums, 1e7 kg and 1e-7 kg: each well posed, C has diagonals 1e14 apart
  Model m;
  m.bodies = {fixtures::rod("heavy", 1.0, {0.5, 0.0}, 0.0), fixtures::rod("light", 1.0, {0.5, 2.0}, 0.0)};
  m.bodies[0].mass = 1e7, m.bodies[0].inertia = 1e7 / 12;
  m.bodies[1].mass = 1e-7, m.bodies[1].inertia = 1e-7 / 12;
  m.joints = {fixtures::joint("Jh", JointType::revolute, kGround, {0, 0}, 0, {-0.5, 0}),
              fixtures::joint("Jl", JointType::revolute, kGround, {0, 2}, 1, {-0.5, 0})};
  const System sys(m);
  for (const char* name : {"proposed", "conventional"}) {
    auto s = makeLinearSolver(name);
    s->analyze(sys);
    Analyzer an(sys, *s);
    std::vector<double> q, qd, qdd(static_cast<std::size_t>(sys.nq()));
    sys.initialState(q, qd);
    const linalg::FactorStatus st = an.acceleration(0.0, q.data(), qd.data(), qdd.data(), nullptr);
    ASSERT_TRUE(st.ok()) << name << ": " << st.message();
    // both rods start horizontal: alpha = -m g (L/2) / (J + m L^2/4) = -14.715, whatever the mass
    EXPECT_NEAR(qdd[2], -14.715, 1e-9) << name;
    EXPECT_NEAR(qdd[5], -14.715, 1e-9) << name;
  }
}

TEST(Solvers, UnknownNamesAreRejected) {
  EXPECT_THROW(makeLinearSolver("cholesky"), std::invalid_argument);
  const System sys(io::makeChain(3));
  ProposedSolver s("metis");
  EXPECT_THROW(s.analyze(sys), std::invalid_argument);
}

}  // namespace

namespace skymbd {
namespace {

TEST(Solvers, AnOrderingWhoseProfileCannotFitIsRefusedBeforeAllocating) {
  // a shuffled order of a 100000-link chain: C's profile is about n^2 / 2 = 1e10 entries (80 GB)
  const double ram = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  if (!(ram < 60e9)) GTEST_SKIP() << "this machine could hold the profile: " << ram / 1e9 << " GB";
  const System sys(io::makeChain(100000));
  ProposedSolver shuffled("shuffled");
  try {
    shuffled.analyze(sys);
    ADD_FAILURE() << "analysed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint ordering 'shuffled' gives C a profile of"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("use sloan"), std::string::npos) << e.what();
  }
  ProposedSolver sloan("sloan");
  EXPECT_NO_THROW(sloan.analyze(sys));
}

}  // namespace
}  // namespace skymbd
