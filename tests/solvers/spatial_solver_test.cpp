// The linear solvers on spatial models (6 velocities per body, M_b = diag(m I, J) with J a full
// inertia tensor): the proposed solver in every ordering, the conventional one and the
// partitioned one (automatic and random partitions, 1 and 2 threads) against a dense KKT solve
// written here, for every joint type (blocks of 1 to 6 rows), two joints on one pair of bodies,
// chains and closed loops, at random states; rows removed as redundant; SchurComplement's tail
// solves against its full solve.
#include "analysis/analysis.hpp"
#include "analysis/redundancy.hpp"
#include "io/model_io.hpp"
#include "partition/partition.hpp"
#include "solvers/linear_solver.hpp"
#include "solvers/newton.hpp"
#include "solvers/partitioned.hpp"
#include "solvers/schur.hpp"
#include "test_models.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace skymbd {
namespace {

namespace sp = elements::spatial;
using fixtures::numbered;
using fixtures::randomBody3;
using fixtures::randomJoint3;
using fixtures::randomQuat;
using fixtures::randomVec3;

// ---- models ---------------------------------------------------------------------------------

Model spatialModel(const std::string& name) {
  Model m;
  m.dimension = 3;
  m.name = name;
  return m;
}

// every joint type in a chain of 7 bodies, joint k from body k - 1 (the ground for k = 0) to body
// k, every other one written from the outer body; both drivers (6 rows on their pair of bodies);
// a distance joint beside the cylindrical one (two joints on one pair of bodies: their block of C
// gets a product from each body). Blocks of 1, 3, 4, 5 and 6 rows; 31 rows on 42 velocities.
// closed: a spherical joint from the last body to the ground, closing a loop through every joint
Model everyTypeChain(std::mt19937& g, bool closed) {
  Model m = spatialModel(closed ? "every-type-loop" : "every-type-chain");
  const JointType3 types[] = {JointType3::spherical,   JointType3::revolute, JointType3::universal,
                              JointType3::cylindrical, JointType3::translational, JointType3::fixed,
                              JointType3::distance};
  for (int b = 0; b < 7; ++b) m.spatial.bodies.push_back(randomBody3(g, numbered("b", b), 0.5 + b));
  for (int k = 0; k < 7; ++k) {
    const int outer = k, inner = k == 0 ? kGround : k - 1;
    const bool reversed = k % 2 == 1;
    m.spatial.joints.push_back(
        randomJoint3(g, numbered("j", k), types[k], reversed ? outer : inner, reversed ? inner : outer));
  }
  m.spatial.joints.push_back(randomJoint3(g, "beside", JointType3::distance, 2, 3));
  if (closed) m.spatial.joints.push_back(randomJoint3(g, "close", JointType3::spherical, 6, kGround));
  Driver3 turn;
  turn.name = "turn";
  turn.joint = 1;  // revolute
  turn.position = TimeFunction::parse("0.3 + 0.5 * sin(2 * t)");
  Driver3 slide;
  slide.name = "slide";
  slide.joint = 4;  // translational
  slide.position = TimeFunction::parse("0.1 * t * t");
  m.spatial.drivers = {turn, slide};
  return m;
}

// A spatial four-bar (RSSR), assembled at its initial state: crank revolute to the ground at O,
// coupler spherical to the crank at A and to the rocker at B, rocker revolute to the ground at D
// about an axis skew to the crank's. Bodies at random orientations, the joint points and axes
// written in their axes, so that every joint holds.
Model spatialFourbar(std::mt19937& g) {
  Model m = spatialModel("spatial-fourbar");
  const Vec3 O(0.0, 0.0, 0.0), A(0.16, 0.25, 0.05), B(0.9, 0.6, -0.2), D(1.0, 0.0, 0.1);
  const Vec3 h_crank = Vec3::UnitZ(), h_rocker = Vec3(0.3, 0.2, 1.0).normalized();
  const Vec3 centre[3] = {0.5 * (O + A), 0.5 * (A + B), 0.5 * (B + D)};
  Mat3 R[3];
  for (int b = 0; b < 3; ++b) {
    Body3 body = randomBody3(g, b == 0 ? "crank" : b == 1 ? "coupler" : "rocker", 1.0 + 0.5 * b);
    body.position = centre[b];
    R[b] = sp::rotationMatrix(body.orientation);
    m.spatial.bodies.push_back(body);
  }
  const auto local = [&](int b, const Vec3& P) { return Vec3(R[b].transpose() * (P - centre[b])); };
  Joint3 o;
  o.name = "O";
  o.type = JointType3::revolute;
  o.body_i = kGround, o.body_j = 0;
  o.geometry.point_i = O;
  o.geometry.point_j = local(0, O);
  o.geometry.axis_i = h_crank;
  o.geometry.axis_j = R[0].transpose() * h_crank;
  sp::completeGeometry(o.geometry);
  Joint3 a;
  a.name = "A";
  a.type = JointType3::spherical;
  a.body_i = 0, a.body_j = 1;
  a.geometry.point_i = local(0, A);
  a.geometry.point_j = local(1, A);
  Joint3 b = a;
  b.name = "B";
  b.body_i = 1, b.body_j = 2;
  b.geometry.point_i = local(1, B);
  b.geometry.point_j = local(2, B);
  Joint3 d = o;
  d.name = "D";
  d.body_i = 2, d.body_j = kGround;  // written from the rocker
  d.geometry.point_i = local(2, D);
  d.geometry.point_j = D;
  d.geometry.axis_i = R[2].transpose() * h_rocker;
  d.geometry.axis_j = h_rocker;
  sp::completeGeometry(d.geometry);
  m.spatial.joints = {o, a, b, d};
  return m;
}

// ---- the dense reference --------------------------------------------------------------------

// M from multiplyMass on unit vectors, Phi_q from the blocks: [M Phi_q^T; Phi_q 0], nv + nc
Eigen::MatrixXd denseMass(const System& sys) {
  const int nv = sys.nv();
  Eigen::MatrixXd M(nv, nv);
  std::vector<double> e(static_cast<std::size_t>(nv), 0.0), col(static_cast<std::size_t>(nv));
  for (int i = 0; i < nv; ++i) {
    e[i] = 1.0;
    sys.multiplyMass(e.data(), col.data());
    e[i] = 0.0;
    for (int k = 0; k < nv; ++k) M(k, i) = col[k];
  }
  return M;
}

Eigen::MatrixXd denseJacobian(const System& sys, const Evaluation& ev) {
  const int w = sys.bodyWidth();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(sys.nc(), sys.nv());
  for (const JointEnd& e : sys.ends())
    for (int r = 0; r < e.rows; ++r)
      for (int c = 0; c < w; ++c) J(sys.rowStart(e.joint) + r, w * e.body + c) += ev.jac[e.offset + w * r + c];
  return J;
}

struct Kkt {
  Eigen::MatrixXd M, J;
  Eigen::VectorXd x, y;
};

Kkt denseSolve(const System& sys, const Evaluation& ev, const std::vector<double>& r1, const std::vector<double>& r2) {
  Kkt k;
  k.M = denseMass(sys);
  k.J = denseJacobian(sys, ev);
  const int nv = sys.nv(), nc = sys.nc();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nv + nc, nv + nc);
  K.topLeftCorner(nv, nv) = k.M;
  K.topRightCorner(nv, nc) = k.J.transpose();
  K.bottomLeftCorner(nc, nv) = k.J;
  Eigen::VectorXd rhs(nv + nc);
  for (int i = 0; i < nv; ++i) rhs[i] = r1[i];
  for (int i = 0; i < nc; ++i) rhs[nv + i] = r2[i];
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  EXPECT_TRUE(lu.isInvertible()) << "the reference KKT matrix is singular";
  const Eigen::VectorXd s = lu.solve(rhs);
  k.x = s.head(nv);
  k.y = s.tail(nc);
  return k;
}

