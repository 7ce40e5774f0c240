// Redundant constraints (analysis/redundancy.hpp): found exactly, removed, the run goes on, the
// joints named; inconsistent over-constraint and singular initial states refused; the removed
// rows' multipliers are 0 in every solver.
#include "analysis/redundancy.hpp"

#include "analysis/reactions.hpp"
#include "analysis/simulation.hpp"
#include "analysis/statics.hpp"
#include "io/ladder.hpp"
#include "io/model_io.hpp"
#include "linalg/skyline.hpp"
#include "solvers/linear_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>

namespace skymbd {
namespace {

// the canonical four-bar (skymbd gen fourbar) with extra joints appended
std::string fourbar(const std::string& extra_joints) {
  return R"(name: fourbar
gravity: [0, -9.81]
bodies:
  - {name: crank, mass: 1, inertia: 0.08333333333333333, position: [0, 0.5], angle: 1.5707963267948966}
  - {name: coupler, mass: 3, inertia: 2.25, position: [1.3075311374099094, 1.7350934122297295], angle: 0.5121611931861502}
  - {name: follower, mass: 2.5, inertia: 1.3020833333333333, position: [2.8075311374099092, 1.2350934122297295], angle: 1.7253864163355368}
joints:
  - {name: A, type: revolute, body_i: ground, body_j: crank, point_i: [0, 0], point_j: [-0.5, 0]}
  - {name: B, type: revolute, body_i: crank, body_j: coupler, point_i: [0.5, 0], point_j: [-1.5, 0]}
  - {name: C, type: revolute, body_i: coupler, body_j: follower, point_i: [1.5, 0], point_j: [1.25, 0]}
  - {name: D, type: revolute, body_i: follower, body_j: ground, point_i: [-1.25, 0], point_j: [3, 0]}
)" + extra_joints + "simulation: {t_end: 1, report_step: 0.05}\n";
}

// a parallelogram: cranks at x = 0 and x = 2 (length 1), a coupler of length 2, and a third link
// at x = 1 pinned to the ground and to the coupler's middle: one row too many, everywhere
std::string parallelogram(double third_x = 1.0, double start_angle = 1.5707963267948966, double w = 1.0) {
  // a rod of length L from (x0, y0) at angle a, turning at wz
  auto rod = [](const char* n, double L, double x0, double y0, double a, double wz) {
    char b[320];
    std::snprintf(b, sizeof b,
                  "  - {name: %s, mass: %g, inertia: %.17g, position: [%.17g, %.17g], angle: %.17g, angular_velocity: %.17g}\n",
                  n, L, L * L * L / 12.0, x0 + 0.5 * L * std::cos(a), y0 + 0.5 * L * std::sin(a), a, wz);
    return std::string(b);
  };
  const double a = start_angle;
  std::string s = "name: parallelogram\ngravity: [0, -9.81]\nbodies:\n";
  s += rod("crank1", 1, 0, 0, a, w);
  s += rod("crank2", 1, 2, 0, a, w);
  s += rod("third", 1, third_x, 0, a, w);
  s += rod("coupler", 2, std::cos(a), std::sin(a), 0.0, 0.0);
  s += "joints:\n";
  s += "  - {name: A, type: revolute, body_i: ground, body_j: crank1, point_i: [0, 0], point_j: [-0.5, 0]}\n";
  s += "  - {name: B, type: revolute, body_i: ground, body_j: crank2, point_i: [2, 0], point_j: [-0.5, 0]}\n";
  s += "  - {name: C, type: revolute, body_i: crank1, body_j: coupler, point_i: [0.5, 0], point_j: [-1, 0]}\n";
  s += "  - {name: D, type: revolute, body_i: crank2, body_j: coupler, point_i: [0.5, 0], point_j: [1, 0]}\n";
  char e[512];
  std::snprintf(e, sizeof e,
                "  - {name: E, type: revolute, body_i: ground, body_j: third, point_i: [%.17g, 0], point_j: [-0.5, 0]}\n"
                "  - {name: F, type: revolute, body_i: third, body_j: coupler, point_i: [0.5, 0], point_j: [%.17g, 0]}\n",
                third_x, third_x - 1.0);
  s += e;
  s += "simulation: {t_end: 2, report_step: 0.05, tol: 1e-6}\n";
  return s;
}

std::unique_ptr<LinearSolver> solverNamed(const std::string& name, const Model& m) {
  return makeLinearSolver(name, m, SolverOptions{});
}

TEST(SkylineDropping, FindsExactlyTheDependentRowsOfAGramMatrix) {
  // rows of a 7 x 4 matrix R, rows 3 and 5 combinations of earlier ones: A = R R^T
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::vector<double>> R(7, std::vector<double>(4));
  for (auto& r : R)
    for (double& v : r) v = u(rng);
  for (int c = 0; c < 4; ++c) R[3][c] = 2.0 * R[0][c] - 0.5 * R[2][c];
  for (int c = 0; c < 4; ++c) R[5][c] = R[1][c] + R[4][c];
  // rank 4 with rows 0, 1, 2, 4 independent: row 6 is dependent too (4 dimensions)
  linalg::SkylineMatrix A(std::vector<int>(7, 0));
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j <= i; ++j) {
      double s = 0.0;
      for (int c = 0; c < 4; ++c) s += R[i][c] * R[j][c];
      A.at(i, j) = s;
    }
  std::vector<int> dropped;
  std::vector<std::vector<double>> mult;
  ASSERT_TRUE(A.factorizeDroppingDependent(1e-10, dropped, mult).ok());
  EXPECT_EQ(dropped, (std::vector<int>{3, 5, 6}));
  // the dependencies recovered: row 3 = 2 row 0 - 0.5 row 2; row 5 = row 1 + row 4
  std::vector<double> c;
  A.dependency(3, mult[0], c);
  EXPECT_NEAR(c[0], 2.0, 1e-9);
  EXPECT_NEAR(c[1], 0.0, 1e-9);
  EXPECT_NEAR(c[2], -0.5, 1e-9);
  A.dependency(5, mult[1], c);
  EXPECT_NEAR(c[1], 1.0, 1e-9);
  EXPECT_NEAR(c[4], 1.0, 1e-9);
  EXPECT_NEAR(c[3], 0.0, 1e-9);  // a dropped row takes no part
  // row 6 from rows 0, 1, 2, 4
  A.dependency(6, mult[2], c);
  for (int k = 0; k < 4; ++k) {
    double s = 0.0;
    for (int r : {0, 1, 2, 4}) s += c[r] * R[r][k];
    EXPECT_NEAR(s, R[6][k], 1e-9);
  }
}

