// Model files: the examples read back to the canonical mechanisms exactly, the writer
// round-trips, and every bad input is a ModelError naming the file, the line and the fault.
#include "assembly/system.hpp"
#include "io/model_io.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace skymbd {
namespace {

const std::string kSource = SKYMBD_SOURCE_DIR;

// text read as a model must fail with a ModelError at (line, column) whose detail holds what,
// in a message of plain ASCII
void expectReadErrorAt(const std::string& text, int line, int column, const std::string& what) {
  try {
    io::readModelString(text, "bad.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.mark().line, line) << e.what();
    EXPECT_EQ(e.mark().column, column) << e.what();
    EXPECT_NE(e.detail().find(what), std::string::npos) << e.what();
    for (unsigned char c : std::string(e.what())) EXPECT_LT(c, 0x80) << e.what();
  }
}

void expectSameVec(const Vec2& a, const Vec2& b, const std::string& what) {
  EXPECT_EQ(a.x(), b.x()) << what << ".x";
  EXPECT_EQ(a.y(), b.y()) << what << ".y";
}

// every number and name, exactly (marks excepted: only a file has them)
void expectSameModel(const Model& a, const Model& b) {
  EXPECT_EQ(a.name, b.name);
  const Settings &sa = a.settings, &sb = b.settings;
  EXPECT_EQ(sa.t_end, sb.t_end);
  EXPECT_EQ(sa.report_step, sb.report_step);
  EXPECT_EQ(sa.tol, sb.tol);
  EXPECT_EQ(sa.nr_tol, sb.nr_tol);
  EXPECT_EQ(sa.solver, sb.solver);
  EXPECT_EQ(sa.ordering, sb.ordering);
  EXPECT_EQ(sa.integrator, sb.integrator);
  EXPECT_EQ(sa.error_norm, sb.error_norm);
  EXPECT_EQ(sa.rtol, sb.rtol);
  EXPECT_EQ(sa.atol, sb.atol);
  EXPECT_EQ(sa.fixed_step, sb.fixed_step);
  EXPECT_EQ(sa.projection, sb.projection);
  expectSameVec(a.gravity, b.gravity, "gravity");
  ASSERT_EQ(a.bodies.size(), b.bodies.size());
  for (std::size_t i = 0; i < a.bodies.size(); ++i) {
    const Body& x = a.bodies[i];
    const Body& y = b.bodies[i];
    const std::string w = "body " + std::to_string(i) + " (" + x.name + ")";
    EXPECT_EQ(x.name, y.name) << w;
    EXPECT_EQ(x.mass, y.mass) << w;
    EXPECT_EQ(x.inertia, y.inertia) << w;
    expectSameVec(x.position, y.position, w + " position");
    EXPECT_EQ(x.angle, y.angle) << w;
    expectSameVec(x.velocity, y.velocity, w + " velocity");
    EXPECT_EQ(x.angular_velocity, y.angular_velocity) << w;
  }
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    const Joint& x = a.joints[i];
    const Joint& y = b.joints[i];
    const std::string w = "joint " + std::to_string(i) + " (" + x.name + ")";
    EXPECT_EQ(x.name, y.name) << w;
    EXPECT_EQ(x.type, y.type) << w;
    EXPECT_EQ(x.body_i, y.body_i) << w;
    EXPECT_EQ(x.body_j, y.body_j) << w;
    expectSameVec(x.point_i, y.point_i, w + " point_i");
    expectSameVec(x.point_j, y.point_j, w + " point_j");
    expectSameVec(x.axis_i, y.axis_i, w + " axis");
    EXPECT_EQ(x.angle, y.angle) << w;
  }
  ASSERT_EQ(a.loads.size(), b.loads.size());
  for (std::size_t i = 0; i < a.loads.size(); ++i) {
    const Load& x = a.loads[i];
    const Load& y = b.loads[i];
    const std::string w = "load " + std::to_string(i) + " (" + x.name + ")";
    EXPECT_EQ(x.name, y.name) << w;
    EXPECT_EQ(x.type, y.type) << w;
    EXPECT_EQ(x.body, y.body) << w;
    expectSameVec(x.point, y.point, w + " point");
    expectSameVec(x.forceAt(0.0), y.forceAt(0.0), w + " force");
    EXPECT_EQ(x.body_frame, y.body_frame) << w;
    EXPECT_EQ(x.torque.value(0.0), y.torque.value(0.0)) << w;
  }
  const Settings& s = a.settings;
  const Settings& t = b.settings;
  EXPECT_EQ(s.t_end, t.t_end);
  EXPECT_EQ(s.report_step, t.report_step);
  EXPECT_EQ(s.tol, t.tol);
  EXPECT_EQ(s.nr_tol, t.nr_tol);
  EXPECT_EQ(s.nr_max_iter, t.nr_max_iter);
  EXPECT_EQ(s.solver, t.solver);
  EXPECT_EQ(s.ordering, t.ordering);
  EXPECT_EQ(s.max_steps, t.max_steps);
}

TEST(ModelFile, Chain7ExampleIsMakeChain7) {
  const Model m = io::readModelFile(kSource + "/examples/chain7.yaml");
  expectSameModel(m, io::makeChain(7));
  EXPECT_EQ(System(m).nc(), 14);
  EXPECT_EQ(m.mark.file, kSource + "/examples/chain7.yaml");
  EXPECT_EQ(m.bodies[0].mark.line, 5);  // where link1 is written
  EXPECT_EQ(m.joints[6].mark.line, 19);  // J7
}

TEST(ModelFile, FourbarExampleIsMakeFourbar) {
  const Model m = io::readModelFile(kSource + "/examples/fourbar.yaml");
  expectSameModel(m, io::makeFourbar());
  EXPECT_EQ(System(m).nc(), 8);
}

TEST(ModelFile, SliderCrankExample) {
  const Model m = io::readModelFile(kSource + "/examples/slider_crank.yaml");
  ASSERT_EQ(m.bodies.size(), 3u);
  ASSERT_EQ(m.joints.size(), 4u);
  EXPECT_EQ(m.joints[3].type, JointType::translational);
  EXPECT_EQ(m.joints[3].body_i, kGround);
  expectSameVec(m.joints[3].axis_i, Vec2(1.0, 0.0), "rail axis");
  EXPECT_EQ(System(m).nc(), 8);  // 9 coordinates, 8 equations: one degree of freedom
  EXPECT_TRUE(m.loads.empty());
  EXPECT_EQ(m.settings.report_step, 0.01);
}

TEST(ModelFile, GenerousDefaults) {
  const Model m = io::readModelString(
      "bodies:\n"
      "  - {name: a, mass: 2, inertia: 0.5, position: [1, 2]}\n",
      "min.yaml");
  EXPECT_EQ(m.name, "model");
  expectSameVec(m.gravity, Vec2(0.0, -9.81), "gravity");
  EXPECT_EQ(m.bodies[0].angle, 0.0);
  expectSameVec(m.bodies[0].velocity, Vec2::Zero(), "velocity");
  EXPECT_EQ(m.bodies[0].angular_velocity, 0.0);
  EXPECT_TRUE(m.joints.empty());
  const Settings d;
  EXPECT_EQ(m.settings.t_end, d.t_end);
  EXPECT_EQ(m.settings.report_step, d.report_step);
  EXPECT_EQ(m.settings.tol, d.tol);
  EXPECT_EQ(m.settings.nr_tol, d.nr_tol);
  EXPECT_EQ(m.settings.solver, "proposed");
  EXPECT_EQ(m.settings.ordering, "sloan");
}

TEST(ModelFile, JointAndLoadFields) {
  const Model m = io::readModelString(
      "bodies:\n"
      "  - {name: a, mass: 1, inertia: 0.1, position: [0.5, 0], angle: 0.25}\n"
      "  - {name: b, mass: 1, inertia: 0.1, position: [1.5, 0], angle: 0.75}\n"
      "joints:\n"
      "  - {name: p, type: prismatic, body_i: a, point_i: [0, 0], axis: [3, 4], body_j: b, point_j: [0, 0]}\n"
      "  - {name: w, type: weld, body_i: ground, point_i: [0, 0], body_j: a, point_j: [-0.5, 0], angle: 0.2}\n"
      "forces:\n"
      "  - {type: force, body: b, force: [1, 2], frame: body}\n"
      "  - {name: m, type: torque, body: a, torque: -3}\n"
      "simulation: {solver: conventional, ordering: rcm}\n",
      "fields.yaml");
  ASSERT_EQ(m.joints.size(), 2u);
  EXPECT_EQ(m.joints[0].type, JointType::translational);
  EXPECT_DOUBLE_EQ(m.joints[0].axis_i.x(), 0.6);  // normalised
  EXPECT_DOUBLE_EQ(m.joints[0].axis_i.y(), 0.8);
  EXPECT_EQ(m.joints[0].angle, 0.75 - 0.25);  // default: the initial relative angle
  EXPECT_EQ(m.joints[1].type, JointType::fixed);
  EXPECT_EQ(m.joints[1].body_i, kGround);
  EXPECT_EQ(m.joints[1].angle, 0.2);
  ASSERT_EQ(m.loads.size(), 2u);
  EXPECT_EQ(m.loads[0].name, "force1");
  EXPECT_TRUE(m.loads[0].body_frame);
  expectSameVec(m.loads[0].point, Vec2::Zero(), "default point");
  EXPECT_EQ(m.loads[1].type, LoadType::torque);
  EXPECT_EQ(m.loads[1].torque.value(0.0), -3.0);
  EXPECT_EQ(m.settings.solver, "conventional");
  EXPECT_EQ(m.settings.ordering, "rcm");
}

TEST(ModelFile, JsonIsAccepted) {
  const Model m = io::readModelString(R"({
  "name": "pendulum",
  "bodies": [{"name": "rod", "mass": 1, "inertia": 0.25, "position": [0.5, 0]}],
  "joints": [{"name": "pivot", "type": "revolute", "body_i": "ground", "point_i": [0, 0],
              "body_j": "rod", "point_j": [-0.5, 0]}],
  "simulation": {"t_end": 1}
})",
                                      "p.json");
  EXPECT_EQ(m.name, "pendulum");
  ASSERT_EQ(m.joints.size(), 1u);
  EXPECT_EQ(m.joints[0].body_i, kGround);
  EXPECT_EQ(m.settings.t_end, 1.0);
}

