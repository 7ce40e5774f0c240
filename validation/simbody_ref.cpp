// simbody_ref: the canonical mechanisms (examples/, tests/reference/data/README.md; chainN, fourbar) built in
// Simbody 3.7 in RELATIVE (joint) coordinates, integrated with a tight-accuracy error-controlled
// integrator, and written as CSV in skymbd's format, so that skymbd's Cartesian-coordinate
// results can be checked against an independent program (and timed against it). The spatial
// cases (docs/model-format.md "Spatial models") also write the skymbd model file of the same
// mechanism and initial state (--model FILE.yaml).
//
//   simbody_ref chain N -o out.csv [--accuracy 1e-10] [--t-end 5] [--dt 0.05] [options]
//   simbody_ref fourbar -o out.csv [--accuracy 1e-10] [--t-end 5] [--dt 0.02] [options]
//   simbody_ref spatial-double-pendulum [-o out.csv] [--model m.yaml] [--dt 0.01] [options]
//   simbody_ref spatial-fourbar         [-o out.csv] [--model m.yaml] ...   (RSSR)
//   simbody_ref heavy-top               [-o out.csv] [--model m.yaml] ...
//   simbody_ref spatial-chain N [--spherical] [-o out.csv] [--model m.yaml] ...
//
// Options: --ctol TOL         constraint (projection) tolerance, default = accuracy
//          --integrator NAME  merson (default) | fehlberg | cpodes
//          --interpolate      allow the integrator to interpolate to report times
//                             (default: it steps exactly onto every report time)
//          --time-forward [K] no integration: time K forward-dynamics evaluations (realize
//                             Acceleration from Position) at the initial state, print us_per_realize
//          --evals K          the K of --time-forward (default 1000)
//          --dump FILE        spatial --time-forward: write every body's global angular velocity,
//                             centre-of-mass velocity, angular and centre-of-mass acceleration at
//                             the timed state (validation/peer_check.py compares MuJoCo and DART)
//          --model FILE       spatial cases: write the skymbd model file (dimension: 3)
//          --qw-positive      spatial cases: write every quaternion with qw >= 0 (default: the
//                             sign continuous in time, qw >= 0 at t = 0)
//
// stdout: wall_s=<integration wall time>, cpu_s=<its process CPU time>, steps=..., and other
//         integrator statistics (one key=value per line).
// stderr: diagnostics (energy drift; for the fourbar the loop-closure errors over the run; for
//         the spatial cases see validation/README.md).
//
// Build without -DNDEBUG (Debian's Simbody is built without it; see CMakeLists.txt).
#ifdef NDEBUG
#error "simbody_ref must be compiled without -DNDEBUG: Debian's Simbody 3.7 is built without it"
#endif
#include "Simbody.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

using namespace SimTK;