TEST(SkylineDropping, MinimumPivotRatioIsTheSineSquaredOfTheClosestRow) {
  // two unit rows at angle a: d_1 / A_11 = sin^2 a
  const double a = 1e-3;
  linalg::SkylineMatrix A(std::vector<int>{0, 0});
  A.at(0, 0) = 1.0;
  A.at(1, 0) = std::cos(a);
  A.at(1, 1) = 1.0;
  const linalg::FactorStatus st = A.factorize();
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st.min_row, 1);
  EXPECT_NEAR(st.min_ratio, std::sin(a) * std::sin(a), 1e-12);
}

TEST(Redundancy, APinGivenTwiceIsRemovedWithItsPartnerNamed) {
  System sys(io::readModelString(fourbar(
      "  - {name: D2, type: revolute, body_i: follower, body_j: ground, point_i: [-1.25, 0], point_j: [3, 0]}\n")));
  const RedundancyReport rep = removeRedundantConstraints(sys);
  ASSERT_TRUE(rep.singular.empty()) << rep.singular;
  ASSERT_EQ(rep.removed.size(), 2u);
  for (const RedundantRow& r : rep.removed) {
    EXPECT_EQ(sys.jointName(r.joint), "D2");
    EXPECT_EQ(r.partners, std::vector<int>{3});  // D
  }
  EXPECT_EQ(sys.removedRows(), (std::vector<int>{8, 9}));
  const std::vector<std::string> lines = describeRedundancy(sys, rep);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("joint 'D2' (revolute): rows 1, 2 of 2 removed as redundant (dependent on joint 'D')"),
            std::string::npos)
      << lines[0];
}

