// `skymbd check` as a user meets it: the built binary reads a model and reports what it is and
// whether it will run. Checked: every model in examples/ (the degrees of freedom by Grübler's
// count and by the rank of Phi_q, derived by hand from each file below; exit 0); a redundant
// parallelogram and a door on two coaxial hinges (the redundant joint named, the rank's count
// right, exit 0); a four-bar that cannot close (exit 2, "cannot be assembled"); an over-driven
// four-bar (exit 2, the driver named); check's exit 0 exactly when a short `skymbd run` of the
// same model succeeds; C's profile and bandwidth equal to `skymbd matrix`'s for every order; the
// partition equal to what `skymbd run --solver partitioned` prints; a file that cannot be read.
#include "cli/cli_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using namespace skymbd::test;


std::string example(const std::string& name) { return kSource + "/examples/" + name + ".yaml"; }
std::string testModel(const std::string& name) { return kSource + "/tests/models/" + name + ".yaml"; }

class Check : public CliFixture<Check> {
 public:
  static constexpr const char* kName = "check";

 protected:
  static Outcome check(const std::string& model) { return run("check " + quote(model)); }
};

// the line of the report that starts with prefix (empty when there is none)
std::string line(const std::string& out, const std::string& prefix) {
  std::istringstream in(out);
  for (std::string l; std::getline(in, l);)
    if (l.rfind(prefix, 0) == 0) return l;
  return {};
}

struct Dof {
  int gruebler = 0, coordinates = 0, rows = 0, rank = 0, by_rank = 0;
};
Dof dofOf(const std::string& out) {
  const std::string l = line(out, "degrees of freedom: ");
  static const std::regex re(R"(Gruebler (-?\d+) \((\d+) coordinates - (\d+) rows\); rank of Phi_q (\d+) .* -> (-?\d+)$)");
  std::smatch m;
  Dof d;
  if (!std::regex_search(l, m, re)) {
    ADD_FAILURE() << "no degrees-of-freedom line in:\n" << out;
    return d;
  }
  d.gruebler = std::stoi(m[1]);
  d.coordinates = std::stoi(m[2]);
  d.rows = std::stoi(m[3]);
  d.rank = std::stoi(m[4]);
  d.by_rank = std::stoi(m[5]);
  return d;
}

struct ExampleDof {
  const char* name;
  int coordinates, rows, gruebler, rank_dof;
};

// Derived by hand from each file (3 coordinates a body; revolute 2 rows, translational 2,
// point_on_line 1, gear 1, a driver 1):
const ExampleDof kExamples[] = {
    // chain7: 7 links, 21 coordinates; 7 revolutes (J1 to the ground, J2..J7 between links) =
    // 14 rows: 21 - 14 = 7; an open chain has no dependent rows: rank 14, 7
    {"chain7", 21, 14, 7, 7},
    // fourbar: crank, coupler, follower, 9 coordinates; revolutes A, B, C, D = 8 rows: 1; a
    // closed four-bar away from its change points has independent rows: rank 8, 1
    {"fourbar", 9, 8, 1, 1},
    // slider_crank: crank, rod, slider, 9; revolutes O, B, C (6) + translational rail (2) = 8: 1;
    // rank 8, 1
    {"slider_crank", 9, 8, 1, 1},
    // quick_return: crank, lever, link, ram, 12; revolutes C, O, Q, R (8) + point_on_line slot (1)
    // + translational guide (2) = 11 joint rows + driver motor (1) = 12: 0; rank 12, 0 (kinematic)
    {"quick_return", 12, 12, 0, 0},
    // gear_train: pinion, idler, output, 9; revolutes axle1..3 (6) + gears mesh12, mesh23 (2) = 8:
    // 1 (the train turns as one); rank 8, 1
    {"gear_train", 9, 8, 1, 1},
    // suspension: chassis, lower_arm, upper_arm, upright, 12; translational heave (2) +
    // revolutes A, C, B, D (8) = 10: 2 (heave and wheel hop); rank 10, 2
    {"suspension", 12, 10, 2, 2},
    // crank_rocker_driven: crank, coupler, rocker, 9; revolutes O2, B, C, O4 (8) + driver motor
    // (1) = 9: 0; rank 9, 0 (kinematic)
    {"crank_rocker_driven", 9, 9, 0, 0},
    // slider_crank_spring: crank, rod, slider, 9; revolutes O, A, B (6) + translational rail (2)
    // = 8: 1 (the spring is a load, no constraint); rank 8, 1
    {"slider_crank_spring", 9, 8, 1, 1},
    // chain6-split: 6 links, 18; 6 revolutes = 12 rows: 6; rank 12, 6 (subsystems S1, S2)
    {"chain6-split", 18, 12, 6, 6},
};

