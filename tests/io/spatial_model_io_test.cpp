// Spatial model files (issue 14, `dimension: 3`): every field read as docs/model-format.md says,
// the defaults at the initial state, the writer's round trip, makeSpatialChain, Model::validate
// on spatial models, and every bad input one line at the right file:line:col.
#include "elements/spatial/joints.hpp"
#include "io/model_io.hpp"
#include "io/yaml_tree.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace skymbd {
namespace {

namespace sp = elements::spatial;

Mat3 rotationOf(const Model& m, int b) {
  return b == kGround ? Mat3::Identity() : sp::rotationMatrix(m.spatial.bodies[static_cast<std::size_t>(b)].orientation);
}
Vec3 positionOf(const Model& m, int b) {
  return b == kGround ? Vec3::Zero() : m.spatial.bodies[static_cast<std::size_t>(b)].position;
}

void expectNear(const Vec3& a, const Vec3& b, double tol, const std::string& what) {
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), tol) << what << ": [" << a.transpose() << "] vs [" << b.transpose() << "]";
}
void expectSame(const Vec3& a, const Vec3& b, const std::string& what) {
  for (int k = 0; k < 3; ++k) EXPECT_EQ(a[k], b[k]) << what << " [" << k << "]";
}

// every field of two spatial models, exactly (marks excepted)
void expectSameSpatialModel(const Model& a, const Model& b) {
  EXPECT_EQ(a.dimension, 3);
  EXPECT_EQ(b.dimension, 3);
  EXPECT_EQ(a.name, b.name);
  const SpatialModel &x = a.spatial, &y = b.spatial;
  expectSame(x.gravity, y.gravity, "gravity");
  ASSERT_EQ(x.bodies.size(), y.bodies.size());
  for (std::size_t i = 0; i < x.bodies.size(); ++i) {
    const Body3 &p = x.bodies[i], &q = y.bodies[i];
    const std::string w = "body " + p.name;
    EXPECT_EQ(p.name, q.name);
    EXPECT_EQ(p.mass, q.mass) << w;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(p.inertia(r, c), q.inertia(r, c)) << w << " inertia " << r << c;
    expectSame(p.position, q.position, w + " position");
    for (int k = 0; k < 4; ++k) EXPECT_EQ(p.orientation[k], q.orientation[k]) << w << " orientation " << k;
    expectSame(p.velocity, q.velocity, w + " velocity");
    expectSame(p.angular_velocity, q.angular_velocity, w + " angular_velocity");
  }
  ASSERT_EQ(x.joints.size(), y.joints.size());
  for (std::size_t i = 0; i < x.joints.size(); ++i) {
    const Joint3 &p = x.joints[i], &q = y.joints[i];
    const std::string w = "joint " + p.name;
    EXPECT_EQ(p.name, q.name);
    EXPECT_EQ(p.type, q.type) << w;
    EXPECT_EQ(p.body_i, q.body_i) << w;
    EXPECT_EQ(p.body_j, q.body_j) << w;
    const JointGeometry3 &g = p.geometry, &h = q.geometry;
    expectSame(g.point_i, h.point_i, w + " point_i");
    expectSame(g.point_j, h.point_j, w + " point_j");
    expectSame(g.axis_i, h.axis_i, w + " axis_i");
    expectSame(g.axis_j, h.axis_j, w + " axis_j");
    expectSame(g.ref_i, h.ref_i, w + " ref_i");
    expectSame(g.ref_j, h.ref_j, w + " ref_j");
    EXPECT_EQ(g.distance, h.distance) << w;
  }
  ASSERT_EQ(x.drivers.size(), y.drivers.size());
  for (std::size_t i = 0; i < x.drivers.size(); ++i) {
    EXPECT_EQ(x.drivers[i].name, y.drivers[i].name);
    EXPECT_EQ(x.drivers[i].joint, y.drivers[i].joint);
    EXPECT_EQ(x.drivers[i].position.text(), y.drivers[i].position.text());
    for (double t : {0.0, 0.3, 1.7}) EXPECT_EQ(x.drivers[i].position.value(t), y.drivers[i].position.value(t));
  }
  ASSERT_EQ(x.loads.size(), y.loads.size());
  for (std::size_t i = 0; i < x.loads.size(); ++i) {
    const Load3 &p = x.loads[i], &q = y.loads[i];
    const std::string w = "load " + p.name;
    EXPECT_EQ(p.name, q.name);
    EXPECT_EQ(p.type, q.type) << w;
    EXPECT_EQ(p.body, q.body) << w;
    EXPECT_EQ(p.body_j, q.body_j) << w;
    EXPECT_EQ(p.joint, q.joint) << w;
    expectSame(p.point, q.point, w + " point");
    expectSame(p.point_j, q.point_j, w + " point_j");
    for (int k = 0; k < 3; ++k)
      for (double t : {0.0, 0.3, 1.7}) {
        EXPECT_EQ(p.force[k].value(t), q.force[k].value(t)) << w << " force " << k;
        EXPECT_EQ(p.torque[k].value(t), q.torque[k].value(t)) << w << " torque " << k;
      }
    EXPECT_EQ(p.body_frame, q.body_frame) << w;
    EXPECT_EQ(p.stiffness, q.stiffness) << w;
    EXPECT_EQ(p.damping, q.damping) << w;
    EXPECT_EQ(p.free_length, q.free_length) << w;
    EXPECT_EQ(p.free_angle, q.free_angle) << w;
    EXPECT_EQ(p.actuator.value(0.5), q.actuator.value(0.5)) << w;
  }
  EXPECT_EQ(a.settings.t_end, b.settings.t_end);
  EXPECT_EQ(a.settings.report_step, b.settings.report_step);
  EXPECT_EQ(a.settings.tol, b.settings.tol);
  EXPECT_EQ(a.settings.nr_tol, b.settings.nr_tol);
  EXPECT_EQ(a.settings.solver, b.settings.solver);
  EXPECT_EQ(a.settings.integrator, b.settings.integrator);
}

// A model with every type and every field, written as a user would: both orientation forms,
// both inertia forms, defaults and explicit values, expressions.
const char* const kEverything = R"yaml(dimension: 3
name: everything
gravity: [0, 0, -9.81]
bodies:
  - {name: a, mass: 2, inertia: [0.1, 0.2, 0.25, 0.01, -0.02, 0.03], position: [0.5, 0, 0], orientation: [0.9, 0.1, 0.3, 0.3], velocity: [1, 2, 3], angular_velocity: [0.1, -0.2, 0.3]}
  - {name: b, mass: 1, inertia: [0.1, 0.1, 0.15], position: [1.5, 0.2, 0], orientation: {axis: [0, 0, 2], angle: 0.7}}
  - {name: c, mass: 3, inertia: [1, 1, 1], position: [2, 1, 1]}
  - {name: d, mass: 0.5, inertia: [0.02, 0.03, 0.04], position: [0, -1, 0.5], orientation: {axis: [1, 1, 0], angle: -1.2}}