namespace {

struct Options {
    std::string mech;      // "chain" | "fourbar" | one of the spatial cases (isSpatial())
    int n = 0;             // chain length
    std::string out;
    double accuracy = 1e-10;
    double ctol = -1;      // <0: same as accuracy
    double tEnd = 5.0;
    double dt = -1;        // <0: mechanism default
    std::string integrator = "merson";
    bool interpolate = false;
    long timeForward = 0;  // > 0: time this many forward-dynamics realizations instead
    std::string dump;      // spatial --time-forward: the bodies' velocities and accelerations
    std::string model;     // spatial: write the skymbd model file here
    bool spherical = false;   // spatial-chain: spherical joints instead of revolute ones
    bool qwPositive = false;  // spatial: qw >= 0 in every row instead of a continuous sign
    bool isSpatial() const {
        return mech == "spatial-double-pendulum" || mech == "spatial-fourbar" || mech == "heavy-top" ||
               mech == "spatial-chain";
    }
};

[[noreturn]] void usage(const char* msg) {
    if (msg) std::fprintf(stderr, "simbody_ref: %s\n", msg);
    std::fprintf(stderr,
                 "usage: simbody_ref chain N -o out.csv [--accuracy A] [--t-end T] [--dt DT]\n"
                 "       simbody_ref fourbar -o out.csv [--accuracy A] [--t-end T] [--dt DT]\n"
                 "       simbody_ref spatial-double-pendulum|spatial-fourbar|heavy-top [-o out.csv]\n"
                 "                   [--model m.yaml] [--accuracy A] [--t-end T] [--dt DT] [--qw-positive]\n"
                 "       simbody_ref spatial-chain N [--spherical] [-o out.csv] [--model m.yaml] [...]\n"
                 "  further options: --ctol TOL (default = accuracy), --integrator "
                 "merson|fehlberg|cpodes, --interpolate,\n"
                 "  --time-forward [K] | --time-forward --evals K (no -o: time K forward-dynamics\n"
                 "  realizations at the initial state, default K = 1000, print us_per_realize; compare\n"
                 "  skymbd bench), --dump FILE (spatial, with --time-forward: the bodies' global w, v,\n"
                 "  alpha, a at that state)\n");
    std::exit(1);
}

double toDouble(const char* s, const char* what) {
    char* end = nullptr;
    double v = std::strtod(s, &end);
    if (end == s || *end != '\0') usage((std::string("bad number for ") + what).c_str());
    return v;
}

Options parse(int argc, char** argv) {
    Options o;
    if (argc < 2) usage(nullptr);
    int i = 1;
    o.mech = argv[i++];
    if (o.mech == "chain" || o.mech == "spatial-chain") {
        if (i >= argc) usage("chain needs N");
        char* end = nullptr;
        long n = std::strtol(argv[i++], &end, 10);
        if (*end != '\0' || n < 1) usage("N must be a positive integer");
        o.n = static_cast<int>(n);
    } else if (o.mech != "fourbar" && !o.isSpatial()) {
        usage("mechanism must be chain, fourbar, spatial-double-pendulum, spatial-fourbar, heavy-top or "
              "spatial-chain");
    }
    long evals = 0;
    for (; i < argc; ++i) {
        std::string a = argv[i];
        auto val = [&](const char* what) -> const char* {
            if (i + 1 >= argc) usage((std::string(what) + " needs a value").c_str());
            return argv[++i];
        };
        if (a == "-o") o.out = val("-o");
        else if (a == "--accuracy") o.accuracy = toDouble(val("--accuracy"), "--accuracy");
        else if (a == "--ctol") o.ctol = toDouble(val("--ctol"), "--ctol");
        else if (a == "--t-end") o.tEnd = toDouble(val("--t-end"), "--t-end");
        else if (a == "--dt") o.dt = toDouble(val("--dt"), "--dt");
        else if (a == "--integrator") o.integrator = val("--integrator");
        else if (a == "--interpolate") o.interpolate = true;
        else if (a == "--model" && o.isSpatial()) o.model = val("--model");
        else if (a == "--spherical" && o.mech == "spatial-chain") o.spherical = true;
        else if (a == "--qw-positive" && o.isSpatial()) o.qwPositive = true;
        else if (a == "--time-forward") {
            // K is optional: a number right after it, else --evals K or the default
            char* end = nullptr;
            const double k = i + 1 < argc ? std::strtod(argv[i + 1], &end) : 0;
            if (i + 1 < argc && end != argv[i + 1] && *end == '\0') {
                o.timeForward = static_cast<long>(k);
                ++i;
                if (o.timeForward <= 0) usage("--time-forward K needs K >= 1");
            } else if (o.timeForward <= 0) {
                o.timeForward = 1000;
            }
        } else if (a == "--evals") {
            evals = static_cast<long>(toDouble(val("--evals"), "--evals"));
            if (evals <= 0) usage("--evals needs K >= 1");
        } else if (a == "--dump" && o.isSpatial()) o.dump = val("--dump");
        else if (a == "-h" || a == "--help") usage(nullptr);
        else usage(("unknown argument " + a).c_str());
    }
    if (evals > 0) {
        if (o.timeForward <= 0) usage("--evals goes with --time-forward");
        o.timeForward = evals;
    }
    if (!o.dump.empty() && o.timeForward <= 0) usage("--dump goes with --time-forward");
    if (o.out.empty() && o.timeForward <= 0 && o.model.empty())
        usage(o.isSpatial() ? "-o out.csv or --model m.yaml is required" : "-o out.csv is required");
    if (o.dt < 0) o.dt = o.isSpatial() ? 0.01 : (o.mech == "fourbar") ? 0.02 : 0.05;
    if (o.ctol < 0) o.ctol = o.accuracy;
    if (!(o.accuracy > 0 && o.accuracy < 1)) usage("--accuracy must be in (0,1)");
    if (!(o.dt > 0) || !(o.tEnd >= 0)) usage("--dt must be > 0 and --t-end >= 0");
    return o;
}

// Uniform slender rod along its body x axis, frame at the centre of mass:
// Izz = Iyy = m L^2 / 12, Ixx = 0 (only Izz matters for the planar motion).
Body::Rigid rod(double m, double L) {
    const double J = m * L * L / 12.0;
    return Body::Rigid(MassProperties(m, Vec3(0), Inertia(0, J, J)));
}

struct Reported {
    std::string name;
    MobilizedBody mb;
    int parent = -1;  // index in the Reported list of the body whose angle this one's pin is
                      // relative to; -1 = ground.
};

// ============================================================================ spatial cases
//
// A spatial case is first described as skymbd sees it (SpModel: bodies with their mass, inertia
// about the centre of mass in body axes, initial pose and global velocities; joints with their
// points and axes in body axes), then built in Simbody from that description, and written as a
// skymbd model file from the same numbers. Each Simbody body frame IS the skymbd body frame: origin
// at the centre of mass, axes the skymbd body axes, so the inertia is the same six numbers and
// getBodyOriginLocation/Velocity/Acceleration are the centre-of-mass quantities.

struct SpBody {
    std::string name;
    double m = 0;
    Mat33 J{0, 0, 0, 0, 0, 0, 0, 0, 0};  // inertia about the centre of mass, body axes (matrix entries: J(0,1) = Ixy)
    Vec3 p{0.0};   // centre of mass, global
    Rotation R;    // body axes -> global axes
    Vec3 v{0.0};   // centre-of-mass velocity, global
    Vec3 w{0.0};   // angular velocity, GLOBAL axes
};

struct SpJoint {
    std::string name;
    bool revolute = false;  // else spherical
    int bi = -1, bj = -1;   // body indices, -1 = ground
    Vec3 pi{0.0}, pj{0.0};  // joint points in body i / body j axes (global for the ground)
    Vec3 ai{0.0}, aj{0.0};  // revolute: the axis in body i / body j axes
    bool cut = false;       // spherical only: closed by a Constraint::Ball, not a mobilizer
};

struct SpModel {
    std::string name;
    std::vector<std::string> comment;  // lines of the model file's header comment
    std::vector<SpBody> bodies;
    std::vector<SpJoint> joints;
    // heavy top: the body, its symmetry axis in body axes, the fixed point is the ground origin
    int top = -1;
    Vec3 topAxis{0.0};
    double topI1 = 0, topI3 = 0, topL = 0;
};

const Vec3 kGravity(0, -9.81, 0);

// (all nine elements given: GCC's -Warray-bounds misreads Simbody's Mat33(scalar) constructor)
Mat33 diag3(double a, double b, double c) { return Mat33(a, 0, 0, 0, b, 0, 0, 0, c); }

// a solid cylinder of mass m, radius r and length L along body x
Mat33 cylinderX(double m, double r, double L) {
    return diag3(m * r * r / 2, m * (3 * r * r + L * L) / 12, m * (3 * r * r + L * L) / 12);
}

// solid box with edges a, b, c along body x, y, z
Mat33 box(double m, double a, double b, double c) {
    return diag3(m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12);
}

// inertia J_P given in axes P, expressed in body axes B where R_BP takes P to B: R J_P R^T,
// made exactly symmetric
Mat33 turned(const Mat33& JP, const Rotation& R_BP) {
    const Mat33& R = R_BP.asMat33();
    Mat33 J = R * JP * ~R;
    for (int i = 0; i < 3; ++i)
        for (int k = i + 1; k < 3; ++k) J(i, k) = J(k, i) = 0.5 * (J(i, k) + J(k, i));
    return J;
}

Vec3 unit(const Vec3& a) { return a / a.norm(); }

double normInf(const Vec3& a) { return std::max({std::fabs(a[0]), std::fabs(a[1]), std::fabs(a[2])}); }

// the rotation taking unit a to unit b about a x b (the smallest turn); a, b not opposite
Rotation turnOnto(const Vec3& a, const Vec3& b) {
    const Vec3 c = cross(a, b);
    const double s = c.norm(), co = dot(a, b);
    if (s < 1e-14) return Rotation();
    return Rotation(std::atan2(s, co), UnitVec3(c / s));
}

// a. two bodies on spherical joints: a thin rod (principal axes) swinging out of the plane, and a
// box whose body axes are NOT its principal axes (a non-diagonal inertia tensor), tilted out of
// the plane and turning about all three axes.
SpModel makeDoublePendulum() {
    SpModel M;
    M.name = "spatial_double_pendulum";
    SpBody up;
    up.name = "upper";
    up.m = 1.0;
    up.J = cylinderX(1.0, 0.01, 1.0);  // rod of 1 m along body x, radius 0.01 m
    up.p = Vec3(0.5, 0, 0);            // along +x from the fixed point at the origin
    up.R = Rotation();
    up.w = Vec3(0.2, 1.0, 0.5);        // global: spin about the rod, out of the plane (y), in it (z)
    up.v = cross(up.w, up.p);          // the origin is fixed
    SpBody lo;
    lo.name = "lower";
    lo.m = 1.0;
    // a box of 1 x 0.2 x 0.1 m, its edges (principal axes P) turned from the body axes by R_BP
    const Rotation R_BP(0.5, UnitVec3(1, 2, 3));
    lo.J = turned(box(1.0, 1.0, 0.2, 0.1), R_BP);
    const Vec3 sJ2 = R_BP * Vec3(-0.5, 0, 0);  // centre of one end face, body axes
    const Vec3 J2 = up.p + up.R * Vec3(0.5, 0, 0);                  // (1, 0, 0)
    const Vec3 d = unit(Vec3(0.3, -1.0, 0.4));                      // box's long axis at t = 0
    lo.R = turnOnto(Vec3(1, 0, 0), d) * ~R_BP;                      // so R * R_BP * x = d
    lo.p = J2 - lo.R * sJ2;                                         // J2 + 0.5 d
    lo.w = Vec3(1.0, -0.5, 0.3);
    lo.v = up.v + cross(up.w, J2 - up.p) + cross(lo.w, lo.p - J2);
    M.bodies = {up, lo};
    SpJoint j1;
    j1.name = "J1";
    j1.bi = -1;
    j1.bj = 0;
    j1.pi = Vec3(0, 0, 0);
    j1.pj = Vec3(-0.5, 0, 0);
    SpJoint j2;
    j2.name = "J2";
    j2.bi = 0;
    j2.bj = 1;
    j2.pi = Vec3(0.5, 0, 0);
    j2.pj = sJ2;
    M.joints = {j1, j2};
    M.comment = {
        "spatial double pendulum: 'upper' is a rod of 1 kg and 1 m (a cylinder of radius 0.01 m along",
        "body x) on a spherical joint J1 at the origin, along +x, turning at w = (0.2, 1, 0.5) rad/s",
        "(global); 'lower' is a box of 1 kg and 1 x 0.2 x 0.1 m whose edges are turned from its body",
        "axes by 0.5 rad about (1, 2, 3) (so its inertia in body axes is not diagonal), hanging from",
        "upper's end (1, 0, 0) on a spherical joint J2 at the centre of one end face, its long axis",
        "along (0.3, -1, 0.4) (out of the plane), turning at w = (1, -0.5, 0.3) rad/s (global)."};
    return M;
}

// b. RSSR spatial four-bar: crank on a revolute about global z at A = 0, coupler with spherical
// joints at B and C, rocker on a revolute about global x at D. Returns the model and (through
// the out-parameters) the geometry, for the loop-closure check.
struct RssrGeometry {
    double a = 0.3, b = 1.2, c = 0.8;  // crank, coupler, rocker lengths
    Vec3 D{0.2, 0.2, 0.8};             // rocker pivot
    double theta0 = 0.5235987755982988;  // pi/6: initial crank angle from global x about z
    double thetaDot0 = 3.0;               // initial crank speed [rad/s]
    double spin0 = 0.5;                   // initial coupler spin about its own axis B->C [rad/s]
};

SpModel makeRssr(const RssrGeometry& g) {
    const double th = g.theta0;
    const Vec3 B(g.a * std::cos(th), g.a * std::sin(th), 0);
    // rocker tip C = D + c (0, cos psi, sin psi): |C - B| = b gives
    //   w_y cos psi + w_z sin psi = K, w = D - B, K = (b^2 - |w|^2 - c^2) / (2 c)
    const Vec3 w = g.D - B;
    const double K = (g.b * g.b - dot(w, w) - g.c * g.c) / (2 * g.c);
    const double rho = std::hypot(w[1], w[2]);
    if (!(std::fabs(K) < rho)) throw std::runtime_error("RSSR: the loop does not close at theta0");
    const double psi = std::atan2(w[2], w[1]) + std::acos(K / rho);  // the '+' assembly branch
    const Vec3 C = g.D + g.c * Vec3(0, std::cos(psi), std::sin(psi));
    // velocities: B' = thetaDot z x (B - A); C' = psiDot x x (C - D); (C - B).(C' - B') = 0
    const Vec3 vB = g.thetaDot0 * cross(Vec3(0, 0, 1), B);
    const Vec3 tC = cross(Vec3(1, 0, 0), C - g.D);
    const double psiDot = dot(C - B, vB) / dot(C - B, tC);
    const Vec3 vC = psiDot * tC;
    const Vec3 e = (C - B) / g.b;
    // coupler: vC - vB = w2 x (b e): the part of w2 normal to e is e x (vC - vB) / b; its part
    // along e (the spin, an idle degree of freedom of the kinematics) is chosen: spin0
    const Vec3 w2 = cross(e, vC - vB) / g.b + g.spin0 * e;

    SpModel M;
    M.name = "rssr";
    SpBody crank;
    crank.name = "crank";
    crank.m = 1.0;
    crank.J = cylinderX(1.0, 0.02, g.a);
    crank.R = Rotation(th, ZAxis);  // body x along A->B, body z along the axis
    crank.p = 0.5 * B;
    crank.w = Vec3(0, 0, g.thetaDot0);
    crank.v = cross(crank.w, crank.p);
    SpBody coupler;
    coupler.name = "coupler";
    coupler.m = 2.0;
    // body x along B->C; y, z: e x (the global axis most normal to e), normalised, and x cross it
    int k = 0;
    for (int i = 1; i < 3; ++i)
        if (std::fabs(e[i]) < std::fabs(e[k])) k = i;
    Vec3 ek(0.0);
    ek[k] = 1;
    const Vec3 zc = unit(cross(e, ek)), yc = cross(zc, e);
    Mat33 Rc;
    for (int i = 0; i < 3; ++i) {
        Rc(i, 0) = e[i];
        Rc(i, 1) = yc[i];
        Rc(i, 2) = zc[i];
    }
    coupler.R = Rotation(Rc);  // orthonormal to round-off
    // a bar of 1.2 x 0.12 x 0.06 m whose cross-section is turned 30 degrees about its length:
    // non-diagonal inertia (Iyz) in body axes, and a spin inertia Ixx that is not small
    coupler.J = turned(box(2.0, g.b, 0.12, 0.06), Rotation(Pi / 6, XAxis));
    coupler.p = 0.5 * (B + C);
    coupler.w = w2;
    coupler.v = vB + cross(w2, coupler.p - B);
    SpBody rocker;
    rocker.name = "rocker";
    rocker.m = 1.5;
    rocker.J = cylinderX(1.5, 0.02, g.c);
    // body axes at psi = 0: x = global y, y = global z, z = global x (the axis); then turned by psi
    const Mat33 R0(0, 0, 1,
                   1, 0, 0,
                   0, 1, 0);
    rocker.R = Rotation(psi, XAxis) * Rotation(R0);
    rocker.p = 0.5 * (g.D + C);
    rocker.w = Vec3(psiDot, 0, 0);
    rocker.v = cross(rocker.w, rocker.p - g.D);
    M.bodies = {crank, coupler, rocker};

    SpJoint jA, jB, jC, jD;
    jA.name = "A";
    jA.revolute = true;
    jA.bi = -1;
    jA.bj = 0;
    jA.pi = Vec3(0, 0, 0);
    jA.pj = Vec3(-g.a / 2, 0, 0);
    jA.ai = Vec3(0, 0, 1);
    jA.aj = Vec3(0, 0, 1);
    jB.name = "B";
    jB.bi = 0;
    jB.bj = 1;
    jB.pi = Vec3(g.a / 2, 0, 0);
    jB.pj = Vec3(-g.b / 2, 0, 0);
    jC.name = "C";
    jC.bi = 1;
    jC.bj = 2;
    jC.pi = Vec3(g.b / 2, 0, 0);
    jC.pj = Vec3(g.c / 2, 0, 0);
    jC.cut = true;  // Simbody: Constraint::Ball (the rocker is on its own mobilizer D)
    jD.name = "D";
    jD.revolute = true;
    jD.bi = -1;
    jD.bj = 2;
    jD.pi = g.D;
    jD.pj = Vec3(-g.c / 2, 0, 0);
    jD.ai = Vec3(1, 0, 0);
    jD.aj = Vec3(0, 0, 1);
    M.joints = {jA, jB, jC, jD};
    char buf[256];
    M.comment = {
        "RSSR spatial four-bar: crank (1 kg, 0.3 m, cylinder of radius 0.02 m along body x) on a",
        "revolute joint A about global z at the origin; coupler (2 kg, a bar of 1.2 x 0.12 x 0.06 m",
        "along body x, its cross-section turned 30 deg about its length: Iyz != 0) on spherical joints",
        "B and C at its ends; rocker (1.5 kg, 0.8 m, cylinder of radius 0.02 m along body x) on a",
        "revolute joint D about global x at (0.2, 0.2, 0.8) (body z is its axis). Gravity, no driver.",
    };
    std::snprintf(buf, sizeof buf,
                  "Initial state: crank angle pi/6 from x, crank speed %g rad/s about +z; rocker angle and speed,",
                  g.thetaDot0);
    M.comment.push_back(buf);
    std::snprintf(buf, sizeof buf,
                  "coupler velocities from the closed loop; coupler spin about its axis B->C %g rad/s.",
                  g.spin0);
    M.comment.push_back(buf);
    return M;
}

// c. heavy symmetric top on a spherical joint at the origin: symmetry axis body z, centre of mass
// at distance l from the fixed point along it, tilted from the vertical (global y) by theta0
// about global z, spinning at omega3 about its axis plus a precession rate phiDot0 about the
// vertical (no nutation rate at t = 0: theta0 is a turning point of the nutation).
SpModel makeHeavyTop() {
    const double m = 1.0, l = 0.05, I1 = 2.0e-3, I3 = 3.0e-3;
    const double theta0 = 0.5, omega3 = 60.0, phiDot0 = 1.5;
    SpModel M;
    M.name = "heavy_top";
    SpBody top;
    top.name = "top";
    top.m = m;
    top.J = diag3(I1, I1, I3);
    // body z -> global y (the turn by -pi/2 about x, written exactly), then tilt by theta0 about
    // global z
    const Mat33 Rx(1, 0, 0,
                   0, 0, 1,
                   0, -1, 0);
    top.R = Rotation(theta0, ZAxis) * Rotation(Rx);
    const Vec3 k = top.R * Vec3(0, 0, 1);  // (-sin theta0, cos theta0, 0)
    top.p = l * k;
    top.w = phiDot0 * Vec3(0, 1, 0) + (omega3 - phiDot0 * std::cos(theta0)) * k;  // w . k = omega3
    top.v = cross(top.w, top.p);
    M.bodies = {top};
    SpJoint j;
    j.name = "tip";
    j.bi = -1;
    j.bj = 0;
    j.pi = Vec3(0, 0, 0);
    j.pj = Vec3(0, 0, -l);
    M.joints = {j};
    M.top = 0;
    M.topAxis = Vec3(0, 0, 1);
    M.topI1 = I1;
    M.topI3 = I3;
    M.topL = l;
    M.comment = {
        "heavy symmetric top: 1 kg, inertia about the centre of mass I1 = I2 = 2e-3, I3 = 3e-3 kg m^2",
        "(symmetry axis body z), centre of mass 0.05 m from the fixed point along body z, on a",
        "spherical joint at the origin. Its axis is tilted 0.5 rad from the vertical (global y) towards",
        "-x; it spins at w.k = 60 rad/s about its axis k and precesses at 1.5 rad/s about +y, with no",
        "nutation rate at t = 0: w = 1.5 y + (60 - 1.5 cos 0.5) k."};
    return M;
}

// d. N uniform rods (1 kg, 1 m, cylinders of radius 0.01 m along body x), joint k at the end of
// rod k-1 (the origin for k = 1) and the start of rod k, its axis a_k = (0, -sin((k-1) pi/4),
// cos((k-1) pi/4)) in both bodies' axes (each axis turned 45 degrees about the rod from the
// previous one); the chain bent by 0.3 rad about every a_k from the straight line along +x;
// at rest. With spherical = true the same bodies and initial state on spherical joints.
SpModel makeSpatialChain(int n, bool spherical) {
    SpModel M;
    M.name = "spatial_chain" + std::to_string(n) + (spherical ? "_spherical" : "_revolute");
    const double L = 1.0, bend = 0.3;
    Rotation R;                 // orientation of the previous rod (ground: identity)
    Vec3 P(0.0);                // joint point, global
    for (int k = 1; k <= n; ++k) {
        // (cos, sin) of (k-1) pi/4, exactly where they are 0 or +-1
        static const double h = std::sqrt(0.5);
        static const double cs[8][2] = {{1, 0}, {h, h}, {0, 1}, {-h, h}, {-1, 0}, {-h, -h}, {0, -1}, {h, -h}};
        const Vec3 a(0, -cs[(k - 1) % 8][1], cs[(k - 1) % 8][0]);
        R = R * Rotation(bend, UnitVec3(a));
        SpBody b;
        b.name = "link" + std::to_string(k);
        b.m = 1.0;
        b.J = cylinderX(1.0, 0.01, L);
        b.R = R;
        b.p = P + R * Vec3(L / 2, 0, 0);
        M.bodies.push_back(b);
        SpJoint j;
        j.name = "J" + std::to_string(k);
        j.revolute = !spherical;
        j.bi = k - 2;
        j.bj = k - 1;
        j.pi = k == 1 ? Vec3(0, 0, 0) : Vec3(L / 2, 0, 0);
        j.pj = Vec3(-L / 2, 0, 0);
        if (!spherical) {
            j.ai = a;
            j.aj = a;
        }
        M.joints.push_back(j);
        P = P + R * Vec3(L, 0, 0);
    }
    M.comment = {
        "spatial chain: " + std::to_string(n) +
            " uniform rods of 1 kg and 1 m (cylinders of radius 0.01 m along body x), rod k joined to",
        std::string("rod k-1 (rod 1 to the ground at the origin) by a ") + (spherical ? "spherical" : "revolute") +
            " joint Jk at the end of rod k-1 and the start",
        "of rod k. The chain is bent from the straight line along +x by 0.3 rad at every joint about",
        std::string("a_k = (0, -sin((k-1) pi/4), cos((k-1) pi/4)) in rod k-1's axes (") +
            (spherical ? "the axes of the revolute chain's joints" : "the joints' axes") + "),",
        "each axis turned 45 deg about the rod from the one before. At rest; gravity -y."};
    return M;
}

// ---- model file
std::string num(double x) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", x + 0.0);  // + 0.0: no "-0"
    return b;
}
std::string vec(const Vec3& v) { return "[" + num(v[0]) + ", " + num(v[1]) + ", " + num(v[2]) + "]"; }

