// mujoco_ref: the spatial chain of validation/simbody_ref (`spatial-chain N [--spherical]`) in
// MuJoCo (Debian's libmujoco-dev, 2.2.2), for issue 14's side-by-side timing of one forward-dynamics
// evaluation (bench/side_by_side_spatial.py) and its check against Simbody (validation/peer_check.py).
//
//   mujoco_ref spatial-chain N [--spherical] [--evals K] [--stages] [--dump FILE] [--xml FILE] [--serve]
//
// The chain (validation/README.md, "spatial-chain N"): N rods of 1 kg, 1 m, solid cylinders of
// radius 0.01 m along body x; joint k at the end of rod k-1 (the origin for k = 1) and the start of
// rod k, axis a_k = (0, -sin((k-1) pi/4), cos((k-1) pi/4)) in both bodies' axes; bent by 0.3 rad
// about every a_k from the straight line along +x; gravity (0, -9.81, 0). The MJCF model is made
// here as strings (several files joined by <include>: see makeXml) and loaded from MuJoCo's
// virtual file system: every body frame is the rod's
// centre of mass with the rod's axes (<inertial pos="0 0 0" diaginertia=...>), placed STRAIGHT
// (pos (1, 0, 0) in its parent, (0.5, 0, 0) for rod 1); the joint sits at the rod's start
// (-0.5, 0, 0), a hinge about a_k or a ball. No geoms, contacts disabled, no damping, armature,
// friction loss, limits, actuators or sensors.
//
// The state: the bend is in qpos (hinge angle 0.3; ball quaternion Rot(a_k, 0.3)), and the
// velocities are those simbody_ref --time-forward sets: hinge rate u_k = 0.1 (1 + (k-1) % 3);
// ball: Simbody's u = (0.1, 0.2, 0.3) is the relative angular velocity in the PARENT's axes, MuJoCo's
// ball qvel is it in the CHILD's axes, so qvel_k = Rot(a_k, 0.3)^T (0.1, 0.2, 0.3).
//
// Timed: mj_forward(m, d) K times on that state (nothing is cached between calls: every call
// recomputes kinematics, composite-rigid-body mass matrix, its LDL factorization, bias forces by
// RNE, and qacc = M^-1 (qfrc_passive - qfrc_bias)). stdout, one key=value per line:
//   us_per_eval=    mj_forward per call [us]
//   with --stages: us_position=, us_pos_kinematics=, us_pos_inertia=, us_velocity=, us_acceleration=,
//                   us_constraint=: MuJoCo's own per-stage timers (mjcb_time) over a second run of K calls; inertia =
//                   mj_crb + mj_factorM (inside position), velocity = mj_comVel + mj_passive + mj_rne,
//                   acceleration = mj_solveM; these add a clock call per stage
//   setup_s=        making and compiling the model (mj_loadXML: for long chains this dominates the run),
//                   mj_makeData, setting the state
//   evals=, nq=, nv=, nM= (nonzeros of MuJoCo's tree-sparse mass matrix: sum over dofs of their depth)
// --serve: after the set-up print "ready setup_s=...", then for every line K read from stdin time K
// calls and print us_per_eval=...; stop at EOF or K = 0 (bench/side_by_side_spatial.py keeps one
// such process per chain, so a long set-up is paid once and the rounds stay interleaved).
// --dump FILE: every body's global angular velocity, centre-of-mass velocity, angular and
// centre-of-mass acceleration (simbody_ref's --dump format). --xml FILE: write the MJCF model.
#include <mujoco/mujoco.h>
#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

struct Options {
    int n = 0;
    bool spherical = false;
    long evals = 1000;
    bool stages = false, serve = false;
    std::string dump, xml;
};

[[noreturn]] void usage(const char* msg) {
    if (msg) std::fprintf(stderr, "mujoco_ref: %s\n", msg);
    std::fprintf(stderr,
                 "usage: mujoco_ref spatial-chain N [--spherical] [--evals K] [--stages] [--dump FILE] [--xml FILE]\n"
                 "                  [--serve]\n");
    std::exit(1);
}