TEST_F(Check, EveryExampleWillRunWithItsDegreesOfFreedom) {
  int seen = 0;
  for (const ExampleDof& e : kExamples) {
    SCOPED_TRACE(e.name);
    const Outcome o = check(example(e.name));
    EXPECT_EQ(o.code, 0) << o.out << o.err;
    EXPECT_EQ(o.err, "");
    EXPECT_EQ(line(o.out, "model "), std::string("model ") + e.name + " (" + example(e.name) + ")");
    const Dof d = dofOf(o.out);
    EXPECT_EQ(d.coordinates, e.coordinates);
    EXPECT_EQ(d.rows, e.rows);
    EXPECT_EQ(d.gruebler, e.gruebler);
    EXPECT_EQ(d.by_rank, e.rank_dof);
    EXPECT_EQ(d.rank, e.coordinates - e.rank_dof);
    EXPECT_EQ(line(o.out, "redundant constraints: "), "redundant constraints: none");
    EXPECT_EQ(line(o.out, "coordinates "), "coordinates " + std::to_string(e.coordinates) + ", constraint rows " +
                                               std::to_string(e.rows) + line(o.out, "coordinates ").substr(line(o.out, "coordinates ").find(" (")));
    // assembled: the residual after the position analysis at rounding level
    const std::string as = line(o.out, "assembly: ");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(as, m, std::regex(R"(, (\S+) after the initial position analysis .*\|Phi_q q' \+ Phi_t\| (\S+) after)"))) << as;
    EXPECT_LE(std::stod(m[1]), 1e-9) << as;
    EXPECT_LE(std::stod(m[2]), 1e-9) << as;
    EXPECT_NE(line(o.out, "partitioned solver: partition ("), "") << o.out;
    EXPECT_EQ(line(o.out, "the model will run").substr(0, 18), "the model will run") << o.out;
    if (e.rank_dof == 0) {
      EXPECT_NE(o.out.find("no degrees of freedom: kinematic analysis"), std::string::npos) << o.out;
    }
    ++seen;
  }
  // every model in examples/ is in the table
  int files = 0;
  for (const auto& f : fs::directory_iterator(kSource + "/examples"))
    if (f.path().extension() == ".yaml") ++files;
  EXPECT_EQ(seen, files);
}

TEST_F(Check, ModelLineListsElementsByType) {
  const Outcome o = check(example("quick_return"));
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(line(o.out, "bodies "),
            "bodies 4; joints 6: revolute 4, point_on_line 1, translational 1; drivers 1: joint 1; loads 0 (gravity 0 -9.81)");
  EXPECT_EQ(line(o.out, "coordinates "), "coordinates 12, constraint rows 12 (joints 11, drivers 1)");
  const Outcome g = check(example("gear_train"));
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_EQ(line(g.out, "bodies "),
            "bodies 3; joints 5: revolute 3, gear 2; drivers 0; loads 2: torque 1, rotational_spring_damper 1 (gravity 0 -9.81)");
}

// parallelogram5: 4 bodies, 12 coordinates; revolutes A..F = 12 rows: Gruebler 0. The middle
// crank E-F moves with the others, so F's rows depend on A..E: one of them is redundant (rank 11),
// 1 degree of freedom by rank.
TEST_F(Check, RedundantParallelogramIsNamedAndRuns) {
  const Outcome o = check(testModel("parallelogram5"));
  EXPECT_EQ(o.code, 0) << o.out << o.err;
  EXPECT_EQ(o.err, "");
  const Dof d = dofOf(o.out);
  EXPECT_EQ(d.gruebler, 0);
  EXPECT_EQ(d.rank, 11);
  EXPECT_EQ(d.by_rank, 1);
  EXPECT_EQ(line(o.out, "redundant constraints: "), "redundant constraints: 1 row, removed with a warning when the model runs:");
  EXPECT_NE(o.out.find("\n  joint 'F' (revolute): row "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find(" of 2 removed as redundant (dependent on joint 'A', "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("the model will run (1 redundant row removed, with a warning)"), std::string::npos) << o.out;
  // the run agrees: it starts, warning of the same row
  const Outcome r = run("run " + quote(testModel("parallelogram5")) + " -q --t-end 0.05 -o " + quote(path("p5.csv").string()));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + testModel("parallelogram5") + ": joint 'F' (revolute)"), std::string::npos) << r.err;
  // projected only where violated: the removed row counts in that test too (the kept rows alone
  // let it drift past nr_tol: the run stopped at t = 3.82 s with |Phi| 4.4e-3 at 'F')
  const Outcome v = run("run " + quote(testModel("parallelogram5")) +
                        " -q --t-end 5 --integrator rk4 --fixed-step 0.01 --projection violated --nr-tol 1e-6 -o " +
                        quote(path("p5v.csv").string()));
  EXPECT_EQ(v.code, 0) << v.err;
}