double maxAbs(const Eigen::VectorXd& v) { return v.size() ? v.lpNorm<Eigen::Infinity>() : 0.0; }

// x, y against the reference to 1e-10 of its size, and the KKT residuals of x, y themselves
void expectSolves(const Kkt& ref, const std::vector<double>& r1, const std::vector<double>& r2,
                  const std::vector<double>& xs, const std::vector<double>& ys, const std::string& who) {
  const Eigen::Map<const Eigen::VectorXd> x(xs.data(), static_cast<Eigen::Index>(xs.size())),
      y(ys.data(), static_cast<Eigen::Index>(ys.size())), b1(r1.data(), static_cast<Eigen::Index>(r1.size())),
      b2(r2.data(), static_cast<Eigen::Index>(r2.size()));
  EXPECT_LE(maxAbs(x - ref.x), 1e-10 * maxAbs(ref.x)) << who << ": x";
  EXPECT_LE(maxAbs(y - ref.y), 1e-10 * std::max(maxAbs(ref.y), 1e-300)) << who << ": y";
  // M x + Phi_q^T y = r1, Phi_q x = r2
  const Eigen::VectorXd Mx = ref.M * x, Jty = ref.J.transpose() * y, Jx = ref.J * x;
  const double s1 = std::max({maxAbs(b1), maxAbs(Mx), maxAbs(Jty)}), s2 = std::max(maxAbs(b2), maxAbs(Jx));
  EXPECT_LE(maxAbs(Mx + Jty - b1), 1e-11 * s1) << who << ": M x + Phi_q^T y - r1";
  EXPECT_LE(maxAbs(Jx - b2), 1e-11 * s2) << who << ": Phi_q x - r2";
}

