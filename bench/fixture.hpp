// Shared set-up of the skymbd benchmarks: the mechanisms (chainN, fourbar, ladder) and a "rig"
// (System + solver + Simulation) at an assembled, moving state.
//
// Everything here is set-up: it is never inside a timed loop. Rigs are cached by
// (model, solver) so that Google Benchmark's repeated calls of a benchmark function (iteration
// estimate, --benchmark_repetitions) do not redo an expensive assembly (conventional chain1024:
// one 5120 x 5120 dense LU, about 5 s).
#pragma once

#include "analysis/simulation.hpp"
#include "elements/spatial/joints.hpp"
#include "io/model_io.hpp"
#include "linalg/ordering.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace skymbd::bench {

/// Prints a message and aborts: a benchmark whose set-up is wrong must not report a time.
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "skymbd_bench: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// The ladder: two parallel rails of rail_links rods each (L = 1, m = 1, J = 1/12), rail A along
/// y = 0 pinned to the ground at (0, 0), rail B along y = H = 1 pinned to the ground at (0, 1),
/// rails built exactly like chainN (rods pinned end to end). Every rung_every-th link of the
/// rails (links k, 2k, ...) is joined by a vertical rung rod (L = H, m = H, J = H^3/12) pinned at
/// its lower end to the centre of rail A's link and at its upper end to the centre of rail B's
/// link. Every rung closes one loop (the first with the ground), so the joint graph has
/// rail_links / rung_every independent loops. Degrees of freedom: 2 rail_links - rungs.
/// The initial state is exactly consistent (all rods horizontal, rungs vertical, at rest), and
/// Phi_q has full row rank there: the rail joints strictly between two rungs lie on two distinct
/// lines, so each loop's closure equations are independent of the others' (rung_every >= 2).
inline Model makeLadder(int rail_links, int rung_every) {
  if (rail_links < 2 || rung_every < 2) fail("makeLadder: need rail_links >= 2 and rung_every >= 2");
  Model m;
  m.name = "ladder" + std::to_string(rail_links) + "x" + std::to_string(rung_every);
  const double L = 1.0, H = 1.0;
  auto rail = [&](const char* tag, double y) {
    const int first = static_cast<int>(m.bodies.size());
    for (int i = 1; i <= rail_links; ++i) {
      Body b;
      b.name = std::string(tag) + std::to_string(i);
      b.mass = 1.0;
      b.inertia = L * L / 12.0;
      b.position = Vec2((i - 0.5) * L, y);
      m.bodies.push_back(b);
      Joint j;
      j.name = std::string("J") + tag + std::to_string(i);
      j.body_i = i == 1 ? kGround : first + i - 2;
      j.point_i = i == 1 ? Vec2(0.0, y) : Vec2(L / 2, 0.0);
      j.body_j = first + i - 1;
      j.point_j = Vec2(-L / 2, 0.0);
      m.joints.push_back(j);
    }
    return first;
  };
  const int a0 = rail("a", 0.0);
  const int b0 = rail("b", H);
  for (int i = rung_every; i <= rail_links; i += rung_every) {
    Body r;
    r.name = "rung" + std::to_string(i);
    r.mass = H;
    r.inertia = H * H * H / 12.0;
    r.position = Vec2((i - 0.5) * L, H / 2);
    r.angle = std::numbers::pi / 2;  // body x axis points up: lower end (-H/2, 0), upper end (+H/2, 0)
    const int rb = static_cast<int>(m.bodies.size());
    m.bodies.push_back(r);
    Joint lo;
    lo.name = "Ra" + std::to_string(i);
    lo.body_i = a0 + i - 1;
    lo.point_i = Vec2(0.0, 0.0);
    lo.body_j = rb;
    lo.point_j = Vec2(-H / 2, 0.0);
    m.joints.push_back(lo);
    Joint hi;
    hi.name = "Rb" + std::to_string(i);
    hi.body_i = rb;
    hi.point_i = Vec2(H / 2, 0.0);
    hi.body_j = b0 + i - 1;
    hi.point_j = Vec2(0.0, 0.0);
    m.joints.push_back(hi);
  }
  m.validate();
  return m;
}

