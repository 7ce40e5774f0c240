// Spatial models (issue 14) simulated end to end: the planar reference answers reproduced by
// the spatial formulation, in the plane z = 0 and in a tilted one, and a heavy symmetric top
// against its conservation laws and the closed-form bounds of its nutation.
//
// chain7: tests/reference/data/chain7.csv (independent, relative coordinates; usable to 1e-9 in
// positions and angles, 1e-8 in velocities over the whole 5 s, and in accelerations to 1e-8 up
// to 2.9 s: chain7.meta.json). The spatial chain is the planar one: each link a rod of 1 kg and
// 1 m with J_zz = 1/12 (the planar inertia) about its revolute axis.
#include <gtest/gtest.h>

#include "analysis/simulation.hpp"
#include "elements/spatial/frame.hpp"
#include "io/model_io.hpp"
#include "solvers/linear_solver.hpp"
#include "test_models.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace skymbd {
namespace {

namespace sp = elements::spatial;

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (std::size_t c = 0; c < header.size(); ++c)
      if (header[c] == name) return static_cast<int>(c);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Table readCsv(const std::string& path) {
  Table t;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) t.header.push_back(h);
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ls(line);
    for (std::string v; std::getline(ls, v, ',');) r.push_back(std::strtod(v.c_str(), nullptr));
    t.rows.push_back(std::move(r));
  }
  return t;
}

// the reported states of a run: t, q (nq), qd and qdd (nv) per report
struct Trajectory {
  std::vector<double> t;
  std::vector<std::vector<double>> q, qd, qdd;
  SimulationResult result;
};

Trajectory simulate(const Model& m, const std::string& solver_name, double tol, double t_end, double report_step,
             const std::string& integrator = "rkf45") {
  System sys(m);
  auto solver = makeLinearSolver(solver_name);
  solver->analyze(sys);
  SimulationOptions o;
  o.t_end = t_end;
  o.report_step = report_step;
  o.tol = tol;
  o.nr_tol = tol;
  o.integrator = integrator;
  Simulation sim(sys, *solver, o);
  Trajectory r;
  r.result = sim.run([&](double t, const double* q, const double* qd, const double* qdd, const double*) {
    r.t.push_back(t);
    r.q.emplace_back(q, q + sys.nq());
    r.qd.emplace_back(qd, qd + sys.nv());
    r.qdd.emplace_back(qdd, qdd + sys.nv());
    return true;
  });
  return r;
}

// the spatial chain7 of the reference, its plane turned by R (R = I: the plane z = 0): every
// position, orientation, global joint point and axis, and gravity, turned
Model chain7(const Mat3& R) {
  Model m = io::makeSpatialChain(7, Vec3::UnitZ());
  const Quat pr = sp::quatFromRotationMatrix(R);
  SpatialModel& s = m.spatial;
  s.gravity = R * Vec3(0.0, -9.81, 0.0);
  for (Body3& b : s.bodies) {
    b.inertia = Mat3::Zero();
    b.inertia.diagonal() << 1e-3, 1.0 / 12.0, 1.0 / 12.0;  // J_zz = J_yy = m L^2 / 12 (the planar chain7)
    b.position = R * b.position;
    b.orientation = sp::quatProduct(pr, b.orientation);
  }
  for (Joint3& j : s.joints)
    if (j.body_i == kGround) {
      JointGeometry3& g = j.geometry;
      g.point_i = R * g.point_i;
      g.axis_i = R * g.axis_i;
      g.ref_i = R * g.ref_i;
    }
  m.settings.t_end = 5.0;
  return m;
}

