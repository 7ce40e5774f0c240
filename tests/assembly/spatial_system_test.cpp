// The System on spatial models (issue 14): the layout puts every element's rows and blocks where
// its bodies' velocities are, evaluate() gives Phi, Phi_q (against v = (r', w' in body axes)),
// gamma and Q as the motion defines them (finite differences along the exact motion of constant
// body-axis velocities), and a model in the xy plane with every axis along z gives the planar
// System's numbers.
#include "assembly/system.hpp"
#include "elements/spatial/joints.hpp"
#include "io/model_io.hpp"
#include "solvers/linear_solver.hpp"
#include "test_models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace skymbd {
namespace {

namespace sp = elements::spatial;

// three bodies, every joint type, both drivers and every load type (not assembled: the
// derivatives hold anywhere); tests/test_models.hpp
Model everyElement(std::mt19937& g) { return fixtures::spatialEveryElement(g); }

// Phi of sys at (t, q)
std::vector<double> phiAt(const System& sys, double t, const std::vector<double>& q) {
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(t, q.data(), nullptr, System::kPhi, ev);
  return ev.Phi;
}

// q moved along the exact motion of constant velocities v (body-axis w') for a time h, and the
// time t + h: r + h r', p (x) exp(h w' / 2)
std::vector<double> moved(const System& sys, const std::vector<double>& q, const std::vector<double>& v, double h) {
  std::vector<double> dq(v.size()), out = q;
  for (std::size_t i = 0; i < v.size(); ++i) dq[i] = h * v[i];
  sys.retract(out.data(), dq.data());
  return out;
}

TEST(SpatialSystem, LayoutRowsBlocksAndSizes) {
  std::mt19937 g(1);
  const System sys(everyElement(g));
  EXPECT_EQ(sys.dimension(), 3);
  EXPECT_EQ(sys.nq(), 21);
  EXPECT_EQ(sys.nv(), 18);
  EXPECT_EQ(sys.bodyWidth(), 6);
  // spherical 3, revolute 5, universal 4, cylindrical 4, translational 5, fixed 6, distance 1, drivers 1 + 1
  EXPECT_EQ(sys.nc(), 3 + 5 + 4 + 4 + 5 + 6 + 1 + 1 + 1);
  EXPECT_EQ(sys.numJoints(), 9);
  EXPECT_EQ(sys.numModelJoints(), 7);
  EXPECT_EQ(sys.jointTypeName(3), "cylindrical");
  EXPECT_EQ(sys.jointTypeName(7), "revolute driver");
  EXPECT_EQ(sys.jointName(8), "slide");
  std::size_t blocks = 0;
  for (const JointEnd& e : sys.ends()) blocks += static_cast<std::size_t>(6 * e.rows);
  EXPECT_EQ(blocks, sys.jacSize());
  for (int b = 0; b < 3; ++b)
    for (int e : sys.bodyEnds(b)) EXPECT_EQ(sys.ends()[static_cast<std::size_t>(e)].body, b);
}

TEST(SpatialSystem, InitialStateUnitQuaternionsAndBodyAxisAngularVelocity) {
  std::mt19937 g(2);
  Model m = everyElement(g);
  m.spatial.bodies[1].orientation *= 1.0 + 5e-10;  // unit to 1e-9 (what validate takes): made unit
  const System sys(m);
  std::vector<double> q, v;
  sys.initialState(q, v);
  ASSERT_EQ(q.size(), 21u);
  ASSERT_EQ(v.size(), 18u);
  for (int b = 0; b < 3; ++b) {
    const Quat p(q[7 * b + 3], q[7 * b + 4], q[7 * b + 5], q[7 * b + 6]);
    EXPECT_NEAR(p.norm(), 1.0, 1e-15);
    const Vec3 wb(v[6 * b + 3], v[6 * b + 4], v[6 * b + 5]);
    const Vec3 w = sp::rotationMatrix(p) * wb;
    EXPECT_LT((w - m.spatial.bodies[b].angular_velocity).norm(), 1e-14);
  }
}

// Phi_q x = d/dh Phi(q (+) h x) at h = 0, for every row, and Phi_q^T the transpose of Phi_q
TEST(SpatialSystem, JacobianIsTheDerivativeAlongTheRetraction) {
  std::mt19937 g(3);
  const System sys(everyElement(g));
  std::vector<double> q, v;
  sys.initialState(q, v);
  Evaluation ev = sys.makeEvaluation();
  const double t = 0.4;
  sys.evaluate(t, q.data(), nullptr, System::kPhi | System::kJacobian, ev);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> x(18);
    for (double& xi : x) xi = std::uniform_real_distribution<double>(-1, 1)(g);
    std::vector<double> jx(static_cast<std::size_t>(sys.nc()));
    sys.multiplyJacobian(ev, x.data(), jx.data());
    const double h = 1e-5;
    const auto p1 = phiAt(sys, t, moved(sys, q, x, h)), p0 = phiAt(sys, t, moved(sys, q, x, -h));
    for (int r = 0; r < sys.nc(); ++r)
      EXPECT_NEAR(jx[r], (p1[r] - p0[r]) / (2 * h), 1e-7 * (1 + std::abs(jx[r]))) << "row " << r << " of " << sys.elementLabel(sys.jointOfRow(r));
    // y . (Phi_q x) = (Phi_q^T y) . x
    std::vector<double> y(static_cast<std::size_t>(sys.nc())), jty(18, 0.0);
    for (double& yi : y) yi = std::uniform_real_distribution<double>(-1, 1)(g);
    sys.addJacobianTranspose(ev, y.data(), jty.data());
    double a = 0, b = 0;
    for (int r = 0; r < sys.nc(); ++r) a += y[r] * jx[r];
    for (int i = 0; i < 18; ++i) b += jty[i] * x[i];
    EXPECT_NEAR(a, b, 1e-12 * (1 + std::abs(a)));
  }
}

