#include "cli/check.hpp"

#include "analysis/redundancy.hpp"
#include "analysis/simulation.hpp"
#include "cli/options.hpp"
#include "cli/pattern.hpp"
#include "cli/run_setup.hpp"
#include "elements/registry.hpp"
#include "io/model_io.hpp"
#include "solvers/partitioned.hpp"

#include "elements/spatial/frame.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace skymbd::cli {

namespace {

std::string fmt(const char* format, double x) {
  if (!std::isfinite(x)) return "(not finite)";
  char b[48];
  std::snprintf(b, sizeof b, format, x);
  return b;
}

// "4: revolute 3, translational 1" (types in order of first appearance), or "0"
template <class Items, class Name>
std::string countByType(const Items& items, Name name) {
  std::vector<std::pair<std::string, int>> counts;
  for (const auto& it : items) {
    const std::string n = name(it);
    auto c = std::find_if(counts.begin(), counts.end(), [&](const auto& p) { return p.first == n; });
    if (c == counts.end())
      counts.emplace_back(n, 1);
    else
      ++c->second;
  }
  std::string s = std::to_string(items.size());
  for (std::size_t k = 0; k < counts.size(); ++k)
    s += (k ? ", " : ": ") + counts[k].first + " " + std::to_string(counts[k].second);
  return s;
}

double maxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::isnan(x) ? HUGE_VAL : std::abs(x));
  return m;
}

// The residuals of every row, those removed as redundant included (their true Jacobian rows):
// velocity Phi_q qd + Phi_t and, with qdd, acceleration Phi_q qdd - gamma.
struct RowResiduals {
  std::vector<double> vel, acc;
  std::vector<double> Phi_t, gamma;
};
RowResiduals allRowResiduals(System& sys, const std::vector<double>& q, const std::vector<double>& qd,
                             const std::vector<double>* qdd) {
  const std::vector<int> removed = sys.removedRows();
  sys.setRemovedRows({});
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), qd.data(), System::kJacobian | System::kPhiT | System::kGamma, ev);
  sys.setRemovedRows(removed);
  RowResiduals r;
  const std::size_t nc = static_cast<std::size_t>(sys.nc());
  r.vel.assign(nc, 0.0);
  sys.multiplyJacobian(ev, qd.data(), r.vel.data());
  for (std::size_t i = 0; i < nc; ++i) r.vel[i] += ev.Phi_t[i];
  r.Phi_t = ev.Phi_t;
  r.gamma = ev.gamma;
  if (qdd) {
    r.acc.assign(nc, 0.0);
    sys.multiplyJacobian(ev, qdd->data(), r.acc.data());
    for (std::size_t i = 0; i < nc; ++i) r.acc[i] -= ev.gamma[i];
  }
  return r;
}

// a spatial load type's name in a model file
const char* spatialLoadTypeName(LoadType3 t) {
  switch (t) {
    case LoadType3::force: return "force";
    case LoadType3::torque: return "torque";
    case LoadType3::spring_damper: return "spring_damper";
    case LoadType3::rotational_spring_damper: return "rotational_spring_damper";
  }
  return "?";
}