// The reference's columns of link k (x, y, phi, vx, vy, w, ax, ay, alpha) from the spatial state,
// turned back by R^T; the out-of-plane parts (z, the in-plane components of w and alpha, the turn
// of the body z axis away from R z) into off_plane
void planarColumns(const Mat3& R, const double* q, const double* qd, const double* qdd, int k, double phi_prev,
                   double out[9], double& off_plane) {
  const double* x = q + 7 * k;
  const double* v = qd + 6 * k;
  const double* a = qdd + 6 * k;
  const Mat3 A = R.transpose() * sp::rotationMatrix(Quat(x[3], x[4], x[5], x[6]));  // body -> the plane's axes
  const Vec3 r = R.transpose() * Vec3(x[0], x[1], x[2]), rd = R.transpose() * Vec3(v[0], v[1], v[2]),
             rdd = R.transpose() * Vec3(a[0], a[1], a[2]);
  const Vec3 w = A * Vec3(v[3], v[4], v[5]), alpha = A * Vec3(a[3], a[4], a[5]);
  double phi = std::atan2(A(1, 0), A(0, 0));  // the turn of body x in the plane
  phi += 2.0 * std::numbers::pi * std::round((phi_prev - phi) / (2.0 * std::numbers::pi));
  const double vals[9] = {r.x(), r.y(), phi, rd.x(), rd.y(), w.z(), rdd.x(), rdd.y(), alpha.z()};
  std::copy(vals, vals + 9, out);
  for (const double d : {r.z(), rd.z(), rdd.z(), w.x(), w.y(), alpha.x(), alpha.y(), A(2, 0), A(2, 1), 1.0 - A(2, 2)})
    off_plane = std::max(off_plane, std::abs(d));
}

// max differences from the reference: positions and angles, velocities, accelerations up to
// t_acc and after
struct Differences {
  double pos = 0.0, vel = 0.0, acc = 0.0, acc_late = 0.0, off_plane = 0.0;
  int rows = 0;
};

Differences againstChain7Reference(const Mat3& R, const std::string& solver, double t_end = 5.0) {
  const Table ref = readCsv(std::string(SKYMBD_REFERENCE_DIR) + "/chain7.csv");
  const Trajectory run = simulate(chain7(R), solver, 1e-10, t_end, 0.05);
  EXPECT_TRUE(run.result.ok) << run.result.error;
  EXPECT_EQ(run.t.size(), static_cast<std::size_t>(std::lround(t_end / 0.05)) + 1);
  Differences d;
  std::vector<double> phi_prev(7, 0.0);
  for (std::size_t i = 0; i < std::min(run.t.size(), ref.rows.size()); ++i) {
    EXPECT_NEAR(run.t[i], ref.rows[i][0], 1e-12);
    for (int k = 0; k < 7; ++k) {
      double c[9];
      planarColumns(R, run.q[i].data(), run.qd[i].data(), run.qdd[i].data(), k, phi_prev[k], c, d.off_plane);
      phi_prev[k] = c[2];
      const std::string link = "link" + std::to_string(k + 1);
      static const char* names[9] = {"x", "y", "phi", "vx", "vy", "w", "ax", "ay", "alpha"};
      for (int n = 0; n < 9; ++n) {
        const double e = std::abs(c[n] - ref.rows[i][ref.column(link + "." + names[n])]);
        if (n < 3) d.pos = std::max(d.pos, e);
        else if (n < 6) d.vel = std::max(d.vel, e);
        else if (run.t[i] <= 2.9 + 1e-9) d.acc = std::max(d.acc, e);
        else d.acc_late = std::max(d.acc_late, e);
      }
    }
    ++d.rows;
  }
  return d;
}

TEST(SpatialReference, Chain7InThePlaneMatchesThePlanarReference) {
  // the conventional solver (a dense LU of the 77 x 77 augmented matrix: 20 s for the 5 s here)
  // over the first second
  for (const char* solver : {"proposed", "conventional"}) {
    SCOPED_TRACE(solver);
    const bool dense = std::string(solver) == "conventional";
    const Differences d = againstChain7Reference(Mat3::Identity(), solver, dense ? 1.0 : 5.0);
    EXPECT_EQ(d.rows, dense ? 21 : 101);
    EXPECT_LT(d.pos, 1e-8);
    EXPECT_LT(d.vel, 1e-8);
    EXPECT_LT(d.acc, 1e-8);
    EXPECT_LT(d.acc_late, 1e-6);  // beyond the reference's own 1e-8 window
    EXPECT_LT(d.off_plane, 1e-12);
    std::printf("chain7 (%s) in the plane z = 0: positions and angles %.3g, velocities %.3g, accelerations %.3g "
                "(to 2.9 s), %.3g (after); out of the plane %.3g\n",
                solver, d.pos, d.vel, d.acc, d.acc_late, d.off_plane);
  }
}