// along the exact motion of constant v (r' and body-axis w' constant, so v-dot = 0):
// Phi-dot = Phi_q v + Phi_t and Phi-ddot = -gamma, row by row
TEST(SpatialSystem, PhiTAndGammaAlongTheExactMotion) {
  std::mt19937 g(4);
  const System sys(everyElement(g));
  std::vector<double> q, v;
  sys.initialState(q, v);
  Evaluation ev = sys.makeEvaluation();
  const double t = 0.7, h = 1e-4;
  sys.evaluate(t, q.data(), v.data(), System::kAll, ev);
  std::vector<double> jv(static_cast<std::size_t>(sys.nc()));
  sys.multiplyJacobian(ev, v.data(), jv.data());
  const auto pp = phiAt(sys, t + h, moved(sys, q, v, h)), pm = phiAt(sys, t - h, moved(sys, q, v, -h));
  const auto p0 = phiAt(sys, t, q);
  for (int r = 0; r < sys.nc(); ++r) {
    const std::string who = sys.elementLabel(sys.jointOfRow(r)) + " row " + std::to_string(r);
    EXPECT_NEAR(jv[r] + ev.Phi_t[r], (pp[r] - pm[r]) / (2 * h), 1e-6 * (1 + std::abs(jv[r]))) << who;
    EXPECT_NEAR(-ev.gamma[r], (pp[r] - 2 * p0[r] + pm[r]) / (h * h), 2e-4 * (1 + std::abs(ev.gamma[r]))) << who;
  }
}