Vec4 quat(const Rotation& R) {  // [w, x, y, z], canonical (w >= 0)
    const Quaternion q = R.convertRotationToQuaternion();
    Vec4 r = q.asVec4();
    if (r[0] < 0) r = -r;
    return r;
}

void writeModel(const SpModel& M, const Options& o, const std::string& command) {
    FILE* f = std::fopen(o.model.c_str(), "w");
    if (!f) throw std::runtime_error("cannot open " + o.model);
    std::fprintf(f, "# skymbd spatial model (docs/model-format.md), written by validation/simbody_ref:\n");
    std::fprintf(f, "#   %s\n", command.c_str());
    std::fprintf(f, "# (the same command with -o REF.csv [--accuracy A] writes Simbody's trajectory of exactly this\n"
                    "# mechanism and initial state; validation/README.md)\n#\n");
    for (const auto& c : M.comment) std::fprintf(f, "# %s\n", c.c_str());
    std::fprintf(f, "dimension: 3\nname: %s\ngravity: %s\nbodies:\n", M.name.c_str(), vec(kGravity).c_str());
    for (const SpBody& b : M.bodies) {
        const Vec4 q = quat(b.R);
        std::fprintf(f,
                     "  - {name: %s, mass: %s, inertia: [%s, %s, %s, %s, %s, %s], position: %s, "
                     "orientation: [%s, %s, %s, %s], velocity: %s, angular_velocity: %s}\n",
                     b.name.c_str(), num(b.m).c_str(), num(b.J(0, 0)).c_str(), num(b.J(1, 1)).c_str(),
                     num(b.J(2, 2)).c_str(), num(b.J(0, 1)).c_str(), num(b.J(0, 2)).c_str(),
                     num(b.J(1, 2)).c_str(), vec(b.p).c_str(), num(q[0]).c_str(), num(q[1]).c_str(),
                     num(q[2]).c_str(), num(q[3]).c_str(), vec(b.v).c_str(), vec(b.w).c_str());
    }
    std::fprintf(f, "joints:\n");
    auto bname = [&](int i) { return i < 0 ? std::string("ground") : M.bodies[static_cast<size_t>(i)].name; };
    for (const SpJoint& j : M.joints) {
        std::fprintf(f, "  - {name: %s, type: %s, body_i: %s, body_j: %s, point_i: %s, point_j: %s",
                     j.name.c_str(), j.revolute ? "revolute" : "spherical", bname(j.bi).c_str(),
                     bname(j.bj).c_str(), vec(j.pi).c_str(), vec(j.pj).c_str());
        if (j.revolute) std::fprintf(f, ", axis_i: %s, axis_j: %s", vec(j.ai).c_str(), vec(j.aj).c_str());
        std::fprintf(f, "}\n");
    }
    std::fprintf(f, "simulation: {t_end: %s, report_step: %s}\n", num(o.tEnd).c_str(), num(o.dt).c_str());
    if (std::fclose(f) != 0) throw std::runtime_error("error writing " + o.model);
}