// The condition number of Phi_q M^-1/2 (C = Phi_q M^-1 Phi_q^T has its square)
double conditionAt(const System& sys, const std::vector<double>& q) {
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), nullptr, System::kJacobian, ev);
  const Eigen::MatrixXd L = denseMass(sys).llt().matrixL();
  const Eigen::MatrixXd JL = L.triangularView<Eigen::Lower>().solve(denseJacobian(sys, ev).transpose()).transpose();
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(JL).singularValues();
  return sv.size() ? sv[0] / sv[sv.size() - 1] : 1.0;
}

// A state off the model's: centres moved, every orientation a random unit quaternion. Drawn
// again where Phi_q M^-1/2 has a condition number above 300: near a singular configuration of
// the joints' rows (a revolute's axis along a reference vector of the other body, at a random
// state) any two solvers agree only to what the condition allows, the Schur complement's square
// of it against the dense LU's.
std::vector<double> randomState(const System& sys, std::mt19937& g) {
  std::vector<double> q0, v;
  sys.initialState(q0, v);
  for (int draw = 0;; ++draw) {
    std::vector<double> q = q0;
    for (int b = 0; b < sys.numBodies(); ++b) {
      const Vec3 dr = randomVec3(g, 0.3);
      const Quat p = randomQuat(g);
      for (int k = 0; k < 3; ++k) q[7 * b + k] += dr[k];
      for (int k = 0; k < 4; ++k) q[7 * b + 3 + k] = p[k];
    }
    if (conditionAt(sys, q) < 300.0 || draw == 100) return q;
  }
}

std::vector<double> randomValues(std::mt19937& g, int n, double a) {
  std::uniform_real_distribution<double> u(-a, a);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& x : v) x = u(g);
  return v;
}

Partition randomPartition(int nb, int k, std::mt19937& g) {
  Partition p;
  for (int s = 0; s < k; ++s) p.names.push_back(numbered("R", s));
  p.body_subsystem.resize(static_cast<std::size_t>(nb));
  std::vector<int> order(static_cast<std::size_t>(nb));
  for (int b = 0; b < nb; ++b) order[b] = b;
  std::shuffle(order.begin(), order.end(), g);
  std::uniform_int_distribution<int> pick(0, k - 1);
  for (int i = 0; i < nb; ++i) p.body_subsystem[order[i]] = i < k ? i : pick(g);  // none empty
  return p;
}

struct Named {
  std::string name;
  std::unique_ptr<LinearSolver> solver;
};

// every solver and ordering; the partitioned one on automatic partitions into 2 and 3, a random
// partition into 2 (on 1 thread) and into 3 (on 2 threads)
std::vector<Named> everySolver(const Model& m, std::mt19937& g) {
  std::vector<Named> s;
  for (const char* order : {"natural", "sloan", "rcm", "shuffled"})
    s.push_back({std::string("proposed ") + order, std::make_unique<ProposedSolver>(order)});
  s.push_back({"conventional", std::make_unique<ConventionalSolver>()});
  const int nb = m.numBodies();
  for (int k = 2; k <= std::min(3, nb); ++k) {
    s.push_back({numbered("partitioned automatic K=", k),
                 std::make_unique<PartitionedSolver>(partitionAutomatic(m, k), 1)});
    s.push_back({numbered("partitioned random K=", k),
                 std::make_unique<PartitionedSolver>(randomPartition(nb, k, g), k - 1)});
  }
  return s;
}

// every solver on sys at `trials` random states (the model's own first: assembled for the
// four-bar) against the dense solve
void expectEverySolverSolves(const Model& m, std::mt19937& g, int trials) {
  const System sys(m);
  std::vector<Named> solvers = everySolver(m, g);
  for (Named& s : solvers) ASSERT_NO_THROW(s.solver->analyze(sys)) << m.name << " " << s.name;
  Evaluation ev = sys.makeEvaluation();
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<double> q, v;
    sys.initialState(q, v);
    if (trial > 0) q = randomState(sys, g);
    sys.evaluate(0.3, q.data(), v.data(), System::kAll, ev);
    const auto r1 = randomValues(g, sys.nv(), 5.0), r2 = randomValues(g, sys.nc(), 5.0);
    const Kkt ref = denseSolve(sys, ev, r1, r2);
    for (Named& s : solvers) {
      const std::string who = m.name + " trial " + std::to_string(trial) + " " + s.name;
      const linalg::FactorStatus st = s.solver->factorize(sys, ev);
      ASSERT_TRUE(st.ok()) << who << ": " << st.message();
      std::vector<double> x(static_cast<std::size_t>(sys.nv()), 0.0), y(static_cast<std::size_t>(sys.nc()), 0.0);
      s.solver->solve(sys, ev, r1.data(), r2.data(), x.data(), y.data());
      expectSolves(ref, r1, r2, x, y, who);
    }
  }
}