// Q: gravity, the gyroscopic term (against omega x (A J A^T) omega in global axes), the loads;
// its conservative part is minus the gradient of the potential along the retraction
TEST(SpatialSystem, ForcesGravityGyroscopicAndLoads) {
  std::mt19937 g(5);
  Model m = everyElement(g);
  m.spatial.loads.clear();
  const System bare(m);
  std::vector<double> q, v;
  bare.initialState(q, v);
  Evaluation ev = bare.makeEvaluation();
  bare.evaluate(0.0, q.data(), v.data(), System::kForces, ev);
  for (int b = 0; b < 3; ++b) {
    const Body3& body = m.spatial.bodies[b];
    const Mat3 A = sp::rotationMatrix(Quat(q[7 * b + 3], q[7 * b + 4], q[7 * b + 5], q[7 * b + 6]));
    const Vec3 w = A * Vec3(v[6 * b + 3], v[6 * b + 4], v[6 * b + 5]);
    const Vec3 gyro_global = -w.cross(A * body.inertia * A.transpose() * w);
    const Vec3 expect = A.transpose() * gyro_global;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(ev.Q[6 * b + k], body.mass * m.spatial.gravity[k], 1e-14);
      EXPECT_NEAR(ev.Q[6 * b + 3 + k], expect[k], 1e-12 * (1 + expect.norm()));
    }
  }
  // conservative loads only (damping off, torque off): Q . x = -dV/dh along q (+) h x, at rest
  Model c = everyElement(g);
  c.spatial.loads.erase(c.spatial.loads.begin() + 1);  // the torque (no potential)
  c.spatial.loads[1].damping = 0.0;
  c.spatial.loads[2].damping = 0.0;
  const System sys(c);
  sys.initialState(q, v);
  Evaluation e2 = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), nullptr, System::kForces, e2);
  for (int trial = 0; trial < 4; ++trial) {
    std::vector<double> x(18);
    for (double& xi : x) xi = std::uniform_real_distribution<double>(-1, 1)(g);
    const double h = 1e-5;
    const double dV = (sys.potentialEnergy(0.0, moved(sys, q, x, h).data()) -
                       sys.potentialEnergy(0.0, moved(sys, q, x, -h).data())) / (2 * h);
    double qx = 0.0;
    for (int i = 0; i < 18; ++i) qx += e2.Q[i] * x[i];
    EXPECT_NEAR(qx, -dV, 1e-6 * (1 + std::abs(dV)));
  }
  // an unset free length is the initial length: the spring starts relaxed
  EXPECT_TRUE(sys.model().spatial.loads[1].free_length.has_value());
}

// Q . v + dissipated - input = -dV/dt: every load's power counted (a torque in body axes is input)
TEST(SpatialSystem, PowerBalanceOfTheLoads) {
  std::mt19937 g(6);
  const System sys(everyElement(g));
  std::vector<double> q, v;
  sys.initialState(q, v);
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), v.data(), System::kForces, ev);
  // the body terms (gravity's power is in the potential; the gyroscopic term does no work)
  Model bare = sys.model();
  bare.spatial.loads.clear();
  const System b(bare);
  Evaluation eb = b.makeEvaluation();
  b.evaluate(0.0, q.data(), v.data(), System::kForces, eb);
  double qv = 0.0;
  for (int i = 0; i < 18; ++i) qv += (ev.Q[i] - eb.Q[i]) * v[i];
  double dissipated = 0, input = 0;
  sys.loadPower(0.0, q.data(), v.data(), dissipated, input);
  const double h = 1e-5;
  const auto V = [&](double s) {
    const System& s0 = sys;
    double e = s0.potentialEnergy(s, moved(sys, q, v, s).data());
    // minus gravity's part, which the bare system has
    e -= b.potentialEnergy(s, moved(b, q, v, s).data());
    return e;
  };
  const double dVdt = (V(h) - V(-h)) / (2 * h);
  EXPECT_NEAR(qv, -dVdt - dissipated + input, 1e-6 * (1 + std::abs(qv)));
  EXPECT_TRUE(sys.hasUncountedWork());
}