/// The ladder used by the linear-algebra and ordering benchmarks: 2 x 150 rail links, a rung
/// every 4 links (37 rungs, 337 bodies, 374 joints, nc = 748, 37 loops).
inline Model makeBenchLadder() { return makeLadder(150, 4); }

/// The joint graph the proposed solver orders (joints adjacent when they share a body),
/// built exactly as ProposedSolver::analyze builds it.
inline linalg::Graph jointGraph(const System& sys) {
  std::vector<std::pair<int, int>> edges;
  for (int b = 0; b < sys.numBodies(); ++b) {
    const auto& be = sys.bodyEnds(b);
    for (std::size_t p = 0; p < be.size(); ++p)
      for (std::size_t r = p + 1; r < be.size(); ++r) edges.emplace_back(sys.ends()[be[p]].joint, sys.ends()[be[r]].joint);
  }
  return linalg::Graph::fromEdges(sys.numJoints(), edges);
}

/// Block size (constraint rows) of every joint.
inline std::vector<int> jointBlocks(const System& sys) {
  std::vector<int> block(static_cast<std::size_t>(sys.numJoints()));
  for (int j = 0; j < sys.numJoints(); ++j) block[j] = sys.jointRows(j);
  return block;
}

/// A model, its System, a linear solver and a Simulation, at a consistent state (q, qd):
/// the model's initial positions (assembled by Newton-Raphson) and a *random* velocity
/// projected onto the constraints by the velocity analysis, so that gamma and the
/// velocity-dependent terms are not zero. Not movable (Simulation holds references).
struct Rig {
  Rig(Model m, const std::string& solver_name, std::uint64_t seed) : sys(std::move(m)) {
    solver = makeLinearSolver(solver_name, "sloan");
    solver->analyze(sys);
    sim = std::make_unique<Simulation>(sys, *solver, SimulationOptions{});
    sys.initialState(q, qd);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (double& v : qd) v = u(rng);
    try {
      assembly_iterations = sim->assemble(0.0, q, qd);
    } catch (const std::exception& e) {
      fail(sys.model().name + " (" + solver_name + "): " + e.what());
    }
    double pos = 0.0, vel = 0.0;
    sim->analyzer().residuals(0.0, q.data(), qd.data(), pos, vel);
    if (pos > 1e-9 || vel > 1e-9)
      fail(sys.model().name + ": state not consistent after assembly (|Phi| = " + std::to_string(pos) +
           ", |Phi_q qd| = " + std::to_string(vel) + ")");
    double vmax = 0.0;
    for (double v : qd) vmax = std::max(vmax, std::abs(v));
    if (!(vmax > 1e-3)) fail(sys.model().name + ": the projected velocity is (nearly) zero");
    qdd.assign(static_cast<std::size_t>(sys.nv()), 0.0);
    lambda.assign(static_cast<std::size_t>(sys.nc()), 0.0);
    checkAcceleration();
  }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  /// One acceleration analysis at (q, qd); aborts when it fails or Phi_q qdd != gamma.
  void checkAcceleration() {
    Analyzer& an = sim->analyzer();
    const auto st = an.acceleration(0.0, q.data(), qd.data(), qdd.data(), lambda.data());
    if (!st.ok()) fail(sys.model().name + ": acceleration analysis failed: " + st.message());
    const Evaluation& ev = an.evaluation();
    std::vector<double> r(static_cast<std::size_t>(sys.nc()));
    sys.multiplyJacobian(ev, qdd.data(), r.data());
    // scale: the size of either side (|gamma| or |Phi_q| |qdd|, rows of Phi_q being O(1) for
    // these models). gamma alone is too small a scale for long chains: chain100000 with a random
    // velocity has max |gamma| = 5.6 but max |qdd| = 5.5e4, and the residual is 4.8e-7 there
    double err = 0.0, scale = 1.0;
    for (int i = 0; i < sys.nc(); ++i) {
      err = std::max(err, std::abs(r[i] - ev.gamma[i]));
      scale = std::max(scale, std::abs(ev.gamma[i]));
    }
    for (double a : qdd) scale = std::max(scale, std::abs(a));
    if (err > 1e-8 * scale)
      fail(sys.model().name + ": Phi_q qdd - gamma = " + std::to_string(err) + " (scale " + std::to_string(scale) + ")");
  }

