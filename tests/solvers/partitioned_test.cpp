// The subsystem partitioning method against the proposed solver: the same accelerations,
// projections and trajectories for given, automatic and random partitions, closed loops across
// subsystems and subsystems off the ground; bit-identical results for 1 and 2 threads; a spatial
// model file's subsystems section (the partition it gives, the trajectory, its errors).
#include "analysis/simulation.hpp"
#include "io/ladder.hpp"
#include "io/model_io.hpp"
#include "partition/partition.hpp"
#include "solvers/partitioned.hpp"
#include "solvers/schur.hpp"
#include "test_models.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>

namespace {

using namespace skymbd;

Model chain6Split() {
  Model m = io::makeChain(6);
  m.subsystems = {{"S1", {0, 1, 2}, {}}, {"S2", {3, 4, 5}, {}}};
  return m;
}

Partition randomPartition(const Model& m, int k, std::mt19937_64& rng) {
  const int nb = static_cast<int>(m.bodies.size());
  Partition p;
  for (int s = 0; s < k; ++s) p.names.push_back(std::to_string(s));
  p.body_subsystem.resize(static_cast<std::size_t>(nb));
  // every subsystem gets one body, the rest at random
  std::vector<int> order(static_cast<std::size_t>(nb));
  for (int b = 0; b < nb; ++b) order[b] = b;
  std::shuffle(order.begin(), order.end(), rng);
  std::uniform_int_distribution<int> pick(0, k - 1);
  for (int i = 0; i < nb; ++i) p.body_subsystem[order[i]] = i < k ? i : pick(rng);
  return p;
}

// accelerations, lambda, velocity and position projections of two solvers at random states
double maxDifference(const System& sys, LinearSolver& a, LinearSolver& b, std::mt19937_64& rng, int trials) {
  Analyzer an_a(sys, a), an_b(sys, b);
  double worst = 0.0;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> q, qd;
    sys.initialState(q, qd);
    // a random nearby state: positions off the manifold, random velocities. 1 cm off: the
    // projection converges in 7-28 iterations, most often with one restart; where it restarts
    // depends on rounding, and when the two solvers restart at different iterations they end on
    // feasible points up to 3e-8 apart (both |Phi| ~ 1e-14), which says nothing about the solvers
    const auto dq = fixtures::randomVector(rng, sys.nq(), 0.01);
    const auto v = fixtures::randomVector(rng, sys.nq(), 2.0);
    for (int i = 0; i < sys.nq(); ++i) q[i] += dq[i];
    std::vector<double> qa = q, qb = q;
    const NewtonResult ra = an_a.position(0.0, qa.data(), 1e-10, 200), rb = an_b.position(0.0, qb.data(), 1e-10, 200);
    EXPECT_TRUE(ra.ok() && rb.ok()) << ra.iterations << " " << ra.residual << " / " << rb.iterations << " " << rb.residual;
    std::vector<double> va = v, vb = v;
    EXPECT_TRUE(an_a.velocity(0.0, qa.data(), va.data()).ok());
    EXPECT_TRUE(an_b.velocity(0.0, qa.data(), vb.data()).ok());
    std::vector<double> aa(sys.nq()), ab(sys.nq()), la(sys.nc()), lb(sys.nc());
    EXPECT_TRUE(an_a.acceleration(0.0, qa.data(), va.data(), aa.data(), la.data()).ok());
    EXPECT_TRUE(an_b.acceleration(0.0, qa.data(), va.data(), ab.data(), lb.data()).ok());
    double scale = 1.0;
    for (double x : aa) scale = std::max(scale, std::abs(x));
    for (double x : la) scale = std::max(scale, std::abs(x));
    // the projections are compared where both took the same path; a restart at another iteration
    // (round-off decides it) ends on another feasible point near the start, as far off as the
    // start is (the velocities and accelerations below are taken at qa by both solvers)
    const bool same_path = ra.iterations == rb.iterations && ra.restarts == rb.restarts;
    for (int i = 0; i < sys.nq(); ++i) {
      if (same_path) worst = std::max(worst, std::abs(qa[i] - qb[i]));
      else EXPECT_LT(std::abs(qa[i] - qb[i]), 1e-6) << "projections on other paths: " << ra.iterations << "/" << rb.iterations;
      worst = std::max(worst, std::abs(va[i] - vb[i]));
      worst = std::max(worst, std::abs(aa[i] - ab[i]) / scale);
    }
    for (int i = 0; i < sys.nc(); ++i) worst = std::max(worst, std::abs(la[i] - lb[i]) / scale);
  }
  return worst;
}

