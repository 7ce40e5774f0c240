// dart_ref: the spatial chain of validation/simbody_ref (`spatial-chain N [--spherical]`) in DART
// (Debian's libdart-dev, 6.12), for issue 14's side-by-side timing of one forward-dynamics
// evaluation (bench/side_by_side_spatial.py) and its check against Simbody (validation/peer_check.py).
//
//   dart_ref spatial-chain N [--spherical] [--evals K] [--dump FILE] [--serve]
//
// The chain (validation/README.md, "spatial-chain N"; the same as mujoco_ref.cpp): N rods of 1 kg,
// 1 m, solid cylinders of radius 0.01 m along body x; joint k at the end of rod k-1 (the origin for
// k = 1) and the start of rod k, axis a_k = (0, -sin((k-1) pi/4), cos((k-1) pi/4)); bent by 0.3 rad
// about every a_k; gravity (0, -9.81, 0). One dart::dynamics::Skeleton, each rod a BodyNode whose
// frame is its centre of mass with the rod's axes (local COM 0, moment of inertia diagonal), on a
// RevoluteJoint about a_k or a BallJoint with the joint frame at (0.5, 0, 0) in the parent (the
// origin for rod 1) and (-0.5, 0, 0) in the child, parallel to both body frames. No damping,
// springs, armature, friction or limits.
//
// The state: the bend in the positions (revolute angle 0.3; ball: the rotation vector 0.3 a_k), the
// velocities those of simbody_ref --time-forward: revolute rate 0.1 (1 + (k-1) % 3); ball: DART's
// velocity is the relative angular velocity in the CHILD's axes, Simbody's u = (0.1, 0.2, 0.3) in
// the parent's, so dq_k = Rot(a_k, 0.3)^T (0.1, 0.2, 0.3).
//
// Timed (us_per_eval): per evaluation, every joint's notifyPositionUpdated() and
// notifyVelocityUpdated() (what setPositions/setVelocities do on a new state: DART caches
// kinematics and articulated inertias, and setPositions with unchanged values does nothing), then
// skel->computeForwardDynamics() (articulated-body algorithm: kinematics, articulated inertias,
// bias forces, accelerations). us_fd_cached: computeForwardDynamics() alone on an unchanged state
// (kinematics and articulated inertias cached). stdout: us_per_eval=, us_fd_cached=, setup_s= (making
// the Skeleton and setting the state: for long chains it dominates the run, see below), evals=,
// dofs=. --dump FILE: every body's global angular velocity, centre-of-mass velocity, angular and
// centre-of-mass acceleration (simbody_ref's --dump format). --serve: as mujoco_ref's (after the
// set-up "ready setup_s=...", then K from stdin -> us_per_eval=... on stdout, until EOF or K = 0).
//
// Size: each BodyNode added makes the Skeleton resize its dense dofs x dofs caches (mass matrix,
// its inverse, augmented ones), and every BodyNode keeps 6 x (its depth) Jacobians, so a chain
// needs O(N^2) memory and O(N^3) time to build (N = 1024: 25-46 s; N = 2000: 387 s and 0.7 GB).
#include <dart/dynamics/BallJoint.hpp>
#include <dart/dynamics/BodyNode.hpp>
#include <dart/dynamics/RevoluteJoint.hpp>
#include <dart/dynamics/Skeleton.hpp>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct Options {
    int n = 0;
    bool spherical = false, serve = false;
    long evals = 1000;
    std::string dump;
};

[[noreturn]] void usage(const char* msg) {
    if (msg) std::fprintf(stderr, "dart_ref: %s\n", msg);
    std::fprintf(stderr, "usage: dart_ref spatial-chain N [--spherical] [--evals K] [--dump FILE] [--serve]\n");
    std::exit(1);
}

Options parse(int argc, char** argv) {
    Options o;
    if (argc < 3 || std::strcmp(argv[1], "spatial-chain") != 0) usage(nullptr);
    char* end = nullptr;
    const long n = std::strtol(argv[2], &end, 10);
    if (*end != '\0' || n < 1 || n > 10000000) usage("N must be a positive integer");
    o.n = static_cast<int>(n);
    for (int i = 3; i < argc; ++i) {
        const std::string a = argv[i];
        auto val = [&]() -> const char* {
            if (i + 1 >= argc) usage((a + " needs a value").c_str());
            return argv[++i];
        };
        if (a == "--spherical") o.spherical = true;
        else if (a == "--serve") o.serve = true;
        else if (a == "--evals") {
            const char* s = val();
            o.evals = std::strtol(s, &end, 10);
            if (*end != '\0' || o.evals < 1) usage("--evals needs K >= 1");
        } else if (a == "--dump") o.dump = val();
        else usage(("unknown argument " + a).c_str());
    }
    return o;
}

// the axis of joint k (1-based), exactly 0 or +-1 where it should be (as simbody_ref)
Eigen::Vector3d axis(int k) {
    static const double h = std::sqrt(0.5);
    static const double cs[8][2] = {{1, 0}, {h, h}, {0, 1}, {-h, h}, {-1, 0}, {-h, -h}, {0, -1}, {h, -h}};
    return Eigen::Vector3d(0, -cs[(k - 1) % 8][1], cs[(k - 1) % 8][0]);
}

const double kBend = 0.3, kL = 1.0, kMass = 1.0, kRadius = 0.01;