// a model with everything the writer has to get right
Model everything() {
  Model m = io::readModelString(
      "name: \"odd: name\"\n"
      "gravity: [0.5, -9.80665]\n"
      "bodies:\n"
      "  - {name: a, mass: 1.1, inertia: 0.1, position: [0.5, 0.1], angle: 0.1, velocity: [1e-3, -2], angular_velocity: 3}\n"
      "  - {name: \"null\", mass: 2, inertia: 0.2, position: [1.5, 0.2], angle: 0.3}\n"
      "  - {name: \"with space\", mass: 3, inertia: 0.3, position: [2.5, 0.3], angle: -0.7}\n"
      "joints:\n"
      "  - {name: R, type: revolute, body_i: ground, point_i: [0.1, 0.2], body_j: a, point_j: [-0.5, 0]}\n"
      "  - {name: T, type: translational, body_i: a, point_i: [0.5, 0], axis: [1, 2], body_j: \"null\", point_j: [0, 0.1]}\n"
      "  - {name: \"F#1\", type: fixed, body_i: \"null\", point_i: [0.5, 0], body_j: with space, point_j: [-0.5, 0], angle: 0.123456789}\n"
      "forces:\n"
      "  - {name: f, type: force, body: a, point: [0.25, 0], force: [1, -2], frame: body}\n"
      "  - {name: g, type: force, body: with space, force: [0, 0.1]}\n"
      "  - {name: t, type: torque, body: \"null\", torque: 1.5e-7}\n"
      "simulation: {t_end: 2.5, report_step: 0.001, tol: 1e-9, nr_tol: 3e-11, solver: conventional, ordering: shuffled,\n"
      "             integrator: dopri5, error_norm: rms, rtol: 1e-7, atol: 1e-9, fixed_step: 0.002, projection: violated}\n",
      "everything.yaml");
  return m;
}

TEST(ModelFile, WriteRoundTrips) {
  for (const Model& m : {io::makeChain(7), io::makeChain(1), io::makeFourbar(), everything()}) {
    SCOPED_TRACE(m.name);
    const std::string text = io::writeModelYaml(m);
    const Model back = io::readModelString(text, "written.yaml");
    expectSameModel(back, m);
    EXPECT_EQ(io::writeModelYaml(back), text);  // and the text is stable
  }
}

TEST(ModelFile, WriterReproducesTheExamples) {
  for (const auto& [file, model] : {std::pair{"chain7.yaml", io::makeChain(7)}, std::pair{"fourbar.yaml", io::makeFourbar()}}) {
    std::ifstream in(kSource + "/examples/" + file);
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(io::writeModelYaml(model), ss.str()) << file;
  }
}

// ---------------------------------------------------------------------------------------
// bad inputs

// line numbers of this text are used below: keep it as it is
const char* const kBase =
    "name: t\n"                  // 1
    "bodies:\n"                  // 2
    "  - name: a\n"              // 3
    "    mass: 1\n"              // 4
    "    inertia: 0.1\n"         // 5
    "    position: [0.5, 0]\n"   // 6
    "  - name: b\n"              // 7
    "    mass: 1\n"              // 8
    "    inertia: 0.1\n"         // 9
    "    position: [1.5, 0]\n"   // 10
    "joints:\n"                  // 11
    "  - name: J1\n"             // 12
    "    type: revolute\n"       // 13
    "    body_i: ground\n"       // 14
    "    point_i: [0, 0]\n"      // 15
    "    body_j: a\n"            // 16
    "    point_j: [-0.5, 0]\n"   // 17
    "  - name: J2\n"             // 18
    "    type: revolute\n"       // 19
    "    body_i: a\n"            // 20
    "    point_i: [0.5, 0]\n"    // 21
    "    body_j: b\n"            // 22
    "    point_j: [-0.5, 0]\n";  // 23

std::vector<std::string> baseLines() {
  std::vector<std::string> lines;
  std::istringstream in(kBase);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}
std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}
// the base with line n (1-based) replaced by text (which may hold several lines, or none)
std::string withLine(int n, const std::string& text) {
  auto lines = baseLines();
  std::vector<std::string> out(lines.begin(), lines.begin() + (n - 1));
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  out.insert(out.end(), lines.begin() + n, lines.end());
  return join(out);
}
std::string withoutLine(int n) { return withLine(n, ""); }

struct BadCase {
  const char* what;
  std::string text;
  int line;
  const char* message;  // a substring of the message
};