// a chain in the xy plane with every axis along z is the planar chain: the revolute's first two
// rows and the (x, y, wz) columns are the planar revolute's (x, y, phi), its other rows vanish,
// and Q's (x, y, wz) entries are the planar Q
TEST(SpatialSystem, PlanarChainReproduced) {
  const Model planar = io::makeChain(3);
  Model m;
  m.dimension = 3;
  m.spatial.gravity = Vec3(planar.gravity.x(), planar.gravity.y(), 0.0);
  std::mt19937 g(7);
  std::vector<double> qp(9), vp(9);
  for (std::size_t b = 0; b < planar.bodies.size(); ++b) {
    const Body& pb = planar.bodies[b];
    Body3 body;
    body.name = pb.name;
    body.mass = pb.mass;
    body.inertia = Vec3(0.6 * pb.inertia, 0.5 * pb.inertia, pb.inertia).asDiagonal();
    const double phi = std::uniform_real_distribution<double>(-1, 1)(g);
    const Vec2 r = pb.position + Vec2(0.1, -0.2) * static_cast<double>(b);
    body.position = Vec3(r.x(), r.y(), 0.0);
    body.orientation = sp::quatFromAxisAngle(Vec3::UnitZ(), phi);
    body.velocity = Vec3(0.3, -0.1 * static_cast<double>(b), 0.0);
    body.angular_velocity = Vec3(0.0, 0.0, 0.5 + static_cast<double>(b));
    qp[3 * b] = r.x(), qp[3 * b + 1] = r.y(), qp[3 * b + 2] = phi;
    vp[3 * b] = body.velocity.x(), vp[3 * b + 1] = body.velocity.y(), vp[3 * b + 2] = body.angular_velocity.z();
    m.spatial.bodies.push_back(body);
  }
  for (const Joint& pj : planar.joints) {
    Joint3 j;
    j.name = pj.name;
    j.type = JointType3::revolute;
    j.body_i = pj.body_i, j.body_j = pj.body_j;
    j.geometry.point_i = Vec3(pj.point_i.x(), pj.point_i.y(), 0.0);
    j.geometry.point_j = Vec3(pj.point_j.x(), pj.point_j.y(), 0.0);
    m.spatial.joints.push_back(j);
  }
  const System s3(m), s2(planar);
  std::vector<double> q, v;
  s3.initialState(q, v);
  Evaluation e3 = s3.makeEvaluation(), e2 = s2.makeEvaluation();
  s3.evaluate(0.0, q.data(), v.data(), System::kAll, e3);
  s2.evaluate(0.0, qp.data(), vp.data(), System::kAll, e2);
  for (int j = 0; j < 3; ++j) {
    for (int r = 0; r < 5; ++r) {
      const int r3 = s3.rowStart(j) + r;
      if (r < 2) {
        const int r2 = s2.rowStart(j) + r;
        EXPECT_NEAR(e3.Phi[r3], e2.Phi[r2], 1e-14);
        EXPECT_NEAR(e3.gamma[r3], e2.gamma[r2], 1e-13);
      } else {
        EXPECT_NEAR(e3.Phi[r3], 0.0, 1e-15);
        EXPECT_NEAR(e3.gamma[r3], 0.0, 1e-13);
      }
    }
    const JointEnd* a3 = s3.endsBegin(j);
    const JointEnd* a2 = s2.endsBegin(j);
    for (; a2 != s2.endsEnd(j); ++a2, ++a3)
      for (int r = 0; r < 2; ++r) {
        const double* J3 = e3.jac.data() + a3->offset + 6 * r;
        const double* J2 = e2.jac.data() + a2->offset + 3 * r;
        EXPECT_NEAR(J3[0], J2[0], 1e-15);
        EXPECT_NEAR(J3[1], J2[1], 1e-15);
        EXPECT_NEAR(J3[5], J2[2], 1e-14);
        EXPECT_NEAR(J3[2], 0.0, 1e-15);
      }
  }
  for (int b = 0; b < 3; ++b) {
    EXPECT_NEAR(e3.Q[6 * b], e2.Q[3 * b], 1e-14);
    EXPECT_NEAR(e3.Q[6 * b + 1], e2.Q[3 * b + 1], 1e-14);
    EXPECT_NEAR(e3.Q[6 * b + 5], e2.Q[3 * b + 2], 1e-14);  // no gyroscopic torque about z in plane motion
  }
  EXPECT_NEAR(s3.kineticEnergy(v.data()), s2.kineticEnergy(vp.data()), 1e-13);
  EXPECT_NEAR(s3.potentialEnergy(0.0, q.data()), s2.potentialEnergy(0.0, qp.data()), 1e-13);
}