// door: 1 body, 3 coordinates; two revolutes at the same axis = 4 rows: Gruebler -1. The lower
// hinge repeats the upper one: both its rows are redundant, rank 2, 1 degree of freedom (the swing).
TEST_F(Check, DoorOnTwoCoaxialHingesNamesTheSecondHinge) {
  const Outcome o = check(testModel("door"));
  EXPECT_EQ(o.code, 0) << o.out << o.err;
  const Dof d = dofOf(o.out);
  EXPECT_EQ(d.gruebler, -1);
  EXPECT_EQ(d.rank, 2);
  EXPECT_EQ(d.by_rank, 1);
  EXPECT_NE(o.out.find("  joint 'lower_hinge' (revolute): rows 1, 2 of 2 removed as redundant (dependent on joint "
                       "'upper_hinge'); its reactions are not determined\n"),
            std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("the model will run (2 redundant rows removed, with a warning)"), std::string::npos) << o.out;
}

// fourbar_open: Gruebler 9 - 8 = 1, but 1 + 1 + 1 < 4: the links cannot reach both pivots
TEST_F(Check, UnassemblableFourBarIsRefused) {
  const std::string model = testModel("fourbar_open");
  const Outcome o = check(model);
  EXPECT_EQ(o.code, 2) << o.out << o.err;
  EXPECT_EQ(dofOf(o.out).gruebler, 1);
  EXPECT_NE(line(o.out, "assembly: ").find("not assembled"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("\nC: 8 x 8; profile natural "), std::string::npos) << o.out;  // still reported
  EXPECT_NE(o.out.find("the model will not run: 1 reason (on standard error)"), std::string::npos) << o.out;
  EXPECT_EQ(o.err.rfind("skymbd: " + model + ": the model cannot be assembled (|Phi| ", 0), 0u) << o.err;
  EXPECT_NE(o.err.find(" left): initial conditions: "), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  const Outcome r = run("run " + quote(model) + " -q -o " + quote(path("open.csv").string()));
  EXPECT_EQ(r.code, 3) << r.err;  // the run fails at its assembly
}

// crank_rocker_overdriven: Gruebler 9 - 10 = -1; the second driver ("hold", on the rocker) is a
// combination of the rest at t = 0 (rank 9, 0 by rank) but holds the rocker still while the crank
// drives it
TEST_F(Check, OverDrivenModelIsRefusedAsTheRunFails) {
  const std::string model = testModel("crank_rocker_overdriven");
  const Outcome o = check(model);
  EXPECT_EQ(o.code, 2) << o.out << o.err;
  const Dof d = dofOf(o.out);
  EXPECT_EQ(d.gruebler, -1);
  EXPECT_EQ(d.rank, 9);
  EXPECT_EQ(d.by_rank, 0);
  EXPECT_NE(o.out.find("  driver 'hold' (joint driver): row 1 of 1 removed as redundant"), std::string::npos) << o.out;
  EXPECT_EQ(o.err.rfind("skymbd: " + model + ": the drivers over-constrain the model: driver 'hold' row 1", 0), 0u) << o.err;
  const Outcome r = run("run " + quote(model) + " -q -o " + quote(path("over.csv").string()));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("driver 'hold'"), std::string::npos) << r.err;
}

// check exits 0 exactly when the run starts (a short run: its assembly and first steps)
TEST_F(Check, AgreesWithRun) {
  std::vector<std::string> models;
  for (const ExampleDof& e : kExamples) models.push_back(example(e.name));
  for (const char* m : {"parallelogram5", "door", "fourbar_open", "crank_rocker_overdriven", "toggle_lock"})
    models.push_back(testModel(m));
  for (const std::string& m : models) {
    SCOPED_TRACE(m);
    const Outcome c = check(m);
    const Outcome r = run("run " + quote(m) + " -q --t-end 0.05 -o " + quote(path("agree.csv").string()));
    EXPECT_TRUE(c.code == 0 || c.code == 2) << c.err;
    EXPECT_EQ(c.code == 0, r.code == 0) << "check: " << c.err << "run: " << r.err;
  }
}

// C's size, profile and bandwidth as `skymbd matrix` (and `skymbd pattern`) print them, per order
TEST_F(Check, ProfilesAreThoseOfMatrix) {
  for (const char* name : {"fourbar", "chain7", "quick_return", "suspension"}) {
    SCOPED_TRACE(name);
    const Outcome o = check(example(name));
    ASSERT_EQ(o.code, 0) << o.err;
    const std::string c = line(o.out, "C: ");
    std::smatch m;
    ASSERT_TRUE(std::regex_match(c, m, std::regex(R"(C: (\d+) x \d+; profile natural (\d+), sloan (\d+), rcm (\d+); )"
                                                  R"(bandwidth natural (\d+), sloan (\d+), rcm (\d+))")))
        << c;
    const char* orders[] = {"natural", "sloan", "rcm"};
    for (int k = 0; k < 3; ++k) {
      const Outcome x = run("matrix " + quote(example(name)) + " --order " + orders[k] + " -o " + quote(path("c.mtx").string()));
      ASSERT_EQ(x.code, 0) << x.err;
      EXPECT_EQ(x.out.rfind("C: " + m[1].str() + " x " + m[1].str() + ", profile " + m[2 + k].str() + ", bandwidth " +
                                m[5 + k].str() + ", order " + orders[k] + " ->",
                            0),
                0u)
          << orders[k] << ": " << x.out << " vs " << c;
      const Outcome p = run("pattern " + quote(example(name)) + " --order " + orders[k] + " -o " + quote(path("c.png").string()));
      ASSERT_EQ(p.code, 0) << p.err;
      EXPECT_EQ(p.out.rfind("C: " + m[1].str() + " x " + m[1].str() + ", profile " + m[2 + k].str() + ", bandwidth " +
                                m[5 + k].str() + ",",
                            0),
                0u)
          << orders[k] << ": " << p.out;
    }
  }
}

// the partition, as `skymbd run --solver partitioned` prints it: the model's subsystems, or METIS K = 2
TEST_F(Check, PartitionIsTheRunsPartition) {
  for (const char* name : {"chain6-split", "fourbar"}) {
    SCOPED_TRACE(name);
    const Outcome o = check(example(name));
    ASSERT_EQ(o.code, 0) << o.err;
    const std::size_t at = o.out.find("partitioned solver: ");
    ASSERT_NE(at, std::string::npos) << o.out;
    const std::size_t from = at + std::string("partitioned solver: ").size();
    const std::string text = o.out.substr(from, o.out.find("the model will run") - from);
    const Outcome r = run("run " + quote(example(name)) + " --solver partitioned --t-end 0.02 -o " + quote(path("part.csv").string()));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.rfind(text, 0), 0u) << "check:\n" << text << "run:\n" << r.out;
    EXPECT_NE(text.find(std::string(name) == "fourbar" ? "automatic, METIS, K = 2" : "from the model"), std::string::npos)
        << text;
  }
}