  System sys;
  std::unique_ptr<LinearSolver> solver;
  std::unique_ptr<Simulation> sim;
  std::vector<double> q, qd, qdd, lambda;
  int assembly_iterations = 0;
};

/// chainN with a rotational spring-damper at every joint (k = 10 N m/rad, c = 0.5 N m s/rad,
/// free at the initial angles): the cost of force elements on two bodies.
inline Model makeSpringChain(int n) { return io::makeSpringChain(n, 10.0, 0.5); }

/// The spatial chains of issue 14's comparison (bench/side_by_side_spatial.py), straight along
/// body x: N rods of 1 kg and 1 m (io::makeSpatialChain), joint k > 1 a revolute about
/// (0, -sin((k-1) pi/4), cos((k-1) pi/4)) in both rods' axes (each axis turned 45 deg about the
/// rod from the one before: no two consecutive ones parallel), or a spherical joint. Straight, so
/// consistent as built; the rig's random velocity makes the state general.
inline Model makeBenchSpatialChain(int n, bool spherical) {
  Model m = io::makeSpatialChain(n);
  m.name = std::string(spherical ? "spatial-spherical" : "spatial-revolute") + std::to_string(n);
  for (std::size_t k = 0; k < m.spatial.joints.size(); ++k) {
    Joint3& j = m.spatial.joints[k];
    if (spherical) {
      j.type = JointType3::spherical;
      continue;
    }
    if (k == 0) continue;  // (the ground joint: about global z, as built)
    const double a = static_cast<double>(k) * std::numbers::pi / 4.0;
    j.geometry.axis_i = j.geometry.axis_j = Vec3(0.0, -std::sin(a), std::cos(a));
    j.geometry.ref_i = j.geometry.ref_j = elements::spatial::perpendicularTo(j.geometry.axis_i);
    elements::spatial::completeGeometry(j.geometry);
  }
  return m;
}

/// Model by benchmark name: "chain<N>", "springchain<N>", "fourbar", "ladder" (makeBenchLadder),
/// "spatial-revolute<N>", "spatial-spherical<N>" (makeBenchSpatialChain).
inline Model modelByName(const std::string& name) {
  if (name == "fourbar") return io::makeFourbar();
  if (name.rfind("spatial-revolute", 0) == 0) return makeBenchSpatialChain(std::stoi(name.substr(16)), false);
  if (name.rfind("spatial-spherical", 0) == 0) return makeBenchSpatialChain(std::stoi(name.substr(17)), true);
  if (name == "ladder") return makeBenchLadder();
  if (name.rfind("springchain", 0) == 0) return makeSpringChain(std::stoi(name.substr(11)));
  if (name.rfind("chain", 0) == 0) return io::makeChain(std::stoi(name.substr(5)));
  fail("unknown model '" + name + "'");
}

/// The cached rig of (model, solver), built on first use.
inline Rig& rig(const std::string& model, const std::string& solver) {
  static std::map<std::string, std::unique_ptr<Rig>> cache;
  auto& slot = cache[model + "/" + solver];
  if (!slot) slot = std::make_unique<Rig>(modelByName(model), solver, 20240601);
  return *slot;
}

/// Number of links (bodies) of a model by benchmark name.
inline int linksOf(const std::string& model) { return rig(model, "proposed").sys.numBodies(); }

}  // namespace skymbd::bench