// ---- tests ----------------------------------------------------------------------------------

TEST(SpatialSolvers, EveryJointTypeInAChainEqualsTheDenseSolve) {
  std::mt19937 g(101);
  const Model m = everyTypeChain(g, false);
  const System sys(m);
  ASSERT_EQ(sys.nc(), 3 + 5 + 4 + 4 + 5 + 6 + 1 + 1 + 1 + 1);
  ASSERT_EQ(sys.nv(), 42);
  expectEverySolverSolves(m, g, 6);
}

TEST(SpatialSolvers, EveryJointTypeInALoopEqualsTheDenseSolve) {
  std::mt19937 g(102);
  expectEverySolverSolves(everyTypeChain(g, true), g, 6);
}

TEST(SpatialSolvers, FourbarAssembledAndAtRandomStatesEqualsTheDenseSolve) {
  std::mt19937 g(103);
  const Model m = spatialFourbar(g);
  {
    // the model's state closes the loop
    const System sys(m);
    std::vector<double> q, v;
    sys.initialState(q, v);
    Evaluation ev = sys.makeEvaluation();
    sys.evaluate(0.0, q.data(), v.data(), System::kPhi, ev);
    EXPECT_LT(sys.maxViolation(ev), 1e-14);
    EXPECT_EQ(sys.nc(), 16);
  }
  expectEverySolverSolves(m, g, 6);
}

TEST(SpatialSolvers, ChainOfRevolutesEqualsTheDenseSolve) {
  std::mt19937 g(104);
  Model m = io::makeSpatialChain(12, Vec3(0.2, 0.5, 1.0));
  for (Body3& b : m.spatial.bodies) b.inertia = randomBody3(g, "x", b.mass).inertia;  // full tensors
  expectEverySolverSolves(m, g, 4);
}

// C itself: the dense Phi_q M^-1 Phi_q^T in every ordering (M^-1 from the dense M)
TEST(SpatialSolvers, SchurComplementEqualsTheDenseProductInEveryOrdering) {
  std::mt19937 g(105);
  for (const Model& m : {everyTypeChain(g, true), spatialFourbar(g)}) {
    const System sys(m);
    const std::vector<double> q = randomState(sys, g);
    Evaluation ev = sys.makeEvaluation();
    sys.evaluate(0.0, q.data(), nullptr, System::kJacobian, ev);
    const Eigen::MatrixXd J = denseJacobian(sys, ev);
    const Eigen::MatrixXd C = J * denseMass(sys).inverse() * J.transpose();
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
          err = std::max(err, std::abs((S.inEnvelope(i, j) ? S.at(i, j) : 0.0) - C(a, b)));
        }
      EXPECT_LT(err, 1e-12 * C.lpNorm<Eigen::Infinity>()) << m.name << " " << order;
    }
  }
}

