// The new elements against answers worked out independently inside the test: a gear pair in
// closed form, a pendulum on a rotational spring at rest where the spring balances gravity, a
// driven crank-rocker whose driver torque is the reduced one-coordinate equation's, a
// slider-crank with a spring-damper conserving kinetic + potential + dissipated, a pendulum in a
// frictionless slot keeping its centre of mass's horizontal position, and reactions that satisfy
// Newton-Euler body by body.
#include "analysis/reactions.hpp"
#include "analysis/simulation.hpp"
#include "analysis/statics.hpp"
#include "io/model_io.hpp"
#include "test_models.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace {

using namespace skymbd;
using fixtures::joint;
using fixtures::rod;

constexpr double kPi = std::numbers::pi;

struct Trace {
  std::vector<double> t;
  std::vector<std::vector<double>> q, qd, qdd, extra;
  SimulationResult result;
};

// a run with reactions and the energy balance per report: extra = reactions, then kinetic,
// potential, dissipated, input
Trace simulate(const Model& m, double t_end, double report_step, double tol = 1e-9) {
  System sys(m);
  auto solver = makeLinearSolver("proposed");
  solver->analyze(sys);
  SimulationOptions o;
  o.tol = tol;
  o.nr_tol = tol;
  o.t_end = t_end;
  o.report_step = report_step;
  o.track_energy = true;
  Simulation sim(sys, *solver, o);
  Trace r;
  const int nq = sys.nq();
  const std::size_t nr = reactionColumns(m).size();
  r.result = sim.run([&](double t, const double* q, const double* qd, const double* qdd, const double* lambda) {
    r.t.push_back(t);
    r.q.emplace_back(q, q + nq);
    r.qd.emplace_back(qd, qd + nq);
    r.qdd.emplace_back(qdd, qdd + nq);
    std::vector<double> e(nr + 4);
    computeReactions(sys, sim.analyzer().evaluation(), q, lambda, e.data());
    e[nr] = sys.kineticEnergy(qd);
    e[nr + 1] = sys.potentialEnergy(t, q);
    e[nr + 2] = sim.dissipatedEnergy();
    e[nr + 3] = sim.inputEnergy();
    r.extra.push_back(e);
    return true;
  });
  return r;
}

Body disc(const char* name, double m, double r, Vec2 at) {
  Body b;
  b.name = name;
  b.mass = m;
  b.inertia = 0.5 * m * r * r;
  b.position = at;
  return b;
}

TEST(Elements, GearPairAcceleratesAsTheClosedForm) {
  // two discs on ground pins, radii 0.3 and 0.1 (ratio -3), a torque tau on the first: the
  // energy rate tau w1 = (J1 + n^2 J2) w1 a1 gives a1 = tau / (J1 + n^2 J2), a2 = n a1
  const double r1 = 0.3, r2 = 0.1, tau = 2.0, n = -r1 / r2;
  Model m;
  m.gravity = Vec2::Zero();
  m.bodies = {disc("g1", 4.0, r1, {0.0, 0.0}), disc("g2", 0.5, r2, {r1 + r2, 0.0})};
  m.joints = {joint("p1", JointType::revolute, kGround, {0.0, 0.0}, 0, {0.0, 0.0}),
              joint("p2", JointType::revolute, kGround, {r1 + r2, 0.0}, 1, {0.0, 0.0})};
  Joint g = joint("mesh", JointType::gear, 0, {0.0, 0.0}, 1, {0.0, 0.0});
  g.ratio = n;
  m.joints.push_back(g);
  Load t;
  t.name = "motor";
  t.type = LoadType::torque;
  t.body = 0;
  t.torque = TimeFunction(tau);
  m.loads.push_back(t);
  const double J1 = m.bodies[0].inertia, J2 = m.bodies[1].inertia;
  const double a1 = tau / (J1 + n * n * J2);
  const Trace r = simulate(m, 1.0, 0.25);
  ASSERT_TRUE(r.result.ok) << r.result.error;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    EXPECT_NEAR(r.qdd[k][2], a1, 1e-10 * a1);
    EXPECT_NEAR(r.qdd[k][5], n * a1, 1e-10 * a1);
    EXPECT_NEAR(r.q[k][2], 0.5 * a1 * r.t[k] * r.t[k], 1e-7);
  }
  // the mesh force: the torque through the mesh on gear 2 is J2 a2 (its pin carries no torque)
  const std::size_t mesh_tz = 3 * 2 + 2;  // joint 2's tz: moment on g2 about its centre
  EXPECT_NEAR(r.extra.back()[mesh_tz], J2 * n * a1, 1e-8);
}