TEST(SpatialSystem, RetractKeepsQuaternionsUnitAndSolversTakeSpatialModels) {
  std::mt19937 g(8);
  const System sys(everyElement(g));
  std::vector<double> q, v;
  sys.initialState(q, v);
  for (int k = 0; k < 1000; ++k) {
    std::vector<double> dq(18);
    for (double& d : dq) d = std::uniform_real_distribution<double>(-1, 1)(g);
    sys.retract(q.data(), dq.data());
  }
  for (int b = 0; b < 3; ++b)
    EXPECT_NEAR(Quat(q[7 * b + 3], q[7 * b + 4], q[7 * b + 5], q[7 * b + 6]).norm(), 1.0, 1e-14);
  // q-dot: r' and p (x) (0, w') / 2
  std::vector<double> qdot(21);
  sys.positionRate(q.data(), v.data(), qdot.data());
  const double h = 1e-6;
  const auto qp = moved(sys, q, v, h), qm = moved(sys, q, v, -h);
  for (int i = 0; i < 21; ++i) EXPECT_NEAR(qdot[i], (qp[i] - qm[i]) / (2 * h), 1e-8);
  // the linear solvers lay out spatial models (tests/solvers/spatial_solver_test.cpp solves them)
  for (const char* name : {"proposed", "conventional"}) {
    auto solver = makeLinearSolver(name);
    EXPECT_NO_THROW(solver->analyze(sys)) << name;
  }
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// appliedForces (Python's Simulation.apply): per body F and a torque, both in global axes, added
// to Q as F and A^T tau (the torque turned into body axes at the q evaluated), and their power
// F . r' + tau . w counted as input
TEST(SpatialSystem, AppliedForceAndTorqueInGlobalAxes) {
  std::mt19937 g(7);
  System sys(everyElement(g));
  std::vector<double> q, v;
  sys.initialState(q, v);
  for (double& x : v) x = std::uniform_real_distribution<double>(-1, 1)(g);
  Evaluation e0 = sys.makeEvaluation(), e1 = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), v.data(), System::kForces, e0);
  double d0 = 0.0, in0 = 0.0;
  sys.loadPower(0.0, q.data(), v.data(), d0, in0);
  const int b = 1;
  const Vec3 F(1.5, -2.0, 0.5), tau(0.3, 0.7, -1.1);
  double* a = sys.appliedForces() + 6 * b;
  for (int k = 0; k < 3; ++k) a[k] = F[k], a[3 + k] = tau[k];
  EXPECT_TRUE(sys.hasUncountedWork());
  sys.evaluate(0.0, q.data(), v.data(), System::kForces, e1);
  const double* p = q.data() + 7 * b + 3;
  const Mat3 A = sp::rotationMatrix(Quat(p[0], p[1], p[2], p[3]));
  ASSERT_GT((A - Mat3::Identity()).norm(), 0.1);  // a body turned: body and global axes differ
  const Vec3 tb = A.transpose() * tau;
  for (int i = 0; i < sys.nv(); ++i) {
    const int body = i / 6, k = i % 6;
    const double want = body != b ? 0.0 : k < 3 ? F[k] : tb[k - 3];
    EXPECT_NEAR(e1.Q[i] - e0.Q[i], want, 1e-14) << i;
  }
  double d1 = 0.0, in1 = 0.0;
  sys.loadPower(0.0, q.data(), v.data(), d1, in1);
  const Vec3 rd(v[6 * b], v[6 * b + 1], v[6 * b + 2]), w = A * Vec3(v[6 * b + 3], v[6 * b + 4], v[6 * b + 5]);
  EXPECT_EQ(d1, d0);
  EXPECT_NEAR(in1 - in0, F.dot(rd) + tau.dot(w), 1e-14);
}