// A duplicated joint's rows removed (System::removeRows): their multipliers are 0 and x and the
// other multipliers are those of the model without the duplicate. The duplicate is the coupler's
// spherical joint B: inboard in one partition, an interface joint in the other.
TEST(SpatialSolvers, RemovedRedundantRowsHaveZeroMultipliersAndChangeNothingElse) {
  std::mt19937 g(106);
  const Model base = spatialFourbar(g);
  Model dup = base;
  Joint3 copy = dup.spatial.joints[2];
  ASSERT_EQ(copy.name, "B");
  copy.name = "B2";
  dup.spatial.joints.push_back(copy);
  const System s0(base);
  System s1(dup);
  const int nc0 = s0.nc();
  std::vector<int> rows;
  for (int r = s1.rowStart(4); r < s1.rowStart(5); ++r) rows.push_back(r);
  ASSERT_EQ(rows.size(), 3u);
  ASSERT_EQ(rows.front(), nc0);
  // found by the redundancy analysis at the assembled state too, and only those
  {
    std::vector<double> q, v;
    s1.initialState(q, v);
    const std::vector<RedundantRow> found = findDependentRows(s1, 0.0, q.data());
    ASSERT_EQ(found.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(found[k].row, rows[k]);
    EXPECT_EQ(found[0].partners, std::vector<int>{2});
  }
  s1.removeRows(rows);
  std::vector<Named> solvers;
  for (const char* order : {"natural", "sloan"})
    solvers.push_back({std::string("proposed ") + order, std::make_unique<ProposedSolver>(order)});
  solvers.push_back({"conventional", std::make_unique<ConventionalSolver>()});
  Partition inboard{{"S1", "S2"}, {0, 1, 1}}, interface{{"S1", "S2"}, {0, 0, 1}};
  solvers.push_back({"partitioned, B inboard", std::make_unique<PartitionedSolver>(inboard, 1)});
  solvers.push_back({"partitioned, B interface", std::make_unique<PartitionedSolver>(interface, 1)});
  for (Named& s : solvers) s.solver->analyze(s1);
  Evaluation e0 = s0.makeEvaluation(), e1 = s1.makeEvaluation();
  for (int trial = 0; trial < 4; ++trial) {
    std::vector<double> q, v;
    s1.initialState(q, v);
    if (trial > 0) q = randomState(s0, g);  // (s1's removed rows are zero: drawn on s0)
    s0.evaluate(0.0, q.data(), v.data(), System::kAll, e0);
    s1.evaluate(0.0, q.data(), v.data(), System::kAll, e1);
    // r2 as the analyses give it: the System writes 0 at removed rows (gamma, -Phi_t)
    const auto r1 = randomValues(g, s0.nv(), 5.0);
    auto r2 = randomValues(g, nc0, 5.0);
    const Kkt ref = denseSolve(s0, e0, r1, r2);
    r2.resize(static_cast<std::size_t>(s1.nc()), 0.0);
    for (Named& s : solvers) {
      const std::string who = "trial " + std::to_string(trial) + " " + s.name;
      const linalg::FactorStatus st = s.solver->factorize(s1, e1);
      ASSERT_TRUE(st.ok()) << who << ": " << st.message();
      std::vector<double> x(static_cast<std::size_t>(s1.nv())), y(static_cast<std::size_t>(s1.nc()), 1.0);
      s.solver->solve(s1, e1, r1.data(), r2.data(), x.data(), y.data());
      for (int r : rows) EXPECT_EQ(y[r], 0.0) << who << " row " << r;
      y.resize(static_cast<std::size_t>(nc0));
      r2.resize(static_cast<std::size_t>(nc0));
      expectSolves(ref, r1, r2, x, y, who);
      r2.resize(static_cast<std::size_t>(s1.nc()), 0.0);
    }
  }
}

// Redundancy on spatial models: the Gram matrix in the metric diag(1, 1, 1, 1/L^2 I) has a zero
// pivot exactly where rows depend on others, and none elsewhere
TEST(SpatialSolvers, MinPivotRatioAndDependentRows) {
  std::mt19937 g(107);
  const Model m = spatialFourbar(g);
  const System sys(m);
  std::vector<double> q, v;
  sys.initialState(q, v);
  int row = -2;
  const double ratio = minPivotRatio(sys, 0.0, q.data(), &row);
  EXPECT_GT(ratio, 1e-6);
  EXPECT_GE(row, 0);
  EXPECT_TRUE(findDependentRows(sys, 0.0, q.data()).empty());
  // every element over three bodies: 30 rows on 18 velocities, 12 of them dependent at least
  const System over(fixtures::spatialEveryElement(g));
  over.initialState(q, v);
  EXPECT_LT(minPivotRatio(over, 0.0, q.data()), 1e-10);
  EXPECT_GE(findDependentRows(over, 0.0, q.data()).size(), 12u);
  // removed at the initial state: none for the four-bar; the rows of a second copy of its first
  // joint (a spatial revolute: 5 rows, dependent on the first's)
  System s2(m);
  EXPECT_TRUE(removeRedundantConstraints(s2).removed.empty());
  EXPECT_TRUE(s2.removedRows().empty());
  Model twice = m;
  twice.spatial.joints.push_back(twice.spatial.joints[0]);
  twice.spatial.joints.back().name += "_copy";
  System s3(twice);
  const RedundancyReport rep = removeRedundantConstraints(s3);
  EXPECT_TRUE(rep.singular.empty()) << rep.singular;
  ASSERT_EQ(rep.removed.size(), 5u);
  for (const RedundantRow& r : rep.removed) EXPECT_EQ(r.joint, static_cast<int>(twice.spatial.joints.size()) - 1);
}

// The tail solves of SchurComplement (the partitioned solver's) against its full solve
TEST(SpatialSolvers, SchurTailSolvesEqualTheFullSolve) {
  std::mt19937 g(108);
  for (const Model& m : {everyTypeChain(g, true), spatialFourbar(g)}) {
    const System sys(m);
    const std::vector<double> q = randomState(sys, g);
    Evaluation ev = sys.makeEvaluation();
    sys.evaluate(0.0, q.data(), nullptr, System::kJacobian, ev);
    const double* minv = sys.massInverse().data();
    std::vector<int> joints(static_cast<std::size_t>(sys.numJoints())), bodies(static_cast<std::size_t>(sys.numBodies()));
    for (int j = 0; j < sys.numJoints(); ++j) joints[j] = j;
    for (int b = 0; b < sys.numBodies(); ++b) bodies[b] = b;
    const int nv = sys.nv(), nc = sys.nc();
    for (const std::vector<int>& tail : {std::vector<int>{sys.numBodies() - 1}, std::vector<int>{0, 2}, std::vector<int>{1}})
      for (const char* order : {"sloan", "natural"}) {
        const std::string who = m.name + " " + order + " tail " + std::to_string(tail.size());
        SchurComplement sc;
        sc.analyze(sys, joints, bodies, order, tail);
        ASSERT_EQ(sc.width(), 6);
        ASSERT_TRUE(sc.factorize(ev, minv).ok()) << who;
        const auto r1 = randomValues(g, nv, 1.0), r2 = randomValues(g, nc, 1.0);
        std::vector<double> r1t(static_cast<std::size_t>(nv), 0.0), zero(static_cast<std::size_t>(nc), 0.0);
        for (int b : tail)
          for (int c = 0; c < 6; ++c) r1t[6 * b + c] = r1[6 * b + c];
        std::vector<double> xf(nv), yf(nc), x(nv), y(nc);
        sc.solve(ev, minv, r1t.data(), zero.data(), xf.data(), yf.data());
        sc.solveTail(ev, minv, r1t.data(), x.data());
        double scale = 0.0, err = 0.0;
        for (double a : xf) scale = std::max(scale, std::abs(a));
        for (int b : tail)
          for (int c = 0; c < 6; ++c) err = std::max(err, std::abs(x[6 * b + c] - xf[6 * b + c]));
        EXPECT_LE(err, 1e-12 * scale) << who << ": solveTail";
        // solveBegin, then solveFinish with r1 changed at the tail bodies
        sc.solveBegin(ev, minv, r1.data(), r2.data(), x.data());
        std::vector<double> r1c = r1;
        for (int b : tail)
          for (int c = 0; c < 6; ++c) r1c[6 * b + c] += std::sin(1.0 + b + c);
        sc.solveFinish(ev, minv, r1c.data(), r2.data(), x.data(), y.data());
        sc.solve(ev, minv, r1c.data(), r2.data(), xf.data(), yf.data());
        scale = err = 0.0;
        for (double a : xf) scale = std::max(scale, std::abs(a));
        for (double a : yf) scale = std::max(scale, std::abs(a));
        for (int i = 0; i < nv; ++i) err = std::max(err, std::abs(x[i] - xf[i]));
        for (int i = 0; i < nc; ++i) err = std::max(err, std::abs(y[i] - yf[i]));
        EXPECT_LE(err, 1e-12 * scale) << who << ": solveBegin + solveFinish";
      }
  }
}

// The partitioned solver on threads (300 bodies: its subsystems run in parallel) gives the bits of
// its serial run, and the proposed solver's solution; the System evaluates with the partition's
// groups set
TEST(SpatialSolvers, PartitionedOnThreadsEqualsSerialAndProposed) {
  std::mt19937 g(109);
  Model m = io::makeSpatialChain(300, Vec3(0.1, 0.3, 1.0));
  for (Body3& b : m.spatial.bodies) b.inertia = randomBody3(g, "x", b.mass).inertia;  // full tensors
  System sys(m);
  const Partition p = partitionAutomatic(m, 4);
  sys.setThreads(2, p.body_subsystem);
  PartitionedSolver serial(p, 1), threaded(p, 2);
  ProposedSolver prop;
  serial.analyze(sys);
  threaded.analyze(sys);
  prop.analyze(sys);
  // a state near the model's (too many rows to draw and check the condition as randomState does)
  std::vector<double> q, v;
  sys.initialState(q, v);
  sys.retract(q.data(), randomValues(g, sys.nv(), 0.2).data());
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), nullptr, System::kAll, ev);
  const auto r1 = randomValues(g, sys.nv(), 5.0), r2 = randomValues(g, sys.nc(), 5.0);
  std::vector<double> xs(sys.nv()), ys(sys.nc()), xt(sys.nv()), yt(sys.nc()), xp(sys.nv()), yp(sys.nc());
  ASSERT_TRUE(serial.factorize(sys, ev).ok());
  ASSERT_TRUE(threaded.factorize(sys, ev).ok());
  ASSERT_TRUE(prop.factorize(sys, ev).ok());
  serial.solve(sys, ev, r1.data(), r2.data(), xs.data(), ys.data());
  threaded.solve(sys, ev, r1.data(), r2.data(), xt.data(), yt.data());
  prop.solve(sys, ev, r1.data(), r2.data(), xp.data(), yp.data());
  EXPECT_EQ(xs, xt);
  EXPECT_EQ(ys, yt);
  double sx = 0.0, sy = 0.0, dx = 0.0, dy = 0.0;
  for (int i = 0; i < sys.nv(); ++i) sx = std::max(sx, std::abs(xp[i])), dx = std::max(dx, std::abs(xs[i] - xp[i]));
  for (int i = 0; i < sys.nc(); ++i) sy = std::max(sy, std::abs(yp[i])), dy = std::max(dy, std::abs(ys[i] - yp[i]));
  EXPECT_LE(dx, 1e-10 * sx);
  EXPECT_LE(dy, 1e-10 * sy);
  // by name, with an automatic partition (a spatial model has no subsystems section)
  SolverOptions o;
  o.partition = 3;
  o.threads = 1;
  auto named = makeLinearSolver("partitioned", m, o);
  EXPECT_NO_THROW(named->analyze(sys));
  EXPECT_NO_THROW(makeLinearSolver("partitioned", m, SolverOptions{})->analyze(sys));  // K = 2
}