TEST(Elements, PendulumOnRotationalSpringRestsWhereTheSpringBalancesGravity) {
  // rod of length L, mass m, pinned at one end; spring k (theta - theta0) about the pin.
  // At rest: -k (theta - theta0) - m g (L/2) cos(theta) = 0, solved here by bisection
  const double L = 1.2, mass = 2.0, k = 40.0, theta0 = 0.5, g = 9.81;
  Model m;
  m.bodies = {rod("rod", L, {L / 2, 0.0}, 0.0)};
  m.bodies[0].mass = mass;
  m.bodies[0].inertia = mass * L * L / 12;
  m.joints = {joint("O", JointType::revolute, kGround, {0.0, 0.0}, 0, {-L / 2, 0.0})};
  Load s;
  s.name = "spring";
  s.type = LoadType::rotational_spring_damper;
  s.body = kGround;
  s.body_j = 0;
  s.stiffness = k;
  s.free_angle = theta0;
  m.loads.push_back(s);
  double lo = -kPi / 2, hi = theta0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (-k * (mid - theta0) - mass * g * L / 2 * std::cos(mid) > 0 ? lo : hi) = mid;
  }
  const double theta = 0.5 * (lo + hi);
  const System sys(m);
  std::vector<double> q, qd, lambda;
  sys.initialState(q, qd);
  const StaticsResult st = solveStatics(sys, 0.0, q, lambda);
  ASSERT_TRUE(st.ok) << st.error;
  EXPECT_NEAR(q[2], theta, 1e-10);
  EXPECT_NEAR(q[0], L / 2 * std::cos(theta), 1e-10);
  EXPECT_NEAR(q[1], L / 2 * std::sin(theta), 1e-10);
  // the pin carries the weight
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), qd.data(), System::kJacobian, ev);
  double rx[3];
  computeReactions(sys, ev, q.data(), lambda.data(), rx);
  EXPECT_NEAR(rx[0], 0.0, 1e-9);
  EXPECT_NEAR(rx[1], mass * g, 1e-9);
}

// The four-bar of examples/fourbar.yaml (uniform rods, 1 kg/m): positions of its bodies as a
// function of the crank angle, from circle intersection, written out independently here
struct Fourbar {
  const double L1 = 1.0, L2 = 3.0, L3 = 2.5;
  const Vec2 D{3.0, 0.0};
  // (x, y, phi) of crank, coupler, follower
  std::array<double, 9> at(double th) const {
    const Vec2 B(L1 * std::cos(th), L1 * std::sin(th));
    const Vec2 BD = D - B;
    const double d = BD.norm();
    const double a = (L2 * L2 - L3 * L3 + d * d) / (2 * d);
    const double h = std::sqrt(L2 * L2 - a * a);
    const Vec2 u = BD / d, nrm(-u.y(), u.x());
    const Vec2 C = B + a * u + h * nrm;  // the upper branch, as assembled
    const Vec2 cc = 0.5 * (B + C), fc = 0.5 * (D + C);
    return {0.5 * B.x(), 0.5 * B.y(), th, cc.x(), cc.y(), std::atan2(C.y() - B.y(), C.x() - B.x()),
            fc.x(), fc.y(), std::atan2(C.y() - D.y(), C.x() - D.x())};
  }
  // the reduced equation at constant speed: tau = M'(th) w^2 / 2 + V'(th), with
  // M = sum m |dr/dth|^2 + J (dphi/dth)^2 and V = sum m g y
  double mass(double th) const {
    const double h = 1e-5;
    const auto p = at(th + h), m = at(th - h);
    const double ms[3] = {L1, L2, L3};
    double M = 0.0;
    for (int b = 0; b < 3; ++b) {
      const double dx = (p[3 * b] - m[3 * b]) / (2 * h), dy = (p[3 * b + 1] - m[3 * b + 1]) / (2 * h);
      const double dp = (p[3 * b + 2] - m[3 * b + 2]) / (2 * h);
      M += ms[b] * (dx * dx + dy * dy) + ms[b] * ms[b] * ms[b] / 12 * dp * dp;
    }
    return M;
  }
  double potential(double th) const {
    const auto p = at(th);
    return 9.81 * (L1 * p[1] + L2 * p[4] + L3 * p[7]);
  }
  double torque(double th, double w) const {
    const double h = 1e-4;
    return (mass(th + h) - mass(th - h)) / (2 * h) * w * w / 2 + (potential(th + h) - potential(th - h)) / (2 * h);
  }
};