TEST(Partitioned, Chain6SplitMatchesTheUnpartitionedChain) {
  const Model m = chain6Split();
  const System sys(m);
  const Partition p = partitionFromModel(m);
  const JointClasses jc = classifyJoints(m, p);
  ASSERT_EQ(jc.interface.size(), 1u);
  EXPECT_EQ(m.joints[jc.interface[0]].name, "J4");
  EXPECT_EQ(jc.inboard[0].size(), 3u);  // J1 J2 J3
  EXPECT_EQ(jc.inboard[1].size(), 2u);  // J5 J6
  PartitionedSolver part(p, 2);
  ProposedSolver prop;
  part.analyze(sys);
  prop.analyze(sys);
  EXPECT_EQ(part.matrixSize(), 2);  // the interface system of J4
  std::mt19937_64 rng(6);
  EXPECT_LT(maxDifference(sys, part, prop, rng, 20), 1e-11);
}

TEST(Partitioned, Chain6SplitTrajectoryMatchesForOneSecond) {
  const Model m = chain6Split();
  const System sys(m);
  SimulationOptions o;
  o.tol = o.nr_tol = 1e-10;
  o.t_end = 1.0;
  std::vector<std::vector<double>> qa, qb;
  for (int which = 0; which < 2; ++which) {
    std::unique_ptr<LinearSolver> s = makeLinearSolver(which ? "proposed" : "partitioned", m, SolverOptions{});
    s->analyze(sys);
    Simulation sim(sys, *s, o);
    auto& out = which ? qb : qa;
    const SimulationResult r = sim.run([&](double, const double* q, const double* qd, const double* qdd, const double*) {
      std::vector<double> row(q, q + sys.nq());
      row.insert(row.end(), qd, qd + sys.nq());
      row.insert(row.end(), qdd, qdd + sys.nq());
      out.push_back(row);
      return true;
    });
    ASSERT_TRUE(r.ok) << r.error;
  }
  ASSERT_EQ(qa.size(), qb.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < qa.size(); ++k)
    for (std::size_t i = 0; i < qa[k].size(); ++i) worst = std::max(worst, std::abs(qa[k][i] - qb[k][i]));
  EXPECT_LT(worst, 1e-8);
}

TEST(Partitioned, RandomPartitionsOfAChainAndALadderMatchProposed) {
  std::mt19937_64 rng(64);
  for (const Model& m : {io::makeChain(64), io::makeLadder(24, 3)}) {
    const System sys(m);
    ProposedSolver prop;
    prop.analyze(sys);
    for (int k = 2; k <= 8; ++k) {
      PartitionedSolver part(randomPartition(m, k, rng), 2);
      part.analyze(sys);
      EXPECT_LT(maxDifference(sys, part, prop, rng, 3), 1e-10) << m.name << " K=" << k;
    }
  }
}

TEST(Partitioned, AutomaticPartitionOfAChainCutsItIntoContiguousPieces) {
  const Model m = io::makeChain(64);
  for (int k : {1, 2, 4, 8}) {
    const Partition p = partitionAutomatic(m, k);
    ASSERT_EQ(p.count(), k);
    const JointClasses jc = classifyJoints(m, p);
    EXPECT_EQ(jc.interface.size(), static_cast<std::size_t>(k - 1)) << "K=" << k;
    std::vector<int> size(static_cast<std::size_t>(k), 0);
    for (int s : p.body_subsystem) ++size[s];
    for (int s = 0; s < k; ++s) EXPECT_NEAR(size[s], 64.0 / k, 0.1 * 64.0 / k + 1) << "K=" << k;
  }
  EXPECT_THROW(partitionAutomatic(m, 65), std::invalid_argument);
  EXPECT_THROW(partitionAutomatic(m, 0), std::invalid_argument);
}