TEST(Redundancy, ThePinGivenTwiceRunsAsTheFourBarInEverySolver) {
  // the same motion as without the duplicate, the duplicate's multipliers 0, D carrying it all
  for (const std::string name : {"proposed", "conventional", "partitioned"}) {
    SCOPED_TRACE(name);
    const Model plain = io::readModelString(fourbar(""));
    const Model doubled = io::readModelString(fourbar(
        "  - {name: D2, type: revolute, body_i: follower, body_j: ground, point_i: [-1.25, 0], point_j: [3, 0]}\n"));
    System s1(plain), s2(doubled);
    ASSERT_EQ(removeRedundantConstraints(s2).removed.size(), 2u);
    auto p1 = solverNamed(name, plain);
    auto p2 = solverNamed(name, doubled);
    p1->analyze(s1);
    p2->analyze(s2);
    SimulationOptions o = SimulationOptions::fromSettings(plain.settings);
    o.t_end = 0.5;
    Simulation sim1(s1, *p1, o), sim2(s2, *p2, o);
    std::vector<std::vector<double>> a, b;
    std::vector<double> lam_doubled;
    sim1.run([&](double, const double* q, const double*, const double*, const double*) {
      a.emplace_back(q, q + 9);
      return true;
    });
    const SimulationResult r = sim2.run([&](double, const double* q, const double*, const double*, const double* lam) {
      b.emplace_back(q, q + 9);
      lam_doubled.assign(lam, lam + 10);
      return true;
    });
    ASSERT_TRUE(r.ok) << r.error;
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k)
      for (int i = 0; i < 9; ++i) EXPECT_NEAR(a[k][i], b[k][i], 1e-9);
    EXPECT_EQ(lam_doubled[8], 0.0);
    EXPECT_EQ(lam_doubled[9], 0.0);
    EXPECT_LT(r.max_position_residual, 1e-3);
  }
}

TEST(Redundancy, AParallelogramWithAThirdLinkLosesOneRowAndMovesAsWithout) {
  System sys(io::readModelString(parallelogram()));
  const RedundancyReport rep = removeRedundantConstraints(sys);
  ASSERT_TRUE(rep.singular.empty()) << rep.singular;
  ASSERT_EQ(rep.removed.size(), 1u);
  EXPECT_EQ(sys.jointName(rep.removed[0].joint), "F");
  // the loop it closes: every other joint takes part
  EXPECT_GE(rep.removed[0].partners.size(), 3u);
  // the motion: the coupler stays level (angle 0) and the cranks turn together; energy kept
  ProposedSolver ps;
  ps.analyze(sys);
  SimulationOptions o = SimulationOptions::fromSettings(sys.model().settings);
  Simulation sim(sys, ps, o);
  double worst_angle = 0.0, worst_crank = 0.0;
  const SimulationResult r = sim.run([&](double, const double* q, const double*, const double*, const double*) {
    worst_angle = std::max(worst_angle, std::abs(q[11]));
    worst_crank = std::max(worst_crank, std::max(std::abs(q[2] - q[5]), std::abs(q[2] - q[8])));
    return true;
  });
  ASSERT_TRUE(r.ok) << r.error;
  // on the way it passes its change point (all links level, where C is nearly singular)
  EXPECT_LT(r.min_pivot_ratio, 1e-4);
  EXPECT_LT(worst_angle, 1e-6);
  EXPECT_LT(worst_crank, 1e-6);
  EXPECT_LT(r.max_energy_change, 1e-5 * 30.0);
}