joints:
  - {name: S, type: spherical, body_i: ground, body_j: a, point_i: [0, 0, 0], point_j: [-0.5, 0, 0]}
  - {name: R, type: hinge, body_i: a, body_j: b, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 0, 3]}
  - {name: R2, type: revolute, body_i: c, body_j: d, point_i: [0, 0, 0.5], point_j: [0, 0.1, 0], axis_i: [0, 1, 0], axis_j: [0, 0, 1], ref_i: [1, 0, 1], ref_j: [0, 1, 0]}
  - {name: U, type: cardan, body_i: b, body_j: c, point_i: [0.5, 0, 0], point_j: [0, 0, 0], axis_i: [0, 0, 1], axis_j: [0.3, 0.4, 0]}
  - {name: C, type: cylindrical, body_i: ground, body_j: c, point_i: [2, 1, 0], axis_i: [0, 0, 1]}
  - {name: T, type: prismatic, body_i: ground, body_j: d, point_i: [0, -1, 0], axis_i: [0, 0, 1], ref_i: [1, 1, 0]}
  - {name: F, type: weld, body_i: b, body_j: d, point_i: [0.2, 0, 0]}
  - {name: F2, type: fixed, body_i: a, body_j: c, point_i: [0, 0, 0], point_j: [0, 0, 0], axis_i: [1, 0, 0], axis_j: [0, 1, 0], ref_i: [0, 1, 0], ref_j: [1, 0, 0]}
  - {name: D, type: rod, body_i: a, body_j: d, point_i: [0.5, 0, 0], point_j: [0, 0, 0]}
  - {name: D2, type: distance, body_i: ground, body_j: b, point_i: [0, 0, 3], point_j: [0, 0, 0], distance: 2.5}
drivers:
  - {name: motor, joint: R, position: "0.5*sin(2*pi*t)"}
  - {name: push, type: joint, joint: T, position: 0.25}
forces:
  - {name: f, type: force, body: a, point: [0.1, 0.2, 0.3], force: [1, "2*t", -3], frame: body}
  - {type: force, body: b, force: [0, 0, 1]}
  - {name: tq, type: torque, body: c, torque: ["sin(t)", 0, 2]}
  - {name: tq2, type: torque, body: d, torque: [0, 1, 0], frame: body}
  - {name: s, type: spring_damper, body_i: ground, point_i: [0, 0, 2], body_j: c, point_j: [0.1, 0, 0], stiffness: 10, damping: 0.5, actuator: "cos(t)"}
  - {name: s2, type: spring_damper, body_i: a, body_j: b, stiffness: 1, free_length: 0.3}
  - {name: k, type: rotational_spring_damper, joint: R, stiffness: 5, damping: 0.1}
  - {name: k2, type: rotational_spring_damper, joint: R2, stiffness: 2, free_angle: 0.4, actuator: "t"}
simulation: {t_end: 2, report_step: 0.01, integrator: dopri5}
)yaml";