TEST(Partitioned, AutomaticPartitionOfALadderMatchesProposed) {
  const Model m = io::makeLadder(30, 3);
  const System sys(m);
  ProposedSolver prop;
  prop.analyze(sys);
  std::mt19937_64 rng(30);
  for (int k : {2, 3, 5}) {
    PartitionedSolver part(partitionAutomatic(m, k), 2);
    part.analyze(sys);
    EXPECT_LT(maxDifference(sys, part, prop, rng, 3), 1e-10) << "K=" << k;
  }
}

TEST(Partitioned, OneAndTwoThreadsGiveBitIdenticalResults) {
  // large enough (>= 256 bodies) that the subsystems really run on threads
  const Model m = io::makeLadder(130, 4);
  ASSERT_GE(m.bodies.size(), 256u);
  const System sys(m);
  const Partition p = partitionAutomatic(m, 4);
  PartitionedSolver one(p, 1), two(p, 2);
  one.analyze(sys);
  two.analyze(sys);
  std::mt19937_64 rng(1);
  EXPECT_EQ(maxDifference(sys, one, two, rng, 5), 0.0);
}

TEST(Partitioned, AutomaticPartitionFillsEverySubsystemOfSmallModels) {
  // METIS k-way leaves parts empty on small graphs; the fallbacks must not
  for (int n = 2; n <= 8; ++n)
    for (int k = 1; k <= n; ++k) {
      const Model m = io::makeChain(n);
      const Partition p = partitionAutomatic(m, k);
      std::vector<int> size(static_cast<std::size_t>(k), 0);
      for (int s : p.body_subsystem) ++size[s];
      for (int s = 0; s < k; ++s) EXPECT_GT(size[s], 0) << "chain" << n << " K=" << k;
    }
  const Model fb = io::makeFourbar();
  const System sys(fb);
  PartitionedSolver part(partitionAutomatic(fb, 2), 1);
  ProposedSolver prop;
  part.analyze(sys);
  prop.analyze(sys);
  std::mt19937_64 rng(2);
  EXPECT_LT(maxDifference(sys, part, prop, rng, 5), 1e-11);
}

TEST(Partitioned, AFourbarCutAcrossTwoSubsystemsMatchesProposed) {
  // crank and follower in one subsystem, the coupler alone off the ground: the loop is cut by B and C
  Model m = io::makeFourbar();
  m.subsystems = {{"pivots", {0, 2}, {}}, {"coupler", {1}, {}}};
  const System sys(m);
  PartitionedSolver part(partitionFromModel(m), 2);
  ProposedSolver prop;
  part.analyze(sys);
  prop.analyze(sys);
  EXPECT_EQ(part.jointClasses().interface.size(), 2u);
  std::mt19937_64 rng(4);
  EXPECT_LT(maxDifference(sys, part, prop, rng, 10), 1e-11);
}