TEST(Redundancy, AParallelogramStartedAtItsChangePointIsASingularConfigurationNotRedundancy) {
  // the third link off the middle (x = 0.6) still closes every parallelogram loop, but with
  // all links level (angle 0) the cranks and the coupler are in line: rows dependent only there
  System sys(io::readModelString(parallelogram(0.6, 0.0, 0.0)));
  const RedundancyReport rep = removeRedundantConstraints(sys);
  // the third link's row is redundant everywhere, but with the links level more rows are
  // dependent than nearby
  EXPECT_FALSE(rep.singular.empty());
  EXPECT_TRUE(sys.removedRows().empty());
  // a parallelogram four-bar (every link 1 long) folded flat: its two branches cross there
  const std::string inline_fourbar = R"(name: inline
bodies:
  - {name: a, mass: 1, inertia: 0.1, position: [0.5, 0], angle: 0}
  - {name: b, mass: 1, inertia: 0.1, position: [1.5, 0], angle: 0}
  - {name: c, mass: 1, inertia: 0.1, position: [1.5, 0], angle: 0}
joints:
  - {name: A, type: revolute, body_i: ground, body_j: a, point_i: [0, 0], point_j: [-0.5, 0]}
  - {name: B, type: revolute, body_i: a, body_j: b, point_i: [0.5, 0], point_j: [-0.5, 0]}
  - {name: C, type: revolute, body_i: b, body_j: c, point_i: [0.5, 0], point_j: [0.5, 0]}
  - {name: D, type: revolute, body_i: c, body_j: ground, point_i: [-0.5, 0], point_j: [1, 0]}
)";
  System s2(io::readModelString(inline_fourbar));
  const RedundancyReport r2 = removeRedundantConstraints(s2);
  EXPECT_FALSE(r2.singular.empty());
  EXPECT_NE(r2.singular.find("singular configuration"), std::string::npos) << r2.singular;
  EXPECT_NE(r2.singular.find("joint 'D'"), std::string::npos) << r2.singular;
  EXPECT_TRUE(s2.removedRows().empty());
}

// a triangle of three bars pinned at its corners, and pinned to the ground at A and C: one
// row too many when the ground points are as far apart as A and C, an over-constraint that
// cannot close otherwise
std::string lockedTriangle(double ground_c) {
  char s[2048];
  std::snprintf(s, sizeof s, R"(name: triangle
gravity: [0, -9.81]
bodies:
  - {name: ab, mass: 1, inertia: 0.1, position: [0.5, 0.8660254037844386], angle: 1.0471975511965976}
  - {name: bc, mass: 1, inertia: 0.1, position: [1.5, 0.8660254037844386], angle: -1.0471975511965976}
  - {name: ca, mass: 1, inertia: 0.1, position: [1, 0], angle: 0}
joints:
  - {name: A, type: revolute, body_i: ab, body_j: ca, point_i: [-1, 0], point_j: [-1, 0]}
  - {name: B, type: revolute, body_i: ab, body_j: bc, point_i: [1, 0], point_j: [-1, 0]}
  - {name: C, type: revolute, body_i: bc, body_j: ca, point_i: [1, 0], point_j: [1, 0]}
  - {name: GA, type: revolute, body_i: ground, body_j: ab, point_i: [0, 0], point_j: [-1, 0]}
  - {name: GC, type: revolute, body_i: ground, body_j: bc, point_i: [%.17g, 0], point_j: [1, 0]}
simulation: {t_end: 0.2, report_step: 0.05}
)",
                ground_c);
  return s;
}

TEST(Redundancy, ALockedTriangleThatFitsLosesOneRowAndIsAStructure) {
  System sys(io::readModelString(lockedTriangle(2.0)));
  const RedundancyReport rep = removeRedundantConstraints(sys);
  ASSERT_TRUE(rep.singular.empty()) << rep.singular;
  ASSERT_EQ(rep.removed.size(), 1u);
  EXPECT_EQ(sys.jointName(rep.removed[0].joint), "GC");
  // 9 coordinates, 9 rows left: a structure, solved by kinematic analysis
  for (const std::string name : {"proposed", "conventional", "partitioned"}) {
    SCOPED_TRACE(name);
    auto s = solverNamed(name, sys.model());
    s->analyze(sys);
    Simulation sim(sys, *s, SimulationOptions::fromSettings(sys.model().settings));
    const SimulationResult r = sim.run([](double, const double*, const double*, const double*, const double*) { return true; });
    EXPECT_TRUE(r.ok) << r.error;
    EXPECT_TRUE(r.kinematic);
  }
}

