// The spatial element layer (src/elements/spatial, issue 14 phase 1) against finite differences
// and independent formulas, at seeded random states (random positions, unit quaternions,
// velocities and accelerations, random joint geometry):
//   quaternions   A(p) orthonormal with det 1; A(p (x) q) = A(p) A(q); axis-angle, rotation
//                 matrix and rotation vector round trips against Rodrigues' formula; retract
//                 keeps |p| = 1, turns the body about a body-axis vector, and its rate at 0 is
//                 quaternionRate; quaternionRate gives A-dot = A w'~ (differences of A)
//   constraints   for every primitive, joint and driver (either body on the ground too):
//                 J = 5-point differences of Phi along the retraction, each of the 6 directions;
//                 d/ds Phi along a motion with velocities v = J v + Phi_t; Phi_t = dPhi/dt;
//                 d^2/ds^2 Phi along a motion with accelerations a = J a - gamma (the quaternion
//                 integrated by RK4 sub-steps); every want bit alone gives the same values
//   assembled     a configuration built to satisfy each joint has |Phi| < 1e-14, rank J = rows,
//                 and the rigid motions of the pair and the joint's free motions (12 - rows of
//                 them, independent) are in the null space of J; drivers: Phi = 0 at theta = f,
//                 J (free motion) = 1
//   planar        a revolute and a distance joint in the xy plane with z axes reproduce the
//                 planar elements (Phi, the (x, y, phi) columns against (x, y, wz), gamma)
//   forces        the gyroscopic torque against omega x J omega in global axes; Q = -grad V along
//                 the retraction for the conservative elements; Q . v = -dV/dt - dissipated +
//                 input along a motion for every element (the damper: -c (s-dot)^2 by
//                 differences of s); the rotational spring's torques about the axis; kinetic energy.
#include "elements/joints/distance.hpp"
#include "elements/joints/revolute.hpp"
#include "elements/spatial/forces.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace skymbd::elements::spatial;
namespace el = skymbd::elements;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec12 = Eigen::Matrix<double, 12, 1>;

constexpr double kPi = std::numbers::pi;
constexpr double kH = 1e-3;    // step of the 5-point stencils (errors O(h^4))
constexpr double kRel = 1e-7;  // tolerance relative to 1 + the scale of the compared quantity
constexpr int kStates = 20;    // random states per check
constexpr unsigned kAllParts = el::kWantPhi | el::kWantJacobian | el::kWantPhiT | el::kWantGamma;

// ---- random states ----------------------------------------------------------------------------

struct Rng {
  std::mt19937 g;
  explicit Rng(unsigned seed) : g(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g); }
  Vec3 vec(double lo = -1.0, double hi = 1.0) { return Vec3(uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)); }
  Vec3 unit() {
    std::normal_distribution<double> n;
    return Vec3(n(g), n(g), n(g)).normalized();
  }
  Quat quat() {
    std::normal_distribution<double> n;
    return quatNormalize(Quat(n(g), n(g), n(g), n(g)));
  }
};

/// A body's coordinates, velocities and accelerations (r'' and w'-dot in body axes).
struct Body {
  double q[7];
  double v[6];
  double a[6];
  bool ground = false;
};

Body randomBody(Rng& rng) {
  Body b;
  const Vec3 r = rng.vec(-1.5, 1.5);
  const Quat p = rng.quat();
  for (int k = 0; k < 3; ++k) b.q[k] = r[k];
  for (int k = 0; k < 4; ++k) b.q[3 + k] = p[k];
  for (int k = 0; k < 6; ++k) b.v[k] = rng.uniform(-1.5, 1.5), b.a[k] = rng.uniform(-2.0, 2.0);
  return b;
}

Body groundBody() {
  Body b{{0, 0, 0, 1, 0, 0, 0}, {0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0}, true};
  return b;
}

Body bodyAt(const Vec3& r, const Quat& p) {
  Body b{};
  for (int k = 0; k < 3; ++k) b.q[k] = r[k];
  for (int k = 0; k < 4; ++k) b.q[3 + k] = p[k];
  return b;
}

Frame3 frameOf(const Body& b, const double* q, const double* v) {
  Frame3 f;
  if (!b.ground) setBodyFrame3(f, q, v);
  return f;
}
Frame3 frameOf(const Body& b) { return frameOf(b, b.q, b.v); }