TEST(SpatialReference, Chain7InATiltedPlaneMatchesTheTurnedReference) {
  // every axis along n = R z, n = (1, 2, 3) / |(1, 2, 3)| turned about by 0.4 rad more
  const Vec3 n = Vec3(1.0, 2.0, 3.0).normalized();
  const Mat3 R = (Eigen::AngleAxisd(0.4, n) * Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), n)).toRotationMatrix();
  ASSERT_LT((R * Vec3::UnitZ() - n).norm(), 1e-15);
  const Differences d = againstChain7Reference(R, "proposed");
  EXPECT_EQ(d.rows, 101);
  EXPECT_LT(d.pos, 1e-8);
  EXPECT_LT(d.vel, 1e-8);
  EXPECT_LT(d.acc, 1e-8);
  EXPECT_LT(d.acc_late, 1e-6);
  EXPECT_LT(d.off_plane, 1e-9);
  std::printf("chain7 in the plane normal to (1, 2, 3): positions and angles %.3g, velocities %.3g, accelerations "
              "%.3g (to 2.9 s), %.3g (after); out of the plane %.3g\n",
              d.pos, d.vel, d.acc, d.acc_late, d.off_plane);
}

TEST(SpatialReference, LooseToleranceFailsTheComparison) {
  // the comparison sees an integration error: at tol 1e-5 the chain is far outside 1e-8
  const Table ref = readCsv(std::string(SKYMBD_REFERENCE_DIR) + "/chain7.csv");
  const Trajectory run = simulate(chain7(Mat3::Identity()), "proposed", 1e-5, 5.0, 0.05);
  ASSERT_TRUE(run.result.ok) << run.result.error;
  double worst = 0.0, off = 0.0, c[9];
  for (std::size_t i = 0; i < run.t.size(); ++i) {
    planarColumns(Mat3::Identity(), run.q[i].data(), run.qd[i].data(), run.qdd[i].data(), 6, 0.0, c, off);
    worst = std::max(worst, std::abs(c[0] - ref.rows[i][ref.column("link7.x")]));
  }
  EXPECT_GT(worst, 1e-6);
}

// ---- the heavy symmetric top --------------------------------------------------------------------

// A top of mass m on a spherical joint at the origin, its centre l along its symmetry axis k
// (body z), moments I1 = I2 (transverse, about the centre) and I3; gravity -g y (y up). Lagrange's
// top: the energy E, the vertical angular momentum L_y about the fixed point and the spin L_3 =
// I3 w3 are conserved, and u = cos(theta) = k . y moves between two roots of
// f(u) = (alpha - beta u)(1 - u^2) - (b - a u)^2 (Goldstein, Classical Mechanics, 5.7), with
// I1' = I1 + m l^2, a = L_3 / I1', b = L_y / I1', alpha = (2 E - L_3^2 / I3 ... ) / I1' and
// beta = 2 m g l / I1' (the potential m g l u).
struct Top {
  double m = 2.0, l = 0.3, I1 = 0.02, I3 = 0.03, g = 9.81;
  double theta0 = 0.5, spin = 40.0, precession = 1.0;  // initial tilt, w3, rate about y
};

Model topModel(const Top& tp) {
  Model m;
  m.dimension = 3;
  m.name = "heavy_top";
  SpatialModel& s = m.spatial;
  s.gravity = Vec3(0.0, -tp.g, 0.0);
  // body axes: k = body z tilted by theta0 from y towards x
  const Mat3 A = Eigen::AngleAxisd(-tp.theta0, Vec3::UnitZ()).toRotationMatrix() *
                 Eigen::AngleAxisd(-std::numbers::pi / 2, Vec3::UnitX()).toRotationMatrix();
  const Vec3 k = A.col(2);
  Body3 b;
  b.name = "top";
  b.mass = tp.m;
  b.inertia = Vec3(tp.I1, tp.I1, tp.I3).asDiagonal();
  b.position = tp.l * k;
  b.orientation = sp::quatFromRotationMatrix(A);
  b.angular_velocity = tp.spin * k + tp.precession * Vec3::UnitY();
  b.velocity = b.angular_velocity.cross(b.position);
  s.bodies.push_back(b);
  Joint3 j;
  j.name = "pivot";
  j.type = JointType3::spherical;
  j.body_i = kGround;
  j.body_j = 0;
  j.geometry.point_i = Vec3::Zero();
  j.geometry.point_j = Vec3(0.0, 0.0, -tp.l);
  s.joints.push_back(j);
  return m;
}