Options parse(int argc, char** argv) {
    Options o;
    if (argc < 3 || std::strcmp(argv[1], "spatial-chain") != 0) usage(nullptr);
    char* end = nullptr;
    const long n = std::strtol(argv[2], &end, 10);
    if (*end != '\0' || n < 1 || n > 1000000) usage("N must be a positive integer");
    o.n = static_cast<int>(n);
    for (int i = 3; i < argc; ++i) {
        const std::string a = argv[i];
        auto val = [&]() -> const char* {
            if (i + 1 >= argc) usage((a + " needs a value").c_str());
            return argv[++i];
        };
        if (a == "--spherical") o.spherical = true;
        else if (a == "--stages") o.stages = true;
        else if (a == "--serve") o.serve = true;
        else if (a == "--evals") {
            const char* s = val();
            o.evals = std::strtol(s, &end, 10);
            if (*end != '\0' || o.evals < 1) usage("--evals needs K >= 1");
        } else if (a == "--dump") o.dump = val();
        else if (a == "--xml") o.xml = val();
        else usage(("unknown argument " + a).c_str());
    }
    return o;
}

struct V3 {
    double x, y, z;
};

std::string num(double x) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", x + 0.0);
    return b;
}

// the axis of joint k (1-based), exactly 0 or +-1 where it should be (as simbody_ref)
V3 axis(int k) {
    static const double h = std::sqrt(0.5);
    static const double cs[8][2] = {{1, 0}, {h, h}, {0, 1}, {-h, h}, {-1, 0}, {-h, -h}, {0, -1}, {h, -h}};
    return {0, -cs[(k - 1) % 8][1], cs[(k - 1) % 8][0]};
}

// v turned by -angle about unit a (Rot(a, angle)^T v), Rodrigues
V3 turnBack(const V3& a, double angle, const V3& v) {
    const double c = std::cos(angle), s = -std::sin(angle);
    const double d = a.x * v.x + a.y * v.y + a.z * v.z;
    const V3 axv{a.y * v.z - a.z * v.y, a.z * v.x - a.x * v.z, a.x * v.y - a.y * v.x};
    return {c * v.x + s * axv.x + (1 - c) * d * a.x, c * v.y + s * axv.y + (1 - c) * d * a.y,
            c * v.z + s * axv.z + (1 - c) * d * a.z};
}

const double kBend = 0.3, kL = 1.0, kMass = 1.0, kRadius = 0.01;

// The MJCF model as files of at most kChunk nested bodies each: Debian's tinyxml2 9 refuses a
// document nested more than 100 elements deep (XML_ELEMENT_DEPTH_EXCEEDED, from N = 97 on), so
// the innermost body of each file holds <include file="partK.xml"/> of the next (MuJoCo's include
// inserts the children of the included file's <mujoco> root in its place, after parsing).
const int kChunk = 64;

std::vector<std::pair<std::string, std::string>> makeXml(const Options& o) {
    const double Ixx = kMass * kRadius * kRadius / 2, Iyy = kMass * (3 * kRadius * kRadius + kL * kL) / 12;
    const std::string inertial = "<inertial pos=\"0 0 0\" mass=\"" + num(kMass) + "\" diaginertia=\"" + num(Ixx) +
                                 " " + num(Iyy) + " " + num(Iyy) + "\"/>";
    std::vector<std::pair<std::string, std::string>> files;
    for (int first = 1, part = 0; first <= o.n; first += kChunk, ++part) {
        const int last = std::min(o.n, first + kChunk - 1);
        std::string x;
        x.reserve(static_cast<size_t>(last - first + 1) * 220 + 400);
        if (part == 0) {
            x += "<mujoco model=\"spatial_chain" + std::to_string(o.n) + (o.spherical ? "_spherical" : "_revolute") +
                 "\">\n";
            x += "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
            x += "  <option gravity=\"0 -9.81 0\"><flag contact=\"disable\"/></option>\n";
            x += "  <worldbody>\n";
        } else {
            x += "<mujoco>\n";
        }
        for (int k = first; k <= last; ++k) {
            const V3 a = axis(k);
            x += "<body name=\"link" + std::to_string(k) + "\" pos=\"" + (k == 1 ? num(kL / 2) : num(kL)) + " 0 0\">";
            x += inertial;
            if (o.spherical)
                x += "<joint name=\"J" + std::to_string(k) + "\" type=\"ball\" pos=\"" + num(-kL / 2) +
                     " 0 0\" damping=\"0\" armature=\"0\" frictionloss=\"0\"/>";
            else
                x += "<joint name=\"J" + std::to_string(k) + "\" type=\"hinge\" pos=\"" + num(-kL / 2) +
                     " 0 0\" axis=\"" + num(a.x) + " " + num(a.y) + " " + num(a.z) +
                     "\" limited=\"false\" damping=\"0\" armature=\"0\" frictionloss=\"0\"/>";
            x += "\n";
        }
        if (last < o.n) x += "<include file=\"part" + std::to_string(part + 1) + ".xml\"/>\n";
        for (int k = first; k <= last; ++k) x += "</body>";
        x += part == 0 ? "\n  </worldbody>\n</mujoco>\n" : "\n</mujoco>\n";
        files.emplace_back(part == 0 ? "spatial_chain.xml" : "part" + std::to_string(part) + ".xml", std::move(x));
    }
    return files;
}