/// The body's coordinates and velocities at time s along the motion r'' = a_r, w'-dot = alpha
/// (from s = 0): r exactly, p by RK4 sub-steps of p-dot = p (x) (0, w'(s)) / 2.
void motion(const Body& b, double s, double* q, double* v) {
  for (int k = 0; k < 3; ++k) {
    q[k] = b.q[k] + b.v[k] * s + 0.5 * b.a[k] * s * s;
    v[k] = b.v[k] + b.a[k] * s;
    v[3 + k] = b.v[3 + k] + b.a[3 + k] * s;
  }
  const Vec3 w0(b.v[3], b.v[4], b.v[5]), al(b.a[3], b.a[4], b.a[5]);
  auto rate = [&](const Quat& p, double tau) {
    const Vec3 w = w0 + al * tau;
    return Quat(0.5 * quatProduct(p, Quat(0.0, w.x(), w.y(), w.z())));
  };
  Quat p(b.q[3], b.q[4], b.q[5], b.q[6]);
  constexpr int kSub = 8;
  const double h = s / kSub;
  for (int n = 0; n < kSub; ++n) {
    const double t = n * h;
    const Quat k1 = rate(p, t), k2 = rate(p + 0.5 * h * k1, t + 0.5 * h), k3 = rate(p + 0.5 * h * k2, t + 0.5 * h),
               k4 = rate(p + h * k3, t + h);
    p += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  for (int k = 0; k < 4; ++k) q[3 + k] = p[k];
  if (b.ground)
    for (int k = 0; k < 7; ++k) q[k] = b.q[k];
  if (b.ground)
    for (int k = 0; k < 6; ++k) v[k] = 0.0;
}

// 5-point stencils over f(-2h), f(-h), f(0), f(h), f(2h)
template <class T>
T firstDerivative(const std::function<T(double)>& f, double h = kH) {
  return T((f(-2.0 * h) - 8.0 * f(-h) + 8.0 * f(h) - f(2.0 * h)) / (12.0 * h));
}
template <class T>
T secondDerivative(const std::function<T(double)>& f, double h = kH) {
  return T((-f(-2.0 * h) + 16.0 * f(-h) - 30.0 * f(0.0) + 16.0 * f(h) - f(2.0 * h)) / (12.0 * h * h));
}

/// q with the retraction by s along direction c (0..5) of the 6 body directions.
void retracted(const double* q, int c, double s, double* out) {
  double dq[6] = {0, 0, 0, 0, 0, 0};
  dq[c] = s;
  retract(q, dq, out);
}

// ---- constraint elements under test ----------------------------------------------------------

/// The driver's position f(t) and its derivatives.
void driverFunction(double t, double f[3]) {
  f[0] = 0.4 + 0.9 * std::sin(1.7 * t) + 0.3 * t * t;
  f[1] = 0.9 * 1.7 * std::cos(1.7 * t) + 0.6 * t;
  f[2] = -0.9 * 1.7 * 1.7 * std::sin(1.7 * t) + 0.6;
}

struct Element {
  std::string name;
  int rows;
  std::function<void(const ConstraintView3&)> eval;
  int point_rows = kGeneralTranslation;  // the type's kPointRows (primitives: not declared)
};

JointGeometry3 randomGeometry(Rng& rng) {
  JointGeometry3 g;
  g.point_i = rng.vec();
  g.point_j = rng.vec();
  g.axis_i = rng.unit();
  g.axis_j = rng.unit();
  g.ref_i = rng.vec();
  g.ref_j = rng.vec();
  g.distance = rng.uniform(0.5, 2.0);
  completeGeometry(g);
  return g;
}

template <class E>
Element joint(const JointGeometry3& g) {
  return {E::kName, E::kRows, [g](const ConstraintView3& v) { E::evaluate(g, v); }, E::kPointRows};
}
template <class E>
Element driver(const JointGeometry3& g) {
  return {E::kName, E::kRows,
          [g](const ConstraintView3& v) {
            double f[3];
            driverFunction(v.t, f);
            E::evaluate(g, f, v);
          },
          E::kPointRows};
}

/// Every primitive (with arbitrary, not unit, vectors), joint and driver, random geometry.
std::vector<Element> allElements(Rng& rng) {
  const JointGeometry3 g = randomGeometry(rng);
  const Vec3 ai = rng.vec(), aj = rng.vec(), si = rng.vec(), sj = rng.vec();
  std::vector<Element> out;
  out.push_back({"primitive dot-1", 1, [=](const ConstraintView3& v) { dot1(v.f[0]->A * ai, v.f[1]->A * aj, v, 0); }});
  out.push_back({"primitive dot-2", 1, [=](const ConstraintView3& v) {
                   const Frame3 &fi = *v.f[0], &fj = *v.f[1];
                   const Vec3 gsi = fi.A * si, gsj = fj.A * sj;
                   dot2(fi.A * ai, gsi, gsj, fj.r + gsj - fi.r - gsi, v, 0);
                 }});
  out.push_back({"primitive spherical", 3, [=](const ConstraintView3& v) { spherical(si, sj, v, 0); }});
  out.push_back({"primitive distance", 1, [=](const ConstraintView3& v) {
                   const Frame3 &fi = *v.f[0], &fj = *v.f[1];
                   const Vec3 gsi = fi.A * si, gsj = fj.A * sj;
                   putRow(distanceRow(fi, fj, gsi, gsj, fj.r + gsj - fi.r - gsi, 0.8, v.what), v, 0);
                 }});
  out.push_back(joint<Spherical>(g));
  out.push_back(joint<Revolute>(g));
  out.push_back(joint<Universal>(g));
  out.push_back(joint<Cylindrical>(g));
  out.push_back(joint<Translational>(g));
  out.push_back(joint<Fixed>(g));
  out.push_back(joint<Distance>(g));
  out.push_back(driver<RevoluteDriver>(g));
  out.push_back(driver<TranslationalDriver>(g));
  return out;
}

struct Result {
  VectorXd Phi, Phi_t, gamma;
  MatrixXd J[2];  // rows x 6 (zero for the ground)
};

Result evaluate(const Element& e, const Frame3& fi, const Frame3& fj, bool gi, bool gj, double t,
                unsigned what = kAllParts) {
  Result r;
  r.Phi = VectorXd::Constant(e.rows, std::nan(""));
  r.Phi_t = r.Phi;
  r.gamma = r.Phi;
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> J[2];
  for (auto& b : J) b = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>::Constant(e.rows, 6, std::nan(""));
  ConstraintView3 v;
  v.what = what;
  v.t = t;
  v.f[0] = &fi, v.f[1] = &fj;
  v.Phi = r.Phi.data(), v.Phi_t = r.Phi_t.data(), v.gamma = r.gamma.data();
  v.J[0] = gi ? nullptr : J[0].data();
  v.J[1] = gj ? nullptr : J[1].data();
  e.eval(v);
  for (int k = 0; k < 2; ++k) {
    if (k == 0 ? gi : gj) r.J[k] = MatrixXd::Zero(e.rows, 6);
    else r.J[k] = J[k];
  }
  return r;
}

VectorXd phiAt(const Element& e, const Body& bi, const double* qi, const Body& bj, const double* qj, double t) {
  const Frame3 fi = frameOf(bi, qi, nullptr), fj = frameOf(bj, qj, nullptr);
  return evaluate(e, fi, fj, bi.ground, bj.ground, t, el::kWantPhi).Phi;
}

/// The pairs of bodies of one random state: both moving, body i the ground, body j the ground.
std::vector<std::pair<Body, Body>> statePairs(Rng& rng) {
  const Body a = randomBody(rng), b = randomBody(rng);
  return {{a, b}, {groundBody(), b}, {a, groundBody()}};
}

double scaleOf(const MatrixXd& m) { return 1.0 + m.cwiseAbs().maxCoeff(); }

TEST(SpatialConstraints, JacobianBlocksAreDifferencesOfPhiAlongTheRetraction) {
  Rng rng(11);
  for (int state = 0; state < kStates; ++state)
    for (const auto& [bi, bj] : statePairs(rng))
      for (const Element& e : allElements(rng)) {
        const double t = rng.uniform(-1.0, 2.0);
        const Result r = evaluate(e, frameOf(bi), frameOf(bj), bi.ground, bj.ground, t);
        for (int k = 0; k < 2; ++k) {
          const Body& b = k == 0 ? bi : bj;
          if (b.ground) continue;
          MatrixXd fd(e.rows, 6);
          for (int c = 0; c < 6; ++c) {
            const std::function<VectorXd(double)> phi = [&](double s) {
              double q[7];
              retracted(b.q, c, s, q);
              return k == 0 ? phiAt(e, bi, q, bj, bj.q, t) : phiAt(e, bi, bi.q, bj, q, t);
            };
            fd.col(c) = firstDerivative(phi);
          }
          EXPECT_LE((fd - r.J[k]).cwiseAbs().maxCoeff(), kRel * scaleOf(r.J[k]))
              << e.name << " state " << state << " body " << k << "\nJ =\n" << r.J[k] << "\nfd =\n" << fd;
        }
      }
}

// kPointRows, on which the solvers' products rely (they skip the zeros it declares): rows
// 0 .. P-1 of the translational columns are +I for body i and -I for body j, every other
// entry of them zero, exactly, at any state
TEST(SpatialConstraints, TranslationalColumnsAreWhatTheTypeDeclares) {
  Rng rng(19);
  int declared = 0;
  for (int state = 0; state < kStates; ++state)
    for (const auto& [bi, bj] : statePairs(rng))
      for (const Element& e : allElements(rng)) {
        if (e.point_rows == kGeneralTranslation) continue;
        ASSERT_TRUE(e.point_rows == 0 || (e.point_rows == 3 && e.rows >= 3)) << e.name;
        ++declared;
        const Result r = evaluate(e, frameOf(bi), frameOf(bj), bi.ground, bj.ground, rng.uniform(-1.0, 2.0));
        for (int k = 0; k < 2; ++k) {
          if (k == 0 ? bi.ground : bj.ground) continue;
          for (int row = 0; row < e.rows; ++row)
            for (int c = 0; c < 3; ++c) {
              const double expected = row < e.point_rows && c == row ? (k == 0 ? 1.0 : -1.0) : 0.0;
              EXPECT_EQ(r.J[k](row, c), expected) << e.name << " body " << k << " row " << row << " column " << c;
            }
        }
      }
  EXPECT_EQ(declared, kStates * 3 * 5);  // spherical, revolute, universal, fixed (3); the revolute driver (0)
}

TEST(SpatialConstraints, RateOfPhiAlongAMotionIsJvPlusPhiT) {
  Rng rng(12);
  for (int state = 0; state < kStates; ++state)
    for (const auto& [bi, bj] : statePairs(rng))
      for (const Element& e : allElements(rng)) {
        const double t = rng.uniform(-1.0, 2.0);
        const Result r = evaluate(e, frameOf(bi), frameOf(bj), bi.ground, bj.ground, t);
        const Eigen::Map<const Vec6> vi(bi.v), vj(bj.v);
        const VectorXd expected = r.J[0] * vi + r.J[1] * vj + r.Phi_t;
        const std::function<VectorXd(double)> phi = [&](double s) {
          double qi[7], qj[7], vvi[6], vvj[6];
          motion(bi, s, qi, vvi);
          motion(bj, s, qj, vvj);
          return phiAt(e, bi, qi, bj, qj, t + s);
        };
        const VectorXd fd = firstDerivative(phi);
        EXPECT_LE((fd - expected).cwiseAbs().maxCoeff(), kRel * (1.0 + expected.cwiseAbs().maxCoeff()))
            << e.name << " state " << state << "\nJ v + Phi_t = " << expected.transpose() << "\nfd = " << fd.transpose();
        // Phi_t alone: the rate in t at fixed q
        const std::function<VectorXd(double)> phit = [&](double s) { return phiAt(e, bi, bi.q, bj, bj.q, t + s); };
        const VectorXd fdt = firstDerivative(phit);
        EXPECT_LE((fdt - r.Phi_t).cwiseAbs().maxCoeff(), kRel * (1.0 + r.Phi_t.cwiseAbs().maxCoeff()))
            << e.name << " state " << state << " Phi_t " << r.Phi_t.transpose() << " fd " << fdt.transpose();
      }
}

TEST(SpatialConstraints, SecondDerivativeOfPhiAlongAMotionIsJaMinusGamma) {
  Rng rng(13);
  for (int state = 0; state < kStates; ++state)
    for (const auto& [bi, bj] : statePairs(rng))
      for (const Element& e : allElements(rng)) {
        const double t = rng.uniform(-1.0, 2.0);
        const Result r = evaluate(e, frameOf(bi), frameOf(bj), bi.ground, bj.ground, t);
        const Eigen::Map<const Vec6> ai(bi.a), aj(bj.a);
        const VectorXd Ja = r.J[0] * ai + r.J[1] * aj;
        const VectorXd expected = Ja - r.gamma;
        const std::function<VectorXd(double)> phi = [&](double s) {
          double qi[7], qj[7], vvi[6], vvj[6];
          motion(bi, s, qi, vvi);
          motion(bj, s, qj, vvj);
          return phiAt(e, bi, qi, bj, qj, t + s);
        };
        const VectorXd fd = secondDerivative(phi);
        const double scale = 1.0 + std::max(Ja.cwiseAbs().maxCoeff(), r.gamma.cwiseAbs().maxCoeff());
        EXPECT_LE((fd - expected).cwiseAbs().maxCoeff(), kRel * scale)
            << e.name << " state " << state << "\nJ a - gamma = " << expected.transpose() << "\nfd = " << fd.transpose();
      }
}

TEST(SpatialConstraints, EachWantBitAloneGivesTheSameValues) {
  Rng rng(14);
  for (int state = 0; state < 3; ++state)
    for (const auto& [bi, bj] : statePairs(rng))
      for (const Element& e : allElements(rng)) {
        const Frame3 fi = frameOf(bi), fj = frameOf(bj);
        const Result all = evaluate(e, fi, fj, bi.ground, bj.ground, 0.7);
        EXPECT_EQ(evaluate(e, fi, fj, bi.ground, bj.ground, 0.7, el::kWantPhi).Phi, all.Phi) << e.name;
        EXPECT_EQ(evaluate(e, fi, fj, bi.ground, bj.ground, 0.7, el::kWantPhiT).Phi_t, all.Phi_t) << e.name;
        EXPECT_EQ(evaluate(e, fi, fj, bi.ground, bj.ground, 0.7, el::kWantGamma).gamma, all.gamma) << e.name;
        const Result jac = evaluate(e, fi, fj, bi.ground, bj.ground, 0.7, el::kWantJacobian);
        EXPECT_EQ(jac.J[0], all.J[0]) << e.name;
        EXPECT_EQ(jac.J[1], all.J[1]) << e.name;
      }
}

// ---- assembled configurations -----------------------------------------------------------------

Mat3 rotY(double a) { return rotationMatrix(quatFromAxisAngle(Vec3::UnitY(), a)); }
Mat3 rotZ(double a) { return rotationMatrix(quatFromAxisAngle(Vec3::UnitZ(), a)); }

/// The joint basis (f, g, h) of a body as the columns of a matrix (body axes).
Mat3 basis(const Vec3& axis, const Vec3& ref) {
  Mat3 B;
  B.col(0) = ref;
  B.col(1) = axis.cross(ref);
  B.col(2) = axis;
  return B;
}

/// Bodies i (random) and j placed so that, in body i's joint basis, j's joint basis is turned by
/// R and its point moved by t from P_i: A_j = A_i B_i R B_j^T, P_j = P_i + A_i B_i t.
std::pair<Body, Body> assemble(Rng& rng, const JointGeometry3& g, const Mat3& R, const Vec3& t) {
  Body bi = randomBody(rng);
  const Mat3 Ai = rotationMatrix(Quat(bi.q[3], bi.q[4], bi.q[5], bi.q[6]));
  const Mat3 Aj = Ai * basis(g.axis_i, g.ref_i) * R * basis(g.axis_j, g.ref_j).transpose();
  const Quat pj = quatFromRotationMatrix(Aj);
  const Vec3 Pi = Vec3(bi.q[0], bi.q[1], bi.q[2]) + Ai * g.point_i;
  const Vec3 Pj = Pi + Ai * basis(g.axis_i, g.ref_i) * t;
  Body bj = bodyAt(Pj - rotationMatrix(pj) * g.point_j, pj);
  return {bi, bj};
}

/// The pair's velocities for a rigid motion of both (a global twist: V at the origin, Omega).
Vec12 rigidMotion(const Body& bi, const Body& bj, const Vec3& V, const Vec3& Om) {
  Vec12 m;
  int k = 0;
  for (const Body* b : {&bi, &bj}) {
    const Frame3 f = frameOf(*b, b->q, nullptr);
    m.segment<3>(6 * k) = V + Om.cross(f.r);
    m.segment<3>(6 * k + 3) = f.toBody(Om);
    ++k;
  }
  return m;
}
/// Body j turning about the global unit axis u through the point X, body i at rest.
Vec12 turnJ(const Body& bj, const Vec3& u, const Vec3& X) {
  const Frame3 f = frameOf(bj, bj.q, nullptr);
  Vec12 m = Vec12::Zero();
  m.segment<3>(6) = u.cross(f.r - X);
  m.segment<3>(9) = f.toBody(u);
  return m;
}
/// Body j translating with the velocity u, body i at rest.
Vec12 slideJ(const Vec3& u) {
  Vec12 m = Vec12::Zero();
  m.segment<3>(6) = u;
  return m;
}

struct Assembled {
  std::string name;
  Element element;
  Body bi, bj;
  std::vector<Vec12> free;  // the joint's free motions (relative), besides the 6 rigid ones
};

std::vector<Assembled> assembledJoints(Rng& rng) {
  std::vector<Assembled> out;
  JointGeometry3 g = randomGeometry(rng);
  const double th = rng.uniform(-3.0, 3.0), s = rng.uniform(-1.0, 1.0);
  auto add = [&](const Element& e, const Mat3& R, const Vec3& t, auto&& freeOf) {
    auto [bi, bj] = assemble(rng, g, R, t);
    out.push_back({e.name, e, bi, bj, freeOf(bi, bj)});
  };
  auto joint_frame = [&](const Body& bi, const Body& bj) {
    const Frame3 fi = frameOf(bi, bi.q, nullptr), fj = frameOf(bj, bj.q, nullptr);
    struct {
      Vec3 Pi, Pj, hi, hj;
    } a{fi.r + fi.A * g.point_i, fj.r + fj.A * g.point_j, fi.A * g.axis_i, fj.A * g.axis_j};
    return a;
  };
  const Mat3 Rrand = rotationMatrix(rng.quat());
  add(joint<Spherical>(g), Rrand, Vec3::Zero(), [&](const Body& bi, const Body& bj) {
    const auto a = joint_frame(bi, bj);
    return std::vector<Vec12>{turnJ(bj, Vec3::UnitX(), a.Pj), turnJ(bj, Vec3::UnitY(), a.Pj), turnJ(bj, Vec3::UnitZ(), a.Pj)};
  });
  add(joint<Revolute>(g), rotZ(th), Vec3::Zero(), [&](const Body& bi, const Body& bj) {
    const auto a = joint_frame(bi, bj);
    return std::vector<Vec12>{turnJ(bj, a.hi, a.Pj)};
  });
  const double beta = rng.uniform(-3.0, 3.0);
  add(joint<Universal>(g), rotZ(th) * rotY(kPi / 2) * rotZ(beta), Vec3::Zero(), [&](const Body& bi, const Body& bj) {
    const auto a = joint_frame(bi, bj);
    return std::vector<Vec12>{turnJ(bj, a.hi, a.Pj), turnJ(bj, a.hj, a.Pj)};
  });
  add(joint<Cylindrical>(g), rotZ(th), Vec3(0, 0, s), [&](const Body& bi, const Body& bj) {
    const auto a = joint_frame(bi, bj);
    return std::vector<Vec12>{turnJ(bj, a.hi, a.Pj), slideJ(a.hi)};
  });
  add(joint<Translational>(g), Mat3::Identity(), Vec3(0, 0, s), [&](const Body& bi, const Body& bj) {
    return std::vector<Vec12>{slideJ(joint_frame(bi, bj).hi)};
  });
  add(joint<Fixed>(g), Mat3::Identity(), Vec3::Zero(), [&](const Body&, const Body&) { return std::vector<Vec12>{}; });
  add(joint<Distance>(g), Rrand, g.distance * rng.unit(), [&](const Body& bi, const Body& bj) {
    const auto a = joint_frame(bi, bj);
    const Vec3 d = a.Pj - a.Pi, n1 = perpendicularTo(d.normalized()), n2 = d.normalized().cross(n1);
    return std::vector<Vec12>{turnJ(bj, Vec3::UnitX(), a.Pj), turnJ(bj, Vec3::UnitY(), a.Pj),
                              turnJ(bj, Vec3::UnitZ(), a.Pj), slideJ(n1), slideJ(n2)};
  });
  return out;
}

TEST(SpatialConstraints, AssembledJointsHaveZeroPhiAndTheirFreeMotionsAreTheNullSpace) {
  Rng rng(21);
  for (int state = 0; state < kStates; ++state)
    for (const Assembled& c : assembledJoints(rng)) {
      const Result r = evaluate(c.element, frameOf(c.bi), frameOf(c.bj), false, false, 0.0);
      EXPECT_LT(r.Phi.cwiseAbs().maxCoeff(), 1e-14) << c.name << " Phi = " << r.Phi.transpose();
      MatrixXd J(c.element.rows, 12);
      J << r.J[0], r.J[1];
      // the joint's free motions and the 6 rigid motions of the pair
      std::vector<Vec12> motions = c.free;
      for (int k = 0; k < 3; ++k) {
        motions.push_back(rigidMotion(c.bi, c.bj, Vec3::Unit(k), Vec3::Zero()));
        motions.push_back(rigidMotion(c.bi, c.bj, Vec3::Zero(), Vec3::Unit(k)));
      }
      MatrixXd M(12, motions.size());
      for (size_t k = 0; k < motions.size(); ++k) M.col(k) = motions[k];
      EXPECT_LT((J * M).cwiseAbs().maxCoeff(), 1e-13) << c.name << "\nJ M =\n" << J * M;
      // rows + independent motions = 12 and J has full row rank: the motions span its null space
      EXPECT_EQ(c.element.rows + static_cast<int>(motions.size()), 12) << c.name;
      const Eigen::JacobiSVD<MatrixXd> svdJ(J), svdM(M);
      EXPECT_GT(svdJ.singularValues().minCoeff(), 1e-6) << c.name << " rank-deficient: " << svdJ.singularValues().transpose();
      EXPECT_GT(svdM.singularValues().minCoeff(), 1e-6) << c.name << " motions dependent";
    }
}

TEST(SpatialConstraints, DriversVanishAtTheirPositionAndMeasureTheFreeMotion) {
  Rng rng(22);
  for (int state = 0; state < kStates; ++state) {
    const JointGeometry3 g = randomGeometry(rng);
    const double t = rng.uniform(-1.0, 2.0);
    double f[3];
    driverFunction(t, f);
    for (int kind = 0; kind < 2; ++kind) {
      // revolute at theta = f(t), translational at slide = f(t)
      const auto [bi, bj] = kind == 0 ? assemble(rng, g, rotZ(f[0]), Vec3::Zero())
                                      : assemble(rng, g, Mat3::Identity(), Vec3(0, 0, f[0]));
      const Element e = kind == 0 ? driver<RevoluteDriver>(g) : driver<TranslationalDriver>(g);
      const Frame3 fi = frameOf(bi, bi.q, nullptr), fj = frameOf(bj, bj.q, nullptr);
      const Result r = evaluate(e, fi, fj, false, false, t);
      EXPECT_LT(std::abs(r.Phi[0]), 1e-14) << e.name;
      EXPECT_NEAR(r.Phi_t[0], -f[1], 1e-14 * (1 + std::abs(f[1]))) << e.name;
      MatrixXd J(1, 12);
      J << r.J[0], r.J[1];
      const Vec3 hi = fi.A * g.axis_i, Pj = fj.r + fj.A * g.point_j;
      const Vec12 free = kind == 0 ? turnJ(bj, hi, Pj) : slideJ(hi);
      EXPECT_NEAR((J * free)(0, 0), 1.0, 1e-14) << e.name << ": dPhi/d(theta or slide) = 1";
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR((J * rigidMotion(bi, bj, Vec3::Unit(k), Vec3::Zero()))(0, 0), 0.0, 1e-14) << e.name;
        EXPECT_NEAR((J * rigidMotion(bi, bj, Vec3::Zero(), Vec3::Unit(k)))(0, 0), 0.0, 1e-14) << e.name;
      }
      if (kind == 0) {
        const RelativeAngle a = relativeAngle(g, fi, fj, 0);
        EXPECT_NEAR(std::remainder(a.angle() - f[0], 2 * kPi), 0.0, 1e-14);
        // the revolute driver's rate with the joint turning at f' is 0: Phi_t = -f'
        Body moving = bj;
        const Vec12 m = turnJ(bj, hi, Pj) * f[1];
        for (int k = 0; k < 6; ++k) moving.v[k] = m[6 + k];
        const Result rm = evaluate(e, fi, frameOf(moving), false, false, t);
        EXPECT_NEAR((J * m)(0, 0) + rm.Phi_t[0], 0.0, 1e-13);
      }
    }
  }
}