// Spatial models (6 velocity coordinates a body; spherical 3 rows, revolute 5): the degrees of
// freedom by the rank, with the idle rotations (a body turning about the line through two of its
// joints, the others held) counted on their own.
struct SpatialDof {
  int gruebler = 0, coordinates = 0, rows = 0, rank = 0, by_rank = 0, idle = 0, without = 0;
  std::string idle_text;
};
SpatialDof spatialDofOf(const std::string& out) {
  const std::string l = line(out, "degrees of freedom: ");
  static const std::regex re(R"(Gruebler (-?\d+) \((\d+) coordinates - (\d+) rows\); rank of Phi_q (\d+) .* -> (-?\d+)(?: \((\d+) of them idle: (.*); (-?\d+) without\))?$)");
  std::smatch m;
  SpatialDof d;
  if (!std::regex_search(l, m, re)) {
    ADD_FAILURE() << "no degrees-of-freedom line in:\n" << out;
    return d;
  }
  d.gruebler = std::stoi(m[1]);
  d.coordinates = std::stoi(m[2]);
  d.rows = std::stoi(m[3]);
  d.rank = std::stoi(m[4]);
  d.by_rank = std::stoi(m[5]);
  d.without = d.by_rank;
  if (m[6].matched) {
    d.idle = std::stoi(m[6]);
    d.idle_text = m[7];
    d.without = std::stoi(m[8]);
  }
  return d;
}