struct TopInvariants {
  double E, Ly, L3, u;
};

TopInvariants invariants(const Top& tp, const double* q, const double* qd) {
  const Mat3 A = sp::rotationMatrix(Quat(q[3], q[4], q[5], q[6]));
  const Vec3 r(q[0], q[1], q[2]), v(qd[0], qd[1], qd[2]), wb(qd[3], qd[4], qd[5]);
  const Vec3 Jwb(tp.I1 * wb.x(), tp.I1 * wb.y(), tp.I3 * wb.z());
  TopInvariants inv;
  inv.E = 0.5 * tp.m * v.squaredNorm() + 0.5 * wb.dot(Jwb) + tp.m * tp.g * r.y();
  const Vec3 L = A * Jwb + tp.m * r.cross(v);  // about the fixed point
  inv.Ly = L.y();
  inv.L3 = tp.I3 * wb.z();
  inv.u = A.col(2).y();
  return inv;
}

TEST(SpatialTop, ConservesEnergyVerticalMomentumAndSpinAndNutatesBetweenTheClosedFormBounds) {
  const Top tp;
  const Trajectory run = simulate(topModel(tp), "proposed", 1e-11, 10.0, 1e-3);
  ASSERT_TRUE(run.result.ok) << run.result.error;
  ASSERT_EQ(run.t.size(), 10001u);
  const TopInvariants c0 = invariants(tp, run.q[0].data(), run.qd[0].data());
  double dE = 0.0, dLy = 0.0, dL3 = 0.0, umin = 1.0, umax = -1.0, qnorm = 0.0;
  for (std::size_t i = 0; i < run.t.size(); ++i) {
    const TopInvariants c = invariants(tp, run.q[i].data(), run.qd[i].data());
    dE = std::max(dE, std::abs(c.E - c0.E));
    dLy = std::max(dLy, std::abs(c.Ly - c0.Ly));
    dL3 = std::max(dL3, std::abs(c.L3 - c0.L3));
    umin = std::min(umin, c.u);
    umax = std::max(umax, c.u);
    qnorm = std::max(qnorm, std::abs(Quat(run.q[i][3], run.q[i][4], run.q[i][5], run.q[i][6]).norm() - 1.0));
  }
  // relative to the sizes of the quantities: the energy to its kinetic part, the momenta to |L3|
  const double Escale = 0.5 * tp.I3 * tp.spin * tp.spin, Lscale = std::abs(c0.L3);
  EXPECT_LT(dE / Escale, 1e-9);
  EXPECT_LT(dLy / Lscale, 1e-9);
  EXPECT_LT(dL3 / Lscale, 1e-9);
  EXPECT_LT(qnorm, 1e-14);
  // the turning points: the roots of f in [-1, 1] around u0 (f(u0) >= 0), by bisection
  const double I1p = tp.I1 + tp.m * tp.l * tp.l;
  const double a = c0.L3 / I1p, b = c0.Ly / I1p, beta = 2.0 * tp.m * tp.g * tp.l / I1p;
  const double alpha = (2.0 * c0.E - c0.L3 * c0.L3 / tp.I3) / I1p;  // 2 E' / I1' with E' the energy without the spin's
  const auto f = [&](double u) { return (alpha - beta * u) * (1.0 - u * u) - (b - a * u) * (b - a * u); };
  // the roots of f in [-1, 1] by a scan and bisection; the motion is the interval between two
  // neighbouring roots where f > 0 that has u0 at an end (the top starts with theta' = 0: w = w3 k
  // + p y has no component along the nodal line y x k) or inside
  std::vector<double> roots;
  const int kScan = 20000;
  for (int i = 0; i < kScan; ++i) {
    double x0 = -1.0 + 2.0 * i / kScan, x1 = -1.0 + 2.0 * (i + 1) / kScan;
    if ((f(x0) > 0) == (f(x1) > 0)) continue;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (x0 + x1);
      ((f(mid) > 0) == (f(x0) > 0) ? x0 : x1) = mid;
    }
    roots.push_back(0.5 * (x0 + x1));
  }
  const double u0 = c0.u;
  double lo = 0.0, hi = 0.0;
  bool found = false;
  for (std::size_t r = 0; r + 1 < roots.size() && !found; ++r)
    if (f(0.5 * (roots[r] + roots[r + 1])) > 0 && u0 > roots[r] - 1e-6 && u0 < roots[r + 1] + 1e-6)
      lo = roots[r], hi = roots[r + 1], found = true;
  ASSERT_TRUE(found) << "u0 = " << u0 << ", " << roots.size() << " roots";
  EXPECT_GT(hi - lo, 1e-3);  // a nutation to be seen
  std::printf("heavy top over 10 s: |dE|/E %.3g, |dLy|/L3 %.3g, |dL3|/L3 %.3g; cos(theta) in [%.12f, %.12f], "
              "closed form [%.12f, %.12f]\n",
              dE / Escale, dLy / Lscale, dL3 / Lscale, umin, umax, lo, hi);
  // sampled every 1 ms: the extremes within the sampling's reach of the bounds, never beyond them
  EXPECT_GT(umin, lo - 1e-9);
  EXPECT_LT(umax, hi + 1e-9);
  EXPECT_NEAR(umin, lo, 1e-5);
  EXPECT_NEAR(umax, hi, 1e-5);
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// A chain of thin rods (J_xx = 5e-5 kg m^2, spin about each rod's axis held by its revolute
// joints) at tol 1e-12: the acceleration analysis' refinement of spatial solves keeps the
// rounding of the spin accelerations below what the error test sees. Without it the steps
// collapsed from the first one (1.8 million steps for 1.5e-4 s).
TEST(SpatialReference, ThinRodsRunAtTightTolerances) {
  const Model m = io::readModelFile(std::string(SKYMBD_SOURCE_DIR) + "/examples/spatial/spatial_chain7_revolute.yaml");
  const Trajectory run = simulate(m, "proposed", 1e-12, 0.5, 0.05);
  ASSERT_TRUE(run.result.ok) << run.result.error;
  EXPECT_EQ(run.t.size(), 11u);
  EXPECT_LT(run.result.stats.rejected, 10);
  EXPECT_LT(run.result.stats.steps, 20000);
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// the tilted plane of Chain7InATiltedPlaneMatchesTheTurnedReference
Mat3 tiltedPlane() {
  const Vec3 n = Vec3(1.0, 2.0, 3.0).normalized();
  return (Eigen::AngleAxisd(0.4, n) * Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), n)).toRotationMatrix();
}