double nowMs() {
    return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
mjtNum timerCallback() { return nowMs(); }

int run(const Options& o) {
    const auto start = std::chrono::steady_clock::now();
    const auto files = makeXml(o);
    if (!o.xml.empty()) {  // the main file under that name, the parts next to it
        const std::string dir = o.xml.find('/') == std::string::npos ? "" : o.xml.substr(0, o.xml.rfind('/') + 1);
        for (size_t i = 0; i < files.size(); ++i) {
            const std::string path = i == 0 ? o.xml : dir + files[i].first;
            FILE* f = std::fopen(path.c_str(), "w");
            if (!f || std::fputs(files[i].second.c_str(), f) < 0 || std::fclose(f) != 0) {
                std::fprintf(stderr, "mujoco_ref: cannot write %s\n", path.c_str());
                return 1;
            }
        }
    }
    // the virtual file system is a large struct (about 2 MB): on the heap
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    if (files.size() > mjMAXVFS) {
        std::fprintf(stderr, "mujoco_ref: N too large (%zu files, MuJoCo's VFS holds %d)\n", files.size(), mjMAXVFS);
        return 1;
    }
    for (const auto& [fname, text] : files) {
        if (mj_makeEmptyFileVFS(vfs.get(), fname.c_str(), static_cast<int>(text.size())) != 0) {
            std::fprintf(stderr, "mujoco_ref: mj_makeEmptyFileVFS failed\n");
            return 3;
        }
        std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), fname.c_str())], text.data(), text.size());
    }
    char err[1000] = "";
    mjModel* m = mj_loadXML(files[0].first.c_str(), vfs.get(), err, sizeof err);
    mj_deleteVFS(vfs.get());
    if (!m) {
        std::fprintf(stderr, "mujoco_ref: mj_loadXML: %s\n", err);
        return 3;
    }
    if (err[0]) std::fprintf(stderr, "mujoco_ref: mj_loadXML warning: %s\n", err);
    mjData* d = mj_makeData(m);
    if (!d) {
        std::fprintf(stderr, "mujoco_ref: mj_makeData failed\n");
        mj_deleteModel(m);
        return 3;
    }
    // the state (the header): joint k has dof adr m->jnt_dofadr[k-1], qpos adr m->jnt_qposadr[k-1]
    for (int k = 1; k <= o.n; ++k) {
        const V3 a = axis(k);
        const int qa = m->jnt_qposadr[k - 1], va = m->jnt_dofadr[k - 1];
        if (o.spherical) {
            const double c = std::cos(kBend / 2), s = std::sin(kBend / 2);
            d->qpos[qa] = c;
            d->qpos[qa + 1] = s * a.x;
            d->qpos[qa + 2] = s * a.y;
            d->qpos[qa + 3] = s * a.z;
            const V3 u = turnBack(a, kBend, V3{0.1, 0.2, 0.3});
            d->qvel[va] = u.x;
            d->qvel[va + 1] = u.y;
            d->qvel[va + 2] = u.z;
        } else {
            d->qpos[qa] = kBend;
            d->qvel[va] = 0.1 * (1 + (k - 1) % 3);
        }
    }
    const double setupS = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    mj_forward(m, d);
    if (!o.dump.empty()) {
        mj_rnePostConstraint(m, d);  // cacc, for mj_objectAcceleration
        FILE* f = std::fopen(o.dump.c_str(), "w");
        if (!f) {
            std::fprintf(stderr, "mujoco_ref: cannot open %s\n", o.dump.c_str());
            return 1;
        }
        std::fprintf(f, "# mujoco_ref %s: body wx wy wz vx vy vz alphax alphay alphaz ax ay az x y z ex ey ez (global "
                        "axes; v, a of the centre of mass; x y z the centre of mass, e the body x axis)\n", m->names);
        for (int b = 1; b < m->nbody; ++b) {
            mjtNum vel[6], acc[6];  // [rotational; linear] at the body frame's origin (the centre of mass), global
            mj_objectVelocity(m, d, mjOBJ_BODY, b, vel, 0);
            mj_objectAcceleration(m, d, mjOBJ_BODY, b, acc, 0);
            // MuJoCo's RNE starts from cacc(world) = -gravity (accelerometer convention): add it back
            for (int i : {0, 1, 2}) acc[3 + i] += m->opt.gravity[i];
            std::fprintf(f, "%s", m->names + m->name_bodyadr[b]);
            for (int i : {0, 1, 2, 3, 4, 5}) std::fprintf(f, " %.17g", vel[i]);
            for (int i : {0, 1, 2, 3, 4, 5}) std::fprintf(f, " %.17g", acc[i]);
            for (int i : {0, 1, 2}) std::fprintf(f, " %.17g", d->xpos[3 * b + i]);
            for (int i : {0, 3, 6}) std::fprintf(f, " %.17g", d->xmat[9 * b + i]);  // row-major: column x
            std::fprintf(f, "\n");
        }
        if (std::fclose(f) != 0) return 1;
    }
    auto timeEvals = [&](long evals) {
        const auto t0 = std::chrono::steady_clock::now();
        for (long k = 0; k < evals; ++k) mj_forward(m, d);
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
        mj_deleteData(d);
        mj_deleteModel(m);
        return 0;
    }
    std::printf("us_per_eval=%.6g\n", timeEvals(o.evals));
    std::printf("setup_s=%.3f\n", setupS);

    // MuJoCo's stage timers over a second run
    if (!o.stages) {
        std::printf("evals=%ld nq=%d nv=%d nM=%d mujoco=%s\n", o.evals, m->nq, m->nv, m->nM, mj_versionString());
        mj_deleteData(d);
        mj_deleteModel(m);
        return 0;
    }
    mjcb_time = timerCallback;
    for (int i = 0; i < mjNTIMER; ++i) d->timer[i].duration = d->timer[i].number = 0;
    for (long k = 0; k < o.evals; ++k) mj_forward(m, d);
    mjcb_time = nullptr;
    auto us = [&](int t) { return 1e3 * d->timer[t].duration / std::max(1, d->timer[t].number); };
    std::printf("us_position=%.6g\nus_pos_kinematics=%.6g\nus_pos_inertia=%.6g\nus_velocity=%.6g\n"
                "us_acceleration=%.6g\nus_constraint=%.6g\n",
                us(mjTIMER_POSITION), us(mjTIMER_POS_KINEMATICS), us(mjTIMER_POS_INERTIA), us(mjTIMER_VELOCITY),
                us(mjTIMER_ACCELERATION), us(mjTIMER_CONSTRAINT));
    std::printf("evals=%ld nq=%d nv=%d nM=%d mujoco=%s\n", o.evals, m->nq, m->nv, m->nM, mj_versionString());
    mj_deleteData(d);
    mj_deleteModel(m);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    // MuJoCo's XML reader, schema check and DOM clean-up recurse once per nesting level of the
    // body tree: run in a thread with a stack that grows with N (64 MB + 16 kB per body)
    struct Job {
        Options o;
        int rc = 0;
    } job{parse(argc, argv)};
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setstacksize(&attr, (size_t{64} << 20) + static_cast<size_t>(job.o.n) * (size_t{16} << 10));
    pthread_t th;
    auto body = [](void* p) -> void* {
        Job* j = static_cast<Job*>(p);
        j->rc = run(j->o);
        return nullptr;
    };
    if (pthread_create(&th, &attr, body, &job) != 0) {
        std::fprintf(stderr, "mujoco_ref: pthread_create failed\n");
        return 3;
    }
    pthread_join(th, nullptr);
    pthread_attr_destroy(&attr);
    return job.rc;
}
