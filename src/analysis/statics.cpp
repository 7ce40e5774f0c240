#include "analysis/statics.hpp"

#include "elements/planar.hpp"
#include "elements/registry.hpp"
#include "solvers/linear_solver.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace skymbd {

namespace {

constexpr int kC = elements::kBodyCoords;

// colours of the bodies such that no two bodies of one colour are within two elements of each
// other (distance-2 colouring of the body graph): perturbing a colour's bodies together then
// changes each body's generalised constraint force through one perturbed body at most
std::vector<std::vector<int>> colourBodies(const System& sys) {
  const int nb = sys.numBodies();
  std::vector<std::set<int>> adj(static_cast<std::size_t>(nb));
  for (int j = 0; j < sys.numJoints(); ++j)
    for (const JointEnd* a = sys.endsBegin(j); a != sys.endsEnd(j); ++a)
      for (const JointEnd* b = sys.endsBegin(j); b != sys.endsEnd(j); ++b)
        if (a->body != b->body) adj[a->body].insert(b->body);
  std::vector<int> colour(static_cast<std::size_t>(nb), -1);
  std::vector<std::vector<int>> classes;
  for (int b = 0; b < nb; ++b) {
    std::set<int> used;
    for (int n : adj[b]) {
      if (colour[n] >= 0) used.insert(colour[n]);
      for (int m : adj[n])
        if (colour[m] >= 0) used.insert(colour[m]);
    }
    int c = 0;
    while (used.count(c)) ++c;
    colour[b] = c;
    if (c >= static_cast<int>(classes.size())) classes.resize(static_cast<std::size_t>(c) + 1);
    classes[c].push_back(b);
  }
  return classes;
}

double maxAbs(const std::vector<double>& v, std::size_t from = 0, std::size_t to = static_cast<std::size_t>(-1)) {
  double m = 0.0;
  for (std::size_t i = from; i < std::min(to, v.size()); ++i) m = std::max(m, std::abs(v[i]));
  return m;
}

// Spatial models: the bodies each body's residual Phi_q^T lambda - Q depends on besides its own:
// those it shares a joint or a two-body load with
std::vector<std::vector<int>> spatialNeighbours(const System& sys) {
  const int nb = sys.numBodies();
  std::vector<std::set<int>> adj(static_cast<std::size_t>(nb));
  const auto link = [&](int a, int b) {
    if (a >= 0 && b >= 0 && a != b) adj[a].insert(b), adj[b].insert(a);
  };
  for (int j = 0; j < sys.numJoints(); ++j)
    for (const JointEnd* a = sys.endsBegin(j); a != sys.endsEnd(j); ++a)
      for (const JointEnd* b = sys.endsBegin(j); b != sys.endsEnd(j); ++b) link(a->body, b->body);
  const SpatialModel& sm = sys.model().spatial;
  for (const Load3& l : sm.loads) {
    if (l.type == LoadType3::spring_damper) link(l.body, l.body_j);
    if (l.type == LoadType3::rotational_spring_damper && l.joint >= 0 && l.joint < static_cast<int>(sm.joints.size()))
      link(sm.joints[l.joint].body_i, sm.joints[l.joint].body_j);
  }
  std::vector<std::vector<int>> out(static_cast<std::size_t>(nb));
  for (int b = 0; b < nb; ++b) out[b].assign(adj[b].begin(), adj[b].end());
  return out;
}

// Static equilibrium of a spatial model in the tangent space: the unknowns are the corrections
// dv (6 per body: dr, and dtheta in body axes) and dlambda, q moved by System::retract (the
// quaternions stay unit). The residual is [Phi_q^T lambda - Q; Phi] with the 6-wide Jacobian
// blocks and Q (force in global axes, torque in body axes: Q . dv is the virtual work), at zero
// velocity. Its derivative along the retraction, d(Phi_q^T lambda - Q)/d(dv), by central
// differences (the spatial loads give no dQ/dq), bodies coloured so that no two of a colour
// share a neighbour (joints and two-body loads). Otherwise the planar method below: the
// least-squares lambda to start, Levenberg–Marquardt where the matrix is singular, backtracking.
StaticsResult solveStaticsSpatial(const System& sys, double t, std::vector<double>& q, std::vector<double>& lambda,
                                  const StaticsOptions& opt) {
  const int nv = sys.nv(), nc = sys.nc(), n = nv + nc, nb = sys.numBodies();
  const int kW = sys.bodyWidth(), kQ = sys.bodyPositionWidth();
  StaticsResult res;
  lambda.assign(static_cast<std::size_t>(nc), 0.0);
  sys.normalizeOrientations(q.data());
  Evaluation ev = sys.makeEvaluation(), evp = sys.makeEvaluation();
  const std::vector<double> zero(static_cast<std::size_t>(nv), 0.0);
  const std::vector<std::vector<int>> nbrs = spatialNeighbours(sys);
  // distance-2 colouring over that graph
  std::vector<std::vector<int>> colours;
  {
    std::vector<int> colour(static_cast<std::size_t>(nb), -1);
    for (int b = 0; b < nb; ++b) {
      std::set<int> used;
      for (int a : nbrs[b]) {
        if (colour[a] >= 0) used.insert(colour[a]);
        for (int c : nbrs[a])
          if (colour[c] >= 0) used.insert(colour[c]);
      }
      int c = 0;
      while (used.count(c)) ++c;
      colour[b] = c;
      if (c >= static_cast<int>(colours.size())) colours.resize(static_cast<std::size_t>(c) + 1);
      colours[c].push_back(b);
    }
  }
  std::vector<double> F(static_cast<std::size_t>(n)), gp(static_cast<std::size_t>(nv)), gm(gp), qp(q), dv(gp);
  const unsigned what = System::kPhi | System::kJacobian | System::kForces;
  // the force part Phi_q^T lambda - Q at x into g (ev_at evaluated there)
  auto forceResidual = [&](const std::vector<double>& x, const std::vector<double>& lam, Evaluation& e, double* g) {
    sys.evaluate(t, x.data(), zero.data(), what, e);
    std::fill(g, g + nv, 0.0);
    sys.addJacobianTranspose(e, lam.data(), g);
    for (int i = 0; i < nv; ++i) g[i] -= e.Q[i];
  };
  auto residual = [&](const std::vector<double>& x, const std::vector<double>& lam, std::vector<double>& out) {
    forceResidual(x, lam, ev, out.data());
    for (int i = 0; i < nc; ++i) out[nv + i] = ev.Phi[i];
    for (int r : sys.removedRows()) out[nv + r] = 0.0;  // checked on their own at the end
  };
  {  // lambda to start from: the least-squares balance of the loads at q
    ProposedSolver ps;
    ps.analyze(sys);
    sys.evaluate(t, q.data(), zero.data(), System::kJacobian | System::kForces, ev);
    if (ps.factorize(sys, ev).ok()) {
      const std::vector<double> r2(static_cast<std::size_t>(nc), 0.0);
      std::vector<double> x(static_cast<std::size_t>(nv));
      ps.solve(sys, ev, ev.Q.data(), r2.data(), x.data(), lambda.data());
      for (double& l : lambda)
        if (!std::isfinite(l)) l = 0.0;
    }
  }
  double length_scale = 1.0;
  for (int b = 0; b < nb; ++b)
    for (int k = 0; k < 3; ++k) length_scale = std::max(length_scale, std::abs(q[kQ * b + k]));
  residual(q, lambda, F);
  const double force_scale = std::max(1.0, maxAbs(ev.Q));
  auto merit = [&](const std::vector<double>& f) {
    return std::max(maxAbs(f, 0, static_cast<std::size_t>(nv)) / force_scale,
                    maxAbs(f, static_cast<std::size_t>(nv)) / length_scale);
  };
  double m0 = merit(F);
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::SparseMatrix<double> A(n, n);
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  Eigen::VectorXd rhs(n), dx(n);
  std::vector<double> qn(q), ln(lambda), Fn(F);
  std::vector<int> own(static_cast<std::size_t>(nb));
  // once within the tolerance, Newton steps go on while they still reduce the merit tenfold (at
  // most 3): the residual at the answer ends near rounding, not just below the tolerance
  int polish = 0;
  for (int it = 0;; ++it) {
    res.iterations = it;
    res.force_residual = maxAbs(F, 0, static_cast<std::size_t>(nv));
    res.constraint_residual = maxAbs(F, static_cast<std::size_t>(nv));
    if (!std::isfinite(m0)) {
      res.error = "statics: the residual is not finite";
      return res;
    }
    const bool converged = m0 <= opt.tol;
    if (converged && (polish >= 3 || m0 <= 1e-14 || it >= opt.max_iter)) break;
    if (it >= opt.max_iter) break;
    trip.clear();
    for (const JointEnd& e : sys.ends()) {
      const double* J = ev.jac.data() + e.offset;
      const int r0 = nv + sys.rowStart(e.joint);
      for (int r = 0; r < e.rows; ++r)
        for (int c = 0; c < kW; ++c) {
          const double v = J[kW * r + c];
          if (v == 0.0) continue;
          trip.emplace_back(r0 + r, kW * e.body + c, v);
          trip.emplace_back(kW * e.body + c, r0 + r, v);
        }
    }
    for (int r : sys.removedRows()) trip.emplace_back(nv + r, nv + r, 1.0);
    // d(Phi_q^T lambda - Q)/d(dv) by central differences along the retraction
    for (const std::vector<int>& cls : colours) {
      std::fill(own.begin(), own.end(), -1);
      for (int b : cls) {
        own[b] = b;
        for (int a : nbrs[b]) own[a] = b;
      }
      for (int c = 0; c < kW; ++c) {
        const auto stepOf = [&](int b) { return c < 3 ? 1e-6 * std::max(1.0, std::abs(q[kQ * b + c])) : 1e-6; };
        for (int sign : {1, -1}) {
          std::fill(dv.begin(), dv.end(), 0.0);
          for (int b : cls) dv[kW * b + c] = sign * stepOf(b);
          qp = q;
          sys.retract(qp.data(), dv.data());
          forceResidual(qp, lambda, evp, sign > 0 ? gp.data() : gm.data());
        }
        for (int row_body = 0; row_body < nb; ++row_body) {
          const int b = own[row_body];
          if (b < 0) continue;
          const double h = 2.0 * stepOf(b);
          for (int r = 0; r < kW; ++r) {
            const double v = (gp[kW * row_body + r] - gm[kW * row_body + r]) / h;
            if (v != 0.0) trip.emplace_back(kW * row_body + r, kW * b + c, v);
          }
        }
      }
    }
    A.setFromTriplets(trip.begin(), trip.end());
    lu.compute(A);
    const double mu_unit = force_scale / length_scale;
    for (double mu = 1e-3 * mu_unit; lu.info() != Eigen::Success && mu <= 1e3 * mu_unit; mu *= 10.0) {
      Eigen::SparseMatrix<double> Areg = A;
      for (int i = 0; i < nv; ++i) Areg.coeffRef(i, i) += mu;
      lu.compute(Areg);
    }
    if (lu.info() != Eigen::Success) {
      if (converged) break;
      res.error = "statics: the Newton matrix is singular (redundant constraints, or a mechanism without stiffness "
                  "against a load)";
      return res;
    }
    for (int i = 0; i < n; ++i) rhs[i] = -F[i];
    dx = lu.solve(rhs);
    double step = 1.0;
    bool moved = false;
    for (int k = 0; k < 30; ++k, step *= 0.5) {
      for (int i = 0; i < nv; ++i) dv[i] = step * dx[i];
      qn = q;
      sys.retract(qn.data(), dv.data());
      for (int i = 0; i < nc; ++i) ln[i] = lambda[i] + step * dx[nv + i];
      residual(qn, ln, Fn);
      const double m1 = merit(Fn);
      if (std::isfinite(m1) && m1 < (converged ? 0.1 * m0 : m0)) {
        q = qn, lambda = ln, F = Fn, m0 = m1;
        moved = true;
        break;
      }
      if (converged) break;  // polishing: the full step or none
    }
    if (!moved) {
      residual(q, lambda, F);  // ev back at q
      break;
    }
    if (converged) ++polish;
  }
  res.force_residual = maxAbs(F, 0, static_cast<std::size_t>(nv));
  res.constraint_residual = maxAbs(F, static_cast<std::size_t>(nv));
  if (m0 <= opt.tol) {
    for (int r : sys.removedRows())
      if (!(std::abs(ev.Phi[r]) / length_scale <= opt.tol)) {
        std::ostringstream os;
        os << "statics: the joints cannot all close (|Phi| = " << std::abs(ev.Phi[r])
           << " at a row removed as redundant, joint '" << sys.jointName(sys.jointOfRow(r))
           << "'): the over-constraint is not consistent";
        res.error = os.str();
        return res;
      }
    for (double x : q)
      if (!std::isfinite(x)) {
        res.error = "statics: the equilibrium is not finite";
        return res;
      }
    res.ok = true;
    return res;
  }
  std::ostringstream os;
  os << "statics did not converge: |Phi_q^T lambda - Q| = " << res.force_residual << ", |Phi| = " << res.constraint_residual
     << " after " << res.iterations << " iterations";
  res.error = os.str();
  return res;
}

}  // namespace