// SchurComplement's tail solves against its full solve, on a chain, a ladder (loops) and every
// joint type (3-row fixed joints, joints to the ground), for tail bodies at the ends of the
// mechanism, anywhere in it, or none, with Sloan and natural orders (analyze always moves the
// tail joints behind the rest).
TEST(SchurTail, SplitSolvesEqualTheFullSolve) {
  std::mt19937_64 rng(2024);
  // every joint type, without the last fixed joint: with it a, pinned and sliding on b, which is
  // fixed to c, fixed to the ground, has 4 equations for its 3 coordinates (a zero pivot)
  Model types = fixtures::allJointTypes();
  ASSERT_EQ(types.joints.back().name, "F4");
  types.joints.pop_back();
  for (const Model& m : {io::makeChain(64), io::makeLadder(24, 3), types}) {
    const System sys(m);
    std::vector<double> q, qd;
    sys.initialState(q, qd);
    // a generic state, off the initial one
    const auto dq = fixtures::randomVector(rng, sys.nq(), 0.3);
    for (int i = 0; i < sys.nq(); ++i) q[i] += dq[i];
    Evaluation ev = sys.makeEvaluation();
    sys.evaluate(0.0, q.data(), qd.data(), System::kJacobian, ev);
    const double* minv = sys.massInvDiag().data();
    std::vector<int> joints(static_cast<std::size_t>(sys.numJoints())), bodies(static_cast<std::size_t>(sys.numBodies()));
    for (int j = 0; j < sys.numJoints(); ++j) joints[j] = j;
    for (int b = 0; b < sys.numBodies(); ++b) bodies[b] = b;
    std::uniform_int_distribution<int> pick(0, sys.numBodies() - 1);
    for (const char* order : {"sloan", "natural"})
      for (int trial = 0; trial < 9; ++trial) {
        std::vector<int> tail;
        if (trial == 0) tail = {sys.numBodies() - 1};
        else if (trial == 1) tail = {0};
        else
          for (int k = 0; k < trial - 2; ++k) tail.push_back(pick(rng));  // trial 2: no tail
        std::sort(tail.begin(), tail.end());
        tail.erase(std::unique(tail.begin(), tail.end()), tail.end());
        SchurComplement sc;
        sc.analyze(sys, joints, bodies, order, tail);
        const linalg::FactorStatus fst = sc.factorize(ev, minv);
        ASSERT_TRUE(fst.ok()) << m.name << " " << order << " trial " << trial << ": " << fst.message();
        const int n = sc.rows();
        // every joint on a tail body has its rows in the tail
        std::vector<int> crow(static_cast<std::size_t>(sys.nc()));
        for (int i = 0; i < n; ++i) crow[sc.modelRow(i)] = i;
        for (int b : tail)
          for (int e : sys.bodyEnds(b)) EXPECT_GE(crow[sys.rowStart(sys.ends()[e].joint)], sc.tailRow());
        if (m.name.rfind("chain", 0) == 0 && trial == 0) {
          EXPECT_EQ(sc.tailRow(), n - 2) << "one joint on the last link";
        }
        if (m.name.rfind("chain", 0) == 0 && trial == 1) {
          EXPECT_EQ(sc.tailRow(), n - 4) << "two joints on the first link";
        }
        if (tail.empty()) {
          EXPECT_EQ(sc.tailRow(), n);
        }

        const auto r1 = fixtures::randomVector(rng, sys.nq(), 1.0);
        const auto r2 = fixtures::randomVector(rng, sys.nc(), 1.0);
        std::vector<double> xf(sys.nq()), yf(sys.nc()), x(sys.nq()), y(sys.nc());
        // solveTail = the full solve of (r1 on the tail bodies, 0) at the tail bodies
        std::vector<double> r1t(sys.nq(), 0.0), zero(sys.nc(), 0.0);
        for (int b : tail)
          for (int c = 0; c < 3; ++c) r1t[3 * b + c] = r1[3 * b + c];
        sc.solve(ev, minv, r1t.data(), zero.data(), xf.data(), yf.data());
        sc.solveTail(ev, minv, r1t.data(), x.data());
        double scale = 1.0, err = 0.0;
        for (double v : xf) scale = std::max(scale, std::abs(v));
        for (int b : tail)
          for (int c = 0; c < 3; ++c) err = std::max(err, std::abs(x[3 * b + c] - xf[3 * b + c]));
        EXPECT_LE(err, 1e-12 * scale) << m.name << " " << order << " trial " << trial;
        // solveBegin: x at the tail bodies of the full solve; solveFinish after r1 changed there
        sc.solve(ev, minv, r1.data(), r2.data(), xf.data(), yf.data());
        sc.solveBegin(ev, minv, r1.data(), r2.data(), x.data());
        err = 0.0;
        for (int b : tail)
          for (int c = 0; c < 3; ++c) err = std::max(err, std::abs(x[3 * b + c] - xf[3 * b + c]));
        EXPECT_LE(err, 1e-12 * scale) << m.name << " " << order << " trial " << trial;
        std::vector<double> r1c = r1;
        for (int b : tail)
          for (int c = 0; c < 3; ++c) r1c[3 * b + c] += std::sin(1.0 + b + c);
        sc.solveFinish(ev, minv, r1c.data(), r2.data(), x.data(), y.data());
        sc.solve(ev, minv, r1c.data(), r2.data(), xf.data(), yf.data());
        scale = 1.0;
        for (double v : xf) scale = std::max(scale, std::abs(v));
        for (double v : yf) scale = std::max(scale, std::abs(v));
        err = 0.0;
        for (int i = 0; i < sys.nq(); ++i) err = std::max(err, std::abs(x[i] - xf[i]));
        for (int i = 0; i < sys.nc(); ++i) err = std::max(err, std::abs(y[i] - yf[i]));
        EXPECT_LE(err, 1e-11 * scale) << m.name << " " << order << " trial " << trial;
      }
  }
}

}  // namespace