// the tilted chain7 with a rotational spring-damper of k = 1e5 N m/rad, c = 1 N m s/rad at
// every joint: the stiff model of issue 10, spatial
Model stiffTiltedChain7() {
  Model m = chain7(tiltedPlane());
  fixtures::addRotationalSpringDampers(m, 1e5, 1.0);
  return m;
}

// the largest distance of a run's centres of mass from another's, report by report
double positionDifference(const Trajectory& a, const Trajectory& b) {
  double worst = 0.0;
  EXPECT_EQ(a.t.size(), b.t.size());
  for (std::size_t i = 0; i < std::min(a.t.size(), b.t.size()); ++i)
    for (std::size_t k = 0; k < a.q[i].size() / 7; ++k)
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a.q[i][7 * k + c] - b.q[i][7 * k + c]));
  return worst;
}

// Generalized-alpha on a spatial model (Lie group form: each step's displacement moves q along
// System::retract; the Newton matrix [M + E, Phi_q^T; Phi_q, 0]): the tilted chain7 converges to
// the reference at the method's second order, with unit quaternions at every report
TEST(SpatialGeneralizedAlpha, Chain7ConvergesAtSecondOrderToTheReference) {
  const Mat3 R = tiltedPlane();
  const Table ref = readCsv(std::string(SKYMBD_REFERENCE_DIR) + "/chain7.csv");
  double err[2] = {0.0, 0.0};
  long steps[2] = {0, 0};
  const double tols[2] = {1e-6, 1e-8};
  for (int run_k = 0; run_k < 2; ++run_k) {
    const Trajectory run = simulate(chain7(R), "proposed", tols[run_k], 1.0, 0.05, "genalpha");
    ASSERT_TRUE(run.result.ok) << run.result.error;
    EXPECT_EQ(run.result.integrator, "genalpha");
    EXPECT_EQ(run.result.stats.failed, 0);
    EXPECT_LT(run.result.max_position_residual, 1e-9);
    steps[run_k] = run.result.stats.steps;
    double off = 0.0, c[9];
    std::vector<double> phi_prev(7, 0.0);
    for (std::size_t i = 0; i < run.t.size(); ++i)
      for (int k = 0; k < 7; ++k) {
        const double* p = run.q[i].data() + 7 * k + 3;
        EXPECT_NEAR(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]), 1.0, 1e-14);
        planarColumns(R, run.q[i].data(), run.qd[i].data(), run.qdd[i].data(), k, phi_prev[k], c, off);
        phi_prev[k] = c[2];
        const std::string link = "link" + std::to_string(k + 1);
        for (int n = 0; n < 2; ++n)
          err[run_k] = std::max(err[run_k], std::abs(c[n] - ref.rows[i][ref.column(link + (n == 0 ? ".x" : ".y"))]));
      }
    EXPECT_LT(off, 1e-8);  // it stays in its plane
  }
  const double order = std::log(err[0] / err[1]) / std::log(static_cast<double>(steps[1]) / static_cast<double>(steps[0]));
  std::printf("genalpha on the tilted spatial chain7 over 1 s: %ld steps, error %.3g; %ld steps, %.3g: order %.2f\n",
              steps[0], err[0], steps[1], err[1], order);
  EXPECT_GT(order, 1.6);
  EXPECT_LT(order, 2.6);
  EXPECT_LT(err[1], 1e-4);
  EXPECT_GT(steps[1], steps[0]);
}

