// simbody_ref: the canonical mechanisms (examples/, tests/reference/data/README.md; chainN, fourbar) built in
// Simbody 3.7 in RELATIVE (joint) coordinates, integrated with a tight-accuracy error-controlled
// integrator, and written as CSV in skymbd's format, so that skymbd's Cartesian-coordinate
// results can be checked against an independent program (and timed against it).
//
//   simbody_ref chain N -o out.csv [--accuracy 1e-10] [--t-end 5] [--dt 0.05] [options]
//   simbody_ref fourbar -o out.csv [--accuracy 1e-10] [--t-end 5] [--dt 0.02] [options]
//
// Options: --ctol TOL         constraint (projection) tolerance, default = accuracy
//          --integrator NAME  merson (default) | fehlberg | cpodes
//          --interpolate      allow the integrator to interpolate to report times
//                             (default: it steps exactly onto every report time)
//          --time-forward K   no integration: time K forward-dynamics evaluations (realize
//                             Acceleration from Position) at the initial state, print us_per_realize
//
// stdout: wall_s=<integration wall time>, cpu_s=<its process CPU time>, steps=..., and other
//         integrator statistics (one key=value per line).
// stderr: diagnostics (energy drift; for the fourbar the loop-closure errors over the run).
//
// Build without -DNDEBUG (Debian's Simbody is built without it; see CMakeLists.txt).
#ifdef NDEBUG
#error "simbody_ref must be compiled without -DNDEBUG: Debian's Simbody 3.7 is built without it"
#endif
#include "Simbody.h"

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
    std::string mech;      // "chain" | "fourbar"
    int n = 0;             // chain length
    std::string out;
    double accuracy = 1e-10;
    double ctol = -1;      // <0: same as accuracy
    double tEnd = 5.0;
    double dt = -1;        // <0: mechanism default
    std::string integrator = "merson";
    bool interpolate = false;
    long timeForward = 0;  // > 0: time this many forward-dynamics realizations instead
};

[[noreturn]] void usage(const char* msg) {
    if (msg) std::fprintf(stderr, "simbody_ref: %s\n", msg);
    std::fprintf(stderr,
                 "usage: simbody_ref chain N -o out.csv [--accuracy A] [--t-end T] [--dt DT]\n"
                 "       simbody_ref fourbar -o out.csv [--accuracy A] [--t-end T] [--dt DT]\n"
                 "  further options: --ctol TOL (default = accuracy), --integrator "
                 "merson|fehlberg|cpodes, --interpolate,\n"
                 "  --time-forward K (no -o: time K forward-dynamics realizations at the initial state,\n"
                 "  print us_per_realize; compare skymbd bench)\n");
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
    if (o.mech == "chain") {
        if (i >= argc) usage("chain needs N");
        char* end = nullptr;
        long n = std::strtol(argv[i++], &end, 10);
        if (*end != '\0' || n < 1) usage("N must be a positive integer");
        o.n = static_cast<int>(n);
    } else if (o.mech != "fourbar") {
        usage("mechanism must be 'chain' or 'fourbar'");
    }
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
        else if (a == "--time-forward") o.timeForward = static_cast<long>(toDouble(val("--time-forward"), "--time-forward"));
        else if (a == "-h" || a == "--help") usage(nullptr);
        else usage(("unknown argument " + a).c_str());
    }
    if (o.out.empty() && o.timeForward <= 0) usage("-o out.csv is required");
    if (o.dt < 0) o.dt = (o.mech == "fourbar") ? 0.02 : 0.05;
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

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse(argc, argv);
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