std::vector<BadCase> badCases() {
  return {
      {"not YAML (syntax)", withLine(5, "    inertia: 0.1: 2"), 5, "not valid YAML"},
      {"not YAML (garbage)", withLine(5, "@@@ %%% !!!"), 5, "not valid YAML"},
      {"not a model (plain text)", "this is not a model file\n", 1, "must be a mapping"},
      {"not a model (a list)", "- bodies\n- joints\n", 1, "must be a mapping"},
      {"empty file", "", 1, "empty"},
      {"only comments", "# nothing here\n\n", 1, "empty"},
      {"missing mass", withoutLine(8), 7, "missing field 'mass'"},
      {"missing position", withoutLine(6), 3, "missing field 'position'"},
      {"missing joint type", withoutLine(19), 18, "missing field 'type'"},
      {"missing bodies", "name: x\njoints: []\n", 1, "missing field 'bodies'"},
      {"no bodies", "name: x\nbodies: []\n", 2, "at least one body"},
      {"mass without a value", withLine(8, "    mass:"), 8, "has no value"},
      {"unknown body in a joint", withLine(22, "    body_j: c"), 22, "unknown body 'c'"},
      {"negative mass", withLine(8, "    mass: -2"), 8, "mass must be positive"},
      {"zero mass", withLine(4, "    mass: 0"), 4, "mass must be positive"},
      {"zero inertia", withLine(9, "    inertia: 0"), 9, "inertia must be positive"},
      {"duplicate body name", withLine(7, "  - name: a"), 7, "duplicate body name 'a'"},
      {"body called ground", withLine(7, "  - name: ground"), 7, "reserved"},
      {"duplicate joint name", withLine(18, "  - name: J1"), 18, "duplicate joint name 'J1'"},
      {"joint of a body to itself", withLine(22, "    body_j: a"), 22, "to itself"},
      {"ground to ground", withLine(16, "    body_j: ground"), 16, "to itself"},
      {"non-numeric point coordinate", withLine(15, "    point_i: [a, 0]"), 15, "must be a number, got 'a'"},
      {"point with three numbers", withLine(21, "    point_i: [0.5, 0, 0]"), 21, "list of two numbers"},
      {"point with one number", withLine(17, "    point_j: [1]"), 17, "list of two numbers"},
      {"point not a list", withLine(17, "    point_j: 1"), 17, "list of two numbers"},
      {"unknown joint type", withLine(19, "    type: hinge"), 19, "unknown joint type 'hinge'"},
      {"unknown field (typo)", withLine(8, "    mas: 1"), 8, "unknown field 'mas'"},
      {"unknown top-level key", withLine(1, "nmae: t"), 1, "unknown field 'nmae'"},
      {"field given twice", withLine(8, "    mass: 1\n    mass: 2"), 9, "given twice"},
      {"axis [0, 0]", withLine(19, "    type: translational\n    axis: [0, 0]"), 20, "axis must be a nonzero vector"},
      {"translational without axis", withLine(19, "    type: translational"), 18, "missing field 'axis'"},
      {"axis on a revolute", withLine(19, "    type: revolute\n    axis: [1, 0]"), 20, "does not apply to a revolute joint"},
      {"angle on a revolute", withLine(19, "    type: revolute\n    angle: 0"), 20, "does not apply to a revolute joint"},
      {"infinite number", withLine(5, "    inertia: .inf"), 5, "must be finite"},
      {"number out of range", withLine(5, "    inertia: 1e999"), 5, "out of range"},
      {"bodies not a list", "bodies:\n  a: 1\n", 2, "'bodies' must be a list"},
      {"body not a mapping", "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n  - b\n", 3,
       "each body must be a mapping"},
      {"load on the ground", std::string(kBase) + "forces:\n  - {type: torque, body: ground, torque: 1}\n", 25,
       "cannot act on the ground"},
      {"unknown load type", std::string(kBase) + "forces:\n  - {type: spring, body: a}\n", 25, "unknown load type 'spring'"},
      {"bad load frame", std::string(kBase) + "forces:\n  - {type: force, body: a, force: [1, 0], frame: local}\n", 25,
       "unknown frame 'local'"},
      {"torque with a point", std::string(kBase) + "forces:\n  - {type: torque, body: a, torque: 1, point: [0, 0]}\n", 25,
       "does not apply to a load of type torque"},
      {"unknown solver", std::string(kBase) + "simulation:\n  solver: fastest\n", 25, "unknown solver 'fastest'"},
      {"unknown ordering", std::string(kBase) + "simulation:\n  ordering: best\n", 25, "unknown ordering 'best'"},
      {"negative report step", std::string(kBase) + "simulation:\n  report_step: -1\n", 25, "report_step must be positive"},
      {"zero t_end", std::string(kBase) + "simulation:\n  t_end: 0\n", 25, "t_end must be positive"},
      {"tol out of (0, 1)", std::string(kBase) + "simulation:\n  tol: 2\n", 25, "tol must lie in (0, 1)"},
      {"unknown integrator", std::string(kBase) + "simulation:\n  integrator: rk5\n", 25, "unknown integrator 'rk5'"},
      {"unknown error norm", std::string(kBase) + "simulation:\n  error_norm: max\n", 25, "unknown error_norm 'max'"},
      {"unknown projection", std::string(kBase) + "simulation:\n  projection: never\n", 25, "unknown projection 'never'"},
      {"fixed step longer than the run", std::string(kBase) + "simulation:\n  t_end: 1\n  fixed_step: 2\n", 26,
       "fixed_step must be 0 (adaptive steps) or positive and at most t_end"},
      {"negative fixed step", std::string(kBase) + "simulation:\n  fixed_step: -1\n", 25, "fixed_step must be 0"},
      {"rtol out of range", std::string(kBase) + "simulation:\n  rtol: 1e-20\n", 25, "rtol must be 0 (the default) or lie in"},
      {"too many report times", std::string(kBase) + "simulation:\n  t_end: 1e6\n  report_step: 1e-6\n", 26,
       "report times"},
      {"second document", std::string(kBase) + "---\nname: other\n", 25, "second YAML document"},
      {"subsystem with an unknown body", std::string(kBase) + "subsystems:\n  - {name: S1, bodies: [a, zz]}\n", 25,
       "unknown body 'zz'"},
      {"body in two subsystems", std::string(kBase) + "subsystems:\n  - {name: S1, bodies: [a, b]}\n  - {name: S2, bodies: [b]}\n",
       26, "is in subsystems 'S1' and 'S2'"},
      {"body in no subsystem", std::string(kBase) + "subsystems:\n  - {name: S1, bodies: [a]}\n", 25, "in no subsystem"},
      {"ground in a subsystem", std::string(kBase) + "subsystems:\n  - {name: S1, bodies: [a, b, ground]}\n", 25,
       "ground belongs to no subsystem"},
      {"duplicate subsystem", std::string(kBase) + "subsystems:\n  - {name: S1, bodies: [a]}\n  - {name: S1, bodies: [b]}\n", 26,
       "duplicate subsystem name 'S1'"},
      // yaml-cpp 0.7 neither fails nor moves on at a stray ',' (LoadAll loops, allocating without end)
      {"stray comma first", ",\n" + std::string(kBase), 1, "not valid YAML: unexpected ','"},
      {"stray comma after a list", "- a\n,\n", 2, "not valid YAML: unexpected ','"},
      {"stray comma in a body", withLine(5, "    ,"), 5, "not valid YAML"},
      {"nesting too deep", "bodies: " + std::string(5000, '[') + std::string(5000, ']') + "\n", 1, "not valid YAML"},
  };
}

TEST(ModelFile, IntegratorSettingsTakeZeroForTheirDefaultsAndLeaveTheCombinationToTheRun) {
  const Model m = io::readModelString(std::string(kBase) + "simulation: {rtol: 0, atol: 0, fixed_step: 0, integrator: rk4}\n",
                                      "defaults.yaml");
  EXPECT_EQ(m.settings.rtol, 0.0);
  EXPECT_EQ(m.settings.atol, 0.0);
  EXPECT_EQ(m.settings.fixed_step, 0.0);
  EXPECT_EQ(m.settings.integrator, "rk4");  // its fixed step may come from the command line
}

TEST(ModelFile, BadInputsNameFileLineAndFault) {
  for (const BadCase& c : badCases()) {
    SCOPED_TRACE(c.what);
    try {
      io::readModelString(c.text, "bad.yaml");
      ADD_FAILURE() << "accepted: " << c.what;
    } catch (const ModelError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.mark().file, "bad.yaml");
      EXPECT_EQ(e.mark().line, c.line) << what;
      EXPECT_GE(e.mark().column, 1) << what;
      EXPECT_EQ(what.rfind("bad.yaml:" + std::to_string(c.line) + ":", 0), 0u) << what;
      EXPECT_NE(e.detail().find(c.message), std::string::npos) << "message: " << what << "\nexpected: " << c.message;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a ModelError: " << e.what();
    }
  }
}