TEST(SpatialModelFile, EveryFieldIsRead) {
  const Model m = io::readModelString(kEverything, "every.yaml");
  EXPECT_EQ(m.dimension, 3);
  EXPECT_EQ(m.name, "everything");
  EXPECT_TRUE(m.bodies.empty() && m.joints.empty() && m.drivers.empty() && m.loads.empty());  // the planar lists
  const SpatialModel& s = m.spatial;
  expectSame(s.gravity, Vec3(0, 0, -9.81), "gravity");
  ASSERT_EQ(s.bodies.size(), 4u);
  const Body3& a = s.bodies[0];
  EXPECT_EQ(a.name, "a");
  EXPECT_EQ(a.mark.line, 5);
  EXPECT_EQ(a.mass, 2.0);
  Mat3 J;
  J << 0.1, 0.01, -0.02, 0.01, 0.2, 0.03, -0.02, 0.03, 0.25;  // [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]: the matrix entries
  EXPECT_EQ(a.inertia, J);
  expectSame(a.position, Vec3(0.5, 0, 0), "position");
  const Quat q0(0.9, 0.1, 0.3, 0.3);
  EXPECT_LE((a.orientation - q0 / q0.norm()).cwiseAbs().maxCoeff(), 1e-16) << "not normalised";
  EXPECT_NEAR(a.orientation.norm(), 1.0, 1e-15);
  expectSame(a.velocity, Vec3(1, 2, 3), "velocity");
  expectSame(a.angular_velocity, Vec3(0.1, -0.2, 0.3), "angular velocity (global axes)");
  // the principal form: a diagonal matrix; the defaults: identity, at rest
  const Body3& c = s.bodies[2];
  EXPECT_EQ(c.inertia, Mat3::Identity());
  EXPECT_EQ(c.orientation, Quat(1, 0, 0, 0));
  EXPECT_EQ(c.velocity, Vec3::Zero());
  EXPECT_EQ(c.angular_velocity, Vec3::Zero());
  // axis-angle: the axis normalised
  const Quat qb = sp::quatFromAxisAngle(Vec3::UnitZ(), 0.7);
  EXPECT_LE((s.bodies[1].orientation - qb).cwiseAbs().maxCoeff(), 1e-16);

  ASSERT_EQ(s.joints.size(), 10u);
  const JointType3 types[] = {JointType3::spherical, JointType3::revolute, JointType3::revolute,
                              JointType3::universal, JointType3::cylindrical, JointType3::translational,
                              JointType3::fixed,     JointType3::fixed,    JointType3::distance, JointType3::distance};
  for (std::size_t k = 0; k < 10; ++k) EXPECT_EQ(s.joints[k].type, types[k]) << s.joints[k].name;  // aliases included
  EXPECT_EQ(s.joints[0].body_i, kGround);
  EXPECT_EQ(s.joints[0].body_j, 0);
  expectSame(s.joints[0].geometry.point_j, Vec3(-0.5, 0, 0), "S point_j");
  expectSame(s.joints[1].geometry.axis_i, Vec3::UnitZ(), "R axis_i normalised");
  // explicit axes and references: normalised, the references made normal to their axes
  const JointGeometry3& r2 = s.joints[2].geometry;
  expectSame(r2.axis_i, Vec3::UnitY(), "R2 axis_i");
  expectSame(r2.axis_j, Vec3::UnitZ(), "R2 axis_j");
  expectNear(r2.ref_i, Vec3(1, 0, 1).normalized(), 1e-15, "R2 ref_i");
  expectSame(r2.ref_j, Vec3::UnitY(), "R2 ref_j");
  expectSame(r2.point_j, Vec3(0, 0.1, 0), "R2 point_j");
  expectNear(s.joints[3].geometry.axis_j, Vec3(0.6, 0.8, 0), 1e-15, "U axis_j");
  // the distance: the given one, or the initial one
  EXPECT_EQ(s.joints[9].geometry.distance, 2.5);
  const Vec3 pa = positionOf(m, 0) + rotationOf(m, 0) * Vec3(0.5, 0, 0), pd = positionOf(m, 3);
  EXPECT_NEAR(s.joints[8].geometry.distance, (pd - pa).norm(), 1e-15);
  for (const Joint3& j : s.joints) {
    const JointGeometry3& g = j.geometry;
    EXPECT_NEAR(g.axis_i.norm(), 1.0, 1e-15) << j.name;
    EXPECT_NEAR(g.axis_j.norm(), 1.0, 1e-15) << j.name;
    EXPECT_NEAR(g.ref_i.norm(), 1.0, 1e-15) << j.name;
    EXPECT_NEAR(g.ref_i.dot(g.axis_i), 0.0, 1e-15) << j.name;
    EXPECT_NEAR(g.ref_j.dot(g.axis_j), 0.0, 1e-15) << j.name;
  }

  ASSERT_EQ(s.drivers.size(), 2u);
  EXPECT_EQ(s.drivers[0].joint, 1);
  EXPECT_NEAR(s.drivers[0].position.value(0.125), 0.5 * std::sin(2 * M_PI * 0.125), 1e-15);
  EXPECT_EQ(s.drivers[1].joint, 5);
  EXPECT_EQ(s.drivers[1].position.value(3.0), 0.25);

  ASSERT_EQ(s.loads.size(), 8u);
  const Load3& f = s.loads[0];
  EXPECT_EQ(f.type, LoadType3::force);
  EXPECT_EQ(f.body, 0);
  expectSame(f.point, Vec3(0.1, 0.2, 0.3), "force point");
  EXPECT_EQ(f.force[0].value(1.0), 1.0);
  EXPECT_EQ(f.force[1].value(1.5), 3.0);
  EXPECT_EQ(f.force[2].value(0.0), -3.0);
  EXPECT_TRUE(f.body_frame);
  EXPECT_EQ(s.loads[1].name, "force2");  // the planar default name
  EXPECT_FALSE(s.loads[1].body_frame);   // global axes by default
  expectSame(s.loads[1].point, Vec3::Zero(), "default point");
  EXPECT_EQ(s.loads[2].type, LoadType3::torque);
  EXPECT_NEAR(s.loads[2].torque[0].value(0.5), std::sin(0.5), 1e-15);
  EXPECT_EQ(s.loads[2].torque[2].value(0.0), 2.0);
  EXPECT_TRUE(s.loads[3].body_frame);
  const Load3& sd = s.loads[4];
  EXPECT_EQ(sd.type, LoadType3::spring_damper);
  EXPECT_EQ(sd.body, kGround);
  EXPECT_EQ(sd.body_j, 2);
  EXPECT_EQ(sd.stiffness, 10.0);
  EXPECT_EQ(sd.damping, 0.5);
  EXPECT_NEAR(sd.actuator.value(1.0), std::cos(1.0), 1e-15);
  // the free length by default: the initial distance of the points
  ASSERT_TRUE(sd.free_length.has_value());
  EXPECT_NEAR(*sd.free_length, (positionOf(m, 2) + Vec3(0.1, 0, 0) - Vec3(0, 0, 2)).norm(), 1e-15);
  EXPECT_EQ(*s.loads[5].free_length, 0.3);
  const Load3& k = s.loads[6];
  EXPECT_EQ(k.type, LoadType3::rotational_spring_damper);
  EXPECT_EQ(k.joint, 1);
  EXPECT_EQ(k.body, 0);  // the joint's bodies
  EXPECT_EQ(k.body_j, 1);
  ASSERT_TRUE(k.free_angle.has_value());
  EXPECT_NEAR(*k.free_angle, 0.0, 1e-12);  // ref_j defaulted: the joint's angle is 0 at the start
  EXPECT_EQ(*s.loads[7].free_angle, 0.4);
  EXPECT_EQ(s.loads[7].actuator.value(2.0), 2.0);
  EXPECT_EQ(m.settings.t_end, 2.0);
  EXPECT_EQ(m.settings.integrator, "dopri5");
}