TEST(Elements, DrivenCrankRockerEffortIsTheReducedEquationsTorque) {
  Model m = io::makeFourbar();
  const double w = 2 * kPi;
  Driver d;
  d.name = "motor";
  d.type = DriverType::joint;
  d.joint = 0;  // A: ground - crank
  d.position = TimeFunction::parse("pi/2 + 2*pi*t");
  m.drivers.push_back(d);
  const Trace r = simulate(m, 1.0, 0.01);
  ASSERT_TRUE(r.result.ok) << r.result.error;
  EXPECT_TRUE(r.result.kinematic);
  ASSERT_EQ(r.t.size(), 101u);
  const Fourbar fb;
  const std::size_t effort = 3 * 4;  // after the four joints' fx, fy, tz
  double tau_max = 0.0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const double th = kPi / 2 + w * r.t[k];
    const auto p = fb.at(th);
    for (int c = 0; c < 9; ++c) ASSERT_NEAR(r.q[k][c], p[c] + (c % 3 == 2 && c > 2 ? 2 * kPi * std::round((r.q[k][c] - p[c]) / (2 * kPi)) : 0.0), 1e-9);
    const double tau = fb.torque(th, w);
    tau_max = std::max(tau_max, std::abs(tau));
    EXPECT_NEAR(r.extra[k][effort], tau, 1e-5 * (1 + std::abs(tau))) << "t = " << r.t[k];
    // its power is the rate of kinetic plus potential energy: sum of qd M qdd - m g . v
    double dE = 0.0;
    for (int b = 0; b < 3; ++b) {
      const Body& body = m.bodies[b];
      const auto& v = r.qd[k];
      const auto& a = r.qdd[k];
      dE += body.mass * (v[3 * b] * a[3 * b] + v[3 * b + 1] * a[3 * b + 1]) + body.inertia * v[3 * b + 2] * a[3 * b + 2];
      dE -= body.mass * (m.gravity.x() * v[3 * b] + m.gravity.y() * v[3 * b + 1]);
    }
    EXPECT_NEAR(r.extra[k][effort] * w, dE, 1e-9 * (1 + std::abs(dE)));
  }
  EXPECT_GT(tau_max, 10.0);  // the test means something
  // and over the whole run kinetic + potential - input stays put (Simpson in the kinematic mode)
  const auto& e0 = r.extra.front();
  const auto& e1 = r.extra.back();
  EXPECT_NEAR(e1[effort + 1] + e1[effort + 2] - e1[effort + 4], e0[effort + 1] + e0[effort + 2], 1e-6 * e0[effort + 2]);
}

TEST(Elements, SliderCrankWithSpringDamperConservesKineticPotentialAndDissipated) {
  const Model m = fixtures::sliderCrankWithShock();
  const Trace r = simulate(m, 3.0, 0.05, 1e-9);
  ASSERT_TRUE(r.result.ok) << r.result.error;
  const std::size_t e = reactionColumns(m).size();
  const double E0 = r.extra[0][e] + r.extra[0][e + 1];
  double worst = 0.0;
  for (const auto& x : r.extra) worst = std::max(worst, std::abs(x[e] + x[e + 1] + x[e + 2] - x[e + 3] - E0));
  const double dissipated = r.extra.back()[e + 2];
  EXPECT_GT(dissipated, 0.05 * std::abs(E0)) << "the damper must take a real share";
  EXPECT_LT(worst, 1e-6 * dissipated);
  EXPECT_EQ(r.extra.back()[e + 3], 0.0);  // nothing supplies energy
}