StaticsResult solveStatics(const System& sys, double t, std::vector<double>& q, std::vector<double>& lambda,
                           const StaticsOptions& opt) {
  if (sys.dimension() == 3) return solveStaticsSpatial(sys, t, q, lambda, opt);
  const int nq = sys.nq(), nc = sys.nc(), n = nq + nc;
  StaticsResult res;
  lambda.assign(static_cast<std::size_t>(nc), 0.0);
  Evaluation ev = sys.makeEvaluation(), evp = sys.makeEvaluation(), evm = sys.makeEvaluation();
  const std::vector<double> zero(static_cast<std::size_t>(nq), 0.0);
  const std::vector<std::vector<int>> colours = colourBodies(sys);
  std::vector<double> g(static_cast<std::size_t>(nq)), gp(g), gm(g), qp(q), F(static_cast<std::size_t>(n));
  const unsigned what = System::kPhi | System::kJacobian | System::kForces | System::kForceJacobians;

  // F = [Phi_q^T lambda - Q; Phi] at (q, lambda), into F; ev holds the evaluation there
  auto residual = [&](const std::vector<double>& x, const std::vector<double>& lam, std::vector<double>& out) {
    sys.evaluate(t, x.data(), zero.data(), what, ev);
    std::fill(out.begin(), out.begin() + nq, 0.0);
    sys.addJacobianTranspose(ev, lam.data(), out.data());
    for (int i = 0; i < nq; ++i) out[i] -= ev.Q[i];
    for (int i = 0; i < nc; ++i) out[nq + i] = ev.Phi[i];
    for (int r : sys.removedRows()) out[nq + r] = 0.0;  // checked on their own at the end
  };
  // lambda to start from: the least-squares balance of the loads at q, C lambda = Phi_q M^-1 Q (the
  // acceleration analysis at rest without gamma); from lambda = 0 the constraint curvature would
  // be missing from the first Newton matrix, which is then singular where gravity alone holds
  // the mechanism (a pendulum)
  {
    ProposedSolver ps;
    ps.analyze(sys);
    sys.evaluate(t, q.data(), zero.data(), System::kJacobian | System::kForces, ev);
    if (ps.factorize(sys, ev).ok()) {
      const std::vector<double> r2(static_cast<std::size_t>(nc), 0.0);
      std::vector<double> x(static_cast<std::size_t>(nq));
      ps.solve(sys, ev, ev.Q.data(), r2.data(), x.data(), lambda.data());
    }
  }
  double force_scale = 1.0, length_scale = 1.0;
  for (double v : q) length_scale = std::max(length_scale, std::abs(v));
  residual(q, lambda, F);
  force_scale = std::max(1.0, maxAbs(ev.Q));
  auto merit = [&](const std::vector<double>& f) {
    return std::max(maxAbs(f, 0, static_cast<std::size_t>(nq)) / force_scale,
                    maxAbs(f, static_cast<std::size_t>(nq)) / length_scale);
  };
  double m0 = merit(F);
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::SparseMatrix<double> A(n, n);
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  Eigen::VectorXd rhs(n), dx(n);
  std::vector<double> qn(q), ln(lambda), Fn(F);
  for (int it = 0;; ++it) {
    res.iterations = it;
    res.force_residual = maxAbs(F, 0, static_cast<std::size_t>(nq));
    res.constraint_residual = maxAbs(F, static_cast<std::size_t>(nq));
    if (!std::isfinite(m0)) {
      res.error = "statics: the residual is not finite";
      return res;
    }
    if (m0 <= opt.tol) {
      // rows removed as redundant must hold with the rest
      for (int r : sys.removedRows())
        if (!(std::abs(ev.Phi[r]) / length_scale <= opt.tol)) {
          std::ostringstream os;
          os << "statics: the joints cannot all close (|Phi| = " << std::abs(ev.Phi[r])
             << " at a row removed as redundant, joint '" << sys.jointName(sys.jointOfRow(r))
             << "'): the over-constraint is not consistent";
          res.error = os.str();
          return res;
        }
      res.ok = true;
      return res;
    }
    if (it >= opt.max_iter) break;
    trip.clear();
    // Phi_q and its transpose
    for (const JointEnd& e : sys.ends()) {
      const double* J = ev.jac.data() + e.offset;
      const int r0 = nq + sys.rowStart(e.joint);
      for (int r = 0; r < e.rows; ++r)
        for (int c = 0; c < kC; ++c) {
          const double v = J[kC * r + c];
          if (v == 0.0) continue;
          trip.emplace_back(r0 + r, kC * e.body + c, v);
          trip.emplace_back(kC * e.body + c, r0 + r, v);
        }
    }
    // rows removed as redundant: zero in Phi_q, an identity row here (their lambda stays 0)
    for (int r : sys.removedRows()) trip.emplace_back(nq + r, nq + r, 1.0);
    // -dQ/dq of every load on its bodies
    for (std::size_t l = 0; l < sys.model().loads.size(); ++l) {
      const Load& ld = sys.model().loads[l];
      const int b[2] = {ld.body, elements::forceType(ld.type).bodies == 2 ? ld.body_j : kGround};
      const double* K = ev.Kload.data() + 36 * l;
      for (int x = 0; x < 2; ++x)
        for (int y = 0; y < 2; ++y) {
          if (b[x] < 0 || b[y] < 0) continue;
          for (int r = 0; r < kC; ++r)
            for (int c = 0; c < kC; ++c) {
              const double v = K[6 * (kC * x + r) + kC * y + c];
              if (v != 0.0) trip.emplace_back(kC * b[x] + r, kC * b[y] + c, -v);
            }
        }
    }
    // d(Phi_q^T lambda)/dq by central differences, a colour and a coordinate at a time
    for (const std::vector<int>& cls : colours)
      for (int c = 0; c < kC; ++c) {
        qp = q;
        for (int b : cls) qp[kC * b + c] += 1e-6 * std::max(1.0, std::abs(q[kC * b + c]));
        sys.evaluate(t, qp.data(), nullptr, System::kJacobian, evp);
        qp = q;
        for (int b : cls) qp[kC * b + c] -= 1e-6 * std::max(1.0, std::abs(q[kC * b + c]));
        sys.evaluate(t, qp.data(), nullptr, System::kJacobian, evm);
        std::fill(gp.begin(), gp.end(), 0.0);
        std::fill(gm.begin(), gm.end(), 0.0);
        sys.addJacobianTranspose(evp, lambda.data(), gp.data());
        sys.addJacobianTranspose(evm, lambda.data(), gm.data());
        // column (b, c) has its entries at b and the bodies next to it
        std::vector<int> owner(static_cast<std::size_t>(sys.numBodies()), -1);
        for (int b : cls) {
          owner[b] = b;
          for (int e : sys.bodyEnds(b))
            for (const JointEnd* o = sys.endsBegin(sys.ends()[e].joint); o != sys.endsEnd(sys.ends()[e].joint); ++o)
              owner[o->body] = b;
        }
        for (int row_body = 0; row_body < sys.numBodies(); ++row_body) {
          const int b = owner[row_body];
          if (b < 0) continue;
          const double h = 2e-6 * std::max(1.0, std::abs(q[kC * b + c]));
          for (int r = 0; r < kC; ++r) {
            const double v = (gp[kC * row_body + r] - gm[kC * row_body + r]) / h;
            if (v != 0.0) trip.emplace_back(kC * row_body + r, kC * b + c, v);
          }
        }
      }
    A.setFromTriplets(trip.begin(), trip.end());
    lu.compute(A);
    // where the mechanism has no stiffness against the load in the direction it can move (a
    // pendulum held level: gravity's curvature is 0 there) the matrix is singular. A
    // Levenberg-Marquardt term mu on the coordinates' diagonal then turns the step along the
    // load (dq = Q / mu along the free motion), mu growing tenfold until it factorises
    const double mu_unit = force_scale / length_scale;
    for (double mu = 1e-3 * mu_unit; lu.info() != Eigen::Success && mu <= 1e3 * mu_unit; mu *= 10.0) {
      Eigen::SparseMatrix<double> Areg = A;
      for (int i = 0; i < nq; ++i) Areg.coeffRef(i, i) += mu;
      lu.compute(Areg);
    }
    if (lu.info() != Eigen::Success) {
      res.error = "statics: the Newton matrix is singular (redundant constraints, or a mechanism without stiffness "
                  "against a load)";
      return res;
    }
    for (int i = 0; i < n; ++i) rhs[i] = -F[i];
    dx = lu.solve(rhs);
    // backtracking: the longest of 1, 1/2, ... that lowers the merit
    double step = 1.0;
    bool moved = false;
    for (int k = 0; k < 30; ++k, step *= 0.5) {
      for (int i = 0; i < nq; ++i) qn[i] = q[i] + step * dx[i];
      for (int i = 0; i < nc; ++i) ln[i] = lambda[i] + step * dx[nq + i];
      residual(qn, ln, Fn);
      const double m1 = merit(Fn);
      if (std::isfinite(m1) && m1 < m0) {
        q = qn, lambda = ln, F = Fn, m0 = m1;
        moved = true;
        break;
      }
    }
    if (!moved) {
      residual(q, lambda, F);  // ev back at q
      break;
    }
  }
  std::ostringstream os;
  os << "statics did not converge: |Phi_q^T lambda - Q| = " << res.force_residual << ", |Phi| = " << res.constraint_residual
     << " after " << res.iterations << " iterations";
  res.error = os.str();
  return res;
}

}  // namespace skymbd