// ---- heavy top: closed-form nutation bounds. With u = cos(theta) (theta the tilt of the axis
// from the vertical), I1' = I1 + m l^2 about the fixed point, the conserved energy E, vertical
// angular momentum Ly (about the fixed point) and spin w3:
//   u'^2 = f(u) = (1 - u^2)(alpha - beta u) - (bb - aa u)^2,
//   alpha = (2E - I3 w3^2)/I1', beta = 2 m g l / I1', aa = I3 w3 / I1', bb = Ly / I1'.
// The axis nutates between the two roots of f in [-1, 1]. Returns them (u_low, u_high).
std::pair<double, double> nutationBounds(double m, double g, double l, double I1, double I3, double E,
                                         double Ly, double w3, double u0) {
    const double I1p = I1 + m * l * l;
    const double alpha = (2 * E - I3 * w3 * w3) / I1p, beta = 2 * m * g * l / I1p;
    const double aa = I3 * w3 / I1p, bb = Ly / I1p;
    // f(u) = c3 u^3 + c2 u^2 + c1 u + c0
    const double c3 = beta, c2 = -alpha - aa * aa, c1 = 2 * aa * bb - beta, c0 = alpha - bb * bb;
    auto f = [&](double u) { return ((c3 * u + c2) * u + c1) * u + c0; };
    // roots by bisection on sign changes over [-1, 1] (f(+-1) <= 0; f > 0 between the roots)
    std::vector<double> roots;
    const int N = 200000;
    double ua = -1, fa = f(ua);
    for (int i = 1; i <= N; ++i) {
        double ub = -1 + 2.0 * i / N, fb = f(ub);
        if ((fa <= 0) != (fb <= 0)) {
            double lo = ua, hi = ub, flo = fa;
            for (int it = 0; it < 200; ++it) {
                const double mid = 0.5 * (lo + hi), fm = f(mid);
                if ((fm <= 0) == (flo <= 0)) {
                    lo = mid;
                    flo = fm;
                } else {
                    hi = mid;
                }
            }
            roots.push_back(0.5 * (lo + hi));
        }
        ua = ub;
        fa = fb;
    }
    if (roots.size() == 2) return {roots[0], roots[1]};
    // u0 is a double root of the sampled picture or the roots are closer than the grid: fall
    // back to deflation of the root u0 (theta' = 0 at t = 0)
    const double q2 = c3, q1 = c2 + u0 * q2, q0 = c1 + u0 * q1;
    const double disc = std::sqrt(std::max(0.0, q1 * q1 - 4 * q2 * q0));
    const double r1 = (-q1 - disc) / (2 * q2), r2 = (-q1 + disc) / (2 * q2);
    const double other = std::fabs(r1) <= 1 ? r1 : r2;
    return {std::min(u0, other), std::max(u0, other)};
}

