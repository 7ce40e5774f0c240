// The implicit methods' Newton matrix (solvers/newton.hpp) against dense algebra written here:
// (x_q, x_v) of  [M + E_psd, Phi_q^T; Phi_q, 0] [z; mu] = [M b_v + gamma K b_q; Phi_q b_v],
// x_v = z, x_q = b_q + gamma z, with E_psd the positive part of the symmetric part of
// -(gamma D + gamma^2 K) of each load, found by a dense eigen-decomposition of its whole 6 x 6.
#include "analysis/simulation.hpp"
#include "elements/registry.hpp"
#include "io/model_io.hpp"
#include "solvers/newton.hpp"
#include "test_models.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <random>

namespace {

using namespace skymbd;

struct Dense {
  Eigen::VectorXd xq, xv;
};

Dense denseNewton(const System& sys, const Evaluation& ev, double gamma, const Eigen::VectorXd& bq,
                  const Eigen::VectorXd& bv) {
  const int nq = sys.nq(), nc = sys.nc();
  Eigen::MatrixXd Meff = Eigen::MatrixXd::Zero(nq, nq), K = Eigen::MatrixXd::Zero(nq, nq);
  for (int i = 0; i < nq; ++i) Meff(i, i) = sys.massDiag()[i];
  const Eigen::MatrixXd M = Meff;
  for (std::size_t l = 0; l < sys.model().loads.size(); ++l) {
    const Load& ld = sys.model().loads[l];
    const int b[2] = {ld.body, elements::forceType(ld.type).bodies == 2 ? ld.body_j : kGround};
    Eigen::Matrix<double, 6, 6> Kl, Dl;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) Kl(r, c) = ev.Kload[36 * l + 6 * r + c], Dl(r, c) = ev.Dload[36 * l + 6 * r + c];
    // the ground's coordinates are not unknowns
    for (int s = 0; s < 2; ++s)
      if (b[s] < 0) {
        Kl.middleRows(3 * s, 3).setZero(), Kl.middleCols(3 * s, 3).setZero();
        Dl.middleRows(3 * s, 3).setZero(), Dl.middleCols(3 * s, 3).setZero();
      }
    const Eigen::Matrix<double, 6, 6> E = -(gamma * Dl + gamma * gamma * Kl);
    const Eigen::Matrix<double, 6, 6> Es = 0.5 * (E + E.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(Es);
    Eigen::Matrix<double, 6, 6> P = Eigen::Matrix<double, 6, 6>::Zero();
    for (int k = 0; k < 6; ++k)
      if (eig.eigenvalues()(k) > 0) P += eig.eigenvalues()(k) * eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose();
    for (int x = 0; x < 2; ++x)
      for (int y = 0; y < 2; ++y) {
        if (b[x] < 0 || b[y] < 0) continue;
        Meff.block(3 * b[x], 3 * b[y], 3, 3) += P.block(3 * x, 3 * y, 3, 3);
        K.block(3 * b[x], 3 * b[y], 3, 3) += Kl.block(3 * x, 3 * y, 3, 3);
      }
  }
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nc, nq);
  for (const JointEnd& e : sys.ends())
    for (int r = 0; r < e.rows; ++r)
      for (int c = 0; c < 3; ++c) J(sys.rowStart(e.joint) + r, 3 * e.body + c) += ev.jac[e.offset + 3 * r + c];
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nq + nc, nq + nc);
  A.topLeftCorner(nq, nq) = Meff;
  A.topRightCorner(nq, nc) = J.transpose();
  A.bottomLeftCorner(nc, nq) = J;
  for (int r : sys.removedRows()) A(nq + r, nq + r) = 1.0;
  Eigen::VectorXd rhs(nq + nc);
  rhs.head(nq) = M * bv + gamma * K * bq;
  rhs.tail(nc) = J * bv;
  const Eigen::VectorXd s = A.fullPivLu().solve(rhs);
  Dense d;
  d.xv = s.head(nq);
  d.xq = bq + gamma * d.xv;
  return d;
}

Model springsOfEveryKind() {
  // a chain with rotational springs, a translational spring-damper across two links and a
  // follower force: loads of one and two bodies, K not symmetric, geometric stiffness
  Model m = io::makeSpringChain(5, 3e4, 2.0);
  Load s;
  s.name = "tsda";
  s.type = LoadType::spring_damper;
  s.body = 0;
  s.point = Vec2(0.2, 0.0);
  s.body_j = 3;
  s.point_j = Vec2(-0.1, 0.05);
  s.stiffness = 2e4;
  s.damping = 30.0;
  s.free_length = 2.0;  // stretched at the initial state: geometric stiffness
  m.loads.push_back(s);
  Load f;
  f.name = "follower";
  f.type = LoadType::force;
  f.body = 4;
  f.point = Vec2(0.5, 0.0);
  f.force_x = TimeFunction(3.0);
  f.force_y = TimeFunction(-7.0);
  f.body_frame = true;
  m.loads.push_back(f);
  m.validate();
  return m;
}

// a model's System with the proposed solver and its initial state assembled
struct Assembled {
  explicit Assembled(const Model& m)
      : sys(m), solver(makeLinearSolver("proposed")), sim((solver->analyze(sys), sys), *solver, {}) {
    sys.initialState(q, qd);
    sim.assemble(0.0, q, qd);
  }
  System sys;
  std::unique_ptr<LinearSolver> solver;
  Simulation sim;
  std::vector<double> q, qd;
};