TEST(Redundancy, ALockedTriangleThatCannotCloseFailsInEverySolverNamingItsJoints) {
  for (const std::string name : {"proposed", "conventional", "partitioned"}) {
    SCOPED_TRACE(name);
    System sys(io::readModelString(lockedTriangle(2.2)));
    removeRedundantConstraints(sys);
    auto s = solverNamed(name, sys.model());
    s->analyze(sys);
    Simulation sim(sys, *s, SimulationOptions::fromSettings(sys.model().settings));
    try {
      sim.run([](double, const double*, const double*, const double*, const double*) { return true; });
      ADD_FAILURE() << "ran";
    } catch (const AssemblyError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("initial conditions"), std::string::npos) << what;
      EXPECT_NE(what.find("joint '"), std::string::npos) << what;
    }
  }
}

// a driven non-Grashof four-bar that locks at t = acos(3/8) - pi/3 (the file says how)
Model toggle() { return io::readModelFile(std::string(SKYMBD_SOURCE_DIR) + "/tests/models/toggle_lock.yaml"); }


TEST(Singular, ADrivenFourBarThatLocksStopsAtTheLockNamingItsJointsInEverySolver) {
  const double t_lock = std::acos(0.375) - std::acos(0.5);
  for (const std::string name : {"proposed", "conventional", "partitioned"}) {
    SCOPED_TRACE(name);
    System sys(toggle());
    ASSERT_TRUE(removeRedundantConstraints(sys).removed.empty());
    auto s = solverNamed(name, sys.model());
    s->analyze(sys);
    Simulation sim(sys, *s, SimulationOptions::fromSettings(sys.model().settings));
    double t_last = -1.0;
    bool finite = true;
    const SimulationResult r = sim.run([&](double t, const double* q, const double* qd, const double* qdd, const double*) {
      t_last = t;
      for (int i = 0; i < sys.nq(); ++i) finite = finite && std::isfinite(q[i]) && std::isfinite(qd[i]) && std::isfinite(qdd[i]);
      return true;
    });
    EXPECT_FALSE(r.ok);
    EXPECT_TRUE(finite);
    // every report before the lock was made
    EXPECT_NEAR(t_last, 0.13, 1e-12);
    EXPECT_NE(r.error.find("singular configuration at t = 0.139"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("driver 'motor' depends on 'A', 'B', 'C', 'D'"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("|Phi| = "), std::string::npos) << r.error;
    // the lock is where it must be
    const std::size_t at = r.error.find("t = 0.139");
    ASSERT_NE(at, std::string::npos);
    EXPECT_NEAR(std::stod(r.error.substr(at + 4)), t_lock, 1e-4);
  }
}

TEST(Singular, MinPivotRatioMeasuresTheAngleToTheOtherRows) {
  // the toggle at its start: healthy; the flat parallelogram: exactly singular
  System sys(toggle());
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  int row = -1;
  EXPECT_GT(minPivotRatio(sys, 0.0, q.data(), &row), 1e-3);
  System flat(io::readModelString(parallelogram(1.0, 0.0, 0.0)));
  flat.initialState(q, qd);
  EXPECT_EQ(minPivotRatio(flat, 0.0, q.data(), &row), 0.0);
  EXPECT_GE(row, 0);
}

TEST(Redundancy, ChainsAndLaddersHaveNone) {
  for (const Model& m : {io::makeChain(200), io::makeLadder(20, 3), io::makeFourbar()}) {
    System sys(m);
    const RedundancyReport rep = removeRedundantConstraints(sys);
    EXPECT_TRUE(rep.removed.empty()) << m.name;
    EXPECT_TRUE(rep.singular.empty()) << rep.singular;
  }
}

TEST(Redundancy, ReactionsOfARemovedRowAreUndeterminedAndTheRestBalance) {
  System sys(io::readModelString(fourbar(
      "  - {name: D2, type: revolute, body_i: follower, body_j: ground, point_i: [-1.25, 0], point_j: [3, 0]}\n")));
  removeRedundantConstraints(sys);
  const std::vector<bool> und = undeterminedReactions(sys);
  ASSERT_EQ(und.size(), reactionColumns(sys.model()).size());
  for (std::size_t c = 0; c < und.size(); ++c) EXPECT_EQ(und[c], c >= 12) << c;  // D2's three columns
}

}  // namespace
}  // namespace skymbd