int runSpatial(const Options& o, const std::string& command) {
    RssrGeometry rssr;
    SpModel M = o.mech == "spatial-double-pendulum" ? makeDoublePendulum()
                : o.mech == "spatial-fourbar"       ? makeRssr(rssr)
                : o.mech == "heavy-top"             ? makeHeavyTop()
                                                    : makeSpatialChain(o.n, o.spherical);
    if (!o.model.empty()) writeModel(M, o, command);

    MultibodySystem system;
    SimbodyMatterSubsystem matter(system);
    GeneralForceSubsystem forces(system);
    Force::Gravity gravity(forces, matter, kGravity);

    const size_t nb = M.bodies.size();
    std::vector<MobilizedBody> mobod(nb);
    std::vector<bool> made(nb, false);
    std::vector<Transform> X_PF(nb), X_BM(nb);  // the mobilizer frames of each body's tree joint
    std::vector<int> parentOf(nb, -1);
    auto bodyRef = [&](int b) -> MobilizedBody& {
        return b < 0 ? static_cast<MobilizedBody&>(matter.updGround()) : mobod[static_cast<size_t>(b)];
    };
    for (const SpJoint& j : M.joints) {
        if (j.cut) continue;
        if (j.bj < 0 || made[static_cast<size_t>(j.bj)] || (j.bi >= 0 && !made[static_cast<size_t>(j.bi)]))
            throw std::runtime_error("joint " + j.name + ": not a tree joint in order");
        const size_t b = static_cast<size_t>(j.bj);
        const Mat33& J = M.bodies[b].J;
        const Body::Rigid body(MassProperties(M.bodies[b].m, Vec3(0),
                                              Inertia(J(0, 0), J(1, 1), J(2, 2), J(0, 1), J(0, 2), J(1, 2))));
        if (j.revolute) {  // a Pin turns about the common z axis of F and M
            X_PF[b] = Transform(Rotation(UnitVec3(j.ai), ZAxis), j.pi);
            X_BM[b] = Transform(Rotation(UnitVec3(j.aj), ZAxis), j.pj);
            mobod[b] = MobilizedBody::Pin(bodyRef(j.bi), X_PF[b], body, X_BM[b]);
        } else {           // a Ball: F and M parallel to the body frames
            X_PF[b] = Transform(j.pi);
            X_BM[b] = Transform(j.pj);
            mobod[b] = MobilizedBody::Ball(bodyRef(j.bi), X_PF[b], body, X_BM[b]);
        }
        parentOf[b] = j.bi;
        made[b] = true;
    }
    for (size_t b = 0; b < nb; ++b)
        if (!made[b]) throw std::runtime_error("body " + M.bodies[b].name + " has no tree joint");
    struct Cut {
        const SpJoint* j;
    };
    std::vector<Cut> cuts;
    for (const SpJoint& j : M.joints)
        if (j.cut) {
            Constraint::Ball(bodyRef(j.bi), j.pi, bodyRef(j.bj), j.pj);
            cuts.push_back({&j});
        }

    // ---- the initial state: each mobilizer fitted to the bodies' poses and velocities
    State state = system.realizeTopology();
    system.realizeModel(state);
    auto X_G = [&](int b) {
        return b < 0 ? Transform() : Transform(M.bodies[static_cast<size_t>(b)].R, M.bodies[static_cast<size_t>(b)].p);
    };
    for (size_t b = 0; b < nb; ++b) {
        const Transform X_FM = ~X_PF[b] * ~X_G(parentOf[b]) * X_G(static_cast<int>(b)) * X_BM[b];
        mobod[b].setQToFitTransform(state, X_FM);
    }
    system.realize(state, Stage::Position);
    for (size_t b = 0; b < nb; ++b) {
        const int p = parentOf[b];
        const Vec3 wP = p < 0 ? Vec3(0) : M.bodies[static_cast<size_t>(p)].w;
        const Rotation R_GF = X_G(p).R() * X_PF[b].R();
        mobod[b].setUToFitAngularVelocity(state, ~R_GF * (M.bodies[b].w - wP));  // w_FM in F
    }
    system.realize(state, Stage::Velocity);

    // loop-closure errors of the cut joints: position, velocity, acceleration (max norms)
    auto closure = [&](const State& s, Stage st) {
        Vec3 e(0);
        for (const Cut& c : cuts) {
            const MobilizedBody& A = bodyRef(c.j->bi);
            const MobilizedBody& Bb = bodyRef(c.j->bj);
            e[0] = std::max(e[0], (A.findStationLocationInGround(s, c.j->pi) -
                                   Bb.findStationLocationInGround(s, c.j->pj)).norm());
            if (st >= Stage::Velocity)
                e[1] = std::max(e[1], (A.findStationVelocityInGround(s, c.j->pi) -
                                       Bb.findStationVelocityInGround(s, c.j->pj)).norm());
            if (st >= Stage::Acceleration)
                e[2] = std::max(e[2], (A.findStationAccelerationInGround(s, c.j->pi) -
                                       Bb.findStationAccelerationInGround(s, c.j->pj)).norm());
        }
        return e;
    };
    // the state Simbody starts from against the model's numbers (the model file)
    {
        double dp = 0, dR = 0, dv = 0, dw = 0, dj = 0;
        for (size_t b = 0; b < nb; ++b) {
            const SpBody& B = M.bodies[b];
            dp = std::max(dp, normInf(mobod[b].getBodyOriginLocation(state) - B.p));
            const Mat33 D = mobod[b].getBodyRotation(state).asMat33() - B.R.asMat33();
            for (int i = 0; i < 3; ++i)
                for (int k = 0; k < 3; ++k) dR = std::max(dR, std::fabs(D(i, k)));
            dv = std::max(dv, normInf(mobod[b].getBodyOriginVelocity(state) - B.v));
            dw = std::max(dw, normInf(mobod[b].getBodyAngularVelocity(state) - B.w));
        }
        for (const SpJoint& j : M.joints) {  // every joint of the file holds at the start
            dj = std::max(dj, (X_G(j.bi).p() + X_G(j.bi).R() * j.pi - X_G(j.bj).p() - X_G(j.bj).R() * j.pj).norm());
            if (j.revolute)
                dj = std::max(dj, (X_G(j.bi).R() * j.ai - X_G(j.bj).R() * j.aj).norm());
        }
        const Vec3 c = closure(state, Stage::Velocity);
        std::fprintf(stderr,
                     "%s: initial state of Simbody vs the model's numbers: max |dr| = %.2e m, |dA| = %.2e, "
                     "|dv| = %.2e m/s, |dw| = %.2e rad/s; joints of the file at the start: %.2e; "
                     "loop closure %.2e m, %.2e m/s\n",
                     M.name.c_str(), dp, dR, dv, dw, dj, c[0], c[1]);
        // The chain's orientations are products of N rotations (R_k = R_(k-1) Rot(a_k, 0.3)), in the
        // file and in Simbody alike, and their round-off grows with N (|dr| 1.3e-10 m at N = 1024,
        // 1.9e-7 m at N = 10^4; about 2e-19 N^3): the tolerance grows like N^3 from 1e-12 (N <= 100).
        const double tol = o.mech == "spatial-chain" ? std::max(1e-12, 1e-18 * std::pow(double(o.n), 3)) : 1e-12;
        if (!(std::max({dp, dR, dv, dw, dj, c[0], c[1]}) < tol))
            throw std::runtime_error("the Simbody initial state does not reproduce the model");
    }
    if (o.out.empty() && o.timeForward <= 0) return 0;  // --model only

    if (o.timeForward > 0) {
        bool rest = true;
        for (const SpBody& B : M.bodies) rest = rest && normInf(B.w) == 0 && normInf(B.v) == 0;
        if (rest)
            for (int i = 0; i < state.getNU(); ++i) state.updU()[i] = 0.1 * (1 + i % 3);
        system.realize(state, Stage::Acceleration);
        if (!o.dump.empty()) {
            FILE* f = std::fopen(o.dump.c_str(), "w");
            if (!f) throw std::runtime_error("cannot open " + o.dump);
            std::fprintf(f, "# simbody_ref %s: body wx wy wz vx vy vz alphax alphay alphaz ax ay az x y z ex ey ez "
                            "(global axes; v, a of the centre of mass; x y z the centre of mass, e the body x axis)\n",
                         M.name.c_str());
            for (size_t b = 0; b < nb; ++b) {
                const Vec3 vals[6] = {mobod[b].getBodyAngularVelocity(state), mobod[b].getBodyOriginVelocity(state),
                                      mobod[b].getBodyAngularAcceleration(state),
                                      mobod[b].getBodyOriginAcceleration(state), mobod[b].getBodyOriginLocation(state),
                                      Vec3(mobod[b].getBodyRotation(state).x())};
                std::fprintf(f, "%s", M.bodies[b].name.c_str());
                for (const Vec3& x : vals) std::fprintf(f, " %.17g %.17g %.17g", x[0], x[1], x[2]);
                std::fprintf(f, "\n");
            }
            if (std::fclose(f) != 0) throw std::runtime_error("error writing " + o.dump);
        }
        const auto f0 = std::chrono::steady_clock::now();
        for (long k = 0; k < o.timeForward; ++k) {
            state.invalidateAllCacheAtOrAbove(Stage::Position);
            system.realize(state, Stage::Acceleration);
        }
        const auto f1 = std::chrono::steady_clock::now();
        std::printf("us_per_realize=%.6g\n",
                    1e6 * std::chrono::duration<double>(f1 - f0).count() / static_cast<double>(o.timeForward));
        std::printf("evals=%ld nq=%d nu=%d\n", o.timeForward, state.getNQ(), state.getNU());
        return 0;
    }

    std::unique_ptr<Integrator> integ;
    if (o.integrator == "merson") integ.reset(new RungeKuttaMersonIntegrator(system));
    else if (o.integrator == "fehlberg") integ.reset(new RungeKuttaFeldbergIntegrator(system));
    else if (o.integrator == "cpodes") integ.reset(new CPodesIntegrator(system, CPodes::BDF, CPodes::Newton));
    else usage("unknown --integrator");
    integ->setAccuracy(o.accuracy);
    integ->setConstraintTolerance(o.ctol);
    integ->setAllowInterpolation(o.interpolate);
    const bool perStep = !cuts.empty() || M.top >= 0;  // closure / nutation checks at every step
    integ->setReturnEveryInternalStep(perStep);

    // heavy top: conserved vertical angular momentum about the fixed point (the origin) and spin
    const Vec3 up(0, 1, 0);
    auto topLy = [&](const State& s) {
        const MobilizedBody& b = mobod[static_cast<size_t>(M.top)];
        const Rotation& R = b.getBodyRotation(s);
        const Vec3 w = b.getBodyAngularVelocity(s);
        const Vec3 L = M.bodies[static_cast<size_t>(M.top)].m * cross(b.getBodyOriginLocation(s), b.getBodyOriginVelocity(s)) +
                       R * (M.bodies[static_cast<size_t>(M.top)].J * (~R * w));
        return dot(L, up);
    };
    auto topAxis = [&](const State& s) { return mobod[static_cast<size_t>(M.top)].getBodyRotation(s) * M.topAxis; };
    auto topSpin = [&](const State& s) {
        return dot(mobod[static_cast<size_t>(M.top)].getBodyAngularVelocity(s), topAxis(s));
    };

    const long nrep = static_cast<long>(std::floor(o.tEnd / o.dt + 1e-9));
    const size_t ncol = 1 + 19 * nb;
    std::vector<double> rows;
    rows.reserve(static_cast<size_t>(nrep + 1) * ncol);
    std::vector<Vec4> prevQ(nb, Vec4(0));
    double minQdot = 1;  // smallest |q . q_previous| seen (sign continuity margin)
    double e0 = 0, maxDE = 0, ly0 = 0, maxDLy = 0, w30 = 0, maxDw3 = 0;
    Vec3 maxClosure(0);
    double maxClosureStep = 0;
    bool first = true;

    auto quatOf = [&](const State& s, size_t b) {
        Vec4 q = mobod[b].getBodyRotation(s).convertRotationToQuaternion().asVec4();
        if (q[0] < 0) q = -q;
        if (prevQ[b].normSqr() > 0) {
            const double d = dot(q, prevQ[b]);
            minQdot = std::min(minQdot, std::fabs(d));
            if (!o.qwPositive && d < 0) q = -q;
        }
        prevQ[b] = q;
        return q;
    };

    auto record = [&](const State& sIn) {
        State s = sIn;
        system.realize(s, Stage::Acceleration);
        rows.push_back(s.getTime());
        for (size_t b = 0; b < nb; ++b) {
            const MobilizedBody& mb = mobod[b];
            const Vec3 p = mb.getBodyOriginLocation(s);
            const Vec4 q = quatOf(s, b);
            const Vec3 v = mb.getBodyOriginVelocity(s);
            const Vec3 w = mb.getBodyAngularVelocity(s);
            const Vec3 a = mb.getBodyOriginAcceleration(s);
            const Vec3 al = mb.getBodyAngularAcceleration(s);
            const double vals[19] = {p[0], p[1], p[2], q[0], q[1], q[2], q[3], v[0],  v[1], v[2],
                                     w[0], w[1], w[2], a[0], a[1], a[2], al[0], al[1], al[2]};
            rows.insert(rows.end(), vals, vals + 19);
        }
        const double E = system.calcEnergy(s);
        if (first) e0 = E;
        maxDE = std::max(maxDE, std::fabs(E - e0));
        if (M.top >= 0) {
            if (first) {
                ly0 = topLy(s);
                w30 = topSpin(s);
            }
            maxDLy = std::max(maxDLy, std::fabs(topLy(s) - ly0));
            maxDw3 = std::max(maxDw3, std::fabs(topSpin(s) - w30));
        }
        const Vec3 c = closure(s, Stage::Acceleration);
        for (int k = 0; k < 3; ++k) maxClosure[k] = std::max(maxClosure[k], c[k]);
        first = false;
    };

    // heavy top: extremes of u = cos(tilt) = k_y over the run, from every internal step: where
    // u' = (w x k)_y changes sign between two steps, the extremum of the cubic Hermite
    // interpolant of (u, u') on that step
    double uMin = 2, uMax = -2;
    double tPrev = 0, uPrev = 0, dPrev = 0;
    bool havePrev = false;
    int nutationTurns = 0;
    auto topStep = [&](const State& s) {
        const Vec3 k = topAxis(s);
        const double u = k[1];
        const double du = cross(mobod[static_cast<size_t>(M.top)].getBodyAngularVelocity(s), k)[1];
        const double t = s.getTime();
        if (havePrev && t > tPrev && ((dPrev > 0) != (du > 0))) {
            const double h = t - tPrev;
            const double A = 6 * uPrev + 3 * h * dPrev - 6 * u + 3 * h * du;
            const double B = -6 * uPrev - 4 * h * dPrev + 6 * u - 2 * h * du;
            const double C = h * dPrev;
            double sx = -1;
            if (std::fabs(A) < 1e-300) sx = -C / B;
            else {
                const double disc = std::sqrt(std::max(0.0, B * B - 4 * A * C));
                for (double r : {(-B - disc) / (2 * A), (-B + disc) / (2 * A)})
                    if (r >= -1e-9 && r <= 1 + 1e-9) sx = r;
            }
            if (sx >= -1e-9) {
                const double x = std::min(1.0, std::max(0.0, sx));
                const double h00 = 2 * x * x * x - 3 * x * x + 1, h10 = x * x * x - 2 * x * x + x;
                const double h01 = -2 * x * x * x + 3 * x * x, h11 = x * x * x - x * x;
                const double ue = h00 * uPrev + h10 * h * dPrev + h01 * u + h11 * h * du;
                uMin = std::min(uMin, ue);
                uMax = std::max(uMax, ue);
                ++nutationTurns;
            }
        }
        uMin = std::min(uMin, u);
        uMax = std::max(uMax, u);
        tPrev = t;
        uPrev = u;
        dPrev = du;
        havePrev = true;
    };

    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    integ->initialize(state);
    record(integ->getState());
    if (M.top >= 0) topStep(integ->getState());
    for (long k = 1; k <= nrep; ++k) {
        const double tr = k * o.dt;
        while (integ->getTime() < tr - 1e-12 * std::max(1.0, tr)) {
            const Integrator::SuccessfulStepStatus st = integ->stepTo(tr);
            if (perStep) {
                const State& s = integ->getState();
                if (!cuts.empty()) maxClosureStep = std::max(maxClosureStep, closure(s, Stage::Position)[0]);
                if (M.top >= 0) topStep(s);
                for (size_t b = 0; b < nb; ++b) quatOf(s, b);  // sign continuity over the steps
            }
            if (st == Integrator::EndOfSimulation && integ->getTime() < tr - 1e-12)
                throw std::runtime_error("integrator ended the simulation at t=" + std::to_string(integ->getTime()) +
                                         ": " + Integrator::getTerminationReasonString(integ->getTerminationReason()));
        }
        record(integ->getState());
    }
    const auto t1 = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(t1 - t0).count();
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;

    FILE* f = std::fopen(o.out.c_str(), "w");
    if (!f) throw std::runtime_error("cannot open " + o.out);
    std::fputs("t", f);
    static const char* q[19] = {"x",  "y",  "z",  "qw", "qx", "qy", "qz", "vx",     "vy",     "vz",
                                "wx", "wy", "wz", "ax", "ay", "az", "alphax", "alphay", "alphaz"};
    for (const auto& b : M.bodies)
        for (const char* qq : q) std::fprintf(f, ",%s.%s", b.name.c_str(), qq);
    std::fputc('\n', f);
    for (size_t r = 0; r < rows.size() / ncol; ++r) {
        for (size_t c = 0; c < ncol; ++c) std::fprintf(f, c ? ",%.17g" : "%.17g", rows[r * ncol + c]);
        std::fputc('\n', f);
    }
    if (std::fclose(f) != 0) throw std::runtime_error("error writing " + o.out);

    std::printf("wall_s=%.6f\n", wall);
    std::printf("cpu_s=%.6f\n", cpu);
    std::printf("steps=%d\n", integ->getNumStepsTaken());
    std::printf("steps_attempted=%d\n", integ->getNumStepsAttempted());
    std::printf("error_test_failures=%d\n", integ->getNumErrorTestFailures());
    std::printf("realizations=%d\n", integ->getNumRealizations());
    std::printf("projections=%d\n", integ->getNumProjections());
    std::printf("integrator=%s accuracy=%g ctol=%g bodies=%zu frames=%zu\n", integ->getMethodName(), o.accuracy,
                o.ctol, nb, rows.size() / ncol);
    std::fprintf(stderr, "%s: E(0) = %.17g J, max |E(t) - E(0)| over report times: %.3e J\n", M.name.c_str(), e0,
                 maxDE);
    std::fprintf(stderr, "%s: quaternion sign: %s; smallest |q(t) . q(previous)| %.3f\n", M.name.c_str(),
                 o.qwPositive ? "qw >= 0" : "continuous in time", minQdot);
    if (minQdot < 0.5)
        std::fprintf(stderr, "%s: WARNING: a body turned more than 120 deg between two samples: the continuous "
                             "sign is not reliable (use a smaller --dt)\n", M.name.c_str());
    if (!cuts.empty())
        std::fprintf(stderr,
                     "%s: loop closure (the cut spherical joint) over the run: max |pos err| = %.3e m at report "
                     "times, %.3e m over all %d internal steps; max |vel err| = %.3e m/s; max |acc err| = %.3e "
                     "m/s^2\n",
                     M.name.c_str(), maxClosure[0], maxClosureStep, integ->getNumStepsTaken(), maxClosure[1],
                     maxClosure[2]);
    if (M.top >= 0) {
        const SpBody& B = M.bodies[static_cast<size_t>(M.top)];
        const double u0 = (B.R * M.topAxis)[1];
        const auto bounds = nutationBounds(B.m, -kGravity[1], M.topL, M.topI1, M.topI3, e0, ly0, w30, u0);
        std::fprintf(stderr,
                     "%s: Ly(0) = %.17g kg m^2/s (vertical angular momentum about the fixed point), max |Ly(t) - "
                     "Ly(0)| = %.3e; spin w.k(0) = %.17g rad/s, max |w.k(t) - w.k(0)| = %.3e\n",
                     M.name.c_str(), ly0, maxDLy, w30, maxDw3);
        std::fprintf(stderr,
                     "%s: nutation: tilt theta = acos(k_y) in [%.12f, %.12f] rad closed form (u = cos theta in "
                     "[%.15f, %.15f]); Simbody over %d turning points: [%.12f, %.12f] (u in [%.15f, %.15f]); "
                     "du_low = %.2e, du_high = %.2e\n",
                     M.name.c_str(), std::acos(bounds.second), std::acos(bounds.first), bounds.first, bounds.second,
                     nutationTurns, std::acos(std::min(1.0, uMax)), std::acos(std::max(-1.0, uMin)), uMin, uMax,
                     uMin - bounds.first, uMax - bounds.second);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse(argc, argv);
    if (o.isSpatial()) {
        // the command that writes this model file (for its header), without the file names
        std::string command = "simbody_ref " + o.mech;
        if (o.mech == "spatial-chain") command += " " + std::to_string(o.n) + (o.spherical ? " --spherical" : "");
        command += " --t-end " + num(o.tEnd) + " --dt " + num(o.dt) + " --model FILE.yaml";
        try {
            return runSpatial(o, command);
        } catch (const std::exception& ex) {
            std::fprintf(stderr, "simbody_ref: failed: %s\n", ex.what());
            return 3;
        }
    }
    try {
        MultibodySystem system;
        SimbodyMatterSubsystem matter(system);
        GeneralForceSubsystem forces(system);
        Force::Gravity gravity(forces, matter, Vec3(0, -9.81, 0));

        // Every mobilizer frame F (on the parent) and M (on the child) is a pure translation of
        // the body frame, so a Pin's angle q is exactly the child's absolute angle minus the
        // parent's: phi_child = phi_parent + q. Absolute angles are therefore sums of q's, which
        // Simbody integrates without wrapping -> phi is continuous.
        std::vector<Reported> bodies;
        std::vector<double> q0;  // initial pin angles, same order as bodies
        MobilizedBody::Pin follower;  // fourbar only
        const Vec3 followerD(-1.25, 0, 0);  // follower's D end (its -L/2 end), body frame
        const Vec3 groundD(3, 0, 0);

        if (o.mech == "chain") {
            const double L = 1.0, m = 1.0;
            MobilizedBody parent = matter.Ground();
            Transform X_PF(Vec3(0, 0, 0));  // J1 at the ground origin
            for (int i = 0; i < o.n; ++i) {
                MobilizedBody::Pin link(parent, X_PF, rod(m, L), Transform(Vec3(-L / 2, 0, 0)));
                bodies.push_back({"link" + std::to_string(i + 1), link, i - 1});
                q0.push_back(0.0);  // horizontal along +x
                parent = link;
                X_PF = Transform(Vec3(L / 2, 0, 0));  // Ji at link(i-1)'s +L/2 end
            }
        } else {
            // fourbar of examples/fourbar.yaml. Body x axes: crank A->B, coupler B->C,
            // follower D->C; each joint point at the rod's -L/2 or +L/2 end accordingly.
            const Vec3 A(0, 0, 0), B(0, 1, 0), C(2.615062274819819, 2.470186824459459, 0);
            const double phiCrank = std::atan2(B[1] - A[1], B[0] - A[0]);        // pi/2
            const double phiCoupler = std::atan2(C[1] - B[1], C[0] - B[0]);
            const double phiFollower = std::atan2(C[1] - groundD[1], C[0] - groundD[0]);
            MobilizedBody::Pin crank(matter.Ground(), Transform(A), rod(1.0, 1.0),
                                     Transform(Vec3(-0.5, 0, 0)));               // A at crank -L/2
            MobilizedBody::Pin coupler(crank, Transform(Vec3(0.5, 0, 0)),        // B: crank +L/2
                                       rod(3.0, 3.0), Transform(Vec3(-1.5, 0, 0)));  // coupler -L/2
            follower = MobilizedBody::Pin(coupler, Transform(Vec3(1.5, 0, 0)),  // C: coupler +L/2
                                          rod(2.5, 2.5), Transform(Vec3(1.25, 0, 0)));  // follower +L/2
            bodies.push_back({"crank", crank, -1});
            bodies.push_back({"coupler", coupler, 0});
            bodies.push_back({"follower", follower, 1});
            q0 = {phiCrank, phiCoupler - phiCrank, phiFollower - phiCoupler};

            // Loop closure: the revolute joint D between follower and ground, as two
            // PointInPlane constraints on the follower's D end point p (body frame (-1.25,0,0)):
            //   n = (1,0,0), height 3:  p_x - 3 = 0
            //   n = (0,1,0), height 0:  p_y     = 0
            // A planar revolute joint is exactly "point of body i coincides with point of body j"
            // in the plane (2 equations; the relative rotation about z stays free). Here every
            // mobilizer is a Pin about z, so the mechanism cannot leave the xy plane: p_z = 0 and
            // all rotations are about z identically. The 3rd equation of a 3-D ball joint
            // (p_z = 0) would be redundant (a zero row in the constraint Jacobian), and a 3-D
            // pin would add 2 more redundant orientation equations. The two in-plane equations
            // are precisely the planar revolute closure Phi_D = r_follower + A(phi) s'_D - D = 0
            // of the Cartesian formulation, leaving the one degree of freedom of the four-bar.
            Constraint::PointInPlane(matter.Ground(), UnitVec3(1, 0, 0), groundD[0], follower,
                                     followerD);
            Constraint::PointInPlane(matter.Ground(), UnitVec3(0, 1, 0), groundD[1], follower,
                                     followerD);
        }

        State state = system.realizeTopology();
        for (size_t i = 0; i < bodies.size(); ++i) bodies[i].mb.setOneQ(state, 0, q0[i]);
        for (size_t i = 0; i < bodies.size(); ++i) bodies[i].mb.setOneU(state, 0, 0.0);  // at rest

        auto closure = [&](const State& s, Stage st) -> Vec3 {  // |pos|, |vel|, |acc| loop errors
            Vec3 e(0);
            if (o.mech != "fourbar") return e;
            Vec3 p = follower.findStationLocationInGround(s, followerD) - groundD;
            e[0] = std::sqrt(p[0] * p[0] + p[1] * p[1]);
            if (st >= Stage::Velocity) {
                Vec3 v = follower.findStationVelocityInGround(s, followerD);
                e[1] = std::sqrt(v[0] * v[0] + v[1] * v[1]);
            }
            if (st >= Stage::Acceleration) {
                Vec3 a = follower.findStationAccelerationInGround(s, followerD);
                e[2] = std::sqrt(a[0] * a[0] + a[1] * a[1]);
            }
            return e;
        };

        if (o.mech == "fourbar") {
            system.realize(state, Stage::Position);
            const double e0 = closure(state, Stage::Position)[0];
            // Tighten the closure with the crank held at exactly 90 degrees.
            Assembler assembler(system);
            assembler.lockMobilizer(bodies[0].mb.getMobilizedBodyIndex());
            assembler.setAccuracy(1e-15).setErrorTolerance(1e-15);
            assembler.initialize(state);
            try {
                assembler.assemble(state);  // already within tolerance -> returns at once
            } catch (const std::exception& ex) {
                std::fprintf(stderr, "note: assembler: %s\n", ex.what());
            }
            system.realize(state, Stage::Velocity);
            system.projectU(state, 1e-15);  // at rest: satisfied already
            system.realize(state, Stage::Position);
            std::fprintf(stderr,
                         "fourbar initial loop closure |D_follower - D|: %.3e from the given "
                         "points, %.3e after assembly; crank angle after assembly %.17g\n",
                         e0, closure(state, Stage::Position)[0], bodies[0].mb.getOneQ(state, 0));
        }

        if (o.timeForward > 0) {
            // one forward-dynamics evaluation = everything from the positions on (kinematics,
            // mass properties, constraint and multiplier solve, accelerations), as skymbd bench
            // times one acceleration analysis from (q, qd)
            for (size_t i = 0; i < bodies.size(); ++i) bodies[i].mb.setOneU(state, 0, 0.1 * (1 + i % 3));
            system.realize(state, Stage::Acceleration);
            const auto f0 = std::chrono::steady_clock::now();
            for (long k = 0; k < o.timeForward; ++k) {
                state.invalidateAllCacheAtOrAbove(Stage::Position);
                system.realize(state, Stage::Acceleration);
            }
            const auto f1 = std::chrono::steady_clock::now();
            std::printf("us_per_realize=%.6g\n",
                        1e6 * std::chrono::duration<double>(f1 - f0).count() / static_cast<double>(o.timeForward));
            return 0;
        }

        std::unique_ptr<Integrator> integ;
        if (o.integrator == "merson") integ.reset(new RungeKuttaMersonIntegrator(system));
        else if (o.integrator == "fehlberg") integ.reset(new RungeKuttaFeldbergIntegrator(system));
        else if (o.integrator == "cpodes") integ.reset(new CPodesIntegrator(system, CPodes::BDF, CPodes::Newton));
        else usage("unknown --integrator");
        integ->setAccuracy(o.accuracy);
        integ->setConstraintTolerance(o.ctol);
        integ->setAllowInterpolation(o.interpolate);
        // No setFinalTime(): every report time is passed to stepTo() as its own target (with
        // CPodes, a report time equal to the final time made it stop one report early).
        if (o.mech == "fourbar") integ->setReturnEveryInternalStep(true);  // closure check per step

        const long nrep = static_cast<long>(std::floor(o.tEnd / o.dt + 1e-9));
        const size_t ncol = 1 + 9 * bodies.size();
        std::vector<double> rows;
        rows.reserve(static_cast<size_t>(nrep + 1) * ncol);
        std::vector<double> phi(bodies.size());
        double e0 = 0, maxDE = 0;
        Vec3 maxClosure(0);         // over report times (pos, vel, acc)
        double maxClosureStep = 0;  // position closure over every internal step

        auto record = [&](const State& sIn) {
            State s = sIn;
            system.realize(s, Stage::Acceleration);
            rows.push_back(s.getTime());
            for (size_t i = 0; i < bodies.size(); ++i) {
                const MobilizedBody& mb = bodies[i].mb;
                phi[i] = (bodies[i].parent >= 0 ? phi[bodies[i].parent] : 0.0) + mb.getOneQ(s, 0);
                const Vec3 p = mb.getBodyOriginLocation(s);
                const Vec3 v = mb.getBodyOriginVelocity(s);
                const Vec3 a = mb.getBodyOriginAcceleration(s);
                const double w = mb.getBodyAngularVelocity(s)[2];
                const double al = mb.getBodyAngularAcceleration(s)[2];
                const double vals[9] = {p[0], p[1], phi[i], v[0], v[1], w, a[0], a[1], al};
                rows.insert(rows.end(), vals, vals + 9);
            }
            const double E = system.calcEnergy(s);
            if (rows.size() == ncol) e0 = E;
            maxDE = std::max(maxDE, std::fabs(E - e0));
            const Vec3 c = closure(s, Stage::Acceleration);
            for (int k = 0; k < 3; ++k) maxClosure[k] = std::max(maxClosure[k], c[k]);
        };

        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        integ->initialize(state);
        record(integ->getState());
        for (long k = 1; k <= nrep; ++k) {
            const double tr = k * o.dt;
            while (integ->getTime() < tr - 1e-12 * std::max(1.0, tr)) {
                const Integrator::SuccessfulStepStatus st = integ->stepTo(tr);
                if (o.mech == "fourbar")
                    maxClosureStep = std::max(maxClosureStep,
                                              closure(integ->getState(), Stage::Position)[0]);
                if (st == Integrator::EndOfSimulation && integ->getTime() < tr - 1e-12)
                    throw std::runtime_error("integrator ended the simulation at t=" +
                                             std::to_string(integ->getTime()) + ": " +
                                             Integrator::getTerminationReasonString(
                                                 integ->getTerminationReason()));
            }
            record(integ->getState());
        }
        const auto t1 = std::chrono::steady_clock::now();
        const double wall = std::chrono::duration<double>(t1 - t0).count();
        const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;

        FILE* f = std::fopen(o.out.c_str(), "w");
        if (!f) throw std::runtime_error("cannot open " + o.out);
        std::fputs("t", f);
        static const char* q[9] = {"x", "y", "phi", "vx", "vy", "w", "ax", "ay", "alpha"};
        for (const auto& b : bodies)
            for (const char* qq : q) std::fprintf(f, ",%s.%s", b.name.c_str(), qq);
        std::fputc('\n', f);
        for (size_t r = 0; r < rows.size() / ncol; ++r) {
            for (size_t c = 0; c < ncol; ++c)
                std::fprintf(f, c ? ",%.17g" : "%.17g", rows[r * ncol + c]);
            std::fputc('\n', f);
        }
        if (std::fclose(f) != 0) throw std::runtime_error("error writing " + o.out);

        std::printf("wall_s=%.6f\n", wall);
        std::printf("cpu_s=%.6f\n", cpu);
        std::printf("steps=%d\n", integ->getNumStepsTaken());
        std::printf("steps_attempted=%d\n", integ->getNumStepsAttempted());
        std::printf("error_test_failures=%d\n", integ->getNumErrorTestFailures());
        std::printf("realizations=%d\n", integ->getNumRealizations());
        std::printf("projections=%d\n", integ->getNumProjections());
        std::printf("integrator=%s accuracy=%g ctol=%g bodies=%zu frames=%zu\n",
                    integ->getMethodName(), o.accuracy, o.ctol, bodies.size(), rows.size() / ncol);
        std::fprintf(stderr, "max |E(t) - E(0)| over report times: %.3e J\n", maxDE);
        if (o.mech == "fourbar")
            std::fprintf(stderr,
                         "fourbar loop closure at D over the run: max |pos err| = %.3e m at report "
                         "times, %.3e m over all %d internal steps; max |vel err| = %.3e m/s; "
                         "max |acc err| = %.3e m/s^2\n",
                         maxClosure[0], maxClosureStep, integ->getNumStepsTaken(), maxClosure[1],
                         maxClosure[2]);
    } catch (const std::exception& ex) {
        std::fprintf(stderr, "simbody_ref: failed: %s\n", ex.what());
        return 3;
    }
    return 0;
}