// The implicit methods' Newton matrix on a spatial model (ImplicitNewton with 6-column blocks,
// the loads' K and D from System::loadJacobiansSpatial): solveKkt solves
// [M + E+, Phi_q^T; Phi_q, 0] [z; mu] = [r1; r2], E+ the positive part of each load's symmetric
// E = -(c_d D + c_k K), against a dense solve that forms E+ itself
TEST(SpatialSolvers, ImplicitNewtonSolvesTheDenseNewtonSystemWithTheLoadsPositivePart) {
  std::mt19937 g(111);
  Model m = spatialFourbar(g);
  Load3 rot;
  rot.name = "rot";
  rot.type = LoadType3::rotational_spring_damper;
  rot.joint = 0;
  rot.stiffness = 2e3, rot.damping = 5.0, rot.free_angle = 0.4;
  Load3 spring;
  spring.name = "spring";
  spring.type = LoadType3::spring_damper;
  spring.body = 0, spring.body_j = 2;
  spring.point = Vec3(0.05, 0.02, -0.01), spring.point_j = Vec3(-0.03, 0.04, 0.02);
  spring.stiffness = 1e4, spring.damping = 20.0, spring.free_length = 0.3;  // in tension
  Load3 push;
  push.name = "push";
  push.type = LoadType3::force;
  push.body = 1;
  push.point = Vec3(0.1, -0.05, 0.02);
  push.force[0] = TimeFunction(3.0), push.force[1] = TimeFunction(-2.0);
  m.spatial.loads = {rot, spring, push};
  const System sys(m);
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  for (double& v : qd) v = std::uniform_real_distribution<double>(-1.0, 1.0)(g);
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.2, q.data(), qd.data(), System::kJacobian, ev);
  const int nv = sys.nv(), nc = sys.nc(), nl = sys.numLoads();
  std::vector<double> K(144 * static_cast<std::size_t>(nl)), D(K.size());
  sys.loadJacobiansSpatial(0.2, q.data(), qd.data(), K.data(), D.data());
  ImplicitNewton newton(sys);
  EXPECT_GT(newton.forceRows(), 0);
  const Eigen::MatrixXd M = denseMass(sys), J = denseJacobian(sys, ev);
  for (const auto& [c_d, c_k] : {std::pair{1e-3, 1e-6}, std::pair{5e-2, 2.5e-3}}) {
    ASSERT_TRUE(newton.setup(ev, c_d, c_k, K.data(), D.data()).ok());
    // E+ of each load over its bodies' velocities (the ground's left out)
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(nv, nv);
    for (int l = 0; l < nl; ++l) {
      std::vector<int> at;  // (load coordinate, model velocity)
      for (int s = 0; s < 2; ++s)
        if (sys.loadBody(l, s) != kGround)
          for (int c = 0; c < 6; ++c) at.push_back(6 * sys.loadBody(l, s) + c), at.push_back(6 * s + c);
      const int n = static_cast<int>(at.size()) / 2;
      Eigen::MatrixXd El(n, n);
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          const std::size_t i = static_cast<std::size_t>(at[2 * a + 1]), j = static_cast<std::size_t>(at[2 * b + 1]);
          const std::size_t o = 144 * static_cast<std::size_t>(l);
          El(a, b) = -0.5 * (c_d * (D[o + 12 * i + j] + D[o + 12 * j + i]) + c_k * (K[o + 12 * i + j] + K[o + 12 * j + i]));
        }
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(El);
      const Eigen::VectorXd lam = eig.eigenvalues().cwiseMax(0.0);
      const Eigen::MatrixXd Ep = eig.eigenvectors() * lam.asDiagonal() * eig.eigenvectors().transpose();
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) E(at[2 * a], at[2 * b]) += Ep(a, b);
    }
    ASSERT_GT(E.cwiseAbs().maxCoeff(), 1e-3 * c_k * 1e4);  // the loads are in it
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nv + nc, nv + nc);
    A.topLeftCorner(nv, nv) = M + E;
    A.topRightCorner(nv, nc) = J.transpose();
    A.bottomLeftCorner(nc, nv) = J;
    std::vector<double> r1(static_cast<std::size_t>(nv)), r2(static_cast<std::size_t>(nc)), z(r1.size());
    for (double& v : r1) v = std::uniform_real_distribution<double>(-5.0, 5.0)(g);
    for (double& v : r2) v = std::uniform_real_distribution<double>(-1.0, 1.0)(g);
    Eigen::VectorXd rhs(nv + nc);
    for (int i = 0; i < nv; ++i) rhs[i] = r1[i];
    for (int i = 0; i < nc; ++i) rhs[nv + i] = r2[i];
    const Eigen::VectorXd ref = Eigen::FullPivLU<Eigen::MatrixXd>(A).solve(rhs).head(nv);
    newton.solveKkt(ev, r1.data(), r2.data(), z.data());
    const Eigen::Map<const Eigen::VectorXd> zv(z.data(), nv);
    EXPECT_LE(maxAbs(zv - ref), 1e-10 * maxAbs(ref)) << "c_d " << c_d;
    // without E+ the answer is another (so the comparison above sees the loads)
    Eigen::MatrixXd A0 = A;
    A0.topLeftCorner(nv, nv) = M;
    EXPECT_GT(maxAbs(Eigen::FullPivLU<Eigen::MatrixXd>(A0).solve(rhs).head(nv) - ref), 1e-6 * maxAbs(ref));
  }
}