// The spatial examples, derived by hand: rssr 3 bodies (18), revolutes A, D (10) and spherical
// B, C (6): 16 rows, Gruebler 2, rank 16: 2 degrees of freedom, one of them the coupler's spin
// about B-C (idle): 1 without, the four-bar's own. The double pendulum: 12 - 6 = 6, the upper
// rod's spin about J1-J2 idle (the lower body has one joint: its turns about J2 are its swing).
// The heavy top: 6 - 3 = 3, none idle. The revolute chain of 7: 42 - 35 = 7.
TEST_F(Check, SpatialExamplesHaveTheirDegreesOfFreedom) {
  struct E {
    const char* name;
    int coordinates, rows, by_rank, idle;
    const char* bodies;
  };
  const E examples[] = {
      {"rssr", 18, 16, 2, 1, "bodies 3; joints 4: revolute 2, spherical 2; drivers 0; loads 0 (gravity 0 -9.81 0)"},
      {"double_pendulum", 12, 6, 6, 1, "bodies 2; joints 2: spherical 2; drivers 0; loads 0 (gravity 0 -9.81 0)"},
      {"heavy_top", 6, 3, 3, 0, "bodies 1; joints 1: spherical 1; drivers 0; loads 0 (gravity 0 -9.81 0)"},
      {"spatial_chain7_revolute", 42, 35, 7, 0, "bodies 7; joints 7: revolute 7; drivers 0; loads 0 (gravity 0 -9.81 0)"},
      {"spatial_chain7_spherical", 42, 21, 21, 6, "bodies 7; joints 7: spherical 7; drivers 0; loads 0 (gravity 0 -9.81 0)"},
  };
  for (const E& e : examples) {
    SCOPED_TRACE(e.name);
    const std::string file = kSource + "/examples/spatial/" + e.name + ".yaml";
    const Outcome o = check(file);
    EXPECT_EQ(o.code, 0) << o.out << o.err;
    EXPECT_EQ(o.err, "");
    EXPECT_EQ(line(o.out, "bodies "), e.bodies);
    EXPECT_EQ(line(o.out, "coordinates "), "coordinates " + std::to_string(e.coordinates) +
                                               " (6 per body: a position and a rotation; " +
                                               std::to_string(e.coordinates / 6 * 7) +
                                               " positions with the unit quaternions), constraint rows " +
                                               std::to_string(e.rows) + " (joints " + std::to_string(e.rows) + ", drivers 0)");
    const SpatialDof d = spatialDofOf(o.out);
    EXPECT_EQ(d.coordinates, e.coordinates);
    EXPECT_EQ(d.rows, e.rows);
    EXPECT_EQ(d.gruebler, e.coordinates - e.rows);
    EXPECT_EQ(d.rank, e.rows);
    EXPECT_EQ(d.by_rank, e.by_rank);
    EXPECT_EQ(d.idle, e.idle);
    EXPECT_EQ(d.without, e.by_rank - e.idle);
    EXPECT_EQ(line(o.out, "redundant constraints: "), "redundant constraints: none");
    EXPECT_EQ(line(o.out, "C: ").rfind("C: " + std::to_string(e.rows) + " x " + std::to_string(e.rows) + "; profile natural ", 0),
              0u)
        << o.out;
    EXPECT_EQ(line(o.out, "the model will run"), "the model will run");
  }
  const Outcome r = check(kSource + "/examples/spatial/rssr.yaml");
  EXPECT_EQ(spatialDofOf(r.out).idle_text, "body 'coupler' turns about the line through its joints B, C");
  // the partition line as the run prints it
  const Outcome p = run("run " + quote(kSource + "/examples/spatial/rssr.yaml") + " --solver partitioned --t-end 0.02 -o " +
                        quote(path("rssr_p.csv").string()));
  ASSERT_EQ(p.code, 0) << p.err;
  const std::size_t at = r.out.find("partitioned solver: ") + std::string("partitioned solver: ").size();
  const std::string text = r.out.substr(at, r.out.find("the model will run") - at);
  EXPECT_EQ(p.out.rfind(text, 0), 0u) << text << " vs " << p.out;
}