// The stiff model of issue 10, spatial: the tilted chain7 with a rotational spring-damper of
// k = 1e5 N m/rad and c = 1 N m s/rad at every joint. Generalized-alpha steps over the fast
// mode that rkf45 must resolve: a tenth of rkf45's steps or fewer at the same tolerance, with
// no failed Newton iteration (the loads' Jacobians in its matrix: without them the iteration
// diverges at these steps), and its error shrinks with its tolerance
TEST(SpatialGeneralizedAlpha, StiffJointSpringsTakeLargeSteps) {
  const Model m = stiffTiltedChain7();
  const Trajectory tight = simulate(m, "proposed", 1e-10, 0.2, 0.01, "rkf45");
  const Trajectory rk = simulate(m, "proposed", 1e-4, 0.2, 0.01, "rkf45");
  const Trajectory ga = simulate(m, "proposed", 1e-4, 0.2, 0.01, "genalpha");
  const Trajectory ga_tight = simulate(m, "proposed", 1e-8, 0.2, 0.01, "genalpha");
  for (const Trajectory* r : {&tight, &rk, &ga, &ga_tight}) ASSERT_TRUE(r->result.ok) << r->result.error;
  EXPECT_EQ(ga.result.stats.failed, 0);
  EXPECT_EQ(ga_tight.result.stats.failed, 0);
  EXPECT_LE(10 * ga.result.stats.steps, rk.result.stats.steps);
  const double e = positionDifference(ga, tight), e_tight = positionDifference(ga_tight, tight);
  std::printf("stiff spatial chain7, 0.2 s: rkf45 %ld steps, genalpha %ld (%ld Newton matrices), error %.3g; at tol "
              "1e-8 %ld steps, error %.3g\n",
              rk.result.stats.steps, ga.result.stats.steps, ga.result.stats.newton_setups, e,
              ga_tight.result.stats.steps, e_tight);
  EXPECT_LT(e, 1e-2);
  EXPECT_LT(e_tight, e / 10.0);
  EXPECT_LT(ga.result.max_position_residual, 1e-9);
}