TEST(SpatialModelFile, QuaternionAndAxisAngleGiveTheSameOrientation) {
  const auto orientationOf = [](const std::string& orientation) {
    const Model m = io::readModelString(
        "dimension: 3\nbodies:\n  - {name: a, mass: 1, inertia: [1, 1, 1], position: [0, 0, 0], orientation: " + orientation +
            "}\n",
        "o.yaml");
    return m.spatial.bodies[0].orientation;
  };
  const double angle = 2.1;
  const Vec3 axis = Vec3(1, -2, 0.5).normalized();
  const Quat aa = orientationOf("{axis: [1, -2, 0.5], angle: 2.1}");
  const Quat q = orientationOf("[" + std::to_string(std::cos(angle / 2)) + ", " + std::to_string(std::sin(angle / 2) * axis.x()) +
                               ", " + std::to_string(std::sin(angle / 2) * axis.y()) + ", " +
                               std::to_string(std::sin(angle / 2) * axis.z()) + "]");
  EXPECT_LE((aa - q).cwiseAbs().maxCoeff(), 1e-6);  // (std::to_string: 6 decimals)
  EXPECT_LE((sp::rotationMatrix(aa) - sp::rotationMatrix(q)).cwiseAbs().maxCoeff(), 2e-6);
  // the rotation is right-handed about the axis: a quarter turn about z takes x to y
  const Mat3 A = sp::rotationMatrix(orientationOf("{axis: [0, 0, 1], angle: 1.5707963267948966}"));
  expectNear(A * Vec3::UnitX(), Vec3::UnitY(), 1e-15, "quarter turn");
  // the same quarter turn as a quaternion, and the same with -q (one orientation)
  const Mat3 B = sp::rotationMatrix(orientationOf("[0.7071067811865476, 0, 0, 0.7071067811865476]"));
  const Mat3 C = sp::rotationMatrix(orientationOf("[-0.7071067811865476, 0, 0, -0.7071067811865476]"));
  EXPECT_LE((A - B).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((B - C).cwiseAbs().maxCoeff(), 1e-15);
  // normalised within 1e-6 of unit length; a unit one kept bit for bit
  const Quat n = orientationOf("[1.0000005, 0, 0, 0]");
  EXPECT_EQ(n, Quat(1, 0, 0, 0));
  const Quat u = orientationOf("[0.5, 0.5, 0.5, 0.5]");
  EXPECT_EQ(u, Quat(0.5, 0.5, 0.5, 0.5));
}

TEST(SpatialModelFile, InertiaInSixAndThreeNumbers) {
  const auto inertiaOf = [](const std::string& inertia) {
    return io::readModelString("dimension: 3\nbodies:\n  - {name: a, mass: 1, inertia: " + inertia + ", position: [0, 0, 0]}\n",
                               "i.yaml")
        .spatial.bodies[0]
        .inertia;
  };
  const Mat3 three = inertiaOf("[0.2, 0.3, 0.4]");
  const Mat3 six = inertiaOf("[0.2, 0.3, 0.4, 0, 0, 0]");
  EXPECT_EQ(three, six);
  EXPECT_EQ(three, Vec3(0.2, 0.3, 0.4).asDiagonal().toDenseMatrix());
  // products of inertia: the off-diagonal entries, symmetric
  const Mat3 p = inertiaOf("[2, 3, 4, 0.1, 0.2, 0.3]");
  EXPECT_EQ(p(0, 1), 0.1);
  EXPECT_EQ(p(1, 0), 0.1);
  EXPECT_EQ(p(0, 2), 0.2);
  EXPECT_EQ(p(2, 0), 0.2);
  EXPECT_EQ(p(1, 2), 0.3);
  EXPECT_EQ(p(2, 1), 0.3);
  // on the triangle inequality's edge (a thin disc: I1 + I2 = I3) and within its 1e-9 slack
  EXPECT_NO_THROW(inertiaOf("[1, 1, 2]"));
  EXPECT_NO_THROW(inertiaOf("[1, 1, 2.000000001]"));
  EXPECT_THROW(inertiaOf("[1, 1, 2.00001]"), ModelError);
}

// The defaults at the initial state, with a rotated body j: axis_j and ref_j are axis_i and ref_i
// carried into body j (the same global vectors), point_j the point of body j at P_i (fixed,
// cylindrical, translational), and the joint's angle 0.
TEST(SpatialModelFile, DefaultsAreTakenAtTheInitialStateInBodyJsAxes) {
  const Model m = io::readModelString(R"yaml(dimension: 3
bodies:
  - {name: a, mass: 1, inertia: [1, 1, 1], position: [0.3, -0.2, 0.1], orientation: {axis: [1, 2, 3], angle: 0.8}}
  - {name: b, mass: 1, inertia: [1, 1, 1], position: [1, 0.5, -0.4], orientation: {axis: [-2, 1, 0.5], angle: 2.3}}
joints:
  - {name: R, type: revolute, body_i: a, body_j: b, point_i: [0.2, 0.1, 0], point_j: [0, 0, 0.3], axis_i: [0, 1, 1]}
  - {name: T, type: translational, body_i: a, body_j: b, point_i: [0.1, 0.2, 0.3], axis_i: [1, 0, 0], ref_i: [0, 0, 1]}
  - {name: C, type: cylindrical, body_i: ground, body_j: b, point_i: [1, 2, 3], axis_i: [0, 1, 0]}
  - {name: F, type: fixed, body_i: b, body_j: a, point_i: [0.5, 0, 0]}
)yaml",
                                      "defaults.yaml");
  const auto& joints = m.spatial.joints;
  ASSERT_EQ(joints.size(), 4u);
  for (const Joint3& j : joints) {
    SCOPED_TRACE(j.name);
    const Mat3 Ai = rotationOf(m, j.body_i), Aj = rotationOf(m, j.body_j);
    const JointGeometry3& g = j.geometry;
    expectNear(Aj * g.axis_j, Ai * g.axis_i, 1e-15, "axis_j carried");
    expectNear(Aj * g.ref_j, Ai * g.ref_i, 1e-15, "ref_j carried");
    sp::Frame3 fi, fj;
    fi.r = positionOf(m, j.body_i), fi.A = Ai;
    fj.r = positionOf(m, j.body_j), fj.A = Aj;
    EXPECT_NEAR(sp::relativeAngle(g, fi, fj, 0).angle(), 0.0, 1e-15);
    if (j.type != JointType3::revolute)
      expectNear(fj.r + Aj * g.point_j, fi.r + Ai * g.point_i, 1e-15, "point_j at P_i");
  }
  expectNear(joints[0].geometry.axis_i, Vec3(0, 1, 1).normalized(), 1e-16, "axis_i normalised");
  expectSame(joints[0].geometry.point_j, Vec3(0, 0, 0.3), "given point_j kept");
  expectSame(joints[0].geometry.ref_i, sp::perpendicularTo(joints[0].geometry.axis_i), "ref_i = perpendicularTo(axis_i)");
  expectSame(joints[1].geometry.ref_i, Vec3::UnitZ(), "ref_i given");
  expectSame(joints[3].geometry.axis_i, Vec3::UnitZ(), "fixed: axis_i defaults to z");
}

TEST(SpatialModelFile, WriteRoundTripsEveryTypeAndField) {
  const Model m = io::readModelString(kEverything, "every.yaml");
  const std::string text = io::writeModelYaml(m);
  EXPECT_EQ(text.rfind("# skymbd model", 0), 0u);
  EXPECT_NE(text.find("\ndimension: 3\n"), std::string::npos) << text;
  const Model back = io::readModelString(text, "back.yaml");
  expectSameSpatialModel(m, back);
  EXPECT_EQ(io::writeModelYaml(back), text);  // a fixed point
}

TEST(SpatialModelFile, SpatialChainRoundTripsAndHangsFromTheOrigin) {
  for (const Vec3& axis : {Vec3(Vec3::UnitZ()), Vec3(0, 1, 1), Vec3(1, 2, -0.5), Vec3(3, 0, 0)}) {
    SCOPED_TRACE(axis.transpose());
    const Model m = io::makeSpatialChain(4, axis);
    ASSERT_NO_THROW(m.validate());
    EXPECT_EQ(m.dimension, 3);
    ASSERT_EQ(m.spatial.bodies.size(), 4u);
    ASSERT_EQ(m.spatial.joints.size(), 4u);
    const Vec3 h = axis.normalized();
    const Vec3 u = m.spatial.bodies[0].position.normalized();
    EXPECT_NEAR(u.dot(h), 0.0, 1e-15);  // the chain lies normal to its joints' axes
    if (std::abs(h.x()) < 0.99) {
      EXPECT_GT(u.x(), 0.0);  // along +x as far as it can
    }
    for (const Joint3& j : m.spatial.joints) {
      const Mat3 Ai = rotationOf(m, j.body_i), Aj = rotationOf(m, j.body_j);
      expectNear(Ai * j.geometry.axis_i, h, 1e-15, j.name + " axis_i");
      expectNear(Aj * j.geometry.axis_j, h, 1e-15, j.name + " axis_j");
      expectNear(positionOf(m, j.body_i) + Ai * j.geometry.point_i, positionOf(m, j.body_j) + Aj * j.geometry.point_j, 1e-15,
                 j.name + " points");
    }
    const std::string text = io::writeModelYaml(m);
    const Model back = io::readModelString(text, "chain.yaml");
    expectSameSpatialModel(m, back);
    // what `skymbd gen spatial-chain` writes takes the reader's fast path, and its tree is yaml-cpp's
    io::yaml::Tree fast, slow;
    ASSERT_TRUE(io::yaml::fastTree(text, fast));
    io::yaml::buildTree(text, slow);
    EXPECT_EQ(io::yaml::treeDifference(fast, slow), "");
  }
  const Model c = io::makeSpatialChain(2);
  EXPECT_EQ(c.spatial.bodies[0].orientation, Quat(1, 0, 0, 0));
  EXPECT_EQ(c.spatial.bodies[1].position, Vec3(1.5, 0, 0));
  EXPECT_EQ(c.spatial.joints[0].body_i, kGround);
  EXPECT_EQ(c.spatial.gravity, Vec3(0, -9.81, 0));
  const Mat3& J = c.spatial.bodies[0].inertia;
  EXPECT_DOUBLE_EQ(J(0, 0), 0.01 * 0.01 / 2);
  EXPECT_DOUBLE_EQ(J(1, 1), (3 * 0.01 * 0.01 + 1) / 12);
  EXPECT_EQ(J(1, 1), J(2, 2));
  EXPECT_THROW(io::makeSpatialChain(0), std::invalid_argument);
  EXPECT_THROW(io::makeSpatialChain(3, Vec3::Zero()), std::invalid_argument);
}