// The ends of a file that the reader takes without a second pass (io::restIsEmpty) and those that
// send it through the full check: the valid ones load, the stray ',' and the second document fail
// on the right line, whatever the last scalar looks like.
TEST(ModelFile, FileEndingsAreCheckedWhateverTheLastScalar) {
  const std::string base(kBase);
  const std::string kFlow = "{bodies: [{name: a, mass: 1, inertia: 1, position: [0, 0]}]}";
  const std::string ok[] = {
      base + "# a comment at the end\n",
      base + "...\n",
      base + "...\n# done\n",
      base + "simulation: {t_end: 1, solver: \"proposed\"}  # quoted, in a flow map\n",
      base + "forces:\n  - {name: 'it''s', type: torque, body: b, torque: 2}\n",
      base + "forces:\n  - {name: \"say \\\"hi\\\"\", type: torque, body: b, torque: 2}\n",
      base + "forces:\n  - name: t\n    type: torque\n    body: b\n    torque: 2",  // no final newline
      kFlow + "\n...\n",
      kFlow + "\r\n...\r\n# crlf\r\n",
      kFlow + "\n... # the end\n",
  };
  for (const std::string& text : ok) {
    SCOPED_TRACE(text.size() > base.size() ? text.substr(base.size()) : text);
    EXPECT_NO_THROW(io::readModelString(text, "ok.yaml"));
  }
  struct Bad {
    std::string text;
    int line;
    const char* message;
  };
  const Bad bad[] = {
      {base + ",\n", 24, "not valid YAML"},
      {base + "forces:\n  - {name: \"t\", type: torque, body: b, torque: 2}\n,\n", 26, "not valid YAML"},
      {base + "simulation: {t_end: 1, solver: 'proposed'}\n  ,\n", 25, "not valid YAML"},
      {"- {name: 'x'}\n,\n", 2, "unexpected ','"},  // where yaml-cpp stops without an error
      {base + "...\n---\nname: other\n", 26, "second YAML document"},
      // '...' ends a document only at column 0 followed by a blank or a line break, and a lone
      // '\r' is no line break for yaml-cpp: after a flow-style document each of these starts a
      // second one (found by a differential fuzz of the reader with and without its fast path)
      {kFlow + "\n ...\n", 2, "second YAML document"},
      {kFlow + "\n...\n ...\n", 3, "second YAML document"},
      {kFlow + "\n...#c\n", 2, "second YAML document"},
      {kFlow + "\n...]\n", 2, "second YAML document"},
      {kFlow + "\r", 1, "second YAML document"},
  };
  for (const Bad& c : bad) {
    SCOPED_TRACE(c.text.size() > base.size() ? c.text.substr(base.size()) : c.text);
    try {
      io::readModelString(c.text, "bad.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const ModelError& e) {
      EXPECT_EQ(e.mark().line, c.line) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << "message: " << e.what();
    }
  }
}

TEST(ModelFile, TypoGetsASuggestion) {
  try {
    io::readModelString(withLine(8, "    mas: 1"), "bad.yaml");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'mass'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("body 'b'"), std::string::npos) << e.what();
  }
}

TEST(ModelFile, ColumnPointsAtTheValue) {
  try {
    io::readModelString(withLine(8, "    mass: -2"), "bad.yaml");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(e.mark().column, 11);  // "    mass: -2": the value starts in column 11
  }
}

TEST(ModelFile, CrlfLineEndingsKeepLineNumbers) {
  std::string text;
  for (const auto& l : baseLines()) text += l + "\r\n";
  EXPECT_NO_THROW(io::readModelString(text, "crlf.yaml"));
  const std::size_t at = text.find("    mass: 1\r\n  ", text.find("name: b"));
  text.replace(at, 11, "    mass: -1");
  try {
    io::readModelString(text, "crlf.yaml");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(e.mark().line, 8) << e.what();
  }
}

TEST(ModelFile, ControlCharactersStayOnOneLine) {
  // a body name with a newline escape and a raw control character in an unknown field
  const std::string text = std::string(kBase) + "forces:\n  - {type: torque, body: \"x\\ny\", torque: 1}\n";
  try {
    io::readModelString(text, "bad.yaml");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("x\\x0ay"), std::string::npos) << e.what();
    EXPECT_EQ(e.mark().line, 25);
  }
  try {
    io::readModelString(std::string("bodies: \"a\x01\"\n"), "bad.yaml");
    FAIL();
  } catch (const ModelError& e) {
    for (unsigned char c : std::string(e.what())) EXPECT_GE(c, 0x20) << e.what();
  }
}