// The loads' Jacobians of the implicit methods' Newton matrix (central differences of each load
// alone) against closed forms for a spring-damper from a ground point to a point of a turned body:
// with the point at the centre of mass and the spring stretched, K = -k u u^T - k (1 - L0 / L)
// (I - u u^T) on r and nothing on the rotation; with the point off the centre at the free length
// and at rest, K = -k g g^T and D = -c g g^T, g = (u, s x A^T u) the length's gradient in the
// tangent space (dL = u . dr + (s x A^T u) . dtheta).
TEST(SpatialSystem, LoadJacobiansAgainstClosedForms) {
  const double k = 2500.0, c = 7.0;
  for (const bool centre : {true, false}) {
    SCOPED_TRACE(centre);
    const std::string s = centre ? "[0, 0, 0]" : "[0.3, -0.2, 0.1]";
    const Model m = io::readModelString(
        "dimension: 3\nbodies:\n  - {name: b, mass: 2, inertia: [0.1, 0.2, 0.3, 0, 0, 0], position: [1.2, -0.4, 0.7], "
        "orientation: {axis: [1, 2, 3], angle: 0.8}}\n"
        "forces:\n  - {name: s, type: spring_damper, body_i: ground, point_i: [0.1, 0.2, -0.3], body_j: b, point_j: " +
            s + ", stiffness: 2500, damping: 7" + (centre ? ", free_length: 0.6" : "") + "}\n",
        "spring.yaml");
    System sys(m);
    ASSERT_EQ(sys.numLoads(), 1);
    ASSERT_EQ(sys.loadBody(0, 0), kGround);
    ASSERT_EQ(sys.loadBody(0, 1), 0);
    std::vector<double> q, v;
    sys.initialState(q, v);
    std::vector<double> K(144), D(144);
    sys.loadJacobiansSpatial(0.0, q.data(), v.data(), K.data(), D.data());
    const Mat3 A = sp::rotationMatrix(Quat(q[3], q[4], q[5], q[6]));
    const Vec3 sj = centre ? Vec3::Zero() : Vec3(0.3, -0.2, 0.1);
    const Vec3 d = Vec3(q[0], q[1], q[2]) + A * sj - Vec3(0.1, 0.2, -0.3);
    const double L = d.norm();
    const Vec3 u = d / L;
    Eigen::Matrix<double, 6, 6> Kw, Dw;
    if (centre) {
      Kw.setZero();
      Dw.setZero();
      Kw.topLeftCorner<3, 3>() = -k * u * u.transpose() - k * (1.0 - 0.6 / L) * (Mat3::Identity() - u * u.transpose());
      Dw.topLeftCorner<3, 3>() = -c * u * u.transpose();
    } else {
      Eigen::Matrix<double, 6, 1> gr;
      gr << u, sj.cross(A.transpose() * u);
      Kw = -k * gr * gr.transpose();
      Dw = -c * gr * gr.transpose();
    }
    for (int r = 0; r < 12; ++r)
      for (int col = 0; col < 12; ++col) {
        const bool on_b = r >= 6 && col >= 6;  // (body_i is the ground: its rows and columns zero)
        EXPECT_NEAR(K[12 * r + col], on_b ? Kw(r - 6, col - 6) : 0.0, 1e-7 * k) << r << " " << col;
        EXPECT_NEAR(D[12 * r + col], on_b ? Dw(r - 6, col - 6) : 0.0, 1e-7 * c) << r << " " << col;
      }
  }
}