// A planar file reads as it did: `dimension: 2` is the default, and the planar reader's checks
// stay as they were.
TEST(SpatialModelFile, DimensionTwoIsThePlanarReader) {
  const std::string planar = "bodies:\n  - {name: a, mass: 2, inertia: 0.5, position: [1, 2], angle: 0.3}\n";
  const Model a = io::readModelString(planar, "p.yaml");
  const Model b = io::readModelString("dimension: 2\n" + planar, "p.yaml");
  EXPECT_EQ(a.dimension, 2);
  EXPECT_EQ(b.dimension, 2);
  ASSERT_EQ(b.bodies.size(), 1u);
  EXPECT_EQ(b.bodies[0].angle, 0.3);
  EXPECT_EQ(b.bodies[0].mark.line, 3);
  EXPECT_TRUE(b.spatial.bodies.empty());
  EXPECT_EQ(io::writeModelYaml(a), io::writeModelYaml(b));  // and no `dimension:` line is written
  EXPECT_EQ(io::writeModelYaml(a).find("dimension"), std::string::npos);
}

// Model::validate on spatial models built in code
TEST(SpatialModel, ValidateChecksSpatialModels) {
  const Model good = io::makeSpatialChain(3);
  EXPECT_NO_THROW(good.validate());
  Model split = good;  // subsystems that hold every body once
  split.subsystems = {Subsystem{"S", {0, 2}, {}}, Subsystem{"T", {1}, {}}};
  EXPECT_NO_THROW(split.validate());
  struct Case {
    const char* what;
    void (*spoil)(Model&);
    const char* message;
  };
  const Case cases[] = {
      {"no bodies", [](Model& m) { m.spatial.bodies.clear(), m.spatial.joints.clear(); }, "no bodies"},
      {"dimension 4", [](Model& m) { m.dimension = 4; }, "dimension must be 2"},
      {"planar bodies too", [](Model& m) { m.bodies.push_back(Body{"p", 1, 1, {}, 0, {}, 0, {}}); }, "planar lists"},
      {"duplicate body", [](Model& m) { m.spatial.bodies[1].name = "link1"; }, "duplicate body name 'link1'"},
      {"ground body", [](Model& m) { m.spatial.bodies[1].name = "ground"; }, "reserved"},
      {"zero mass", [](Model& m) { m.spatial.bodies[0].mass = 0; }, "mass must be positive"},
      {"inertia not PD", [](Model& m) { m.spatial.bodies[0].inertia(2, 2) = -1; }, "not positive definite"},
      {"inertia not symmetric", [](Model& m) { m.spatial.bodies[0].inertia(0, 1) = 0.01; }, "symmetric"},
      {"triangle", [](Model& m) { m.spatial.bodies[0].inertia = Vec3(1, 1, 3).asDiagonal(); }, "triangle inequality"},
      {"not a unit quaternion", [](Model& m) { m.spatial.bodies[0].orientation = Quat(2, 0, 0, 0); }, "unit quaternion"},
      {"non-finite state", [](Model& m) { m.spatial.bodies[0].velocity.x() = NAN; }, "finite"},
      {"joint body out of range", [](Model& m) { m.spatial.joints[0].body_j = 7; }, "out of range"},
      {"joint to itself", [](Model& m) { m.spatial.joints[1].body_i = m.spatial.joints[1].body_j; }, "to itself"},
      {"both ground", [](Model& m) { m.spatial.joints[0].body_j = kGround; }, "joins body 'ground' to itself"},
      {"duplicate joint", [](Model& m) { m.spatial.joints[1].name = "J1"; }, "duplicate joint name"},
      {"zero distance",
       [](Model& m) {
         m.spatial.joints[0].type = JointType3::distance;
         m.spatial.joints[0].geometry.distance = 0;
       },
       "distance must be positive"},
      {"driver on a spherical joint",
       [](Model& m) {
         m.spatial.joints[0].type = JointType3::spherical;
         m.spatial.drivers.push_back(Driver3{"d", 0, TimeFunction(0.0), {}});
       },
       "'J1' is spherical"},
      {"two drivers on a joint",
       [](Model& m) {
         m.spatial.drivers.push_back(Driver3{"d", 0, TimeFunction(0.0), {}});
         m.spatial.drivers.push_back(Driver3{"e", 0, TimeFunction(1.0), {}});
       },
       "redundant drivers"},
      {"driver named as a joint", [](Model& m) { m.spatial.drivers.push_back(Driver3{"J2", 0, TimeFunction(0.0), {}}); },
       "duplicate joint or driver name"},
      {"force on the ground",
       [](Model& m) {
         Load3 l;
         l.name = "f";
         l.body = kGround;
         m.spatial.loads.push_back(l);
       },
       "cannot act on the ground"},
      {"rotational spring on a spherical joint",
       [](Model& m) {
         m.spatial.joints[0].type = JointType3::spherical;
         Load3 l;
         l.name = "k";
         l.type = LoadType3::rotational_spring_damper;
         l.joint = 0;
         m.spatial.loads.push_back(l);
       },
       "revolute joint"},
      {"subsystem missing a body", [](Model& m) { m.subsystems.push_back(Subsystem{"S", {0, 1}, {}}); },
       "body 'link3' is in no subsystem"},
      {"body in two subsystems",
       [](Model& m) {
         m.subsystems.push_back(Subsystem{"S", {0, 1}, {}});
         m.subsystems.push_back(Subsystem{"T", {1, 2}, {}});
       },
       "body 'link2' is in subsystems 'S' and 'T'"},
      {"subsystem body out of range", [](Model& m) { m.subsystems.push_back(Subsystem{"S", {0, 1, 2, 3}, {}}); },
       "subsystem 'S': body out of range"},
      {"empty subsystem",
       [](Model& m) {
         m.subsystems.push_back(Subsystem{"S", {0, 1, 2}, {}});
         m.subsystems.push_back(Subsystem{"T", {}, {}});
       },
       "subsystem 'T' has no bodies"},
      {"gravity", [](Model& m) { m.spatial.gravity.z() = INFINITY; }, "gravity must be finite"},
      {"settings", [](Model& m) { m.settings.t_end = -1; }, "t_end must be positive"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    Model m = good;
    c.spoil(m);
    try {
      m.validate();
      ADD_FAILURE() << "accepted";
    } catch (const ModelError& e) {
      EXPECT_NE(e.detail().find(c.message), std::string::npos) << e.what();
    }
  }
}

// ---- bad input: one line, at the right line and column, that says what is wrong ------------

// The model the bad inputs damage, one line at a time (line k of the file is kBase[k - 1]).
const std::vector<std::string> kBase = {
    "dimension: 3",                                                                                           // 1
    "name: base",                                                                                             // 2
    "bodies:",                                                                                                // 3
    "  - {name: a, mass: 1, inertia: [0.1, 0.1, 0.1], position: [0.5, 0, 0]}",                                // 4
    "  - {name: b, mass: 1, inertia: [0.1, 0.1, 0.1], position: [1.5, 0, 0]}",                                // 5
    "joints:",                                                                                                // 6
    "  - {name: J1, type: spherical, body_i: ground, body_j: a, point_i: [0, 0, 0], point_j: [-0.5, 0, 0]}",  // 7
    "  - {name: J2, type: revolute, body_i: a, body_j: b, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 0, 1]}",  // 8
};

struct Bad {
  const char* what;
  int line;           // the line replaced (1-based), or kBase.size() + 1.. for lines appended
  std::string text;   // its new text (several lines allowed: the error is on the first)
  const char* at;     // where in that line the error points (its first occurrence), "" for column 1
  const char* message;
  int error_line = 0;  // the line of the error when not `line`
};

std::string textWith(const Bad& c) {
  std::vector<std::string> lines = kBase;
  const auto k = static_cast<std::size_t>(c.line);
  if (k <= lines.size()) lines[k - 1] = c.text;
  else lines.push_back(c.text);
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

TEST(SpatialModelFile, BadInputsAreOneLineAtTheirPlace) {
  const int end = static_cast<int>(kBase.size()) + 1;  // a line appended
  const std::string drivers = "drivers:\n";
  const Bad cases[] = {
      {"dimension 4", 1, "dimension: 4", "4", "model field 'dimension' must be 2 (a planar model) or 3 (a spatial model), got 4"},
      {"dimension a word", 1, "dimension: three", "three", "model field 'dimension' must be a number, got 'three'"},
      {"dimension without a value", 1, "dimension:", "dimension", "has no value"},
      {"2-vector position", 4, "  - {name: a, mass: 1, inertia: [0.1, 0.1, 0.1], position: [0.5, 0]}", "[0.5, 0]",
       "body 'a' field 'position' must be a list of three numbers [x, y, z], got 2 numbers"},
      {"2-vector gravity", 2, "gravity: [0, -9.81]", "[", "model field 'gravity' must be a list of three numbers"},
      {"non-finite position", 4, "  - {name: a, mass: 1, inertia: [0.1, 0.1, 0.1], position: [.inf, 0, 0]}", ".inf",
       "body 'a' field 'position' x must be finite, got '.inf'"},
      {"number too large", 4, "  - {name: a, mass: 1e999, inertia: [0.1, 0.1, 0.1], position: [0, 0, 0]}", "1e999",
       "out of range"},
      {"quaternion of norm 2", 4, "  - {name: a, mass: 1, inertia: [0.1, 0.1, 0.1], position: [0, 0, 0], orientation: [2, 0, 0, 0]}",
       "[2", "body 'a' field 'orientation' must be a unit quaternion [w, x, y, z], but its norm is 2"},
      {"quaternion of three numbers", 4,
       "  - {name: a, mass: 1, inertia: [0.1, 0.1, 0.1], position: [0, 0, 0], orientation: [1, 0, 0]}", "[1, 0, 0]",
       "must be a quaternion of four numbers [w, x, y, z]"},
      {"orientation a number", 4, "  - {name: a, mass: 1, inertia: [0.1, 0.1, 0.1], position: [0, 0, 0], orientation: 0.5}",
       "0.5}", "must be a unit quaternion [w, x, y, z] or {axis: [x, y, z], angle: a}, got a single value"},
      {"zero axis", 4,
       "  - {name: a, mass: 1, inertia: [0.1, 0.1, 0.1], position: [1, 0, 0], orientation: {axis: [0, 0, 0], angle: 1}}",
       "[0, 0, 0]", "body 'a' orientation: the axis must be a nonzero vector, got [0, 0, 0]"},
      {"axis-angle without its angle", 4,
       "  - {name: a, mass: 1, inertia: [0.1, 0.1, 0.1], position: [0, 0, 0], orientation: {axis: [0, 0, 1]}}", "{axis",
       "body 'a' orientation: missing field 'angle'"},
      {"axis-angle with an unknown field", 4,
       "  - {name: a, mass: 1, inertia: [0.1, 0.1, 0.1], position: [0, 0, 0], orientation: {axis: [0, 0, 1], angle: 1, turns: 2}}",
       "turns", "unknown field 'turns'"},
      {"inertia not positive definite", 4, "  - {name: a, mass: 1, inertia: [1, 1, 1, 2, 0, 0], position: [0, 0, 0]}",
       "[1, 1, 1, 2", "body 'a': inertia is not positive definite (its principal moments are "},
      {"principal moment negative", 4, "  - {name: a, mass: 1, inertia: [1, -1, 1], position: [0, 0, 0]}", "-1",
       "body 'a': inertia is not positive definite: Iyy = -1"},
      {"triangle inequality (principal form)", 4, "  - {name: a, mass: 1, inertia: [1, 3, 1], position: [0, 0, 0]}",
       "[1, 3, 1]", "inertia violates the triangle inequality Ixx + Izz >= Iyy (1 + 1 < 3)"},
      {"triangle inequality (six numbers)", 4, "  - {name: a, mass: 1, inertia: [1, 2, 2, 0, 0, 1], position: [0, 0, 0]}",
       "[1, 2, 2", "inertia violates the triangle inequality of its principal moments I1 + I2 >= I3"},
      {"inertia of two numbers", 4, "  - {name: a, mass: 1, inertia: [1, 1], position: [0, 0, 0]}", "[1, 1]",
       "must be a list of six numbers [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or of three [Ixx, Iyy, Izz] (principal axes), got 2 numbers"},
      {"inertia a number (planar style)", 4, "  - {name: a, mass: 1, inertia: 0.1, position: [0, 0, 0]}", "0.1",
       "got a single value"},
      {"planar angle on a spatial body", 4, "  - {name: a, mass: 1, inertia: [1, 1, 1], position: [0, 0, 0], angle: 0.3}",
       "angle", "body 'a': field 'angle' belongs to planar models (dimension: 2); a spatial body's attitude is its 'orientation'"},
      {"unknown body field", 4, "  - {name: a, mass: 1, inertia: [1, 1, 1], position: [0, 0, 0], colour: red}", "colour",
       "body 'a': unknown field 'colour'"},
      {"missing position", 4, "  - {name: a, mass: 1, inertia: [1, 1, 1]}", "{", "body 'a': missing field 'position'"},
      {"zero mass", 4, "  - {name: a, mass: 0, inertia: [1, 1, 1], position: [0, 0, 0]}", "0,", "mass must be positive"},
      {"duplicate body", 5, "  - {name: a, mass: 1, inertia: [0.1, 0.1, 0.1], position: [1.5, 0, 0]}", "{",
       "duplicate body name 'a'"},
      {"subsystem with an unknown body", end, "subsystems:\n  - {name: S, bodies: [a, c]}", "c]",
       "subsystem 'S': unknown body 'c'", end + 1},
      {"subsystem listing a joint", end, "subsystems:\n  - {name: S, bodies: [a, J2]}", "J2",
       "subsystem 'S': unknown body 'J2' (it is a joint or driver: a subsystem lists bodies", end + 1},
      {"subsystem with the ground", end, "subsystems:\n  - {name: S, bodies: [ground, a, b]}", "ground",
       "subsystem 'S': the ground belongs to no subsystem", end + 1},
      {"body in two subsystems", end, "subsystems:\n  - {name: S, bodies: [a, b]}\n  - {name: T, bodies: [b]}", "b]",
       "body 'b' is in subsystems 'S' and 'T'", end + 2},
      {"body listed twice", end, "subsystems:\n  - {name: S, bodies: [a, b, a]}", "a]",
       "subsystem 'S': body 'a' is listed twice", end + 1},
      {"body in no subsystem", end, "subsystems:\n  - {name: S, bodies: [a]}", "- {",
       "body 'b' is in no subsystem (each body must be in one)", end + 1},
      {"duplicate subsystem", end, "subsystems:\n  - {name: S, bodies: [a]}\n  - {name: S, bodies: [b]}", "{",
       "duplicate subsystem name 'S'", end + 2},
      {"subsystem without bodies", end, "subsystems:\n  - {name: S, bodies: []}", "[]",
       "subsystem 'S': 'bodies' must be a non-empty list of body names", end + 1},
      {"subsystem field unknown", end, "subsystems:\n  - {name: S, bodies: [a, b], joints: [J1]}", "joints",
       "subsystem: unknown field 'joints'", end + 1},
      {"subsystems not a list", end, "subsystems: {S: [a, b]}", "{", "'subsystems' must be a list"},
      {"subsystems without a value", end, "subsystems:", "subsystems", "'subsystems' has no value"},
      {"universal axes not normal", 8,
       "  - {name: J2, type: universal, body_i: a, body_j: b, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 0, 1], axis_j: [0, 1, 1]}",
       "[0, 1, 1]", "joint 'J2': the axes of a universal joint (the two axes of its cross) must be normal"},
      {"universal without axis_j", 8,
       "  - {name: J2, type: universal, body_i: a, body_j: b, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 0, 1]}",
       "{", "joint 'J2': missing field 'axis_j'"},
      {"revolute without axis_i", 8, "  - {name: J2, type: revolute, body_i: a, body_j: b, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0]}",
       "{", "joint 'J2': missing field 'axis_i'"},
      {"zero axis_i", 8,
       "  - {name: J2, type: revolute, body_i: a, body_j: b, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 0, 0]}",
       "[0, 0, 0]", "joint 'J2': axis_i must be a nonzero vector"},
      {"ref_i along axis_i", 8,
       "  - {name: J2, type: revolute, body_i: a, body_j: b, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 0, 1], ref_i: [0, 0, -2]}",
       "[0, 0, -2]", "joint 'J2': ref_i must not be parallel to axis_i"},
      {"field a type does not use", 7,
       "  - {name: J1, type: spherical, body_i: ground, body_j: a, point_i: [0, 0, 0], point_j: [-0.5, 0, 0], axis_i: [1, 0, 0]}",
       "axis_i", "joint 'J1': field 'axis_i' does not apply to a spatial spherical joint (its fields: name, type, body_i, body_j, point_i, point_j)"},
      {"planar axis on a spatial joint", 8,
       "  - {name: J2, type: revolute, body_i: a, body_j: b, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis: [0, 0, 1]}",
       "axis:", "joint 'J2': field 'axis' belongs to planar models (dimension: 2)"},
      {"planar joint type", 8, "  - {name: J2, type: gear, body_i: a, body_j: b, ratio: 2}", "gear",
       "joint 'J2': joint type 'gear' is planar only (dimension: 2)"},
      {"unknown joint type", 8, "  - {name: J2, type: hinged, body_i: a, body_j: b}", "hinged",
       "unknown joint type 'hinged' (did you mean 'hinge'?"},
      {"unknown body", 8,
       "  - {name: J2, type: revolute, body_i: a, body_j: c, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 0, 1]}",
       "c,", "joint 'J2': unknown body 'c' in 'body_j' (the bodies are: ground, a, b)"},
      {"both ground", 7, "  - {name: J1, type: spherical, body_i: ground, body_j: ground, point_i: [0, 0, 0], point_j: [0, 0, 0]}",
       "ground, point_i", "joint 'J1' joins body 'ground' to itself"},
      {"duplicate joint", 8,
       "  - {name: J1, type: revolute, body_i: a, body_j: b, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], axis_i: [0, 0, 1]}",
       "{", "duplicate joint name 'J1'"},
      {"zero distance", 8,
       "  - {name: J2, type: distance, body_i: a, body_j: b, point_i: [0.5, 0, 0], point_j: [-0.5, 0, 0], distance: 0}", "0}",
       "joint 'J2': the distance must be positive"},
      {"a 2-vector point", 7, "  - {name: J1, type: spherical, body_i: ground, body_j: a, point_i: [0, 0], point_j: [-0.5, 0, 0]}",
       "[0, 0]", "joint 'J1' field 'point_i' must be a list of three numbers"},
      {"driver on a spherical joint", end, drivers + "  - {name: d, joint: J1, position: t}", "J1", 
       "driver 'd': a joint driver needs a revolute or translational joint, and 'J1' is spherical", end + 1},
      {"driver on an unknown joint", end, drivers + "  - {name: d, joint: J9, position: t}", "J9",
       "driver 'd': unknown joint 'J9' in 'joint'", end + 1},
      {"coordinate driver", end, drivers + "  - {name: d, type: coordinate, joint: J2, position: t}", "coordinate",
       "coordinate drivers are planar only", end + 1},
      {"driver with a joint's name", end, drivers + "  - {name: J2, joint: J2, position: t}", "{",
       "duplicate name 'J2' (joints and drivers share one set of names)", end + 1},
      {"two drivers on one joint", end, drivers + "  - {name: d, joint: J2, position: t}\n  - {name: e, joint: J2, position: 1}",
       "{", "driver 'e' drives what driver 'd' drives already (redundant drivers)", end + 2},
      {"force of two components", end, "forces:\n  - {name: f, type: force, body: a, force: [1, 2]}", "[1, 2]",
       "force 'f' field 'force' must be a list of three numbers or expressions of t [x, y, z], got 2 values", end + 1},
      {"force on the ground", end, "forces:\n  - {name: f, type: force, body: ground, force: [1, 2, 3]}", "ground",
       "force 'f': a load cannot act on the ground", end + 1},
      {"expression that does not parse", end, "forces:\n  - {name: f, type: torque, body: a, torque: [0, \"2*t +\", 0]}",
       "+\"", "force 'f' field 'torque' y: expression '2*t +' does not parse", end + 1},  // at the '+'
      {"rotational spring on a spherical joint", end,
       "forces:\n  - {name: k, type: rotational_spring_damper, joint: J1, stiffness: 1}", "J1",
       "force 'k': a rotational_spring_damper acts about a revolute joint's axis, and 'J1' is spherical", end + 1},
      {"rotational spring by its bodies (planar style)", end,
       "forces:\n  - {name: k, type: rotational_spring_damper, body_i: a, body_j: b, stiffness: 1}", "body_i",
       "force 'k': field 'body_i' does not apply to a load of type rotational_spring_damper", end + 1},
      {"negative stiffness", end, "forces:\n  - {name: s, type: spring_damper, body_i: a, body_j: b, stiffness: -1}", "-1",
       "force 's': stiffness must not be negative", end + 1},
      {"unknown frame", end, "forces:\n  - {name: t, type: torque, body: a, torque: [0, 0, 1], frame: local}", "local",
       "force 't': unknown frame 'local'", end + 1},
  };
  EXPECT_GE(sizeof cases / sizeof cases[0], 25u);
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string text = textWith(c);
    const int line = c.error_line ? c.error_line : c.line;
    // the column: where `at` is in the line of the error
    std::vector<std::string> lines;
    for (std::size_t a = 0; a < text.size();) {
      const std::size_t b = text.find('\n', a);
      lines.push_back(text.substr(a, b - a));
      a = b + 1;
    }
    ASSERT_LE(line, static_cast<int>(lines.size()));
    const std::string& l = lines[static_cast<std::size_t>(line - 1)];
    const std::size_t col = std::string(c.at).empty() ? 0 : l.find(c.at);
    ASSERT_NE(col, std::string::npos) << "'" << c.at << "' not in: " << l;
    try {
      io::readModelString(text, "bad.yaml");
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const ModelError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_EQ(e.mark().file, "bad.yaml");
      EXPECT_EQ(e.mark().line, line) << what;
      EXPECT_EQ(e.mark().column, static_cast<int>(col) + 1) << what << "\n  in: " << l;
      EXPECT_EQ(what.rfind("bad.yaml:" + std::to_string(line) + ":" + std::to_string(col + 1) + ": ", 0), 0u) << what;
      EXPECT_NE(e.detail().find(c.message), std::string::npos) << "message: " << what << "\nexpected: " << c.message;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a ModelError: " << e.what();
    }
  }
}

// a subsystems section as in a planar file: read in the file's order, written and read back
TEST(SpatialModelFile, SubsystemsAreReadAndWritten) {
  std::string text;
  for (const std::string& l : kBase) text += l + "\n";
  text += "subsystems:\n  - {name: S2, bodies: [b]}\n  - {name: S1, bodies: [a]}\n";
  const Model m = io::readModelString(text, "subs.yaml");
  ASSERT_EQ(m.subsystems.size(), 2u);
  EXPECT_EQ(m.subsystems[0].name, "S2");
  EXPECT_EQ(m.subsystems[0].bodies, std::vector<int>{1});
  EXPECT_EQ(m.subsystems[1].name, "S1");
  EXPECT_EQ(m.subsystems[1].bodies, std::vector<int>{0});
  EXPECT_EQ(m.subsystems[1].mark.line, 11);
  const std::string written = io::writeModelYaml(m);
  EXPECT_NE(written.find("subsystems:\n  - {name: S2, bodies: [b]}\n  - {name: S1, bodies: [a]}\n"), std::string::npos)
      << written;
  const Model again = io::readModelString(written, "again.yaml");
  ASSERT_EQ(again.subsystems.size(), 2u);
  EXPECT_EQ(again.subsystems[0].bodies, std::vector<int>{1});
  EXPECT_EQ(again.subsystems[1].bodies, std::vector<int>{0});
}

// the same errors whatever the style: a block-style file points at the same values
TEST(SpatialModelFile, BlockStyleErrorsPointAtTheValue) {
  const std::string text =
      "dimension: 3\n"
      "bodies:\n"
      "  - name: a\n"
      "    mass: 1\n"
      "    inertia: [1, 1, 1]\n"
      "    position: [0, 0, 0]\n"
      "    orientation:\n"
      "      axis: [0, 0, 0]\n"
      "      angle: 1\n";
  try {
    io::readModelString(text, "block.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.mark().line, 8) << e.what();
    EXPECT_EQ(e.mark().column, 13) << e.what();
    EXPECT_NE(e.detail().find("nonzero"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// docs/model-format.md: every YAML example of its spatial section loads
TEST(SpatialModelFile, TheDocumentedExamplesLoad) {
  std::ifstream in(std::string(SKYMBD_SOURCE_DIR) + "/docs/model-format.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const std::size_t from = doc.find("\n## Spatial models");
  ASSERT_NE(from, std::string::npos);
  const std::size_t to = doc.find("\n## ", from + 1);
  int examples = 0;
  for (std::size_t a = doc.find("```yaml\n", from); a < to; a = doc.find("```yaml\n", a + 1)) {
    const std::size_t b = doc.find("```\n", a + 8);
    const std::string text = doc.substr(a + 8, b - a - 8);
    SCOPED_TRACE(text);
    Model m;
    ASSERT_NO_THROW(m = io::readModelString(text, "doc.yaml"));
    EXPECT_EQ(m.dimension, 3);
    const Model back = io::readModelString(io::writeModelYaml(m), "doc.yaml");
    expectSameSpatialModel(m, back);
    ++examples;
  }
  EXPECT_GE(examples, 2);
  // the double pendulum: its velocities agree with its joints (the lower rod turns about J2)
  const std::size_t a = doc.find("```yaml\n", from) + 8;
  const Model m = io::readModelString(doc.substr(a, doc.find("```\n", a) - a), "doc.yaml");
  const Body3& lower = m.spatial.bodies[1];
  const Vec3 p = lower.position + rotationOf(m, 1) * Vec3(-0.5, 0, 0);
  expectNear(p, Vec3(1, 0, 0), 1e-15, "J2");
  expectNear(lower.velocity + lower.angular_velocity.cross(p - lower.position), Vec3::Zero(), 1e-15, "P_j at rest");
}

}  // namespace
}  // namespace skymbd