// Spatial: the idle rotations at q, motions of one body alone (every other body held) that the
// constraints allow and that leave every joint point of the body where it is: a turn about the
// line through two (or more) distinct joint points of a body that joins two (or more) others
// (the ground counting as one), such as a coupler's spin between two spherical joints. Each is a
// degree of freedom of the model (a null vector of Phi_q) that moves no other body. Counted per
// body as 6 - rank [K_b; V_b]: K_b the Jacobian blocks of the body (the rows kept), V_b the
// velocity of each of its joint points. A body with one joint point, or joined to one other body
// only, has none: a pendulum's swing about its pivot, a door's on its hinges are their motion.
struct IdleRotations {
  int count = 0;
  int bodies = 0;    ///< bodies with idle rotations
  std::string text;  ///< "body 'coupler' turns about the line through its joints B, C; ..." (3 bodies at most)
};
IdleRotations idleRotations(const System& sys, const std::vector<double>& q) {
  IdleRotations out;
  const SpatialModel& sm = sys.model().spatial;
  const int nb = sys.numBodies(), kW = sys.bodyWidth(), kQ = sys.bodyPositionWidth();
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), nullptr, System::kJacobian, ev);
  double size = 1.0;
  for (int b = 0; b < nb; ++b)
    for (int k = 0; k < 3; ++k) size = std::max(size, std::abs(q[kQ * b + k]));
  for (int b = 0; b < nb; ++b) {
    const double* x = q.data() + kQ * b;
    const Mat3 A = elements::spatial::rotationMatrix(Quat(x[3], x[4], x[5], x[6]));
    const Vec3 r(x[0], x[1], x[2]);
    std::vector<Vec3> points;     // the body's joint points (global), distinct
    std::vector<int> joints;      // the joints at them
    std::vector<int> others;      // the bodies (kGround: the ground) they join it to
    std::vector<double> rows;     // K_b then V_b, 6 values a row
    for (int e : sys.bodyEnds(b)) {
      const JointEnd& end = sys.ends()[e];
      const double* J = ev.jac.data() + end.offset;
      rows.insert(rows.end(), J, J + kW * end.rows);
      if (end.joint >= sys.numModelJoints()) continue;  // a driver: its joint's points count
      const JointGeometry3& g = sm.joints[end.joint].geometry;
      const Vec3 P = r + A * (end.end == 0 ? g.point_i : g.point_j);
      if (std::find(joints.begin(), joints.end(), end.joint) == joints.end()) joints.push_back(end.joint);
      const int other = end.end == 0 ? sm.joints[end.joint].body_j : sm.joints[end.joint].body_i;
      if (std::find(others.begin(), others.end(), other) == others.end()) others.push_back(other);
      bool seen = false;
      for (const Vec3& p : points) seen = seen || (p - P).norm() <= 1e-9 * size;
      if (!seen) points.push_back(P);
    }
    if (points.size() < 2 || others.size() < 2) continue;
    // the velocity of P: r' + w x (P - r) = r' - (P - r)~ A w'
    for (const Vec3& P : points) {
      const Mat3 S = -elements::spatial::tilde(P - r) * A;
      for (int k = 0; k < 3; ++k) {
        double row[6] = {0.0, 0.0, 0.0, S(k, 0), S(k, 1), S(k, 2)};
        row[k] = 1.0;
        rows.insert(rows.end(), row, row + 6);
      }
    }
    const int m = static_cast<int>(rows.size()) / 6;
    Eigen::MatrixXd K(m, 6);
    for (int i = 0; i < m; ++i)
      for (int c = 0; c < 6; ++c) K(i, c) = rows[6 * static_cast<std::size_t>(i) + c];
    // the rotation columns in lengths (times the mechanism's size), so that the threshold is one scale
    K.rightCols(3) /= size;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(K);
    const Eigen::VectorXd sv = svd.singularValues();
    int rank = 0;
    for (int i = 0; i < sv.size(); ++i) rank += sv[i] > 1e-8 * sv[0];
    const int idle = 6 - rank;
    if (idle <= 0) continue;
    out.count += idle;
    if (++out.bodies > 3) continue;  // the first three named
    std::string names;
    for (std::size_t k = 0; k < joints.size(); ++k) names += (k ? ", " : "") + sys.jointName(joints[k]);
    out.text += (out.text.empty() ? "" : "; ") + std::string("body '") + sm.bodies[b].name +
                "' turns about the line through its joints " + names;
  }
  if (out.bodies > 3) out.text += "; and " + std::to_string(out.bodies - 3) + " more bodies";
  return out;
}

// rank of Phi_q at q over every row (none removed)
int rankAt(System& sys, const std::vector<double>& q) {
  const std::vector<int> removed = sys.removedRows();
  sys.setRemovedRows({});
  const int dependent = static_cast<int>(findDependentRows(sys, 0.0, q.data()).size());
  sys.setRemovedRows(removed);
  return sys.nc() - dependent;
}

}  // namespace