TEST(Elements, PendulumInAFrictionlessSlotKeepsItsCentreOfMassHorizontalPosition) {
  // a rod hung from a pin that slides in a horizontal slot of the ground, released at rest at
  // 50 degrees from hanging: no horizontal force acts, so x of the centre of mass stays
  const double L = 1.0;
  const double phi = -kPi / 2 + 50 * kPi / 180;
  Model m;
  m.bodies = {rod("rod", L, {0.3 + 0.5 * std::cos(phi), 0.5 * std::sin(phi)}, phi)};
  Joint s = joint("slot", JointType::point_on_line, kGround, {0.0, 0.0}, 0, {-L / 2, 0.0});
  s.axis_i = Vec2(1.0, 0.0);
  m.joints.push_back(s);
  const Trace r = simulate(m, 3.0, 0.05, 1e-10);
  ASSERT_TRUE(r.result.ok) << r.result.error;
  double xmin = 1e9, xmax = -1e9, phimin = 1e9, phimax = -1e9;
  for (const auto& q : r.q) {
    xmin = std::min(xmin, q[0]), xmax = std::max(xmax, q[0]);
    phimin = std::min(phimin, q[2]), phimax = std::max(phimax, q[2]);
  }
  EXPECT_GT(phimax - phimin, 1.0) << "it must swing";
  EXPECT_LT(xmax - xmin, 1e-7);
  EXPECT_NEAR(xmin, r.q[0][0], 1e-7);
}

// Reactions at random states (positions on the constraint manifold, any velocities): with the
// reported joint forces and driver efforts, the applied loads and gravity, every body obeys
// m a = F and J alpha = M about its centre. (Not for gears: their carrier takes a share, so the
// force on body_i is not the opposite of body_j's.)
void checkNewtonEuler(const Model& m, std::uint64_t seed) {
  System sys(m);
  auto solver = makeLinearSolver("proposed");
  solver->analyze(sys);
  Analyzer an(sys, *solver);
  std::mt19937_64 rng(seed);
  const int nq = sys.nq(), nb = sys.numBodies();
  std::vector<double> q0, qd0;
  sys.initialState(q0, qd0);
  for (int trial = 0; trial < 4; ++trial) {
    std::vector<double> q = q0, qd = fixtures::randomVector(rng, nq, 1.0), qdd(nq), lambda(sys.nc());
    const std::vector<double> dq = fixtures::randomVector(rng, nq, 0.1);
    for (int i = 0; i < nq; ++i) q[i] += dq[i];
    // on the constraint manifold (off it a pin's two points differ and its forces act at each)
    ASSERT_TRUE(an.position(0.3, q.data(), 1e-13, 100).ok()) << m.name;
    ASSERT_TRUE(an.acceleration(0.3, q.data(), qd.data(), qdd.data(), lambda.data()).ok());
    std::vector<double> rx(reactionColumns(m).size());
    computeReactions(sys, an.evaluation(), q.data(), lambda.data(), rx.data());
    // applied: Q without the constraints
    Evaluation ev = sys.makeEvaluation();
    sys.evaluate(0.3, q.data(), qd.data(), System::kForces, ev);
    std::vector<double> F(ev.Q);
    auto centre = [&](int b) { return Vec2(q[3 * b], q[3 * b + 1]); };
    auto A = [&](int b, const Vec2& s) {
      const double c = b < 0 ? 1.0 : std::cos(q[3 * b + 2]), sn = b < 0 ? 0.0 : std::sin(q[3 * b + 2]);
      return Vec2(c * s.x() - sn * s.y(), sn * s.x() + c * s.y());
    };
    auto point = [&](int b, const Vec2& s) { return b < 0 ? s : Vec2(centre(b) + A(b, s)); };
    auto apply = [&](int b, const Vec2& f, const Vec2& at, double moment) {  // force at a global point
      if (b < 0) return;
      const Vec2 arm = at - centre(b);
      F[3 * b] += f.x();
      F[3 * b + 1] += f.y();
      F[3 * b + 2] += moment + arm.x() * f.y() - arm.y() * f.x();
    };
    for (std::size_t j = 0; j < m.joints.size(); ++j) {
      const Joint& jt = m.joints[j];
      const Vec2 f(rx[3 * j], rx[3 * j + 1]);
      const double tz = rx[3 * j + 2];
      const Vec2 P = point(jt.body_j, jt.point_j);
      // reported on body_j (or, body_j being the ground, on the ground), the opposite on body_i
      apply(jt.body_j, f, P, tz);
      apply(jt.body_i, -f, P, -tz);
    }
    for (std::size_t d = 0; d < m.drivers.size(); ++d) {
      const Driver& dr = m.drivers[d];
      const double eff = rx[3 * m.joints.size() + d];
      if (dr.type == DriverType::coordinate) {
        F[3 * dr.body + dr.coordinate] += eff;
      } else {
        const Joint& jt = m.joints[dr.joint];
        if (jt.type == JointType::revolute) {
          apply(jt.body_j, Vec2::Zero(), Vec2::Zero(), eff);
          apply(jt.body_i, Vec2::Zero(), Vec2::Zero(), -eff);
        } else {
          const Vec2 u = A(jt.body_i, jt.axis_i), P = point(jt.body_j, jt.point_j);
          apply(jt.body_j, eff * u, P, 0.0);
          apply(jt.body_i, -eff * u, P, 0.0);
        }
      }
    }
    for (int b = 0; b < nb; ++b) {
      const double mass = m.bodies[b].mass, J = m.bodies[b].inertia;
      const double scale = 1.0 + std::abs(F[3 * b]) + std::abs(F[3 * b + 1]) + std::abs(F[3 * b + 2]);
      EXPECT_NEAR(mass * qdd[3 * b], F[3 * b], 1e-9 * scale) << m.name << " body " << b;
      EXPECT_NEAR(mass * qdd[3 * b + 1], F[3 * b + 1], 1e-9 * scale) << m.name << " body " << b;
      EXPECT_NEAR(J * qdd[3 * b + 2], F[3 * b + 2], 1e-9 * scale) << m.name << " body " << b;
    }
  }
}