// The position, velocity and acceleration analyses take a spatial model
TEST(SpatialSolvers, TheAnalysesTakeSpatialModels) {
  std::mt19937 g(110);
  const System sys(spatialFourbar(g));
  ProposedSolver s;
  s.analyze(sys);
  Analyzer an(sys, s);
  std::vector<double> q, v, a(static_cast<std::size_t>(sys.nv())), lambda(static_cast<std::size_t>(sys.nc()));
  sys.initialState(q, v);
  // from a state moved off the constraints: back on them, the quaternions unit
  std::vector<double> dq(static_cast<std::size_t>(sys.nv()));
  for (double& d : dq) d = std::uniform_real_distribution<double>(-0.02, 0.02)(g);
  sys.retract(q.data(), dq.data());
  const NewtonResult r = an.position(0.0, q.data(), 1e-12, 30);
  ASSERT_TRUE(r.ok()) << an.describeFailure(r);
  EXPECT_LE(r.residual, 1e-12);
  for (int b = 0; b < sys.numBodies(); ++b)
    EXPECT_NEAR(Quat(q[7 * b + 3], q[7 * b + 4], q[7 * b + 5], q[7 * b + 6]).norm(), 1.0, 1e-15);
  // the velocities projected: Phi_q v = -Phi_t, and v moved by the least mass-weighted amount
  // (M (v - v0) in the range of Phi_q^T: orthogonal to every v' with Phi_q v' = 0)
  for (double& x : v) x = std::uniform_real_distribution<double>(-1, 1)(g);
  const std::vector<double> v0 = v;
  ASSERT_TRUE(an.velocity(0.0, q.data(), v.data()).ok());
  double pr = 0.0, vr = 0.0;
  an.residuals(0.0, q.data(), v.data(), pr, vr);
  EXPECT_LE(vr, 1e-12);
  {
    std::vector<double> d(v.size()), Md(v.size()), w(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) d[i] = v[i] - v0[i];
    sys.multiplyMass(d.data(), Md.data());
    for (int trial = 0; trial < 3; ++trial) {  // an admissible v' (projected with Phi_t = 0: a driverless model)
      for (double& x : w) x = std::uniform_real_distribution<double>(-1, 1)(g);
      ASSERT_TRUE(an.velocity(0.0, q.data(), w.data()).ok());
      double dot = 0.0, n = 0.0;
      for (std::size_t i = 0; i < v.size(); ++i) dot += Md[i] * w[i], n += std::abs(Md[i] * w[i]);
      EXPECT_LE(std::abs(dot), 1e-12 * (1 + n));
    }
  }
  ASSERT_TRUE(an.acceleration(0.0, q.data(), v.data(), a.data(), lambda.data()).ok());
  // M qdd + Phi_q^T lambda = Q, Phi_q qdd = gamma
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), v.data(), System::kAll, ev);
  const Kkt ref = denseSolve(sys, ev, ev.Q, ev.gamma);
  expectSolves(ref, ev.Q, ev.gamma, a, lambda, "acceleration analysis");
}

}  // namespace
}  // namespace skymbd