// BDF (CVODE) on a spatial model: its Newton matrix is generalized-alpha's [M + E, Phi_q^T;
// Phi_q, 0] with the quaternions' kinematics around it (Simulation::spatialNewtonSolve). On the
// stiff tilted chain7 it takes a fraction of rkf45's steps at the same tolerance, its error
// against a tight rkf45 run shrinks with its tolerance, the chain stays in its plane and on the
// manifold (unit quaternions); on the plain tilted chain7 it matches the independent reference
TEST(SpatialBdf, StiffJointSpringsAndTheTiltedChain) {
  const Model m = stiffTiltedChain7();
  const Trajectory tight = simulate(m, "proposed", 1e-10, 0.2, 0.01, "rkf45");
  const Trajectory rk = simulate(m, "proposed", 1e-4, 0.2, 0.01, "rkf45");
  const Trajectory bdf = simulate(m, "proposed", 1e-4, 0.2, 0.01, "bdf");
  const Trajectory bdf_tight = simulate(m, "proposed", 1e-7, 0.2, 0.01, "bdf");
  for (const Trajectory* r : {&tight, &rk, &bdf, &bdf_tight}) ASSERT_TRUE(r->result.ok) << r->result.error;
  EXPECT_EQ(bdf.result.integrator, "bdf");
  const double e = positionDifference(bdf, tight), e_tight = positionDifference(bdf_tight, tight);
  std::printf("stiff spatial chain7, 0.2 s: rkf45 %ld steps, bdf %ld (%ld Newton matrices, %ld failed), error %.3g; "
              "at tol 1e-7 %ld steps, error %.3g\n",
              rk.result.stats.steps, bdf.result.stats.steps, bdf.result.stats.newton_setups, bdf.result.stats.failed, e,
              bdf_tight.result.stats.steps, e_tight);
  EXPECT_LE(2 * bdf.result.stats.steps, rk.result.stats.steps);
  EXPECT_EQ(bdf.result.stats.failed, 0);
  EXPECT_LT(e, 1e-2);
  EXPECT_LT(e_tight, e / 10.0);
  for (const Trajectory* r : {&bdf, &bdf_tight}) {
    EXPECT_LT(r->result.max_position_residual, 1e-9);
    for (const std::vector<double>& q : r->q)
      for (std::size_t k = 0; k < q.size() / 7; ++k) {
        const double* p = q.data() + 7 * k + 3;
        EXPECT_NEAR(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3]), 1.0, 1e-14);
      }
  }
  // the plain chain against the independent reference (relative joint angles, SciPy)
  const Mat3 R = tiltedPlane();
  const Table ref = readCsv(std::string(SKYMBD_REFERENCE_DIR) + "/chain7.csv");
  const Trajectory run = simulate(chain7(R), "proposed", 1e-8, 1.0, 0.05, "bdf");
  ASSERT_TRUE(run.result.ok) << run.result.error;
  double err = 0.0, off = 0.0, c[9];
  std::vector<double> phi_prev(7, 0.0);
  ASSERT_LE(run.t.size(), ref.rows.size());
  for (std::size_t i = 0; i < run.t.size(); ++i)
    for (int k = 0; k < 7; ++k) {
      ASSERT_NEAR(ref.rows[i][0], run.t[i], 1e-12);
      planarColumns(R, run.q[i].data(), run.qd[i].data(), run.qdd[i].data(), k, phi_prev[k], c, off);
      phi_prev[k] = c[2];
      const std::string link = "link" + std::to_string(k + 1);
      for (int n = 0; n < 2; ++n)
        err = std::max(err, std::abs(c[n] - ref.rows[i][ref.column(link + (n == 0 ? ".x" : ".y"))]));
    }
  std::printf("bdf on the tilted spatial chain7 over 1 s at tol 1e-8: %ld steps, error %.3g\n", run.result.stats.steps, err);
  EXPECT_LT(off, 1e-8);
  EXPECT_LT(err, 1e-4);
}