TEST(Elements, ReactionsSatisfyNewtonEulerBodyByBodyAtRandomStates) {
  checkNewtonEuler(io::makeFourbar(), 1);
  checkNewtonEuler(fixtures::sliderCrank(), 2);
  checkNewtonEuler(fixtures::sliderCrank(0.3), 3);
  // the new joints, a spring and the drivers
  Model m;
  m.name = "mixed";
  m.bodies = {rod("a", 1.0, {0.5, 0.0}, 0.1), rod("b", 2.0, {1.7, 0.4}, -0.3), rod("c", 1.5, {2.9, 0.2}, 0.7),
              rod("d", 0.8, {0.0, -1.0}, 1.2), rod("e", 0.6, {1.0, 1.0}, 0.4)};
  m.joints.push_back(joint("pin", JointType::revolute, kGround, {0.0, 0.0}, 0, {-0.5, 0.0}));
  Joint dist = joint("link", JointType::distance, 0, {0.5, 0.0}, 1, {-1.0, 0.0});
  dist.distance = 0.4;
  m.joints.push_back(dist);
  Joint slot = joint("slot", JointType::point_on_line, 1, {0.2, 0.1}, 2, {-0.6, 0.0});
  slot.axis_i = Vec2(0.8, 0.6);
  m.joints.push_back(slot);
  Joint rt = joint("rt", JointType::revolute_translational, kGround, {0.0, -1.0}, 3, {0.2, 0.0});
  rt.axis_i = Vec2(1.0, 0.0);
  rt.distance = 0.05;
  m.joints.push_back(rt);
  Joint rp = joint("rack", JointType::rack_pinion, 2, {0.0, -0.1}, 4, {0.0, 0.0});
  rp.axis_i = Vec2(1.0, 0.0);
  rp.radius = 0.2;
  m.joints.push_back(rp);
  Joint tr = joint("guide", JointType::translational, kGround, {0.0, 1.0}, 4, {0.0, 0.0});
  tr.axis_i = Vec2(0.6, 0.8);
  m.joints.push_back(tr);
  Driver d1;
  d1.name = "crank";
  d1.type = DriverType::joint;
  d1.joint = 0;
  d1.position = TimeFunction::parse("0.1 + 2*t^2");
  m.drivers.push_back(d1);
  Driver d2;
  d2.name = "push";
  d2.type = DriverType::joint;
  d2.joint = 5;
  d2.position = TimeFunction::parse("0.3*sin(t)");
  m.drivers.push_back(d2);
  Driver d3;
  d3.name = "lift";
  d3.type = DriverType::coordinate;
  d3.body = 3;
  d3.coordinate = 1;
  d3.position = TimeFunction::parse("-1 + 0.1*t");
  m.drivers.push_back(d3);
  Load sp;
  sp.name = "strut";
  sp.type = LoadType::spring_damper;
  sp.body = 1;
  sp.point = Vec2(1.0, 0.0);
  sp.body_j = 3;
  sp.stiffness = 30;
  sp.damping = 2;
  sp.free_length = 1.0;
  sp.actuator = TimeFunction::parse("5*cos(3*t)");
  m.loads.push_back(sp);
  checkNewtonEuler(m, 4);
}

}  // namespace

