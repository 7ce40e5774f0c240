// The analyses on spatial models beyond the run: joint reactions (computeReactions) against
// closed forms and the Newton–Euler balance of every body, and static equilibrium
// (solveStatics) against closed forms, with its residuals recomputed from scratch.
#include <gtest/gtest.h>

#include "analysis/analysis.hpp"
#include "analysis/reactions.hpp"
#include "analysis/simulation.hpp"
#include "analysis/statics.hpp"
#include "elements/spatial/frame.hpp"
#include "io/model_io.hpp"
#include "solvers/linear_solver.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace skymbd {
namespace {

namespace sp = elements::spatial;
constexpr double kG = 9.81;

std::string num(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// the reactions at one state: by joint, on body_i then body_j, force and torque (global axes)
struct Wrench {
  Vec3 F, T;
};
struct JointReactions {
  Wrench on[2];
};
std::vector<JointReactions> unpack(const System& sys, const std::vector<double>& rx) {
  std::vector<JointReactions> out(static_cast<std::size_t>(sys.numModelJoints()));
  for (int j = 0; j < sys.numModelJoints(); ++j)
    for (int k = 0; k < 2; ++k) {
      const double* o = rx.data() + 12 * j + 6 * k;
      out[j].on[k].F = Vec3(o[0], o[1], o[2]);
      out[j].on[k].T = Vec3(o[3], o[4], o[5]);
    }
  return out;
}

Vec3 jointPoint(const System& sys, int j, int k, const double* q) {
  const Joint3& jt = sys.model().spatial.joints[j];
  sp::Frame3 f;
  sp::setFrame3(f, k == 0 ? jt.body_i : jt.body_j, q, nullptr);
  return f.r + f.A * (k == 0 ? jt.geometry.point_i : jt.geometry.point_j);
}

// Newton–Euler of every body at a state from the reactions and efforts alone (the model has no
// loads but gravity): the largest |m a - m g - sum F| and |J alpha + w x J w - sum (T + (P - r) x F)|
// over the bodies (global axes, about the centre of mass), relative to m g and m g L.
// Drivers: the effort e of a revolute driver is the torque e h_i on body_j and -e h_i on body_i.
void newtonEuler(const System& sys, const double* q, const double* qd, const double* qdd, const std::vector<double>& rx,
                 double& force_err, double& moment_err) {
  const SpatialModel& sm = sys.model().spatial;
  const std::vector<JointReactions> R = unpack(sys, rx);
  const int nb = sys.numBodies(), nj = sys.numModelJoints();
  force_err = moment_err = 0.0;
  for (int b = 0; b < nb; ++b) {
    const double* x = q + 7 * b;
    const Mat3 A = sp::rotationMatrix(Quat(x[3], x[4], x[5], x[6]));
    const Vec3 r(x[0], x[1], x[2]);
    const double m = sys.bodyMass(b);
    const Mat3 Jb = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(sys.inertia(b));
    const Mat3 Jg = A * Jb * A.transpose();
    const Vec3 w = A * Vec3(qd[6 * b + 3], qd[6 * b + 4], qd[6 * b + 5]);
    const Vec3 alpha = A * Vec3(qdd[6 * b + 3], qdd[6 * b + 4], qdd[6 * b + 5]);
    const Vec3 a(qdd[6 * b], qdd[6 * b + 1], qdd[6 * b + 2]);
    Vec3 F = m * sm.gravity, T = Vec3::Zero();
    for (int j = 0; j < nj; ++j)
      for (int k = 0; k < 2; ++k) {
        const Joint3& jt = sm.joints[j];
        if ((k == 0 ? jt.body_i : jt.body_j) != b) continue;
        const Wrench& wr = R[j].on[k];
        F += wr.F;
        T += wr.T + (jointPoint(sys, j, k, q) - r).cross(wr.F);
      }
    for (std::size_t d = 0; d < sm.drivers.size(); ++d) {
      const Joint3& jt = sm.joints[sm.drivers[d].joint];
      EXPECT_EQ(jt.type, JointType3::revolute);
      sp::Frame3 fi;
      sp::setFrame3(fi, jt.body_i, q, nullptr);
      const Vec3 h = fi.A * jt.geometry.axis_i.normalized();
      const double e = rx[12 * nj + d];
      if (jt.body_j == b) T += e * h;
      if (jt.body_i == b) T -= e * h;
    }
    double L = 0.0;
    for (int j = 0; j < nj; ++j) L = std::max(L, (r - jointPoint(sys, j, 0, q)).norm());
    force_err = std::max(force_err, (m * a - F).norm() / (m * kG));
    moment_err = std::max(moment_err, (Jg * alpha + w.cross(Jg * w) - T).norm() / (m * kG * std::max(L, 0.1)));
  }
}

// Newton's third law at every joint between two bodies: F_i = -F_j and T_i = -T_j - (P_j - P_i) x F_j
double thirdLaw(const System& sys, const double* q, const std::vector<double>& rx, double scale) {
  const std::vector<JointReactions> R = unpack(sys, rx);
  double err = 0.0;
  for (int j = 0; j < sys.numModelJoints(); ++j) {
    const Vec3 Pi = jointPoint(sys, j, 0, q), Pj = jointPoint(sys, j, 1, q);
    const Wrench &a = R[j].on[0], &b = R[j].on[1];
    err = std::max(err, (a.F + b.F).norm() / scale);
    err = std::max(err, (a.T + b.T + (Pj - Pi).cross(b.F)).norm() / scale);
  }
  return err;
}

// acceleration analysis at the model's assembled initial state: q, qd, qdd, lambda, reactions
struct AtRest {
  std::vector<double> q, qd, qdd, lambda, rx;
};
AtRest accelerate(const System& sys) {
  AtRest s;
  ProposedSolver solver;
  solver.analyze(sys);
  SimulationOptions o;
  Simulation sim(sys, solver, o);
  sys.initialState(s.q, s.qd);
  sim.assemble(0.0, s.q, s.qd);
  s.qdd.assign(static_cast<std::size_t>(sys.nv()), 0.0);
  s.lambda.assign(static_cast<std::size_t>(sys.nc()), 0.0);
  EXPECT_TRUE(sim.analyzer().acceleration(0.0, s.q.data(), s.qd.data(), s.qdd.data(), s.lambda.data()).ok());
  s.rx.assign(reactionColumns(sys.model()).size(), 0.0);
  computeReactions(sys, sim.analyzer().evaluation(), s.q.data(), s.lambda.data(), s.rx.data());
  return s;
}

TEST(SpatialReactions, ColumnsNameBothBodiesOfEveryJointThenTheDrivers) {
  const Model m = io::readModelString(R"yaml(dimension: 3
bodies:
  - {name: a, mass: 1, inertia: [1, 1, 1], position: [1, 0, 0]}
joints:
  - {name: R, type: revolute, body_i: ground, body_j: a, point_i: [0, 0, 0], point_j: [-1, 0, 0], axis_i: [0, 0, 1]}
drivers:
  - {name: motor, joint: R, position: t}
)yaml");
  const std::vector<std::string> c = reactionColumns(m);
  ASSERT_EQ(c.size(), 13u);
  EXPECT_EQ(c[0], "R.i.fx");
  EXPECT_EQ(c[5], "R.i.tz");
  EXPECT_EQ(c[6], "R.j.fx");
  EXPECT_EQ(c[11], "R.j.tz");
  EXPECT_EQ(c[12], "motor.effort");
  EXPECT_EQ(reactionColumnsPerJoint(m), 12);
}

// A pendulum hanging at rest, its centre below the pivot and off the hinge axis' plane: the joint
// carries m g up and no moment (about P_j) on the body, the opposite on the ground; for a revolute
// about a tilted axis the same
TEST(SpatialReactions, HangingPendulumCarriesItsWeight) {
  for (const char* type : {"spherical", "revolute"}) {
    SCOPED_TRACE(type);
    const std::string extra = std::string(type) == "revolute" ? ", axis_i: [0.3, 0.2, 1]" : "";
    const Model m = io::readModelString(std::string(R"yaml(dimension: 3
gravity: [0, -9.81, 0]
bodies:
  - {name: bob, mass: 2.5, inertia: [0.1, 0.02, 0.1, 0.01, 0, 0.003], position: [0.4, -1.2, 0.3], orientation: {axis: [1, 2, 3], angle: 0.7}}
joints:
  - {name: J, type: )yaml") + type + R"yaml(, body_i: ground, body_j: bob, point_i: [0.4, 0, 0.3], point_j: [0, 0, 0])yaml" +
                                        extra + "}\n");
    // point_j given in body axes: the pivot 1.2 m above the centre
    Model mm = m;
    const Mat3 A = sp::rotationMatrix(mm.spatial.bodies[0].orientation);
    mm.spatial.joints[0].geometry.point_j = A.transpose() * Vec3(0.0, 1.2, 0.0);
    const System sys(mm);
    const AtRest s = accelerate(sys);
    for (double a : s.qdd) EXPECT_NEAR(a, 0.0, 1e-12);
    const std::vector<JointReactions> R = unpack(sys, s.rx);
    const double mg = 2.5 * kG;
    EXPECT_NEAR(R[0].on[1].F.x(), 0.0, 1e-12);
    EXPECT_NEAR(R[0].on[1].F.y(), mg, 1e-12);
    EXPECT_NEAR(R[0].on[1].F.z(), 0.0, 1e-12);
    EXPECT_NEAR(R[0].on[1].T.norm(), 0.0, 1e-12);
    EXPECT_NEAR((R[0].on[0].F + R[0].on[1].F).norm(), 0.0, 1e-12);
    EXPECT_NEAR(R[0].on[0].T.norm(), 0.0, 1e-12);
  }
}

// A rod held level on a hinge (axis z) released at rest, its centre off the hinge's plane by d
// along the axis: alpha = -m g l / (J_zz + m l^2); the joint force on the rod m (0, g + alpha l,
// 0); its moment about P_j (the fixed pivot) from the moment balance there, T + r x m g =
// J_P alpha: nothing about the axis, and the weight's moment over d about x
TEST(SpatialReactions, LevelHingedRodReleasedAtRestMatchesTheClosedForm) {
  const double m = 3.0, l = 0.8, d = 0.25, Jzz = 0.16, Jyy = 0.15, Jxx = 0.01;
  const Model model = io::readModelString("dimension: 3\nbodies:\n  - {name: rod, mass: " + num(m) + ", inertia: [" +
                                          num(Jxx) + ", " + num(Jyy) + ", " + num(Jzz) + "], position: [" + num(l) +
                                          ", 0, " + num(d) + "]}\njoints:\n  - {name: H, type: revolute, body_i: ground, "
                                          "body_j: rod, point_i: [0, 0, 0], point_j: [" + num(-l) + ", 0, " + num(-d) +
                                          "], axis_i: [0, 0, 1]}\n");
  const System sys(model);
  const AtRest s = accelerate(sys);
  const double alpha = -m * kG * l / (Jzz + m * l * l);
  EXPECT_NEAR(s.qdd[5], alpha, 1e-12);
  const std::vector<JointReactions> R = unpack(sys, s.rx);
  EXPECT_NEAR(R[0].on[1].F.x(), 0.0, 1e-12);
  EXPECT_NEAR(R[0].on[1].F.y(), m * (kG + alpha * l), 1e-12);
  EXPECT_NEAR(R[0].on[1].F.z(), 0.0, 1e-12);
  // about P (the origin, fixed): T + r x m g = J_P alpha, J_P = J + m (|r|^2 I - r r^T)
  const Vec3 r(l, 0.0, d);
  const Mat3 JP = Vec3(Jxx, Jyy, Jzz).asDiagonal().toDenseMatrix() + m * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  const Vec3 T = JP * Vec3(0.0, 0.0, alpha) - r.cross(Vec3(0.0, -m * kG, 0.0));
  EXPECT_NEAR(T.z(), 0.0, 1e-12);  // a hinge transmits no moment about its axis
  EXPECT_GT(std::abs(T.x()), 0.1);  // ... but one about x: the weight's moment over d, and inertia
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(R[0].on[1].T[k], T[k], 1e-12) << k;
}

// A spherical pendulum (a rod on a ball joint) in steady conical motion at the cone angle theta:
// Omega^2 = c m g / ((J_perp,P - J_par) cos theta); the joint force balances the weight and gives
// the centripetal force: F = (-m Omega^2 x, m g, -m Omega^2 z) on the body, no moment, at every
// report of a 2 s run
TEST(SpatialReactions, ConicalPendulumJointForceIsWeightAndCentripetalForce) {
  const double m = 1.5, c = 0.7, theta = 0.6, Jpar = 0.002, Jperp = 0.05;
  const double Omega = std::sqrt(c * m * kG / ((Jperp + m * c * c - Jpar) * std::cos(theta)));
  const double rho = c * std::sin(theta);
  const std::string model = "dimension: 3\nbodies:\n  - {name: rod, mass: " + num(m) + ", inertia: [" + num(Jpar) + ", " +
                            num(Jperp) + ", " + num(Jperp) + "], position: [" + num(rho) + ", " + num(-c * std::cos(theta)) +
                            ", 0], orientation: {axis: [0, 0, 1], angle: " + num(theta - std::numbers::pi / 2) +
                            "}, velocity: [0, 0, " + num(-Omega * rho) + "], angular_velocity: [0, " + num(Omega) +
                            ", 0]}\njoints:\n  - {name: S, type: spherical, body_i: ground, body_j: rod, point_i: [0, 0, 0], "
                            "point_j: [" + num(-c) + ", 0, 0]}\nsimulation: {t_end: 2, report_step: 0.05, tol: 1e-10, nr_tol: 1e-11}\n";
  const Model mdl = io::readModelString(model);
  const System sys(mdl);
  ProposedSolver solver;
  solver.analyze(sys);
  Simulation sim(sys, solver, SimulationOptions::fromSettings(mdl.settings));
  std::vector<double> rx(reactionColumns(mdl).size());
  int reports = 0;
  const SimulationResult r = sim.run([&](double, const double* q, const double*, const double*, const double* lambda) {
    computeReactions(sys, sim.analyzer().evaluation(), q, lambda, rx.data());
    const std::vector<JointReactions> R = unpack(sys, rx);
    const Vec3 F = R[0].on[1].F;
    EXPECT_NEAR(F.x(), -m * Omega * Omega * q[0], 1e-6);
    EXPECT_NEAR(F.y(), m * kG, 1e-6);
    EXPECT_NEAR(F.z(), -m * Omega * Omega * q[2], 1e-6);
    EXPECT_NEAR(std::hypot(q[0], q[2]), rho, 1e-7);  // still on its cone
    EXPECT_NEAR(R[0].on[1].T.norm(), 0.0, 1e-9);
    EXPECT_NEAR((R[0].on[0].F + F).norm(), 0.0, 1e-12);
    ++reports;
    return true;
  });
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(reports, 41);
}

// Two- and seven-body chains (ball joints; hinges with turned axes, one driven): at every report
// Newton's third law at each joint and the Newton–Euler equations of every body (m a = m g + the
// joint forces; J alpha + w x J w = the joint torques and force moments about the centre, with
// the driver's effort about its axis), and for the double pendulum the balance of the whole:
// sum m a = sum m g + the ground joint's force, and the moment about the fixed pivot
TEST(SpatialReactions, ChainsSatisfyNewtonEulerAndTheThirdLawAtEveryReport) {
  for (const std::string file : {"double_pendulum.yaml", "spatial_chain7_revolute.yaml", "rssr.yaml", "driven"}) {
    SCOPED_TRACE(file);
    Model mdl;
    if (file == "driven") {  // the seven-link chain with its first hinge driven
      mdl = io::readModelFile(std::string(SKYMBD_SOURCE_DIR) + "/examples/spatial/spatial_chain7_revolute.yaml");
      Driver3 d;
      d.name = "motor";
      d.joint = 0;
      d.position = TimeFunction::parse("0.3*sin(3*t)");
      mdl.spatial.drivers.push_back(d);
    } else {
      mdl = io::readModelFile(std::string(SKYMBD_SOURCE_DIR) + "/examples/spatial/" + file);
    }
    mdl.settings.t_end = 1.0;
    mdl.settings.report_step = 0.05;
    mdl.settings.tol = 1e-8;
    mdl.settings.nr_tol = 1e-10;
    const System sys(mdl);
    ProposedSolver solver;
    solver.analyze(sys);
    Simulation sim(sys, solver, SimulationOptions::fromSettings(mdl.settings));
    std::vector<double> rx(reactionColumns(mdl).size());
    double fe = 0.0, me = 0.0, third = 0.0, whole = 0.0;
    int reports = 0;
    const SimulationResult r = sim.run([&](double, const double* q, const double* qd, const double* qdd, const double* lambda) {
      computeReactions(sys, sim.analyzer().evaluation(), q, lambda, rx.data());
      for (double v : rx) EXPECT_TRUE(std::isfinite(v));
      double f = 0.0, mo = 0.0;
      newtonEuler(sys, q, qd, qdd, rx, f, mo);
      fe = std::max(fe, f), me = std::max(me, mo);
      third = std::max(third, thirdLaw(sys, q, rx, kG));
      if (file == "double_pendulum.yaml") {
        // the whole: the ground joint J1 is the only external force but gravity
        const std::vector<JointReactions> R = unpack(sys, rx);
        Vec3 F = R[0].on[1].F, Fma = Vec3::Zero(), M = R[0].on[1].T, Mh = Vec3::Zero();
        for (int b = 0; b < 2; ++b) {
          const double* x = q + 7 * b;
          const Mat3 A = sp::rotationMatrix(Quat(x[3], x[4], x[5], x[6]));
          const Mat3 Jb = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(sys.inertia(b));
          const Mat3 Jg = A * Jb * A.transpose();
          const Vec3 rb(x[0], x[1], x[2]), a(qdd[6 * b], qdd[6 * b + 1], qdd[6 * b + 2]);
          const Vec3 w = A * Vec3(qd[6 * b + 3], qd[6 * b + 4], qd[6 * b + 5]);
          const Vec3 al = A * Vec3(qdd[6 * b + 3], qdd[6 * b + 4], qdd[6 * b + 5]);
          const double mb = sys.bodyMass(b);
          F += mb * mdl.spatial.gravity;
          Fma += mb * a;
          M += rb.cross(mb * mdl.spatial.gravity);          // J1's pivot is the origin
          Mh += rb.cross(mb * a) + Jg * al + w.cross(Jg * w);  // d/dt of the angular momentum about it
        }
        whole = std::max({whole, (F - Fma).norm() / kG, (M - Mh).norm() / kG});
      }
      ++reports;
      return true;
    });
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(reports, 21);
    EXPECT_LT(fe, 1e-9);
    EXPECT_LT(me, 1e-9);
    EXPECT_LT(third, 1e-11);
    EXPECT_LT(whole, 1e-9);
  }
}

// The planar columns are the spatial ones of the same mechanism in the x-y plane: the chain of 3
// links released level, planar (J.fx, J.fy, J.tz on body_j about P_j) and spatial (J.j.fx,
// J.j.fy, J.j.tz), equal; the spatial out-of-plane parts zero
TEST(SpatialReactions, PlanarChainInTheSpatialFormGivesThePlanarColumns) {
  const Model planar = io::makeChain(3);
  Model spatial = io::makeSpatialChain(3, Vec3::UnitZ());
  for (Body3& b : spatial.spatial.bodies) {
    b.inertia = Mat3::Zero();
    b.inertia.diagonal() << 1e-3, 1.0 / 12.0, 1.0 / 12.0;  // J_zz: the planar links' inertia
  }
  ASSERT_EQ(planar.bodies[0].inertia, 1.0 / 12.0);
  const System ps(planar), ss(spatial);
  std::vector<double> pq, pqd;
  ps.initialState(pq, pqd);
  ProposedSolver solver;
  solver.analyze(ps);
  Analyzer an(ps, solver);
  std::vector<double> pqdd(static_cast<std::size_t>(ps.nv())), plam(static_cast<std::size_t>(ps.nc()));
  ASSERT_TRUE(an.acceleration(0.0, pq.data(), pqd.data(), pqdd.data(), plam.data()).ok());
  std::vector<double> prx(reactionColumns(planar).size());
  computeReactions(ps, an.evaluation(), pq.data(), plam.data(), prx.data());
  const AtRest s = accelerate(ss);
  const std::vector<JointReactions> R = unpack(ss, s.rx);
  for (int j = 0; j < 3; ++j) {
    SCOPED_TRACE(j);
    EXPECT_GT(std::abs(prx[3 * j]) + std::abs(prx[3 * j + 1]), 0.1);
    EXPECT_NEAR(R[j].on[1].F.x(), prx[3 * j], 1e-12);
    EXPECT_NEAR(R[j].on[1].F.y(), prx[3 * j + 1], 1e-12);
    EXPECT_NEAR(R[j].on[1].T.z(), prx[3 * j + 2], 1e-12);
    EXPECT_NEAR(R[j].on[1].F.z(), 0.0, 1e-12);
    EXPECT_NEAR(R[j].on[1].T.x(), 0.0, 1e-12);
    EXPECT_NEAR(R[j].on[1].T.y(), 0.0, 1e-12);
  }
}

// ---- statics -----------------------------------------------------------------------------------

// Phi_q^T lambda - Q and Phi at (q, lambda), recomputed: the largest of each
void residualsAt(const System& sys, const std::vector<double>& q, const std::vector<double>& lambda, double& force,
                 double& phi) {
  Evaluation ev = sys.makeEvaluation();
  const std::vector<double> zero(static_cast<std::size_t>(sys.nv()), 0.0);
  sys.evaluate(0.0, q.data(), zero.data(), System::kPhi | System::kJacobian | System::kForces, ev);
  std::vector<double> g(static_cast<std::size_t>(sys.nv()), 0.0);
  sys.addJacobianTranspose(ev, lambda.data(), g.data());
  force = phi = 0.0;
  for (int i = 0; i < sys.nv(); ++i) force = std::max(force, std::abs(g[i] - ev.Q[i]));
  phi = sys.maxViolation(ev);
}

void expectUnitQuaternions(const System& sys, const std::vector<double>& q) {
  for (int b = 0; b < sys.numBodies(); ++b)
    EXPECT_NEAR(Eigen::Map<const Eigen::Vector4d>(q.data() + 7 * b + 3).norm(), 1.0, 1e-15) << b;
}

// k psi = m g l cos psi: a rod on a hinge, level at the spring's free angle, droops by psi
// (solved here by Newton in one variable); the model in its own axes turned by R (gravity, the
// hinge, the body): the same psi, read from the centre's position in the turned axes
TEST(SpatialStatics, HingedRodWithRotationalSpringDroopsToTheClosedFormAngle) {
  const double m = 2.0, l = 0.6, k = 9.0;
  double psi = 0.5;
  for (int it = 0; it < 50; ++it) psi -= (k * psi - m * kG * l * std::cos(psi)) / (k + m * kG * l * std::sin(psi));
  ASSERT_NEAR(k * psi, m * kG * l * std::cos(psi), 1e-13);
  for (int turned = 0; turned < 2; ++turned) {
    SCOPED_TRACE(turned);
    const Mat3 R = turned ? Eigen::AngleAxisd(0.9, Vec3(1.0, -2.0, 0.5).normalized()).toRotationMatrix() : Mat3::Identity();
    Model mdl = io::readModelString("dimension: 3\nbodies:\n  - {name: rod, mass: " + num(m) +
                                    ", inertia: [0.01, 0.06, 0.06], position: [" + num(l) +
                                    ", 0, 0]}\njoints:\n  - {name: H, type: revolute, body_i: ground, body_j: rod, point_i: "
                                    "[0, 0, 0], point_j: [" + num(-l) + ", 0, 0], axis_i: [0, 0, 1]}\nforces:\n  - {name: k, "
                                    "type: rotational_spring_damper, joint: H, stiffness: " + num(k) + ", free_angle: 0}\n");
    SpatialModel& s = mdl.spatial;
    s.gravity = R * s.gravity;
    s.bodies[0].position = R * s.bodies[0].position;
    s.bodies[0].orientation = sp::quatFromRotationMatrix(R);
    s.joints[0].geometry.axis_i = R * s.joints[0].geometry.axis_i;
    s.joints[0].geometry.ref_i = R * s.joints[0].geometry.ref_i;
    const System sys(mdl);
    std::vector<double> q, qd, lambda;
    sys.initialState(q, qd);
    const StaticsResult r = solveStatics(sys, 0.0, q, lambda);
    ASSERT_TRUE(r.ok) << r.error;
    const Vec3 c = R.transpose() * Vec3(q[0], q[1], q[2]);
    EXPECT_NEAR(std::atan2(-c.y(), c.x()), psi, 1e-11);
    EXPECT_NEAR(c.norm(), l, 1e-12);
    EXPECT_NEAR(c.z(), 0.0, 1e-12);
    expectUnitQuaternions(sys, q);
    double force = 0.0, phi = 0.0;
    residualsAt(sys, q, lambda, force, phi);
    EXPECT_LT(force, 1e-12);
    EXPECT_LT(phi, 1e-13);
    EXPECT_LT(r.force_residual, 1e-12);
    // the hinge carries the weight: its force on the rod is m g up (in the turned axes)
    std::vector<double> rx(reactionColumns(mdl).size());
    Evaluation ev = sys.makeEvaluation();
    sys.evaluate(0.0, q.data(), nullptr, System::kJacobian, ev);
    computeReactions(sys, ev, q.data(), lambda.data(), rx.data());
    const Vec3 F = R.transpose() * Vec3(rx[6], rx[7], rx[8]);
    EXPECT_NEAR(F.x(), 0.0, 1e-11);
    EXPECT_NEAR(F.y(), m * kG, 1e-11);
    EXPECT_NEAR(F.z(), 0.0, 1e-11);
  }
}

// A body on a vertical slider hanging from a spring of free length L0: y = -(L0 + m g / k), the
// slider carrying nothing along its axis; the orientation as it was
TEST(SpatialStatics, BodyHangingFromASpringOnASlider) {
  const double m = 4.0, k = 250.0, L0 = 0.5;
  const Model mdl = io::readModelString("dimension: 3\nbodies:\n  - {name: box, mass: " + num(m) +
                                        ", inertia: [0.2, 0.25, 0.3, 0.01, 0.02, 0.0], position: [0.2, -0.5, -0.1], "
                                        "orientation: {axis: [1, 1, 0], angle: 0.4}}\njoints:\n  - {name: T, type: "
                                        "translational, body_i: ground, body_j: box, point_i: [0.2, 0, -0.1], axis_i: [0, 1, 0]}\n"
                                        "forces:\n  - {name: s, type: spring_damper, body_i: ground, point_i: [0.2, 0, -0.1], "
                                        "body_j: box, stiffness: " + num(k) + ", free_length: " + num(L0) + "}\n");
  const System sys(mdl);
  std::vector<double> q, qd, lambda;
  sys.initialState(q, qd);
  const std::vector<double> q0 = q;
  const StaticsResult r = solveStatics(sys, 0.0, q, lambda);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(q[1], -(L0 + m * kG / k), 1e-12);
  EXPECT_NEAR(q[0], 0.2, 1e-13);
  EXPECT_NEAR(q[2], -0.1, 1e-13);
  for (int c = 3; c < 7; ++c) EXPECT_NEAR(q[c], q0[c], 1e-13);
  double force = 0.0, phi = 0.0;
  residualsAt(sys, q, lambda, force, phi);
  EXPECT_LT(force, 1e-12);
  EXPECT_LT(phi, 1e-13);
  for (double l : lambda) EXPECT_NEAR(l, 0.0, 1e-11);  // spring and weight along the axis
}

// A body on a ball joint, its centre off every body axis, started tilted: it hangs with its
// centre straight below the pivot (the spin about the vertical is free: the Newton matrix is
// singular there, Levenberg–Marquardt steps it), quaternion unit, the joint carrying m g
TEST(SpatialStatics, BallJointedBodyHangsWithItsCentreBelowThePivot) {
  const Model mdl = io::readModelString(R"yaml(dimension: 3
bodies:
  - {name: b, mass: 1.2, inertia: [0.05, 0.07, 0.09, 0.01, -0.005, 0.002], position: [0.5, 0.3, 0.2], orientation: {axis: [0.2, 1, 0.4], angle: 1.1}}
joints:
  - {name: S, type: spherical, body_i: ground, body_j: b, point_i: [0, 1, 0], point_j: [-0.3, 0.4, 0.1]}
)yaml");
  const System sys(mdl);
  std::vector<double> q, qd, lambda;
  sys.initialState(q, qd);
  const StaticsResult r = solveStatics(sys, 0.0, q, lambda);
  ASSERT_TRUE(r.ok) << r.error;
  const double arm = Vec3(-0.3, 0.4, 0.1).norm();
  EXPECT_NEAR(q[0], 0.0, 1e-11);
  EXPECT_NEAR(q[1], 1.0 - arm, 1e-11);
  EXPECT_NEAR(q[2], 0.0, 1e-11);
  expectUnitQuaternions(sys, q);
  double force = 0.0, phi = 0.0;
  residualsAt(sys, q, lambda, force, phi);
  EXPECT_LT(force, 1e-12);
  EXPECT_LT(phi, 1e-13);
}

// The RSSR four-bar under gravity with a spring on its crank: an equilibrium where every residual
// is at rounding, and the reactions balance each body's weight (Newton–Euler with a = 0, with the
// spring's moment on the crank about the hinge)
TEST(SpatialStatics, RssrWithACrankSpringBalancesEveryBody) {
  Model mdl = io::readModelFile(std::string(SKYMBD_SOURCE_DIR) + "/examples/spatial/rssr.yaml");
  for (Body3& b : mdl.spatial.bodies) b.velocity = b.angular_velocity = Vec3::Zero();
  Load3 k;
  k.name = "k";
  k.type = LoadType3::rotational_spring_damper;
  k.joint = 0;
  k.stiffness = 20.0;
  mdl.spatial.loads.push_back(k);
  const System sys(mdl);
  std::vector<double> q, qd, lambda;
  sys.initialState(q, qd);
  const std::vector<double> q0 = q;
  const StaticsResult r = solveStatics(sys, 0.0, q, lambda);
  ASSERT_TRUE(r.ok) << r.error;
  std::vector<double> dq(static_cast<std::size_t>(sys.nv()));
  sys.positionDifference(q.data(), q0.data(), dq.data());
  EXPECT_GT(std::abs(dq[5]), 1e-3);  // the crank turned
  expectUnitQuaternions(sys, q);
  double force = 0.0, phi = 0.0;
  residualsAt(sys, q, lambda, force, phi);
  EXPECT_LT(force, 1e-12);
  EXPECT_LT(phi, 1e-13);
  // the crank's hinge A transmits the spring's moment about its axis: T_z = k (theta - theta0) on
  // the crank from the spring, so the rest (gravity, B) balances it; checked through the other
  // two bodies, which carry no spring: their Newton–Euler at rest
  std::vector<double> rx(reactionColumns(mdl).size()), zero(static_cast<std::size_t>(sys.nv()), 0.0);
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), nullptr, System::kJacobian, ev);
  computeReactions(sys, ev, q.data(), lambda.data(), rx.data());
  EXPECT_LT(thirdLaw(sys, q.data(), rx, kG), 1e-12);
  const std::vector<JointReactions> R = unpack(sys, rx);
  for (int b : {1, 2}) {  // coupler (B as body_j, C as body_i), rocker (C as body_j, D as body_j)
    const Vec3 r(q[7 * b], q[7 * b + 1], q[7 * b + 2]);
    Vec3 F = sys.bodyMass(b) * mdl.spatial.gravity, T = Vec3::Zero();
    for (int j = 0; j < 4; ++j)
      for (int e = 0; e < 2; ++e) {
        const Joint3& jt = mdl.spatial.joints[j];
        if ((e == 0 ? jt.body_i : jt.body_j) != b) continue;
        F += R[j].on[e].F;
        T += R[j].on[e].T + (jointPoint(sys, j, e, q.data()) - r).cross(R[j].on[e].F);
      }
    EXPECT_LT(F.norm(), 1e-11) << b;
    EXPECT_LT(T.norm(), 1e-11) << b;
  }
}

}  // namespace
}  // namespace skymbd