TEST(ImplicitNewton, SolvesTheNewtonSystemOfTheDenseFormulation) {
  std::mt19937_64 rng(7);
  for (const Model& m : {io::makeSpringChain(7, 1e5, 1.0), springsOfEveryKind(), io::makeChain(6), io::makeFourbar()}) {
    Assembled a(m);
    const System& sys = a.sys;
    std::vector<double> q = a.q, qd = a.qd;
    // a moving state off the manifold a little (the Newton matrix is set up at predictions)
    const std::vector<double> dq = fixtures::randomVector(rng, sys.nq(), 1e-3), v = fixtures::randomVector(rng, sys.nq(), 1.0);
    for (int i = 0; i < sys.nq(); ++i) q[i] += dq[i], qd[i] = v[i];
    Evaluation ev = sys.makeEvaluation();
    sys.evaluate(0.3, q.data(), qd.data(), System::kJacobian | System::kForces | System::kForceJacobians, ev);
    ImplicitNewton newton(sys);
    for (double gamma : {1e-4, 3e-3, 5e-2}) {
      ASSERT_TRUE(newton.setup(ev, gamma, gamma * gamma).ok()) << m.name;
      const std::vector<double> bq = fixtures::randomVector(rng, sys.nq(), 1.0), bv = fixtures::randomVector(rng, sys.nq(), 10.0);
      std::vector<double> xq(bq.size()), xv(bq.size());
      newton.solve(ev, gamma, bq.data(), bv.data(), xq.data(), xv.data());
      const Dense d = denseNewton(sys, ev, gamma, Eigen::Map<const Eigen::VectorXd>(bq.data(), sys.nq()),
                                  Eigen::Map<const Eigen::VectorXd>(bv.data(), sys.nq()));
      const double scale = std::max(1.0, d.xv.cwiseAbs().maxCoeff());
      for (int i = 0; i < sys.nq(); ++i) {
        EXPECT_NEAR(xv[i], d.xv(i), 1e-9 * scale) << m.name << " gamma " << gamma << " coordinate " << i;
        EXPECT_NEAR(xq[i], d.xq(i), 1e-9 * scale) << m.name << " gamma " << gamma << " coordinate " << i;
      }
    }
    // a rotational spring reaches two coordinates: two rows each (one for the spring to the
    // ground); no loads, no rows
    if (m.name == "springchain7") {
      EXPECT_EQ(newton.forceRows(), 2 * 7 - 1);
    }
    if (m.loads.empty()) {
      EXPECT_EQ(newton.forceRows(), 0);
    }
  }
}

TEST(ImplicitNewton, IsTheLimitOfTheDerivativeOfTheAccelerationWhenOnlyForcesAreStiff) {
  // for a model whose stiffness is in its forces, (I - gamma J) x with J the finite-difference
  // Jacobian of the right-hand side comes back to b up to the constraint terms left out:
  // those are O(gamma^2 |Phi_qq lambda|), small against the spring's gamma^2 k for k = 1e5
  Assembled a(io::makeSpringChain(4, 1e5, 1.0));
  const System& sys = a.sys;
  Simulation& sim = a.sim;
  const std::vector<double>& q = a.q;
  const int nq = sys.nq(), n = 2 * nq;
  std::vector<double> y(static_cast<std::size_t>(n)), f0(y), f1(y), yp(y);
  std::copy(q.begin(), q.end(), y.begin());
  ASSERT_EQ(sim.rhs(0.0, y.data(), f0.data()), StepStatus::ok);
  const double gamma = 1e-2;
  ASSERT_EQ(sim.newtonSetup(0.0, y.data(), gamma), StepStatus::ok);
  std::mt19937_64 rng(3);
  std::vector<double> b = fixtures::randomVector(rng, n, 1.0), x(b.size());
  // b tangent to the constraints (what Newton corrections are): project its velocity part
  ASSERT_TRUE(sim.analyzer().velocity(0.0, q.data(), b.data() + nq).ok());
  ASSERT_EQ(sim.newtonSolve(b.data(), x.data()), StepStatus::ok);
  // J x by a central difference of rhs
  const double eps = 1e-6;
  for (int i = 0; i < n; ++i) yp[i] = y[i] + eps * x[i];
  ASSERT_EQ(sim.rhs(0.0, yp.data(), f1.data()), StepStatus::ok);
  for (int i = 0; i < n; ++i) yp[i] = y[i] - eps * x[i];
  ASSERT_EQ(sim.rhs(0.0, yp.data(), f0.data()), StepStatus::ok);
  double err = 0.0, bmax = 0.0;
  for (int i = 0; i < n; ++i) {
    const double Jx = (f1[i] - f0[i]) / (2 * eps);
    err = std::max(err, std::abs(x[i] - gamma * Jx - b[i]));
    bmax = std::max(bmax, std::abs(b[i]));
  }
  // measured: 2.9e-3 of |b| (the constraint terms); without the Newton matrix (x = b) it is
  // |gamma J b|, measured 6.7e3 (checked below)
  EXPECT_LT(err / bmax, 2e-2);
  // and x = b, the Newton matrix taken as the identity, is far off: the test can fail
  for (int i = 0; i < n; ++i) yp[i] = y[i] + eps * b[i];
  ASSERT_EQ(sim.rhs(0.0, yp.data(), f1.data()), StepStatus::ok);
  for (int i = 0; i < n; ++i) yp[i] = y[i] - eps * b[i];
  ASSERT_EQ(sim.rhs(0.0, yp.data(), f0.data()), StepStatus::ok);
  double err_identity = 0.0;
  for (int i = 0; i < n; ++i) err_identity = std::max(err_identity, std::abs(gamma * (f1[i] - f0[i]) / (2 * eps)));
  EXPECT_GT(err_identity / bmax, 1.0);
}

}  // namespace