int run(const Options& o) {
    using namespace dart::dynamics;
    const auto start = std::chrono::steady_clock::now();
    SkeletonPtr skel = Skeleton::create("spatial_chain");
    skel->setGravity(Eigen::Vector3d(0, -9.81, 0));
    const double Ixx = kMass * kRadius * kRadius / 2, Iyy = kMass * (3 * kRadius * kRadius + kL * kL) / 12;
    BodyNode* parent = nullptr;
    std::vector<Joint*> joints;
    std::vector<BodyNode*> bodies;
    for (int k = 1; k <= o.n; ++k) {
        const Eigen::Vector3d a = axis(k);
        BodyNode::Properties bp;
        bp.mName = "link" + std::to_string(k);
        bp.mInertia = Inertia(kMass, Eigen::Vector3d::Zero(), Eigen::Vector3d(Ixx, Iyy, Iyy).asDiagonal());
        Eigen::Isometry3d toParent = Eigen::Isometry3d::Identity(), toChild = Eigen::Isometry3d::Identity();
        if (k > 1) toParent.translation() = Eigen::Vector3d(kL / 2, 0, 0);
        toChild.translation() = Eigen::Vector3d(-kL / 2, 0, 0);
        Joint* j = nullptr;
        BodyNode* b = nullptr;
        if (o.spherical) {
            BallJoint::Properties jp;
            jp.mName = "J" + std::to_string(k);
            jp.mT_ParentBodyToJoint = toParent;
            jp.mT_ChildBodyToJoint = toChild;
            auto pair = skel->createJointAndBodyNodePair<BallJoint>(parent, jp, bp);
            j = pair.first;
            b = pair.second;
            const Eigen::Matrix3d R = Eigen::AngleAxisd(kBend, a).toRotationMatrix();
            j->setPositions(BallJoint::convertToPositions(R));
            j->setVelocities(R.transpose() * Eigen::Vector3d(0.1, 0.2, 0.3));
        } else {
            RevoluteJoint::Properties jp;
            jp.mName = "J" + std::to_string(k);
            jp.mT_ParentBodyToJoint = toParent;
            jp.mT_ChildBodyToJoint = toChild;
            jp.mAxis = a;
            auto pair = skel->createJointAndBodyNodePair<RevoluteJoint>(parent, jp, bp);
            j = pair.first;
            b = pair.second;
            j->setPosition(0, kBend);
            j->setVelocity(0, 0.1 * (1 + (k - 1) % 3));
        }
        joints.push_back(j);
        bodies.push_back(b);
        parent = b;
    }
    const double setupS = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    skel->computeForwardDynamics();
    if (!o.dump.empty()) {
        FILE* f = std::fopen(o.dump.c_str(), "w");
        if (!f) {
            std::fprintf(stderr, "dart_ref: cannot open %s\n", o.dump.c_str());
            return 1;
        }
        std::fprintf(f, "# dart_ref spatial_chain%d_%s: body wx wy wz vx vy vz alphax alphay alphaz ax ay az "
                        "x y z ex ey ez (global axes; v, a of the centre of mass; x y z the centre of mass, e the "
                        "body x axis)\n",
                     o.n, o.spherical ? "spherical" : "revolute");
        for (BodyNode* b : bodies) {
            const Eigen::Vector3d vals[6] = {b->getAngularVelocity(),          b->getCOMLinearVelocity(),
                                             b->getAngularAcceleration(),      b->getCOMLinearAcceleration(),
                                             b->getWorldTransform().translation(),
                                             b->getWorldTransform().linear().col(0)};
            std::fprintf(f, "%s", b->getName().c_str());
            for (const Eigen::Vector3d& x : vals) std::fprintf(f, " %.17g %.17g %.17g", x[0], x[1], x[2]);
            std::fprintf(f, "\n");
        }
        if (std::fclose(f) != 0) return 1;
    }
    auto timeEvals = [&](long evals) {
        const auto t0 = std::chrono::steady_clock::now();
        for (long k = 0; k < evals; ++k) {
            for (Joint* j : joints) {
                j->notifyPositionUpdated();
                j->notifyVelocityUpdated();
            }
            skel->computeForwardDynamics();
        }
        return 1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
               static_cast<double>(evals);
    };
    if (o.serve) {  // bench/side_by_side_spatial.py: K on stdin, us_per_eval on stdout, until EOF or 0
        std::printf("ready setup_s=%.3f\n", setupS);
        std::fflush(stdout);
        char line[64];
        while (std::fgets(line, sizeof line, stdin)) {
            const long k = std::strtol(line, nullptr, 10);
            if (k < 1) break;
            std::printf("us_per_eval=%.6g\n", timeEvals(k));
            std::fflush(stdout);
        }
        return 0;
    }
    std::printf("us_per_eval=%.6g\n", timeEvals(o.evals));
    const auto t1 = std::chrono::steady_clock::now();
    for (long k = 0; k < o.evals; ++k) skel->computeForwardDynamics();
    const auto t2 = std::chrono::steady_clock::now();
    std::printf("us_fd_cached=%.6g\n",
                1e6 * std::chrono::duration<double>(t2 - t1).count() / static_cast<double>(o.evals));
    std::printf("setup_s=%.3f\n", setupS);
    std::printf("evals=%ld dofs=%zu\n", o.evals, skel->getNumDofs());
    return 0;
}

}  // namespace

int main(int argc, char** argv) { return run(parse(argc, argv)); }