// ---- the planar case ------------------------------------------------------------------------

TEST(SpatialConstraints, PlanarRevoluteAndDistanceAreReproducedInTheXyPlane) {
  Rng rng(23);
  for (int state = 0; state < kStates; ++state) {
    // two bodies in the xy plane, turning about z; points in the plane
    double q3[2][3], v3[2][3];
    Body b[2];
    for (int k = 0; k < 2; ++k) {
      for (int c = 0; c < 3; ++c) q3[k][c] = rng.uniform(-2.0, 2.0), v3[k][c] = rng.uniform(-2.0, 2.0);
      b[k] = bodyAt(Vec3(q3[k][0], q3[k][1], 0.0), quatFromAxisAngle(Vec3::UnitZ(), q3[k][2]));
      for (int c = 0; c < 6; ++c) b[k].v[c] = 0.0;
      b[k].v[0] = v3[k][0], b[k].v[1] = v3[k][1], b[k].v[5] = v3[k][2];
    }
    JointGeometry3 g;
    g.point_i = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0);
    g.point_j = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0);
    g.axis_i = g.axis_j = Vec3::UnitZ();
    g.ref_i = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0);
    g.ref_j = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0);
    g.distance = rng.uniform(0.5, 2.0);
    completeGeometry(g);
    skymbd::Joint pj;
    pj.point_i = skymbd::Vec2(g.point_i.x(), g.point_i.y());
    pj.point_j = skymbd::Vec2(g.point_j.x(), g.point_j.y());
    pj.distance = g.distance;
    const el::Frame pf[2] = {el::frameOf(0, q3[0], v3[0]), el::frameOf(0, q3[1], v3[1])};
    const Frame3 sf[2] = {frameOf(b[0]), frameOf(b[1])};
    for (int kind = 0; kind < 2; ++kind) {
      const int prow = kind == 0 ? 2 : 1;
      double Phi[3], Phi_t[3], gamma[3], J[2][9];
      el::ConstraintView pv;
      pv.what = kAllParts;
      pv.f[0] = &pf[0], pv.f[1] = &pf[1];
      pv.Phi = Phi, pv.Phi_t = Phi_t, pv.gamma = gamma, pv.J[0] = J[0], pv.J[1] = J[1];
      if (kind == 0) el::Revolute::evaluate(pj, pv);
      else el::Distance::evaluate(pj, pv);
      const Element e = kind == 0 ? joint<Revolute>(g) : joint<Distance>(g);
      const Result r = evaluate(e, sf[0], sf[1], false, false, 0.0);
      const int cols[3] = {0, 1, 5};  // x, y, wz against x, y, phi
      for (int row = 0; row < e.rows; ++row) {
        const bool planar_row = row < prow;
        EXPECT_NEAR(r.Phi[row], planar_row ? Phi[row] : 0.0, 1e-14) << e.name << " row " << row;
        EXPECT_NEAR(r.gamma[row], planar_row ? gamma[row] : 0.0, 1e-13) << e.name << " row " << row;
        for (int k = 0; k < 2; ++k)
          for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(r.J[k](row, cols[c]), planar_row ? J[k][3 * row + c] : 0.0, 1e-14)
                << e.name << " row " << row << " body " << k << " column " << cols[c];
      }
    }
    // the revolute driver at theta = f: its wz columns are the planar driver's phi columns (-1, 1)
    double f[3] = {q3[1][2] - q3[0][2] + std::atan2(g.ref_j.y(), g.ref_j.x()) - std::atan2(g.ref_i.y(), g.ref_i.x()), 0.3, 0.1};
    double Phi, Phi_t, gamma, J[2][6];
    ConstraintView3 v;
    v.what = kAllParts;
    v.f[0] = &sf[0], v.f[1] = &sf[1];
    v.Phi = &Phi, v.Phi_t = &Phi_t, v.gamma = &gamma, v.J[0] = J[0], v.J[1] = J[1];
    RevoluteDriver::evaluate(g, f, v);
    EXPECT_NEAR(Phi, 0.0, 1e-14);
    EXPECT_NEAR(J[0][5], -1.0, 1e-14);
    EXPECT_NEAR(J[1][5], 1.0, 1e-14);
    EXPECT_NEAR(gamma, f[2], 1e-13);  // planar: gamma = f''
  }
}