TEST(SpatialSystem, MassProductsAndTangentDifference) {
  std::mt19937 g(9);
  const System sys(everyElement(g));
  std::vector<double> q, v;
  sys.initialState(q, v);
  const int nv = sys.nv();
  // M v against the blocks diag(m I, J) built here, and M^-1 (M v) = v
  std::vector<double> x(nv), Mx(nv), back(nv);
  for (double& d : x) d = std::uniform_real_distribution<double>(-1, 1)(g);
  sys.multiplyMass(x.data(), Mx.data());
  for (int b = 0; b < sys.numBodies(); ++b) {
    const Body3& body = sys.model().spatial.bodies[b];
    const Vec3 w(x[6 * b + 3], x[6 * b + 4], x[6 * b + 5]);
    const Vec3 Jw = body.inertia * w;
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(Mx[6 * b + k], body.mass * x[6 * b + k]);
      EXPECT_NEAR(Mx[6 * b + 3 + k], Jw[k], 1e-14 * (1 + std::abs(Jw[k])));
      EXPECT_DOUBLE_EQ(sys.massDiag()[6 * b + k], body.mass);
      EXPECT_DOUBLE_EQ(sys.massDiag()[6 * b + 3 + k], body.inertia(k, k));
    }
  }
  sys.multiplyMassInverse(Mx.data(), back.data());
  for (int i = 0; i < nv; ++i) EXPECT_NEAR(back[i], x[i], 1e-12) << i;
  // positionDifference inverts the retraction: q0 (+) dq = q  <=>  q - q0 = dq (angles below pi)
  std::vector<double> q1 = q, d(nv);
  sys.retract(q1.data(), x.data());
  sys.positionDifference(q1.data(), q.data(), d.data());
  for (int i = 0; i < nv; ++i) EXPECT_NEAR(d[i], x[i], 1e-12) << i;
  // the same rotation from the other quaternion sign
  std::vector<double> q2 = q1;
  for (int b = 0; b < sys.numBodies(); ++b)
    for (int k = 3; k < 7; ++k) q2[7 * b + k] = -q2[7 * b + k];
  sys.positionDifference(q2.data(), q.data(), d.data());
  for (int i = 0; i < nv; ++i) EXPECT_NEAR(d[i], x[i], 1e-12) << i;
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// Threads in the spatial evaluation: a 700-link chain (more joints than the parallel threshold)
// with loads of every one-body and two-body type on scattered bodies, evaluated on one thread,
// on two split by index, and on two by the groups of a partition: the same bits
TEST(SpatialSystem, TwoThreadsEvaluateTheBitsOfOne) {
  std::mt19937 g(31);
  Model m = io::makeSpatialChain(700, Vec3(0.2, -0.4, 1.0));
  const Model every = everyElement(g);
  for (int k = 1; k + 1 < 700; k += 13)
    for (const Load3& proto : every.spatial.loads) {
      Load3 l = proto;
      l.name = proto.name + "_" + std::to_string(k);
      if (l.type == LoadType3::rotational_spring_damper) {
        l.joint = k;  // joint k joins bodies k - 1 and k
        l.body = k - 1;
        l.body_j = k;
      } else {
        l.body = k;
        if (l.type == LoadType3::spring_damper) l.body_j = (k * 7) % 700;
      }
      m.spatial.loads.push_back(l);
    }
  System serial(m), split(m), grouped(m);
  split.setThreads(2);
  std::vector<int> group(700);
  for (int b = 0; b < 700; ++b) group[b] = (b * 7919) % 5;
  grouped.setThreads(2, group);
  std::vector<double> q, v;
  serial.initialState(q, v);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> dq(serial.nv());
  for (double& x : dq) x = 0.3 * u(g);
  serial.retract(q.data(), dq.data());
  for (double& x : v) x = 2.0 * u(g);
  Evaluation a = serial.makeEvaluation(), b = split.makeEvaluation(), c = grouped.makeEvaluation();
  serial.evaluate(0.3, q.data(), v.data(), System::kAll, a);
  split.evaluate(0.3, q.data(), v.data(), System::kAll, b);
  grouped.evaluate(0.3, q.data(), v.data(), System::kAll, c);
  double qmax = 0.0;
  for (double x : a.Q) qmax = std::max(qmax, std::abs(x));
  EXPECT_GT(qmax, 1.0);  // the loads are there
  for (const Evaluation* e : {&b, &c}) {
    EXPECT_EQ(a.Phi, e->Phi);
    EXPECT_EQ(a.Phi_t, e->Phi_t);
    EXPECT_EQ(a.jac, e->jac);
    EXPECT_EQ(a.gamma, e->gamma);
    EXPECT_EQ(a.Q, e->Q);
    EXPECT_EQ(a.Qload, e->Qload);
  }
}

}  // namespace
}  // namespace skymbd