// A spatial door on two coaxial hinges: 1 body (6), two revolutes (10 rows), Gruebler -4; the
// lower hinge repeats the upper one: its 5 rows are redundant (rank 5), 1 degree of freedom, the
// swing; the run starts, warning of the same rows. With a third hinge off the axis the door
// cannot move: 0 degrees of freedom by rank.
TEST_F(Check, SpatialDoorOnTwoCoaxialHingesIsRedundant) {
  const std::string door = R"yaml(dimension: 3
name: door3
bodies:
  - {name: door, mass: 20, inertia: [2, 1.5, 0.6], position: [0.4, 1, 0]}
joints:
  - {name: upper, type: revolute, body_i: ground, body_j: door, point_i: [0, 1.8, 0], point_j: [-0.4, 0.8, 0], axis_i: [0, 1, 0]}
  - {name: lower, type: revolute, body_i: ground, body_j: door, point_i: [0, 0.2, 0], point_j: [-0.4, -0.8, 0], axis_i: [0, 1, 0]}
simulation: {t_end: 0.05, report_step: 0.01}
)yaml";
  const std::string file = write("door3.yaml", door);
  const Outcome o = check(file);
  EXPECT_EQ(o.code, 0) << o.out << o.err;
  const SpatialDof d = spatialDofOf(o.out);
  EXPECT_EQ(d.gruebler, -4);
  EXPECT_EQ(d.rank, 5);
  EXPECT_EQ(d.by_rank, 1);
  EXPECT_EQ(d.idle, 0);
  EXPECT_EQ(line(o.out, "redundant constraints: "), "redundant constraints: 5 rows, removed with a warning when the model runs:");
  EXPECT_NE(o.out.find("  joint 'lower' (revolute): rows 1, 2, 3, 4, 5 of 5 removed as redundant (dependent on joint "
                       "'upper'); its reactions are not determined\n"),
            std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("C: 10 x 10;"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("the model will run (5 redundant rows removed, with a warning)"), std::string::npos) << o.out;
  // the run agrees, and leaves the lower hinge's reaction cells empty
  const fs::path csv = path("door3.csv");
  const Outcome r = run("run " + quote(file) + " -q --reactions -o " + quote(csv.string()));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + file + ": joint 'lower' (revolute): rows 1, 2, 3, 4, 5 of 5 removed"), std::string::npos)
      << r.err;
  std::ifstream in(csv);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_NE(header.find(",lower.i.fx,"), std::string::npos) << header;
  EXPECT_EQ(row.substr(row.size() - 12), ",,,,,,,,,,,,") << row;  // lower's 12 columns, last
  EXPECT_EQ(row.find("nan"), std::string::npos) << row;
  // a third hinge off the axis: no motion left
  std::string text = door;
  text.replace(text.find("simulation:"), 0,
               "  - {name: latch, type: revolute, body_i: ground, body_j: door, point_i: [0.8, 1, 0], point_j: [0.4, 0, 0], "
               "axis_i: [0, 1, 0]}\n");
  const Outcome l = check(write("door3_locked.yaml", text));
  EXPECT_EQ(l.code, 0) << l.out << l.err;
  const SpatialDof dl = spatialDofOf(l.out);
  EXPECT_EQ(dl.gruebler, -9);
  EXPECT_EQ(dl.rank, 6);
  EXPECT_EQ(dl.by_rank, 0);
  EXPECT_NE(l.out.find("no degrees of freedom: kinematic analysis"), std::string::npos) << l.out;
}

TEST_F(Check, UnreadableModelIsABadInput) {
  const Outcome o = check(path("missing.yaml").string());
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.out, "");
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_EQ(o.err.rfind("skymbd: ", 0), 0u) << o.err;
  std::ofstream(path("bad.yaml")) << "bodies: [oops\n";
  const Outcome b = check(path("bad.yaml").string());
  EXPECT_EQ(b.code, 2) << b.err;
}

}  // namespace