// ---- quaternions and frames ----------------------------------------------------------------

Mat3 rodrigues(const Vec3& v) {
  const double a = v.norm();
  if (a == 0.0) return Mat3::Identity();
  const Mat3 K = tilde(v / a);
  return Mat3::Identity() + std::sin(a) * K + (1.0 - std::cos(a)) * K * K;
}

TEST(SpatialFrame, RotationMatrixIsOrthonormalAndAHomomorphism) {
  Rng rng(31);
  for (int k = 0; k < 50; ++k) {
    const Quat p = rng.quat(), q = rng.quat();
    const Mat3 A = rotationMatrix(p);
    EXPECT_LT((A.transpose() * A - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_NEAR(A.determinant(), 1.0, 4e-15);
    EXPECT_LT((rotationMatrix(-p) - A).cwiseAbs().maxCoeff(), 1e-16);
    EXPECT_LT((rotationMatrix(quatProduct(p, q)) - A * rotationMatrix(q)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((quatProduct(p, quatConjugate(p)) - Quat(1, 0, 0, 0)).cwiseAbs().maxCoeff(), 1e-15);
    // Haug's form against the rotation of a vector as p (x) (0, s) (x) p*
    const Vec3 s = rng.vec();
    const Quat rs = quatProduct(quatProduct(p, Quat(0, s.x(), s.y(), s.z())), quatConjugate(p));
    EXPECT_LT((A * s - rs.tail<3>()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((tilde(s) * q.tail<3>() - s.cross(Vec3(q.tail<3>()))).cwiseAbs().maxCoeff(), 1e-16);
  }
  EXPECT_EQ(rotationMatrix(Quat(1, 0, 0, 0)), Mat3::Identity());
}

TEST(SpatialFrame, AxisAngleRotationMatrixAndRotationVectorRoundTrips) {
  Rng rng(32);
  std::vector<Vec3> vs;
  for (int k = 0; k < 50; ++k) vs.push_back(rng.unit() * rng.uniform(0.0, kPi - 1e-3));
  for (double a : {1e-12, 1e-7, 9.9e-5, 1.01e-4, 1e-3}) vs.push_back(rng.unit() * a);  // both sides of the Taylor branches
  for (int c = 0; c < 3; ++c) vs.push_back(Vec3::Unit(c) * (kPi - 1e-9));                // the other branches of Shepperd's method
  for (const Vec3& v : vs) {
    const double a = v.norm();
    const Quat p = quatExp(v);
    EXPECT_NEAR(p.norm(), 1.0, 1e-15);
    EXPECT_LT((rotationMatrix(p) - rodrigues(v)).cwiseAbs().maxCoeff(), 1e-15) << v.transpose();
    EXPECT_LT((quatFromAxisAngle(v / a, a) - p).cwiseAbs().maxCoeff(), 1e-15) << v.transpose();
    EXPECT_LT((quatLog(p) - v).cwiseAbs().maxCoeff(), 1e-14 * (1 + a)) << v.transpose();
    EXPECT_LT((quatLog(-p) - v).cwiseAbs().maxCoeff(), 1e-14 * (1 + a)) << v.transpose();
    const Quat back = quatFromRotationMatrix(rotationMatrix(p));
    EXPECT_LT(std::min((back - p).cwiseAbs().maxCoeff(), (back + p).cwiseAbs().maxCoeff()), 1e-14) << v.transpose();
    EXPECT_GE(back[0], 0.0);
  }
  for (int k = 0; k < 50; ++k) {
    const Quat p = rng.quat();
    const Quat back = quatFromRotationMatrix(rotationMatrix(p));
    EXPECT_LT(std::min((back - p).cwiseAbs().maxCoeff(), (back + p).cwiseAbs().maxCoeff()), 1e-14);
  }
}

TEST(SpatialFrame, RetractKeepsUnitQuaternionsAndTurnsAboutBodyAxes) {
  Rng rng(33);
  Body b = randomBody(rng);
  const Mat3 A0 = rotationMatrix(Quat(b.q[3], b.q[4], b.q[5], b.q[6]));
  const Vec3 r0(b.q[0], b.q[1], b.q[2]);
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  double same[7];
  retract(b.q, zero, same);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(same[k], b.q[k], 1e-16);
  // one step: r + dr, A(p) exp(dtheta~) (the turn about a body-axis vector on the right)
  double dq[6];
  for (double& x : dq) x = rng.uniform(-2.0, 2.0);
  double q1[7];
  retract(b.q, dq, q1);
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(q1[k], r0[k] + dq[k]);
  EXPECT_LT((rotationMatrix(Quat(q1[3], q1[4], q1[5], q1[6])) - A0 * rodrigues(Vec3(dq[3], dq[4], dq[5]))).cwiseAbs().maxCoeff(),
            1e-14);
  // many large steps in place: |p| stays 1
  for (int n = 0; n < 10000; ++n) {
    for (double& x : dq) x = rng.uniform(-3.0, 3.0);
    retract(b.q, dq, b.q);
  }
  EXPECT_NEAR(Eigen::Map<const Quat>(b.q + 3).norm(), 1.0, 1e-15);
  // the rate of the retraction at 0 along dtheta is quaternionRate(p, dtheta)
  const Vec3 w = rng.vec();
  const std::function<Quat(double)> p = [&](double s) {
    double d[6] = {0, 0, 0, s * w.x(), s * w.y(), s * w.z()}, out[7];
    retract(b.q, d, out);
    return Quat(out[3], out[4], out[5], out[6]);
  };
  Quat pd;
  quaternionRate(b.q + 3, w.data(), pd.data());
  EXPECT_LT((firstDerivative(p) - pd).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(SpatialFrame, QuaternionRateGivesTheRateOfAForBodyAxisOmega) {
  Rng rng(34);
  for (int k = 0; k < 20; ++k) {
    const Quat p = rng.quat();
    const Vec3 wb = rng.vec(-3.0, 3.0);
    Quat pd;
    quaternionRate(p.data(), wb.data(), pd.data());
    EXPECT_NEAR(p.dot(pd), 0.0, 1e-15);  // tangent to the unit sphere
    const std::function<Mat3(double)> A = [&](double s) { return rotationMatrix(Quat(p + s * pd)); };
    EXPECT_LT((firstDerivative(A) - rotationMatrix(p) * tilde(wb)).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(SpatialFrame, FrameHoldsTheKinematicsOfABody) {
  Rng rng(35);
  for (int k = 0; k < 20; ++k) {
    const Body b = randomBody(rng);
    const Frame3 f = frameOf(b);
    const Vec3 s = rng.vec();
    EXPECT_EQ(f.A, rotationMatrix(f.p));
    EXPECT_LT((f.w - f.A * f.wb).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((f.toBody(f.global(s)) - s).cwiseAbs().maxCoeff(), 1e-15);
    // the velocity of a body point: differences of its position along the motion
    const std::function<Vec3(double)> P = [&](double t) {
      double q[7], v[6];
      motion(b, t, q, v);
      return Vec3(frameOf(b, q, v).r + frameOf(b, q, v).global(s));
    };
    EXPECT_LT((firstDerivative(P) - f.pointVelocity(s)).cwiseAbs().maxCoeff(), 1e-10);
    // setFrame3 picks body 1 of a coordinate array, the ground is at rest at the origin
    double q[14], v[12];
    for (int c = 0; c < 7; ++c) q[7 + c] = b.q[c], q[c] = 0.0;
    for (int c = 0; c < 6; ++c) v[6 + c] = b.v[c], v[c] = 0.0;
    Frame3 g;
    setFrame3(g, 1, q, v);
    EXPECT_EQ(g.A, f.A);
    EXPECT_EQ(g.w, f.w);
    setFrame3(g, skymbd::kGround, q, v);
    EXPECT_EQ(g.A, Mat3::Identity());
    EXPECT_EQ(g.r, Vec3::Zero());
    EXPECT_EQ(g.w, Vec3::Zero());
  }
  // the deterministic completion of an axis to a basis
  for (int k = 0; k < 20; ++k) {
    const Vec3 h = rng.unit();
    Vec3 f, g;
    completeBasis(h, Vec3::Zero(), f, g);
    EXPECT_EQ(f, perpendicularTo(h));
    EXPECT_NEAR(f.dot(h), 0.0, 4e-15);
    EXPECT_NEAR(f.norm(), 1.0, 1e-15);
    EXPECT_LT((f.cross(g) - h).cwiseAbs().maxCoeff(), 1e-15);
    completeBasis(h, 3.0 * h, f, g);
    EXPECT_EQ(f, perpendicularTo(h));
    const Vec3 ref = rng.vec();
    completeBasis(h, ref, f, g);
    EXPECT_NEAR(f.dot(h), 0.0, 4e-15);
    EXPECT_GT(f.dot(ref), 0.0);
  }
}

// ---- forces ---------------------------------------------------------------------------------

Mat3 randomInertia(Rng& rng) {
  Mat3 B;
  for (int k = 0; k < 9; ++k) B.data()[k] = rng.uniform(-1.0, 1.0);
  return B * B.transpose() + 0.1 * Mat3::Identity();
}

TEST(SpatialForces, GyroscopicTorqueAndKineticEnergy) {
  Rng rng(41);
  for (int k = 0; k < 20; ++k) {
    const Body b = randomBody(rng);
    const Frame3 f = frameOf(b);
    const Mat3 J = randomInertia(rng);
    const double m = rng.uniform(0.5, 3.0);
    double Q[6];
    Gyroscopic::evaluate(J, f, Q);
    // in global axes: -(omega x (A J A^T) omega), brought to body axes
    const Mat3 Jg = f.A * J * f.A.transpose();
    const Vec3 expected = f.A.transpose() * -(f.w.cross(Jg * f.w));
    for (int c = 0; c < 3; ++c) EXPECT_EQ(Q[c], 0.0);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(Q[3 + c], expected[c], 1e-14 * (1 + expected.norm()));
    EXPECT_NEAR(Eigen::Map<const Vec6>(Q).dot(Eigen::Map<const Vec6>(b.v)), 0.0, 1e-13);  // no power
    EXPECT_NEAR(kineticEnergy(m, J, f), 0.5 * m * f.rd.squaredNorm() + 0.5 * f.w.dot(Jg * f.w), 1e-13);
  }
}

/// A force element under test, on one or two bodies.
struct Load {
  std::string name;
  int bodies;
  bool conservative;  // its potential accounts for all its work
  std::function<void(const ForceView3&)> eval;
  std::function<double(const Frame3* const[2])> potential;
  std::function<void(const Frame3* const[2], double&, double&)> power;
  unsigned moves_with = kTranslation | kRotation, rates_with = kTranslation | kRotation;  // the type's declaration
};

template <class E>
Load load(const std::string& name, const typename E::Data& d, bool conservative) {
  return {name,
          E::kBodies,
          conservative,
          [d](const ForceView3& v) { E::evaluate(d, v); },
          [d](const Frame3* const f[2]) { return E::potential(d, f); },
          [d](const Frame3* const f[2], double& dis, double& in) { E::power(d, f, dis, in); },
          E::kMovesWith,
          E::kRatesWith};
}

/// A random geometry whose relative angle is well away from its singularity (f_j along h_i,
/// S = C = 0) at the frames: S^2 + C^2 > 1/4 (it is 1 on an assembled revolute).
JointGeometry3 wellDefinedAngle(Rng& rng, const Frame3& fi, const Frame3& fj) {
  for (;;) {
    const JointGeometry3 g = randomGeometry(rng);
    const RelativeAngle a = relativeAngle(g, fi, fj, 0);
    if (a.S.value * a.S.value + a.C.value * a.C.value > 0.25) return g;
  }
}

std::vector<Load> allLoads(Rng& rng, const Frame3& fi, const Frame3& fj) {
  std::vector<Load> out;
  const double mass = rng.uniform(0.5, 3.0);
  const Vec3 g = rng.vec(-10.0, 10.0);
  out.push_back({"gravity", 1, true, [=](const ForceView3& v) { Gravity::evaluate(mass, g, v.Q[0]); },
                 [=](const Frame3* const f[2]) { return Gravity::potential(mass, g, *f[0]); },
                 [](const Frame3* const[2], double& dis, double& in) { dis = in = 0.0; }});
  for (bool body : {false, true}) {
    out.push_back(load<PointForce>(body ? "follower force" : "force", {rng.vec(), rng.vec(-3, 3), body}, !body));
    out.push_back(load<Torque>(body ? "body torque" : "torque", {rng.vec(-3, 3), body}, false));
  }
  SpringDamper::Data sd{rng.vec(), rng.vec(), rng.uniform(1.0, 5.0), 0.0, rng.uniform(0.2, 1.0), 0.0};
  out.push_back(load<SpringDamper>("spring", sd, true));
  sd.damping = rng.uniform(0.5, 2.0), sd.actuator = rng.uniform(-2.0, 2.0);
  out.push_back(load<SpringDamper>("spring-damper-actuator", sd, false));
  sd.stiffness = 0.0, sd.actuator = 0.0;
  out.push_back(load<SpringDamper>("damper", sd, false));
  RotationalSpringDamper::Data rd;
  rd.joint = wellDefinedAngle(rng, fi, fj);
  // the free angle within 2 of the state's angle: no wrap within the differences
  rd.free_angle = relativeAngle(rd.joint, fi, fj, 0).angle() + rng.uniform(-2.0, 2.0);
  rd.stiffness = rng.uniform(1.0, 5.0);
  out.push_back(load<RotationalSpringDamper>("rotational spring", rd, true));
  rd.damping = rng.uniform(0.5, 2.0), rd.actuator = rng.uniform(-2.0, 2.0);
  out.push_back(load<RotationalSpringDamper>("rotational spring-damper-actuator", rd, false));
  rd.stiffness = 0.0, rd.actuator = 0.0;
  out.push_back(load<RotationalSpringDamper>("rotational damper", rd, false));
  return out;
}

/// Q on the two bodies (zeros for the ground and for a one-body element's second body).
Vec12 forcesOf(const Load& l, const Frame3& fi, const Frame3& fj, bool gi, bool gj) {
  Vec12 Q = Vec12::Constant(std::nan(""));
  ForceView3 v;
  v.what = el::kWantForces;
  v.f[0] = &fi, v.f[1] = &fj;
  v.Q[0] = gi ? nullptr : Q.data();
  v.Q[1] = gj || l.bodies == 1 ? nullptr : Q.data() + 6;
  l.eval(v);
  if (gi) Q.head<6>().setZero();
  if (gj || l.bodies == 1) Q.tail<6>().setZero();
  return Q;
}

double potentialAt(const Load& l, const Body& bi, const double* qi, const Body& bj, const double* qj) {
  const Frame3 fi = frameOf(bi, qi, nullptr), fj = frameOf(bj, qj, nullptr);
  const Frame3* f[2] = {&fi, &fj};
  return l.potential(f);
}

// kMovesWith and kRatesWith, on which System::loadJacobiansSpatial relies (it differences Q
// along nothing else): moving a body along a part its type does not declare, or changing that
// part of its velocity, leaves Q the same to the bit; along a declared part Q changes (for some
// state: so that the check sees the motions)
TEST(SpatialForces, QDependsOnlyOnWhatTheTypeDeclares) {
  Rng rng(47);
  int unchanged = 0, changed = 0;
  for (int state = 0; state < kStates; ++state)
    for (const auto& [bi, bj] : statePairs(rng)) {
      if (bi.ground) continue;
      for (const Load& l : allLoads(rng, frameOf(bi), frameOf(bj))) {
        if (l.name == "gravity") continue;  // a body term, not a load
        const Vec12 Q0 = forcesOf(l, frameOf(bi), frameOf(bj), false, bj.ground);
        for (int k = 0; k < l.bodies; ++k) {
          const Body& b = k == 0 ? bi : bj;
          if (b.ground) continue;
          for (const unsigned part : {kTranslation, kRotation}) {
            const int c0 = part == kTranslation ? 0 : 3;
            for (const bool velocity : {false, true}) {
              Body moved = b;
              for (int c = c0; c < c0 + 3; ++c) {
                if (velocity) moved.v[c] += rng.uniform(-2.0, 2.0);
                else if (part == kTranslation) moved.q[c] += rng.uniform(-0.3, 0.3);  // (retract would round p)
                else {
                  double q[7];
                  retracted(moved.q, c, rng.uniform(-0.3, 0.3), q);
                  std::copy(q, q + 7, moved.q);
                }
              }
              const Vec12 Q = k == 0 ? forcesOf(l, frameOf(moved), frameOf(bj), false, bj.ground)
                                     : forcesOf(l, frameOf(bi), frameOf(moved), false, false);
              const bool declared = ((velocity ? l.rates_with : l.moves_with) & part) != 0;
              const std::string what = l.name + " body " + std::to_string(k) + (velocity ? " velocity " : " position ") +
                                       (part == kTranslation ? "translation" : "rotation");
              if (!declared) {
                for (int r = 0; r < 12; ++r) EXPECT_EQ(Q[r], Q0[r]) << what << " entry " << r;
                ++unchanged;
              } else if (Q != Q0) {
                ++changed;
              }
            }
          }
        }
      }
    }
  EXPECT_GT(unchanged, 100);
  EXPECT_GT(changed, 100);
}

// kAffineInRates (every load type): Q along v + s u is affine in s, for a random u of the two
// bodies' velocities: the second difference Q(2) - 2 Q(1) + Q(0) is rounding
TEST(SpatialForces, QIsAffineInTheVelocities) {
  Rng rng(48);
  int checked = 0;
  for (int state = 0; state < kStates; ++state)
    for (const auto& [bi, bj] : statePairs(rng)) {
      if (bi.ground) continue;
      for (const Load& l : allLoads(rng, frameOf(bi), frameOf(bj))) {
        Body ui = bi, uj = bj;
        double u[12];
        for (double& x : u) x = rng.uniform(-3.0, 3.0);
        const auto at = [&](double s) {
          for (int c = 0; c < 6; ++c) ui.v[c] = bi.v[c] + s * u[c], uj.v[c] = bj.ground ? 0.0 : bj.v[c] + s * u[6 + c];
          return forcesOf(l, frameOf(ui), frameOf(uj), false, bj.ground);
        };
        const Vec12 q0 = at(0.0), q1 = at(1.0), q2 = at(2.0);
        const double scale = 1.0 + std::max({q0.cwiseAbs().maxCoeff(), q1.cwiseAbs().maxCoeff(), q2.cwiseAbs().maxCoeff()});
        EXPECT_LE((q2 - 2.0 * q1 + q0).cwiseAbs().maxCoeff(), 1e-13 * scale) << l.name;
        ++checked;
      }
    }
  EXPECT_GT(checked, 100);
}

TEST(SpatialForces, ConservativeForcesAreMinusTheGradientOfTheirPotentialAlongTheRetraction) {
  Rng rng(42);
  int checked = 0;
  for (int state = 0; state < kStates; ++state)
    for (const auto& [bi, bj] : statePairs(rng)) {
      if (bi.ground) continue;  // one-body loads act on body i
      for (const Load& l : allLoads(rng, frameOf(bi), frameOf(bj))) {
        if (!l.conservative) continue;
        const Vec12 Q = forcesOf(l, frameOf(bi), frameOf(bj), false, bj.ground);
        Vec12 grad = Vec12::Zero();
        for (int k = 0; k < l.bodies; ++k) {
          const Body& b = k == 0 ? bi : bj;
          if (b.ground) continue;
          for (int c = 0; c < 6; ++c) {
            const std::function<double(double)> V = [&](double s) {
              double q[7];
              retracted(b.q, c, s, q);
              return k == 0 ? potentialAt(l, bi, q, bj, bj.q) : potentialAt(l, bi, bi.q, bj, q);
            };
            grad[6 * k + c] = firstDerivative(V);
          }
        }
        EXPECT_LE((Q + grad).cwiseAbs().maxCoeff(), kRel * (1.0 + Q.cwiseAbs().maxCoeff()))
            << l.name << " state " << state << "\nQ = " << Q.transpose() << "\n-grad V = " << -grad.transpose();
        ++checked;
      }
    }
  EXPECT_EQ(checked, kStates * 2 * 4);  // gravity, force, spring, rotational spring
}

TEST(SpatialForces, PowerIsMinusTheRateOfThePotentialMinusDissipatedPlusInput) {
  Rng rng(43);
  for (int state = 0; state < kStates; ++state)
    for (const auto& [bi, bj] : statePairs(rng)) {
      if (bi.ground) continue;
      const Frame3 fi = frameOf(bi), fj = frameOf(bj);
      const Frame3* f[2] = {&fi, &fj};
      for (const Load& l : allLoads(rng, fi, fj)) {
        const Vec12 Q = forcesOf(l, fi, fj, false, bj.ground);
        Vec12 v;
        v << Eigen::Map<const Vec6>(bi.v), Eigen::Map<const Vec6>(bj.v);
        if (l.bodies == 1) v.tail<6>().setZero();
        const std::function<double(double)> V = [&](double s) {
          double qi[7], qj[7], vi[6], vj[6];
          motion(bi, s, qi, vi);
          motion(bj, s, qj, vj);
          return potentialAt(l, bi, qi, bj, qj);
        };
        double dissipated, input;
        l.power(f, dissipated, input);
        const double expected = -firstDerivative(V) - dissipated + input;
        EXPECT_NEAR(Q.dot(v), expected, kRel * (1.0 + Q.cwiseAbs().maxCoeff() * v.cwiseAbs().maxCoeff()))
            << l.name << " state " << state;
        EXPECT_GE(dissipated, 0.0) << l.name;
      }
    }
}

TEST(SpatialForces, DampersDissipateCTimesTheSquaredRateOfTheirCoordinate) {
  Rng rng(44);
  for (int state = 0; state < kStates; ++state)
    for (const auto& [bi, bj] : statePairs(rng)) {
      const Frame3 fi = frameOf(bi), fj = frameOf(bj);
      const double c = rng.uniform(0.5, 2.0);
      SpringDamper::Data sd{rng.vec(), rng.vec(), 0.0, c, 0.7, 0.0};
      RotationalSpringDamper::Data rd;
      rd.joint = wellDefinedAngle(rng, fi, fj);
      rd.damping = c;
      const Load loads[2] = {load<SpringDamper>("damper", sd, false), load<RotationalSpringDamper>("rotational damper", rd, false)};
      for (int kind = 0; kind < 2; ++kind) {
        // the rate of the damper's coordinate (l or theta, unwrapped from its value at s = 0) by
        // differences along the motion
        const double theta0 = relativeAngle(rd.joint, fi, fj, 0).angle();
        const std::function<double(double)> coord = [&](double s) {
          double qi[7], qj[7], vi[6], vj[6];
          motion(bi, s, qi, vi);
          motion(bj, s, qj, vj);
          const Frame3 gi = frameOf(bi, qi, nullptr), gj = frameOf(bj, qj, nullptr);
          return kind == 0 ? SpringDamper::geometry(sd, gi, gj).l
                           : theta0 + std::remainder(relativeAngle(rd.joint, gi, gj, 0).angle() - theta0, 2 * kPi);
        };
        const double rate = firstDerivative(coord);
        const Vec12 Q = forcesOf(loads[kind], fi, fj, bi.ground, bj.ground);
        Vec12 v;
        v << Eigen::Map<const Vec6>(bi.v), Eigen::Map<const Vec6>(bj.v);
        EXPECT_NEAR(Q.dot(v), -c * rate * rate, 1e-8 * (1.0 + c * rate * rate)) << loads[kind].name << " state " << state;
      }
    }
}

TEST(SpatialForces, RotationalSpringTurnsTheBodiesAboutTheRevoluteAxis) {
  Rng rng(45);
  for (int state = 0; state < kStates; ++state) {
    RotationalSpringDamper::Data rd;
    rd.joint = randomGeometry(rng);
    rd.stiffness = rng.uniform(1.0, 5.0);
    rd.free_angle = rng.uniform(-3.0, 3.0);
    const double th = rng.uniform(-3.0, 3.0);
    const auto [bi, bj] = assemble(rng, rd.joint, rotZ(th), Vec3::Zero());
    const Frame3 fi = frameOf(bi, bi.q, nullptr), fj = frameOf(bj, bj.q, nullptr);
    const Vec12 Q = forcesOf(load<RotationalSpringDamper>("rotational spring", rd, true), fi, fj, false, false);
    const double m = rd.stiffness * std::remainder(th - rd.free_angle, 2 * kPi);
    const Vec3 h = fi.A * rd.joint.axis_i;
    EXPECT_LT(Q.segment<3>(0).norm() + Q.segment<3>(6).norm(), 1e-15);
    EXPECT_LT((fi.A * Q.segment<3>(3) - m * h).norm(), 1e-13) << "+m h on body i";
    EXPECT_LT((fj.A * Q.segment<3>(9) + m * h).norm(), 1e-13) << "-m h on body j";
  }
}

TEST(SpatialForces, SpringForceActsAlongTheLineOfItsPoints) {
  Rng rng(46);
  for (int state = 0; state < kStates; ++state) {
    const Body bi = randomBody(rng), bj = randomBody(rng);
    const Frame3 fi = frameOf(bi), fj = frameOf(bj);
    SpringDamper::Data sd{rng.vec(), rng.vec(), rng.uniform(1.0, 5.0), rng.uniform(0.5, 2.0), rng.uniform(0.2, 1.0),
                          rng.uniform(-1.0, 1.0)};
    const Vec12 Q = forcesOf(load<SpringDamper>("spring-damper", sd, false), fi, fj, false, false);
    const auto g = SpringDamper::geometry(sd, fi, fj);
    const double f = sd.stiffness * (g.l - sd.free_length) + sd.damping * g.ld + sd.actuator;
    EXPECT_LT((Q.segment<3>(0) - f * g.e).norm(), 1e-13);
    EXPECT_LT((Q.segment<3>(6) + f * g.e).norm(), 1e-13);
    // the moments about the centres: (A s') x F, in body axes
    EXPECT_LT((fi.A * Q.segment<3>(3) - g.si.cross(f * g.e)).norm(), 1e-13);
    EXPECT_LT((fj.A * Q.segment<3>(9) - g.sj.cross(-f * g.e)).norm(), 1e-13);
  }
}

}  // namespace