namespace skymbd {
namespace {

// The new elements under the partitioned solver: drivers, a gear on a moving carrier (three
// bodies, so possibly an interface element of three subsystems), distance and slot joints, and
// springs between bodies of different subsystems, against the proposed solver
TEST(Partitioned, NewElementsAcrossSubsystemsMatchProposed) {
  Model m = io::makeChain(12);
  m.name = "chain12+elements";
  // a gear pair on link 6 (the carrier): links 7 and 8 re-pinned onto link 6's centre and end
  Body g1 = fixtures::rod("gearA", 0.2, {5.5, 0.3}, 0.0), g2 = fixtures::rod("gearB", 0.1, {5.8, 0.3}, 0.0);
  g1.inertia = 0.02;  // discs, not thin rods: a well-conditioned C
  g2.inertia = 0.01;
  m.bodies.push_back(g1);
  m.bodies.push_back(g2);
  const int carrier = 5, ga = 12, gb = 13;
  m.joints.push_back(fixtures::joint("pa", JointType::revolute, carrier, {0.0, 0.3}, ga, {0.0, 0.0}));
  m.joints.push_back(fixtures::joint("pb", JointType::revolute, carrier, {0.3, 0.3}, gb, {0.0, 0.0}));
  Joint gear = fixtures::joint("mesh", JointType::gear, ga, {0.0, 0.0}, gb, {0.0, 0.0});
  gear.carrier = carrier;
  gear.ratio = -2.0;
  m.joints.push_back(gear);
  // (off the chain's line: along it, the tie of a straight chain would be redundant)
  Joint dist = fixtures::joint("tie", JointType::distance, 2, {0.0, 0.0}, 9, {0.0, 1.0});
  dist.distance = std::sqrt(50.0);
  m.joints.push_back(dist);
  Driver d;
  d.name = "wave";
  d.type = DriverType::joint;
  d.joint = 0;
  d.position = TimeFunction::parse("0.1*sin(3*t)");
  m.drivers.push_back(d);
  for (int b = 0; b + 4 < 12; b += 3) {
    Load s;
    s.name = "s" + std::to_string(b);
    s.type = LoadType::spring_damper;
    s.body = b;
    s.body_j = b + 4;
    s.stiffness = 20.0;
    s.damping = 0.3;
    s.free_length = 3.5;
    m.loads.push_back(s);
  }
  std::mt19937_64 rng(8);
  System sys(m);
  ProposedSolver prop;
  prop.analyze(sys);
  for (int k = 2; k <= 5; ++k) {
    PartitionedSolver part(randomPartition(m, k, rng), 2);
    part.analyze(sys);
    EXPECT_LT(maxDifference(sys, part, prop, rng, 3), 1e-9) << "K=" << k;
  }
}

}  // namespace
}  // namespace skymbd

// ---- a spatial model file's subsystems (dimension: 3) ----------------------------------------