namespace {

// The energy integrals ride along outside the error control: the motion is the same with them
TEST(Elements, TrackingEnergyLeavesTheMotionUnchanged) {
  const System sys(fixtures::sliderCrankWithShock());
  std::vector<std::vector<double>> runs[2];
  for (int k = 0; k < 2; ++k) {
    auto solver = makeLinearSolver("proposed");
    solver->analyze(sys);
    SimulationOptions o;
    o.t_end = 1.0;
    o.track_energy = k == 1;
    Simulation sim(sys, *solver, o);
    const SimulationResult r = sim.run([&](double, const double* q, const double* qd, const double*, const double*) {
      std::vector<double> row(q, q + sys.nq());
      row.insert(row.end(), qd, qd + sys.nq());
      runs[k].push_back(row);
      return true;
    });
    ASSERT_TRUE(r.ok) << r.error;
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (std::size_t i = 0; i < runs[0].size(); ++i) EXPECT_EQ(runs[0][i], runs[1][i]) << "report " << i;
}

// Gravity alone holds a pendulum and a four-bar at rest: statics finds where (the hanging
// pendulum; for the four-bar, Phi_q^T lambda = Q with Phi = 0)
TEST(Elements, StaticsWhereGravityIsTheOnlyLoad) {
  Model p;
  p.bodies = {rod("rod", 1.0, {0.5 * std::cos(-1.0), 0.5 * std::sin(-1.0)}, -1.0)};
  p.joints = {joint("O", JointType::revolute, kGround, {0.0, 0.0}, 0, {-0.5, 0.0})};
  for (const Model& m : {p, io::makeFourbar()}) {
    const System sys(m);
    std::vector<double> q, qd, lambda;
    sys.initialState(q, qd);
    const StaticsResult st = solveStatics(sys, 0.0, q, lambda);
    ASSERT_TRUE(st.ok) << m.name << ": " << st.error;
    Evaluation ev = sys.makeEvaluation();
    const std::vector<double> zero(q.size(), 0.0);
    sys.evaluate(0.0, q.data(), zero.data(), System::kPhi | System::kJacobian | System::kForces, ev);
    std::vector<double> g(q.size(), 0.0);
    sys.addJacobianTranspose(ev, lambda.data(), g.data());
    for (std::size_t i = 0; i < q.size(); ++i) EXPECT_NEAR(g[i], ev.Q[i], 1e-9) << m.name << " " << i;
    EXPECT_LT(sys.maxViolation(ev), 1e-10) << m.name;
  }
  // the pendulum hangs straight down (or stands straight up: Newton finds stationary points)
  const System sys(p);
  std::vector<double> q, qd, lambda;
  sys.initialState(q, qd);
  ASSERT_TRUE(solveStatics(sys, 0.0, q, lambda).ok);
  EXPECT_NEAR(std::cos(q[2]), 0.0, 1e-10);
  EXPECT_NEAR(q[0], 0.0, 1e-10);
}

TEST(Elements, StaticsFromALevelPendulumWhereGravityHasNoCurvature) {
  // held level, the pendulum's potential has no curvature along its motion: the Newton matrix
  // is singular there, and the regularised step turns it along gravity, to hang down
  Model p;
  p.bodies = {rod("rod", 1.0, {0.5, 0.0}, 0.0)};
  p.joints = {joint("O", JointType::revolute, kGround, {0.0, 0.0}, 0, {-0.5, 0.0})};
  const System sys(p);
  std::vector<double> q, qd, lambda;
  sys.initialState(q, qd);
  const StaticsResult st = solveStatics(sys, 0.0, q, lambda);
  ASSERT_TRUE(st.ok) << st.error;
  EXPECT_NEAR(q[0], 0.0, 1e-10);
  EXPECT_NEAR(q[1], -0.5, 1e-10);
  EXPECT_NEAR(std::sin(q[2]), -1.0, 1e-10);
  EXPECT_NEAR(lambda[1] * lambda[1] + lambda[0] * lambda[0], 9.81 * 9.81, 1e-8);  // the pin carries the weight
}

}  // namespace