// The same in three dimensions: the heavy top (spinning at 40 rad/s about its tilted axis and
// precessing, so its rotations do not commute) on fixed steps of h, 2 h and 4 h, reported
// between steps (every 0.0125 s against steps of 2e-3 s and less): the centre's error against a
// tight rkf45 run falls fourfold with each halving of h, and the quaternion stays unit
TEST(SpatialGeneralizedAlpha, HeavyTopOnFixedStepsConvergesAtSecondOrder) {
  const Top tp;
  const Model m = topModel(tp);
  const Trajectory ref = simulate(m, "proposed", 1e-12, 0.5, 0.0125);
  ASSERT_TRUE(ref.result.ok) << ref.result.error;
  double err[3] = {0.0, 0.0, 0.0};
  const double steps[3] = {2e-3, 1e-3, 5e-4};
  for (int k = 0; k < 3; ++k) {
    System sys(m);
    auto solver = makeLinearSolver("proposed");
    solver->analyze(sys);
    SimulationOptions o;
    o.t_end = 0.5;
    o.report_step = 0.0125;
    o.nr_tol = 1e-12;
    o.integrator = "genalpha";
    o.fixed_step = steps[k];
    Simulation sim(sys, *solver, o);
    std::size_t i = 0;
    const SimulationResult r = sim.run([&](double t, const double* q, const double*, const double*, const double*) {
      EXPECT_NEAR(t, ref.t[i], 1e-12);
      EXPECT_NEAR(std::sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]), 1.0, 1e-14);
      for (int c = 0; c < 3; ++c) err[k] = std::max(err[k], std::abs(q[c] - ref.q[i][c]));
      ++i;
      return true;
    });
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(i, ref.t.size());
  }
  std::printf("genalpha on the heavy top, fixed steps 2e-3, 1e-3, 5e-4 s: errors %.3g, %.3g, %.3g\n", err[0], err[1],
              err[2]);
  for (int k = 0; k < 2; ++k) {
    const double order = std::log2(err[k] / err[k + 1]);
    EXPECT_GT(order, 1.7) << k;
    EXPECT_LT(order, 2.4) << k;
  }
  EXPECT_LT(err[2], 1e-4);
}

// BDF on the heavy top: the quaternions' kinematics of its Newton solve where the rotations do
// not commute; its error against a tight rkf45 run falls with its tolerance, the quaternion unit
TEST(SpatialBdf, HeavyTopFollowsATightRun) {
  const Top tp;
  const Model m = topModel(tp);
  const Trajectory ref = simulate(m, "proposed", 1e-12, 0.5, 0.0125);
  ASSERT_TRUE(ref.result.ok) << ref.result.error;
  double err[2] = {0.0, 0.0};
  const double tols[2] = {1e-6, 1e-9};
  for (int k = 0; k < 2; ++k) {
    const Trajectory r = simulate(m, "proposed", tols[k], 0.5, 0.0125, "bdf");
    ASSERT_TRUE(r.result.ok) << r.result.error;
    ASSERT_EQ(r.t.size(), ref.t.size());
    for (std::size_t i = 0; i < r.t.size(); ++i) {
      const double* q = r.q[i].data();
      EXPECT_NEAR(std::sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]), 1.0, 1e-14);
      for (int c = 0; c < 3; ++c) err[k] = std::max(err[k], std::abs(q[c] - ref.q[i][c]));
    }
    std::printf("bdf on the heavy top at tol %g: %ld steps, %ld Newton matrices, %ld failed, error %.3g\n", tols[k],
                r.result.stats.steps, r.result.stats.newton_setups, r.result.stats.failed, err[k]);
  }
  EXPECT_LT(err[0], 1e-3);
  EXPECT_LT(err[1], err[0] / 30.0);
}

}  // namespace
}  // namespace skymbd