int cmdCheck(const CheckArgs& a) {
  Model model = readModelFor(a.model);  // ModelError: main says where
  std::vector<std::string> reasons;          // why the run would not start, one line each
  try {
    applyOverrides(model, RunArgs{});  // the settings as the run takes them from the model
  } catch (const std::invalid_argument& e) {
    reasons.push_back(e.what());
  }
  System sys(model);
  // nq: the degrees of freedom's count of coordinates, the velocities (planar: the positions,
  // 3 per body; spatial: 6 per body, the positions being 7: a unit quaternion)
  const int nq = sys.nv(), nc = sys.nc();
  const int driver_rows = nc - sys.rowStart(sys.numModelJoints());
  const bool spatial = model.dimension == 3;

  std::printf("model %s (%s)\n", model.name.c_str(), a.model.c_str());
  if (spatial) {
    const SpatialModel& sm = model.spatial;
    // the constraint elements by index: joints, then drivers (a driver named by the joint type it drives)
    std::vector<int> joints, drivers;
    for (int j = 0; j < sys.numJoints(); ++j) (j < sys.numModelJoints() ? joints : drivers).push_back(j);
    std::printf("bodies %d; joints %s; drivers %s; loads %s (gravity %g %g %g)\n", sys.numBodies(),
                countByType(joints, [&](int j) { return sys.jointTypeName(j); }).c_str(),
                countByType(drivers, [&](int j) { return sys.jointTypeName(j); }).c_str(),
                countByType(sm.loads, [](const Load3& l) { return std::string(spatialLoadTypeName(l.type)); }).c_str(),
                sm.gravity.x(), sm.gravity.y(), sm.gravity.z());
    std::printf("coordinates %d (6 per body: a position and a rotation; %d positions with the unit quaternions), "
                "constraint rows %d (joints %d, drivers %d)\n",
                nq, sys.nq(), nc, nc - driver_rows, driver_rows);
  } else {
    std::printf("bodies %d; joints %s; drivers %s; loads %s (gravity %g %g)\n", sys.numBodies(),
                countByType(model.joints, [](const Joint& j) { return std::string(elements::jointType(j.type).name); }).c_str(),
                countByType(model.drivers, [](const Driver& d) { return std::string(elements::driverType(d.type).name); }).c_str(),
                countByType(model.loads, [](const Load& l) { return std::string(elements::forceType(l.type).name); }).c_str(),
                model.gravity.x(), model.gravity.y());
    std::printf("coordinates %d, constraint rows %d (joints %d, drivers %d)\n", nq, nc, nc - driver_rows, driver_rows);
  }

  // the state as written, then the redundancy analysis (it assembles the state itself)
  std::vector<double> q0, qd0;
  sys.initialState(q0, qd0);
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q0.data(), qd0.data(), System::kPhi, ev);
  const double phi_written = sys.maxViolation(ev);
  const RedundancyReport rep = removeRedundantConstraints(sys);
  if (!rep.singular.empty()) reasons.push_back(rep.singular);
  const int removed = static_cast<int>(sys.removedRows().size());

  // the initial position and velocity analyses as the run does them, with its solver
  std::vector<double> q = q0, qd = qd0, qdd(static_cast<std::size_t>(nq), 0.0);
  std::vector<double> lambda(static_cast<std::size_t>(nc), 0.0);
  bool assembled = false, accelerated = false;
  int iterations = 0;
  std::string assembly_error;
  try {
    const std::unique_ptr<LinearSolver> solver = makeSolver(sys, model.settings, std::nullopt, std::nullopt, false);
    Simulation sim(sys, *solver, SimulationOptions::fromSettings(model.settings));
    try {
      iterations = sim.assemble(0.0, q, qd);
      assembled = true;
    } catch (const AssemblyError& e) {
      assembly_error = e.what();
    }
    if (assembled) {
      // the run's first acceleration analysis (t = 0: a kinematic run's first report, a
      // dynamic run's first right-hand side)
      const linalg::FactorStatus st = sim.analyzer().acceleration(0.0, q.data(), qd.data(), qdd.data(), lambda.data());
      accelerated = st.ok();
      if (!accelerated && rep.singular.empty())
        reasons.push_back("the acceleration analysis at t = 0 fails: " + sim.analyzer().describeFailure(st));
    }
  } catch (const std::invalid_argument& e) {  // a solver the settings name that cannot be made
    reasons.push_back(e.what());
  }
  sys.evaluate(0.0, q.data(), qd.data(), System::kPhi, ev);
  const double phi_after = sys.maxViolation(ev);  // every row, those removed included

  // degrees of freedom
  const int gruebler = nq - nc;
  const bool rank_assembled = assembled && rep.singular.empty();
  const int rank = rank_assembled ? nc - removed : rankAt(sys, q);
  std::string idle_note;
  if (spatial) {  // rotations of a body about the line through its joints, which move nothing else
    const IdleRotations idle = idleRotations(sys, q);
    if (idle.count > 0)
      idle_note = " (" + std::to_string(idle.count) + " of them idle: " + idle.text + "; " +
                  std::to_string(nq - rank - idle.count) + " without)";
  }
  std::printf("degrees of freedom: Gruebler %d (%d coordinates - %d rows); rank of Phi_q %d %s -> %d%s\n", gruebler, nq, nc,
              rank,
              rank_assembled           ? "at the initial state"
              : !rep.singular.empty() ? "at the initial state (a singular configuration)"
                                       : "where the position analysis stopped (not assembled)",
              nq - rank, idle_note.c_str());

  // redundant rows, as the run names them
  if (!rep.singular.empty()) {
    std::printf("redundant constraints: none removed (the initial state is a singular configuration, see below)\n");
  } else if (rep.removed.empty()) {
    std::printf("redundant constraints: none\n");
  } else {
    std::printf("redundant constraints: %d row%s, removed with a warning when the model runs:\n", removed,
                removed == 1 ? "" : "s");
    for (const std::string& l : describeRedundancy(sys, rep, true)) std::printf("  %s\n", l.c_str());
  }

  // residuals
  std::string assembly = "assembly: |Phi| " + fmt("%.3e", phi_written) + " as written, ";
  if (assembled) {
    const RowResiduals res = allRowResiduals(sys, q, qd, accelerated ? &qdd : nullptr);
    // the velocity residual over the rows kept; the removed rows' own, when there are any
    double vel_kept = 0.0, vel_removed = 0.0;
    for (int r = 0; r < nc; ++r) {
      const double v = std::isnan(res.vel[r]) ? HUGE_VAL : std::abs(res.vel[r]);
      double& into = sys.rowRemoved(r) ? vel_removed : vel_kept;
      into = std::max(into, v);
    }
    assembly += fmt("%.3e", phi_after) + " after the initial position analysis (" + std::to_string(iterations) +
                " Newton iteration" + (iterations == 1 ? "" : "s") + "); |Phi_q q' + Phi_t| " + fmt("%.3e", vel_kept) +
                " after the velocity analysis";
    if (removed > 0) assembly += " (" + fmt("%.3e", vel_removed) + " at the rows removed as redundant)";
    // a row removed as redundant holds at t = 0 (the assembly checks it) but must move with the
    // others too: a driver whose motion the joints do not allow over-constrains the model, and
    // the run stops at its first report (the removed row's residual grows from there)
    const double vel_tol = 1e-6 * std::max({1.0, maxAbs(qd), maxAbs(res.Phi_t)});
    const double acc_tol = 1e-6 * std::max({1.0, maxAbs(qdd), maxAbs(res.gamma)});
    std::vector<int> reported;
    for (int r : sys.removedRows()) {
      const int j = sys.jointOfRow(r);
      if (std::find(reported.begin(), reported.end(), j) != reported.end()) continue;
      const bool vel_bad = !(std::abs(res.vel[r]) <= vel_tol);
      const bool acc_bad = !vel_bad && accelerated && !(std::abs(res.acc[r]) <= acc_tol);
      if (!vel_bad && !acc_bad) continue;
      reported.push_back(j);
      const std::string what = vel_bad ? "|Phi_q q' + Phi_t| = " + fmt("%.3g", std::abs(res.vel[r]))
                                       : "|Phi_q q'' - gamma| = " + fmt("%.3g", std::abs(res.acc[r]));
      const std::string row = "row " + std::to_string(r - sys.rowStart(j) + 1);
      if (j >= sys.numModelJoints())
        reasons.push_back("the drivers over-constrain the model: " + sys.elementLabel(j) + " " + row +
                          " is a combination of the other rows at t = 0 (removed as redundant) but prescribes a motion "
                          "they do not allow (" + what + " at it): the run would stop at its first report");
      else
        reasons.push_back(sys.elementLabel(j) + " " + row +
                          " (removed as redundant) does not hold in motion (" + what +
                          " at it): the over-constraint is not consistent, the run would stop at its first report");
    }
  } else {
    assembly += "not assembled";
    if (!assembly_error.empty()) assembly += ": " + fmt("%.3e", phi_after) + " where the position analysis stopped";
    if (!assembly_error.empty() && rep.singular.empty())
      reasons.push_back("the model cannot be assembled (|Phi| " + fmt("%.3g", phi_written) + " as written, " +
                        fmt("%.3g", phi_after) + " left): " + assembly_error);
  }
  std::printf("%s\n", assembly.c_str());

  // C under the three orders: at the assembled state as `skymbd matrix` builds it; where the
  // model does not assemble, at the state as written (the pattern does not depend on the values)
  if (nc == 0) {
    std::printf("C: empty (no constraints)\n");
  } else {
    std::string profiles, bands;
    int n = 0;
    for (const char* order : {"natural", "sloan", "rcm"}) {
      ProposedSolver ps(order);
      ps.analyze(sys);
      bool built = false;
      if (assembled) {
        try {
          assembleInitialMatrix(sys, ps);
          built = true;
        } catch (const AssemblyError&) {
        }
      }
      if (!built) {
        Evaluation e = sys.makeEvaluation();
        sys.evaluate(0.0, q0.data(), qd0.data(), System::kJacobian, e);
        ps.assemble(sys, e);
      }
      const linalg::SkylineMatrix& C = ps.matrix();
      n = C.size();
      profiles += std::string(profiles.empty() ? "" : ", ") + order + " " + std::to_string(C.profile());
      bands += std::string(bands.empty() ? "" : ", ") + order + " " + std::to_string(C.bandwidth());
    }
    std::printf("C: %d x %d; profile %s; bandwidth %s%s\n", n, n, profiles.c_str(), bands.c_str(),
                assembled ? "" : " (the pattern at the state as written)");
  }

  // the partition the partitioned solver would use (the model's subsystems, or METIS K = 2)
  try {
    SolverOptions o;
    o.ordering = model.settings.ordering;
    const std::unique_ptr<LinearSolver> p = makeLinearSolver("partitioned", model, o);
    std::printf("partitioned solver: %s", describeSolverPartition(model, dynamic_cast<const PartitionedSolver&>(*p), std::nullopt).c_str());
  } catch (const std::invalid_argument& e) {
    std::printf("partitioned solver: no partition (%s)\n", e.what());
  }

  if (reasons.empty()) {
    std::string note;
    if (removed > 0)
      note = " (" + std::to_string(removed) + " redundant row" + (removed == 1 ? "" : "s") + " removed, with a warning)";
    if (nq - rank == 0 && nc > 0) note += "; no degrees of freedom: kinematic analysis at each report time";
    std::printf("the model will run%s\n", note.c_str());
    return 0;
  }
  std::printf("the model will not run: %zu reason%s (on standard error)\n", reasons.size(), reasons.size() == 1 ? "" : "s");
  std::fflush(stdout);
  for (const std::string& r : reasons) std::fprintf(stderr, "skymbd: %s: %s\n", a.model.c_str(), oneLine(r).c_str());
  return kExitBadInput;
}

}  // namespace skymbd::cli