namespace {

// examples/spatial/spatial_chain7_revolute.yaml (seven rods on revolute joints with turned axes,
// a motion out of every plane) with a subsystems section of three
Model spatialChain7Split() {
  std::ifstream in(std::string(SKYMBD_SOURCE_DIR) + "/examples/spatial/spatial_chain7_revolute.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::size_t at = text.find("simulation:");
  EXPECT_NE(at, std::string::npos);
  text.insert(at,
              "subsystems:\n  - {name: A, bodies: [link1, link2]}\n  - {name: B, bodies: [link5, link3, link4]}\n"
              "  - {name: C, bodies: [link6, link7]}\n");
  return io::readModelString(text, "spatial_chain7_split.yaml");
}

}  // namespace

TEST(Partitioned, SpatialFileSubsystemsAreThePartitionAndMatchProposed) {
  const Model m = spatialChain7Split();
  ASSERT_EQ(m.dimension, 3);
  ASSERT_EQ(m.subsystems.size(), 3u);
  EXPECT_EQ(m.subsystems[1].bodies, (std::vector<int>{4, 2, 3}));
  const System sys(m);
  // the solver by name takes the file's subsystems as they are
  std::unique_ptr<LinearSolver> part = makeLinearSolver("partitioned", m, SolverOptions{});
  const auto* p = dynamic_cast<const PartitionedSolver*>(part.get());
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->partition().names, (std::vector<std::string>{"A", "B", "C"}));
  EXPECT_EQ(p->partition().body_subsystem, (std::vector<int>{0, 0, 1, 1, 1, 2, 2}));
  const JointClasses jc = classifyJoints(m, p->partition());
  ASSERT_EQ(jc.interface.size(), 2u);
  EXPECT_EQ(m.constraintName(jc.interface[0]), "J3");
  EXPECT_EQ(m.constraintName(jc.interface[1]), "J6");
  part->analyze(sys);
  EXPECT_EQ(part->matrixSize(), 10);  // two revolute joints of 5 rows
  // the trajectory for 1 s at tol 1e-10, against the proposed solver
  SimulationOptions o;
  o.tol = o.nr_tol = 1e-10;
  o.t_end = 1.0;
  o.report_step = 0.01;
  std::vector<std::vector<double>> rows[2];
  for (int which = 0; which < 2; ++which) {
    std::unique_ptr<LinearSolver> s = which ? makeLinearSolver("proposed", m, SolverOptions{})
                                            : makeLinearSolver("partitioned", m, SolverOptions{});
    s->analyze(sys);
    Simulation sim(sys, *s, o);
    const SimulationResult r = sim.run([&](double, const double* q, const double* qd, const double* qdd, const double*) {
      std::vector<double> row(q, q + sys.nq());
      row.insert(row.end(), qd, qd + sys.nv());
      row.insert(row.end(), qdd, qdd + sys.nv());
      rows[which].push_back(row);
      return true;
    });
    ASSERT_TRUE(r.ok) << r.error;
  }
  ASSERT_EQ(rows[0].size(), 101u);
  ASSERT_EQ(rows[0].size(), rows[1].size());
  double worst = 0.0, scale = 1.0, moved = 0.0;
  for (std::size_t k = 0; k < rows[0].size(); ++k)
    for (std::size_t i = 0; i < rows[0][k].size(); ++i) {
      worst = std::max(worst, std::abs(rows[0][k][i] - rows[1][k][i]));
      scale = std::max(scale, std::abs(rows[1][k][i]));
      moved = std::max(moved, std::abs(rows[1][k][i] - rows[1][0][i]));
    }
  EXPECT_LT(worst / scale, 1e-12) << worst << " of " << scale;
  EXPECT_GT(moved, 0.5);  // the chain swings
}

TEST(Partitioned, SpatialFileSubsystemsErrorsSayWhere) {
  std::ifstream in(std::string(SKYMBD_SOURCE_DIR) + "/examples/spatial/spatial_chain7_revolute.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::size_t at = text.find("simulation:");
  ASSERT_NE(at, std::string::npos);
  const int line = static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n')) + 1;
  const struct {
    const char* section;
    int line;  // after "subsystems:"
    const char* message;
  } cases[] = {
      {"  - {name: A, bodies: [link1, link2, link3]}\n  - {name: B, bodies: [link4, link5, link6, link77]}\n", 2,
       "subsystem 'B': unknown body 'link77'"},
      {"  - {name: A, bodies: [link1, link2, link3, J4]}\n  - {name: B, bodies: [link4, link5, link6, link7]}\n", 1,
       "unknown body 'J4' (it is a joint or driver"},
      {"  - {name: A, bodies: [link1, link2, link3, link4]}\n  - {name: B, bodies: [link4, link5, link6, link7]}\n", 2,
       "body 'link4' is in subsystems 'A' and 'B'"},
      {"  - {name: A, bodies: [link1, link2, link3]}\n  - {name: B, bodies: [link4, link5, link6]}\n", 1,
       "body 'link7' is in no subsystem"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.message);
    std::string bad = text;
    bad.insert(at, std::string("subsystems:\n") + c.section);
    try {
      io::readModelString(bad, "bad.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const ModelError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_EQ(e.mark().line, line + c.line) << what;
      EXPECT_EQ(what.rfind("bad.yaml:" + std::to_string(line + c.line) + ":", 0), 0u) << what;
      EXPECT_NE(what.find(c.message), std::string::npos) << what;
    }
  }
}