TEST(ModelFile, FileErrorsNameTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("skymbd_io_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "negative.yaml").string();
  {
    std::ofstream(path) << withLine(8, "    mass: -2");
  }
  try {
    io::readModelFile(path);
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ":8:11: ", 0), 0u) << e.what();
  }
  try {
    io::readModelFile((dir / "missing.yaml").string());
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.yaml: cannot open the file"), std::string::npos) << e.what();
  }
  try {
    io::readModelFile(dir.string());
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace skymbd

namespace {

TEST(ModelFileSubsystems, Chain6SplitExampleIsTheCanonicalPartition) {
  const skymbd::Model m = skymbd::io::readModelFile(std::string(SKYMBD_SOURCE_DIR) + "/examples/chain6-split.yaml");
  const skymbd::Model g = skymbd::io::makeChain6Split();
  ASSERT_EQ(m.subsystems.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(m.subsystems[k].name, g.subsystems[k].name);
    EXPECT_EQ(m.subsystems[k].bodies, g.subsystems[k].bodies);
  }
  EXPECT_EQ(m.settings.solver, "partitioned");
  EXPECT_EQ(skymbd::io::writeModelYaml(m), skymbd::io::writeModelYaml(g));
}

}  // namespace

namespace skymbd {
namespace {

// The new sections and elements: bad input is one line at the right place
TEST(ModelFile, BadElementInputsNameFileLineAndFault) {
  const std::string base(kBase);
  struct Case {
    const char* what;
    std::string text;
    int line;
    const char* message;
  };
  const Case cases[] = {
      {"expression that does not parse", base + "forces:\n  - {name: f, type: torque, body: a, torque: \"5*sin(\"}\n", 25,
       "does not parse"},
      {"expression with an unknown variable", base + "forces:\n  - {name: f, type: torque, body: a, torque: \"x*t\"}\n", 25,
       "unknown variable 'x'"},
      {"expression in a force component", base + "forces:\n  - {name: f, type: force, body: a, force: [0, \"2*q\"]}\n", 25,
       "unknown variable 'q'"},
      {"driver expression", base + "drivers:\n  - {name: d, type: joint, joint: J1, position: \"sin(t\"}\n", 25,
       "does not parse"},
      {"driver on a joint that cannot take it",
       base + "  - {name: W, type: fixed, body_i: b, body_j: ground, point_i: [0, 0], point_j: [1.5, 0]}\n"
              "drivers:\n  - {name: d, type: joint, joint: W, position: \"t\"}\n",
       26, "needs a revolute or translational joint"},
      {"driver on an unknown joint", base + "drivers:\n  - {name: d, type: joint, joint: J9, position: \"t\"}\n", 25,
       "unknown joint 'J9'"},
      {"redundant drivers",
       base + "drivers:\n  - {name: d1, type: joint, joint: J1, position: \"t\"}\n"
              "  - {name: d2, type: joint, joint: J1, position: \"2*t\"}\n",
       26, "redundant drivers"},
      {"redundant coordinate drivers",
       base + "drivers:\n  - {name: d1, type: coordinate, body: a, coordinate: x, position: 0}\n"
              "  - {name: d2, type: coordinate, body: a, coordinate: x, position: 1}\n",
       26, "redundant drivers"},
      {"driver with a joint's name", base + "drivers:\n  - {name: J1, type: joint, joint: J1, position: \"t\"}\n", 25,
       "duplicate name 'J1'"},
      {"unknown coordinate", base + "drivers:\n  - {name: d, type: coordinate, body: a, coordinate: z, position: 0}\n", 25,
       "unknown coordinate 'z'"},
      {"unknown driver type", base + "drivers:\n  - {name: d, type: motor, joint: J1, position: 0}\n", 25,
       "unknown driver type 'motor'"},
      {"field of another driver type", base + "drivers:\n  - {name: d, type: joint, joint: J1, body: a, position: 0}\n", 25,
       "does not apply to a joint driver"},
      {"gear without a common carrier",
       base + "  - {name: G, type: gear, body_i: a, body_j: b, ratio: -2}\n", 24, "have no common carrier"},
      {"gear with a zero ratio",
       base + "  - {name: G, type: gear, body_i: a, body_j: b, ratio: 0}\n", 24, "ratio must not be zero"},
      {"distance of zero", base + "  - {name: D, type: distance, body_i: a, body_j: b, point_i: [0, 0], point_j: [0, 0], distance: 0}\n",
       24, "distance must be positive"},
      {"rack without a radius",
       base + "  - {name: R, type: rack_pinion, body_i: a, body_j: b, point_i: [0, 0], axis: [1, 0]}\n", 24,
       "missing field 'radius'"},
      {"negative stiffness",
       base + "forces:\n  - {name: s, type: spring_damper, body_i: a, body_j: b, stiffness: -1}\n", 25,
       "stiffness must not be negative"},
      {"spring to itself", base + "forces:\n  - {name: s, type: spring_damper, body_i: a, body_j: a, stiffness: 1}\n", 25,
       "to itself"},
      {"unknown load type", base + "forces:\n  - {name: s, type: spring, body_i: a, body_j: b}\n", 25,
       "unknown load type 'spring'"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      io::readModelString(c.text, "bad.yaml");
      ADD_FAILURE() << "accepted: " << c.what;
    } catch (const ModelError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.mark().line, c.line) << what;
      EXPECT_EQ(what.rfind("bad.yaml:" + std::to_string(c.line) + ":", 0), 0u) << what;
      EXPECT_NE(e.detail().find(c.message), std::string::npos) << "message: " << what << "\nexpected: " << c.message;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a ModelError: " << e.what();
    }
  }
}

// An error inside an expression points at its column in the file
TEST(ModelFile, ExpressionErrorPointsAtItsColumn) {
  const std::string text = std::string(kBase) + "forces:\n  - {name: f, type: torque, body: a, torque: \"2*t + x\"}\n";
  try {
    io::readModelString(text, "bad.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const ModelError& e) {
    const std::string line = "  - {name: f, type: torque, body: a, torque: \"2*t + x\"}";
    EXPECT_EQ(e.mark().line, 25);
    EXPECT_EQ(e.mark().column, static_cast<int>(line.find('x')) + 1) << e.what();
  }
}

// Expressions and every new element survive writing and reading back
TEST(ModelFile, NewElementsRoundTrip) {
  const std::string text = std::string(kBase) +
                           "  - {name: D, type: distance, body_i: a, body_j: b, point_i: [0.1, 0], point_j: [0.2, 0]}\n"
                           "drivers:\n  - {name: m, type: joint, joint: J1, position: \"0.5*sin(2*pi*t)\"}\n"
                           "forces:\n  - {name: f, type: force, body: a, force: [\"step(t, 0, 0, 1, 3)\", -2]}\n"
                           "  - {name: s, type: spring_damper, body_i: ground, point_i: [0, 1], body_j: b, stiffness: 5, "
                           "damping: 0.1, actuator: \"cos(t)\"}\n";
  const Model m = io::readModelString(text, "m.yaml");
  ASSERT_EQ(m.drivers.size(), 1u);
  EXPECT_EQ(m.drivers[0].position.text(), "0.5*sin(2*pi*t)");
  EXPECT_NEAR(m.loads[0].force_x.value(0.5), 1.5, 1e-15);
  EXPECT_EQ(m.loads[0].force_y.value(0.5), -2.0);
  // the distance and the free length default to the initial ones
  EXPECT_NEAR(m.joints[2].distance, 1.1, 1e-15);
  EXPECT_NEAR(*m.loads[1].free_length, std::sqrt(1.5 * 1.5 + 1.0), 1e-15);
  const std::string written = io::writeModelYaml(m);
  const Model back = io::readModelString(written, "back.yaml");
  EXPECT_EQ(io::writeModelYaml(back), written);
  EXPECT_EQ(back.drivers[0].position.text(), "0.5*sin(2*pi*t)");
  EXPECT_EQ(back.loads[1].actuator.text(), "cos(t)");
  EXPECT_EQ(back.joints[2].distance, m.joints[2].distance);
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// Aliases are bounded: a cycle and an alias bomb (under a known or an unknown key) are one-line
// errors at their place, not hangs; ordinary anchors and aliases still load
TEST(ModelFile, RecursiveAliasesAndAliasBombsAreErrors) {
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 10; ++i) {
    // appended piece by piece: "a" + std::to_string(i) makes GCC 12 warn of an overlapping memcpy
    // (-Wrestrict, a false positive: GCC bug 105329)
    const std::string n = std::to_string(i), prev = std::to_string(i - 1);
    bomb.append("a").append(n).append(": &a").append(n).append(" [");
    for (int k = 0; k < 9; ++k) bomb.append(k ? ", *a" : "*a").append(prev);
    bomb += "]\n";
  }
  const std::string body = "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n";
  struct Case {
    const char* what;
    std::string text;
    int line;
    const char* message;
  };
  const Case cases[] = {
      {"alias in its own sequence", "bodies: &x\n  - *x\n", 2, "a cycle"},
      {"alias in its own flow sequence", "x: &a [*a]\n" + body, 1, "a cycle"},
      {"alias in its own mapping", "bodies:\n  - &b {name: a, mass: 1, inertia: 1, position: [0, 0], x: *b}\n", 2,
       "a cycle"},
      {"billion laughs under an unknown key", bomb + body, 8, "alias bomb"},
      {"billion laughs in the simulation section", body + "simulation:\n" + [&] {
         std::string b;
         std::istringstream in(bomb);
         for (std::string l; std::getline(in, l);) b += "  " + l + "\n";
         return b;
       }(),
       11, "alias bomb"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      io::readModelString(c.text, "bad.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const ModelError& e) {
      EXPECT_EQ(e.mark().line, c.line) << e.what();
      EXPECT_NE(e.detail().find(c.message), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  // anchors used as intended: one point for two joints
  const Model m = io::readModelString(std::string(kBase) +
                                          "  - {name: J3, type: distance, body_i: ground, point_i: &p [0, 1], body_j: b, "
                                          "point_j: [0, 0]}\n"
                                          "  - {name: J4, type: distance, body_i: ground, point_i: *p, body_j: a, point_j: [0, 0]}\n",
                                      "anchors.yaml");
  EXPECT_EQ(m.joints[3].point_i, Vec2(0.0, 1.0));
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// A NUL byte or another control character is reported where it is (yaml-cpp put it a line later)
TEST(ModelFile, ControlCharactersAreReportedWhereTheyAre) {
  const std::string body = "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n";
  for (const auto& [text, line, column] : {std::tuple{body + std::string("\0\n", 2), 3, 1},
                                           std::tuple{body + "  - {name: b, mass: 1" + std::string(1, '\0') + "}\n", 3, 22},
                                           std::tuple{std::string("bodies:\x1b[31m\n"), 1, 8}})
    expectReadErrorAt(text, line, column, "control character");
}

// The check reads eight bytes at a time where they are printable: a bad byte at any offset of a
// word, and around the line breaks and multi-byte UTF-8 letters the word test sends to the byte
// loop, is found at its own line and column (counted here byte by byte)
TEST(ModelFile, ABadByteIsFoundAtEveryOffset) {
  const std::string good = "bodies:\n  - {name: caf\xc3\xa9, mass: 1, inertia: 1, position: [0, 0]}\n# \xe2\x82\xac end\n";
  for (const char bad : {'\x01', '\x7f', '\x1b', '\x80', '\xff'})
    for (std::size_t at = 0; at <= good.size(); ++at) {
      // not inside a multi-byte letter (that makes another, also reported, error)
      if (at > 0 && at < good.size() && (static_cast<unsigned char>(good[at]) & 0xc0) == 0x80) continue;
      const std::string text = good.substr(0, at) + bad + good.substr(at);
      int line = 1, column = 1;
      for (std::size_t i = 0; i < at; ++i) {
        if (good[i] == '\n') ++line, column = 1;
        else ++column;
      }
      expectReadErrorAt(text, line, column,
                        static_cast<unsigned char>(bad) >= 0x80 ? "is not UTF-8 text" : "control character");
    }
  EXPECT_NO_THROW(io::readModelString(good, "ok.yaml"));
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// Numbers are plain YAML numbers, as documented: a quoted "1" is text (expressions are the
// fields that take strings)
TEST(ModelFile, QuotedNumbersAreRejectedWhereANumberIsExpected) {
  for (const char* v : {"\"1\"", "'1'"}) {
    try {
      io::readModelString(std::string("bodies:\n  - {name: a, mass: ") + v + ", inertia: 1, position: [0, 0]}\n", "q.yaml");
      ADD_FAILURE() << "accepted " << v;
    } catch (const ModelError& e) {
      EXPECT_EQ(e.mark().line, 2) << e.what();
      EXPECT_NE(e.detail().find("must be a plain number"), std::string::npos) << e.what();
    }
  }
  const Model m = io::readModelString(
      "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n"
      "forces:\n  - {name: t, type: torque, body: a, torque: \"2\"}\n",
      "ok.yaml");
  EXPECT_EQ(m.loads[0].torque.value(0.0), 2.0);  // an expression field takes the text "2"
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// The alias check stops where yaml-cpp repeats an empty document (a stray ','): the syntax
// error is reported, not an alias bomb
TEST(ModelFile, StrayCommaAfterAnAnchorIsASyntaxError) {
  for (const char* text : {"&a x\n,\n", "[&a 1, 2]\n,\n"}) {
    try {
      io::readModelString(text, "bad.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const ModelError& e) {
      EXPECT_EQ(e.mark().line, 2) << e.what();
      EXPECT_NE(e.detail().find("unexpected ','"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// A section given with no value ("joints:", "forces: ~") is an error, as every field without a
// value is; an empty list or mapping is not (found by tests/hostile: accepted silently before)
TEST(ModelFile, SectionsWithoutAValueAreErrors) {
  const std::string body = "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n";
  for (const char* section : {"joints", "drivers", "forces", "subsystems", "simulation"})
    for (const char* value : {"", " ~", " null"}) {
      SCOPED_TRACE(std::string(section) + ":" + value);
      try {
        io::readModelString(body + section + ":" + value + "\n", "bad.yaml");
        ADD_FAILURE() << "accepted";
      } catch (const ModelError& e) {
        EXPECT_EQ(e.mark().line, 3) << e.what();
        EXPECT_EQ(e.mark().column, 1) << e.what();
        EXPECT_NE(e.detail().find("'" + std::string(section) + "' has no value"), std::string::npos) << e.what();
      }
    }
  EXPECT_NO_THROW(io::readModelString(body + "joints: []\ndrivers: []\nforces: []\nsimulation: {}\n", "ok.yaml"));
  // a model without joints is written with "joints: []", and reads back
  const Model free = io::readModelString(body, "free.yaml");
  const std::string text = io::writeModelYaml(free);
  EXPECT_NE(text.find("joints: []\n"), std::string::npos) << text;
  EXPECT_EQ(io::readModelString(text, "written.yaml").bodies.size(), 1u);
}

// A scalar tagged !!str is text, as a quoted one is: not a number (it was read as one)
TEST(ModelFile, StrTaggedScalarsAreNotNumbers) {
  for (const char* fields : {"mass: !!str 1, inertia: 1", "mass: 1, inertia: 1, angle: !!str 0"}) {
    SCOPED_TRACE(fields);
    try {
      io::readModelString(std::string("bodies:\n  - {name: a, position: [0, 0], ") + fields + "}\n", "bad.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const ModelError& e) {
      EXPECT_EQ(e.mark().line, 2) << e.what();
      EXPECT_NE(e.detail().find("must be a plain number"), std::string::npos) << e.what();
      EXPECT_NE(e.detail().find("!!str"), std::string::npos) << e.what();
    }
  }
  // where a field takes an expression, the text is one
  const Model m = io::readModelString(
      "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0], angle: !!float 0}\n"
      "forces:\n  - {name: t, type: torque, body: a, torque: !!str 2}\n",
      "ok.yaml");
  EXPECT_EQ(m.loads[0].torque.value(0.0), 2.0);
}

// An expression without t whose value does not fit a double (GiNaC holds 10^400 exactly) is an
// error where it is read, as 1e400 is (it failed the run instead, with exit code 3)
TEST(ModelFile, ConstantExpressionsTooLargeForADoubleAreErrors) {
  for (const char* expr : {"10^400", "exp(1000)", "1e308*10", "-2^1100"}) {
    SCOPED_TRACE(expr);
    for (const std::string& element :
         {"forces:\n  - {name: t, type: torque, body: a, torque: \"" + std::string(expr) + "\"}\n",
          "drivers:\n  - {name: d, type: coordinate, body: a, coordinate: x, position: \"" + std::string(expr) + "\"}\n"}) {
      try {
        io::readModelString("bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n" + element, "bad.yaml");
        ADD_FAILURE() << "accepted";
      } catch (const ModelError& e) {
        EXPECT_EQ(e.mark().line, 4) << e.what();
        EXPECT_NE(e.detail().find("too large for a double"), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_NO_THROW(io::readModelString("bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n"
                                      "forces:\n  - {name: t, type: torque, body: a, torque: \"10^300 * 1e-300\"}\n",
                                      "ok.yaml"));
}

// The tolerance limit is given exactly: 2.2e-14 (the rounded value) is below it, and the message
// no longer says "at least 2.2e-14" to a file that gives 2.2e-14
TEST(ModelFile, ToleranceBelowTheLimitNamesTheExactLimit) {
  const std::string body = "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n";
  try {
    io::readModelString(body + "simulation: {tol: 2.2e-14}\n", "bad.yaml");
    FAIL() << "accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(e.detail().find("at least 2.220446049250313e-14 (100 epsilon), got 2.2e-14"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(io::readModelString(body + "simulation: {tol: 2.220446049250313e-14, nr_tol: 2.220446049250313e-14}\n",
                                      "ok.yaml"));
}

// The text is UTF-8: another byte (a Latin-1 letter, a damaged file) is reported where it is, and
// a UTF-16 or UTF-32 file is named as such (invalid bytes went into names and CSV headers)
TEST(ModelFile, TextThatIsNotUtf8IsReportedWhereItIs) {
  const std::string body = "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n";
  for (const auto& [text, line, column] :
       {std::tuple{std::string("bodies:\n  - {name: a\xff, mass: 1, inertia: 1, position: [0, 0]}\n"), 2, 13},
        std::tuple{body + "# caf\xe9\n", 3, 6}, std::tuple{body + "# \xc0\xaf\n", 3, 3},
        std::tuple{body + "# \xed\xa0\x80\n", 3, 3}, std::tuple{body + "# \xf4\x90\x80\x80\n", 3, 3},
        std::tuple{body + "# \xe2\x82\n", 3, 3}, std::tuple{body + "# \xc3", 3, 3}}) {
    SCOPED_TRACE(text.substr(text.size() > 8 ? text.size() - 8 : 0));
    expectReadErrorAt(text, line, column, "is not UTF-8 text");
  }
  for (const std::string& bom : {std::string("\xff\xfe"), std::string("\xfe\xff"), std::string("\0\0\xfe\xff", 4)}) {
    try {
      io::readModelString(bom + "b\0o\0", "bad.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const ModelError& e) {
      EXPECT_NE(e.detail().find("UTF-16 or UTF-32"), std::string::npos) << e.what();
    }
  }
  // UTF-8 proper (two-, three- and four-byte letters, a leading byte order mark) reads
  const Model m = io::readModelString("\xef\xbb\xbf" "bodies:\n  - {name: \"\xc3\xa9\xe4\xb8\xad\xf0\x9f\x98\x80\", mass: 1, "
                                      "inertia: 1, position: [0, 0]}  # \xce\xb8\n",
                                      "ok.yaml");
  EXPECT_EQ(m.bodies[0].name, "\xc3\xa9\xe4\xb8\xad\xf0\x9f\x98\x80");
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// 50 nested sines: f is short, f'' is written out in 328801 characters, more than muparser takes.
// A load needs f only and takes it; a driver needs f' and f'' and refuses it at its field
TEST(ModelFile, ExpressionsWhoseDerivativesCannotBeEvaluatedAreRefusedByDriversOnly) {
  std::string nested = "t";
  for (int k = 0; k < 50; ++k) nested = "sin(" + nested + ")";
  const std::string head = "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0.5, 0]}\n"
                           "joints:\n  - {name: O, type: revolute, body_i: ground, body_j: a, point_i: [0, 0], point_j: [-0.5, 0]}\n";
  const Model loaded = io::readModelString(head + "forces:\n  - {name: m, type: torque, body: a, torque: \"" + nested + "\"}\n");
  ASSERT_EQ(loaded.loads.size(), 1u);
  try {
    io::readModelString(head + "drivers:\n  - {name: d, type: joint, joint: O, position: \"" + nested + "\"}\n", "m.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const ModelError& e) {
    const std::string w = e.what();
    EXPECT_EQ(w.rfind("m.yaml:6:48: driver 'd': expression 'sin(sin(", 0), 0u) << w;  // at the position's value
    EXPECT_NE(w.find("its second derivative is too long to evaluate (328801 characters"), std::string::npos) << w;
  }
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// One construction path: a model built in code with the defaults left unset (Joint::angle,
// Load::free_length, Load::free_angle) is the model its file is, both when a System is made of
// it and when it is written and read back.
TEST(ModelIo, CodeAndFileMakeTheSameModel) {
  const char* text =
      "name: defaults\n"
      "bodies:\n"
      "  - {name: a, mass: 1, inertia: 0.1, position: [0.5, 0], angle: 0.25}\n"
      "  - {name: b, mass: 2, inertia: 0.2, position: [1.5, 0.5], angle: 0.75}\n"
      "  - {name: c, mass: 1, inertia: 0.1, position: [0, -1], angle: -0.5}\n"
      "  - {name: g, mass: 1, inertia: 0.1, position: [3, 0], angle: 0.3}\n"
      "joints:\n"
      "  - {name: p, type: translational, body_i: a, point_i: [0, 0], axis: [1, 0], body_j: b, point_j: [0, 0]}\n"
      "  - {name: w, type: fixed, body_i: ground, point_i: [0, -1], body_j: c, point_j: [0, 0]}\n"
      "  - {name: pa, type: revolute, body_i: ground, point_i: [0.5, 0], body_j: a, point_j: [0, 0]}\n"
      "  - {name: pg, type: revolute, body_i: ground, point_i: [3, 0], body_j: g, point_j: [0, 0]}\n"
      "  - {name: mesh, type: gear, body_i: a, body_j: g, ratio: -2}\n"
      "forces:\n"
      "  - {name: s, type: spring_damper, body_i: a, point_i: [0.1, 0], body_j: c, point_j: [0, 0.2], stiffness: 10}\n"
      "  - {name: r, type: rotational_spring_damper, body_i: b, body_j: g, stiffness: 5}\n";
  const Model from_file = io::readModelString(text, "defaults.yaml");
  Model in_code;
  in_code.name = "defaults";
  const auto body = [&](const char* n, double m, double J, Vec2 r, double phi) {
    Body b;
    b.name = n, b.mass = m, b.inertia = J, b.position = r, b.angle = phi;
    in_code.bodies.push_back(b);
  };
  body("a", 1, 0.1, {0.5, 0}, 0.25), body("b", 2, 0.2, {1.5, 0.5}, 0.75), body("c", 1, 0.1, {0, -1}, -0.5);
  body("g", 1, 0.1, {3, 0}, 0.3);
  const auto joint = [&](const char* n, JointType t, int bi, Vec2 pi, int bj, Vec2 pj) -> Joint& {
    Joint j;
    j.name = n, j.type = t, j.body_i = bi, j.point_i = pi, j.body_j = bj, j.point_j = pj;
    in_code.joints.push_back(j);
    return in_code.joints.back();
  };
  joint("p", JointType::translational, 0, {0, 0}, 1, {0, 0});
  joint("w", JointType::fixed, kGround, {0, -1}, 2, {0, 0});
  joint("pa", JointType::revolute, kGround, {0.5, 0}, 0, {0, 0});
  joint("pg", JointType::revolute, kGround, {3, 0}, 3, {0, 0});
  joint("mesh", JointType::gear, 0, {0, 0}, 3, {0, 0}).ratio = -2;
  Load s;
  s.name = "s", s.type = LoadType::spring_damper, s.body = 0, s.point = {0.1, 0}, s.body_j = 2, s.point_j = {0, 0.2};
  s.stiffness = 10;
  in_code.loads.push_back(s);
  Load r;
  r.name = "r", r.type = LoadType::rotational_spring_damper, r.body = 1, r.body_j = 3, r.stiffness = 5;
  in_code.loads.push_back(r);
  EXPECT_FALSE(in_code.joints[0].angle.has_value());  // unset until completed

  // the defaults: the values at the initial state
  EXPECT_EQ(*from_file.joints[0].angle, 0.75 - 0.25);
  EXPECT_EQ(*from_file.joints[1].angle, -0.5);
  EXPECT_EQ(*from_file.joints[4].angle, 0.3 - (-2) * 0.25);
  EXPECT_DOUBLE_EQ(*from_file.loads[0].free_length, std::hypot(0.2 * std::sin(0.5) - (0.5 + 0.1 * std::cos(0.25)),
                                                               (-1 + 0.2 * std::cos(0.5)) - 0.1 * std::sin(0.25)));
  EXPECT_EQ(*from_file.loads[1].free_angle, 0.3 - 0.75);

  const System a(from_file), b(in_code);
  for (std::size_t j = 0; j < in_code.joints.size(); ++j) EXPECT_EQ(a.model().joints[j].angle, b.model().joints[j].angle) << j;
  for (std::size_t l = 0; l < in_code.loads.size(); ++l) {
    EXPECT_EQ(a.model().loads[l].free_length, b.model().loads[l].free_length) << l;
    EXPECT_EQ(a.model().loads[l].free_angle, b.model().loads[l].free_angle) << l;
  }
  // the same equations: Phi = 0 and the same Q at the initial state
  std::vector<double> q, qd;
  a.initialState(q, qd);
  Evaluation ea = a.makeEvaluation(), eb = b.makeEvaluation();
  a.evaluate(0.0, q.data(), qd.data(), System::kPhi | System::kForces, ea);
  b.evaluate(0.0, q.data(), qd.data(), System::kPhi | System::kForces, eb);
  EXPECT_EQ(ea.Phi, eb.Phi);
  EXPECT_EQ(ea.Q, eb.Q);
  EXPECT_EQ(a.potentialEnergy(0.0, q.data()), b.potentialEnergy(0.0, q.data()));

  // written and read back: unset fields stay unset in the file, and read back to the same values
  const std::string yaml = io::writeModelYaml(in_code);
  EXPECT_EQ(yaml.find("free_length"), std::string::npos) << yaml;
  const Model again = io::readModelString(yaml, "again.yaml");
  for (std::size_t j = 0; j < in_code.joints.size(); ++j) EXPECT_EQ(again.joints[j].angle, from_file.joints[j].angle) << j;
  for (std::size_t l = 0; l < in_code.loads.size(); ++l) {
    EXPECT_EQ(again.loads[l].free_length, from_file.loads[l].free_length) << l;
    EXPECT_EQ(again.loads[l].free_angle, from_file.loads[l].free_angle) << l;
  }
  EXPECT_EQ(io::writeModelYaml(again), io::writeModelYaml(from_file));
}

}  // namespace
}  // namespace skymbd

// ---- long lists read on several threads (the reader's readLongList) ---------------------------

#include <omp.h>

namespace skymbd {
namespace {

// a chain of n links as skymbd writes it, every 97th joint a distance joint whose length the
// reader computes from the bodies' initial positions
std::vector<std::string> longChainLines(int n) {
  std::istringstream in(io::writeModelYaml(io::makeChain(n)));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  int joint = 0;
  for (std::string& l : lines)
    if (l.find("type: revolute") != std::string::npos && ++joint % 97 == 0) {
      l.replace(l.find("type: revolute"), 14, "type: distance");
      l.replace(l.find("point_j: [-0.5, 0]"), 18, "point_j: [-0.25, 0]");
    }
  return lines;
}
std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}
// the line (0-based) of the item named name
std::size_t lineOf(const std::vector<std::string>& lines, const std::string& name) {
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i].find("{name: " + name + ",") != std::string::npos) return i;
  ADD_FAILURE() << name << " not found";
  return 0;
}
// the OpenMP thread count for the scope of one of these, then the one there was
class Threads {
 public:
  explicit Threads(int n) : before_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~Threads() { omp_set_num_threads(before_); }
  Threads(const Threads&) = delete;
  Threads& operator=(const Threads&) = delete;

 private:
  int before_;
};
// how many threads a parallel region of n gets here (the reader's parallel path needs two)
int teamOf(int n) {
  const Threads scope(n);
  int got = 0;
#pragma omp parallel
  {
#pragma omp single
    got = omp_get_num_threads();
  }
  return got;
}
// the message of reading text on this many threads ("" when it reads)
std::string errorOn(int threads, const std::string& text) {
  const Threads scope(threads);
  std::string what;
  try {
    io::readModelString(text, "long.yaml");
  } catch (const ModelError& e) {
    what = e.what();
  }
  return what;
}

TEST(LongLists, TwoThreadsReadWhatOneReads) {
  ASSERT_EQ(teamOf(2), 2) << "the OpenMP runtime gives one thread: the parallel path is not tested";
  const std::string text = joined(longChainLines(30000));
  const Model one = [&] {
    const Threads scope(1);
    return io::readModelString(text, "long.yaml");
  }();
  const Model two = [&] {
    const Threads scope(2);
    return io::readModelString(text, "long.yaml");
  }();
  expectSameModel(one, two);
  ASSERT_EQ(one.joints.size(), 30000u);
  EXPECT_EQ(one.joints[96].type, JointType::distance);
  EXPECT_NEAR(one.joints[96].distance, 0.25, 1e-15);  // from the bodies' positions: x = 96.25 - 96
  EXPECT_EQ(io::writeModelYaml(one), io::writeModelYaml(two));
  for (std::size_t k : {std::size_t{0}, std::size_t{14999}, std::size_t{15000}, std::size_t{29999}}) {
    EXPECT_EQ(one.bodies[k].mark.line, two.bodies[k].mark.line);
    EXPECT_EQ(one.bodies[k].mark.column, two.bodies[k].mark.column);
    EXPECT_EQ(one.joints[k].mark.line, two.joints[k].mark.line);
    EXPECT_EQ(one.joints[k].mark.file.str(), "long.yaml");
  }
  EXPECT_EQ(one.bodies[20000].mark.line, static_cast<int>(lineOf(longChainLines(30000), "link20001")) + 1);
}

// with several errors in a long list, the first in the file's order is the one reported, on any
// number of threads, whichever thread's slice it is in
TEST(LongLists, TheFirstErrorInTheFileIsReportedOnAnyNumberOfThreads) {
  ASSERT_EQ(teamOf(2), 2) << "the OpenMP runtime gives one thread: the parallel path is not tested";
  const std::vector<std::string> base = longChainLines(30000);
  struct Case {
    std::vector<std::pair<std::string, std::string>> edits;  // item name, (from -> to) as "from|to"
    std::string expected;                                    // in the message
    std::string at;                                          // the item (of the unedited file) whose line it names
  };
  const std::vector<Case> cases = {
      // a name used twice (late), and a bad mass after it: the duplicate
      {{{"link25001", "name: link25001|name: link7"}, {"link26001", "mass: 1|mass: -1"}}, "duplicate body name 'link7'", "link25001"},
      // a bad mass in the second half before a duplicate: the mass
      {{{"link20001", "mass: 1|mass: -1"}, {"link29001", "name: link29001|name: link3"}}, "mass must be positive", "link20001"},
      // errors in both halves: the first half's
      {{{"link101", "inertia: 0.08333333333333333|inertia: 0"}, {"link25001", "mass: 1|mass: 0"}}, "inertia must be positive", "link101"},
      // an unknown field in a joint, and a duplicate joint name before it
      {{{"J17001", "name: J17001|name: J5"}, {"J27001", "point_i|point_k"}}, "duplicate joint name 'J5'", "J17001"},
      // an unknown body in a joint in the second half
      {{{"J29999", "body_j: link29999|body_j: link0"}}, "unknown body 'link0'", "J29999"},
      // only names used twice, every item good on its own: the threads read the lists, and the
      // names' pass after them finds the first duplicate (bodies: in the second half; joints:
      // two of them, the earlier one reported)
      {{{"link27001", "name: link27001|name: link22001"}}, "duplicate body name 'link22001'", "link27001"},
      {{{"J28001", "name: J28001|name: J9"}, {"J16001", "name: J16001|name: J20001"}}, "duplicate joint name 'J20001'", "J20001"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> lines = base;
    const std::size_t line = lineOf(base, c.at) + 1;  // (the edits move no line)
    for (const auto& [item, edit] : c.edits) {
      const std::size_t i = lineOf(base, item);
      const std::string from = edit.substr(0, edit.find('|')), to = edit.substr(edit.find('|') + 1);
      ASSERT_NE(lines[i].find(from), std::string::npos) << from;
      lines[i].replace(lines[i].find(from), from.size(), to);
    }
    const std::string text = joined(lines);
    const std::string one = errorOn(1, text), two = errorOn(2, text), three = errorOn(3, text);
    EXPECT_NE(one.find(c.expected), std::string::npos) << one;
    EXPECT_EQ(one.rfind("long.yaml:" + std::to_string(line) + ":", 0), 0u) << one;
    EXPECT_EQ(one, two);
    EXPECT_EQ(one, three);
  }
}

}  // namespace
}  // namespace skymbd
