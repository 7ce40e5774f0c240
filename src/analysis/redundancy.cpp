#include "analysis/redundancy.hpp"

#include "analysis/analysis.hpp"
#include "solvers/linear_solver.hpp"
#include "solvers/schur.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>

namespace skymbd {

namespace {

constexpr int kC = elements::kBodyCoords;

// The profile C would have with the joints in model order, without building it: the first
// column of a joint's rows is the first row of the earliest joint sharing a body with it.
double naturalProfile(const System& sys) {
  std::vector<int> first_on_body(static_cast<std::size_t>(sys.numBodies()), sys.nc());
  for (int j = 0; j < sys.numJoints(); ++j)
    for (const JointEnd* e = sys.endsBegin(j); e != sys.endsEnd(j); ++e)
      first_on_body[e->body] = std::min(first_on_body[e->body], sys.rowStart(j));
  double p = 0.0;
  for (int j = 0; j < sys.numJoints(); ++j) {
    int f = sys.rowStart(j);
    for (const JointEnd* e = sys.endsBegin(j); e != sys.endsEnd(j); ++e) f = std::min(f, first_on_body[e->body]);
    for (int r = sys.rowStart(j); r < sys.rowStart(j + 1); ++r) p += r - f + 1;
  }
  return p;
}

std::vector<int> rowsOf(const std::vector<RedundantRow>& v) {
  std::vector<int> r;
  for (const RedundantRow& x : v) r.push_back(x.row);
  return r;
}

}  // namespace

namespace {

// The size of the mechanism at q: the largest distance of a body from their centroid (1 when
// they all coincide). Spatial: of the centres r (the first 3 of each body's 7 positions).
double sizeOf(const System& sys, const double* q) {
  const int nb = sys.numBodies();
  if (sys.dimension() == 3) {
    const int kq = sys.bodyPositionWidth();
    double c[3] = {0.0, 0.0, 0.0}, size2 = 0.0;
    for (int b = 0; b < nb; ++b)
      for (int k = 0; k < 3; ++k) c[k] += q[kq * b + k] / nb;
    for (int b = 0; b < nb; ++b) {
      double d2 = 0.0;
      for (int k = 0; k < 3; ++k) d2 += (q[kq * b + k] - c[k]) * (q[kq * b + k] - c[k]);
      size2 = std::max(size2, d2);
    }
    return size2 > 0.0 ? std::sqrt(size2) : 1.0;
  }
  double size = 0.0, cx = 0.0, cy = 0.0;
  for (int b = 0; b < nb; ++b) cx += q[kC * b] / nb, cy += q[kC * b + 1] / nb;
  for (int b = 0; b < nb; ++b) size = std::max(size, std::hypot(q[kC * b] - cx, q[kC * b + 1] - cy));
  return size > 0.0 ? size : 1.0;
}

// Phi_q W Phi_q^T at (t, q) over every joint and body, W = diag(1, 1, 1/L^2) per body (L the
// mechanism's size; spatial diag(1, 1, 1, 1/L^2, 1/L^2, 1/L^2), in massInverse()'s layout
// of 12 values per body): the rank of Phi_q does not depend on the metric, and this one leaves the
// masses out (a mass ratio of 1e18 makes C = Phi_q M^-1 Phi_q^T singular in double precision
// without any dependent row). In model order, so that the later of two dependent rows is the
// one found (the pin given second), or Sloan's where model order would make the profile far
// larger.
void assembleGram(const System& sys, double t, const double* q, SchurComplement& sc) {
  std::vector<int> joints(static_cast<std::size_t>(sys.numJoints())), bodies(static_cast<std::size_t>(sys.numBodies()));
  std::iota(joints.begin(), joints.end(), 0);
  std::iota(bodies.begin(), bodies.end(), 0);
  // (a natural profile within 64 entries a row is banded enough without asking Sloan)
  const double natural = naturalProfile(sys);
  bool sloan = false;
  if (natural > 64.0 * sys.nc()) {
    sc.analyze(sys, joints, bodies, "sloan");
    sloan = natural > 4.0 * static_cast<double>(sc.matrix().profile()) + 1e6;
  }
  if (!sloan) sc.analyze(sys, joints, bodies, "natural");
  const double L = sizeOf(sys, q);
  std::vector<double> w;
  if (sys.dimension() == 3) {
    const int mw = sys.massInverseWidth();  // 1, 1, 1, then a 3 x 3 block
    w.assign(static_cast<std::size_t>(mw * sys.numBodies()), 0.0);
    for (int b = 0; b < sys.numBodies(); ++b)
      for (int k = 0; k < 3; ++k) {
        w[mw * b + k] = 1.0;
        w[mw * b + 3 + 4 * k] = 1.0 / (L * L);
      }
  } else {
    w.assign(static_cast<std::size_t>(sys.nq()), 1.0);
    for (int b = 0; b < sys.numBodies(); ++b) w[kC * b + 2] = 1.0 / (L * L);
  }
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(t, q, nullptr, System::kJacobian, ev);
  sc.assemble(ev, w.data());
}

}  // namespace

double minPivotRatio(const System& sys, double t, const double* q, int* row) {
  if (row) *row = -1;
  if (sys.nc() == 0) return 1.0;
  SchurComplement sc;
  assembleGram(sys, t, q, sc);
  std::vector<int> dropped;
  std::vector<std::vector<double>> multipliers;
  // (a tolerance of 1e-100: a pivot exactly 0, as far as double precision tells)
  const linalg::FactorStatus st = sc.matrix().factorizeDroppingDependent(1e-100, dropped, multipliers);
  if (!dropped.empty()) {  // a pivot exactly 0 (or a zero row)
    if (row) *row = sc.modelRow(dropped.front());
    return 0.0;
  }
  if (!st.ok()) return 0.0;
  if (row && st.min_row >= 0) *row = sc.modelRow(st.min_row);
  return st.min_ratio;
}

std::vector<RedundantRow> findDependentRows(const System& sys, double t, const double* q, double tol) {
  std::vector<RedundantRow> out;
  if (sys.nc() == 0) return out;
  SchurComplement sc;
  assembleGram(sys, t, q, sc);
  linalg::SkylineMatrix& C = sc.matrix();
  const int n = C.size();
  std::vector<double> diag(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) diag[i] = C.at(i, i);
  std::vector<int> dropped;
  std::vector<std::vector<double>> multipliers;
  if (!C.factorizeDroppingDependent(tol, dropped, multipliers).ok()) return out;  // not finite: for the analyses to say
  std::vector<double> c;
  for (std::size_t k = 0; k < dropped.size(); ++k) {
    const int i = dropped[k];
    RedundantRow rr;
    rr.row = sc.modelRow(i);
    rr.joint = sys.jointOfRow(rr.row);
    rr.local_row = rr.row - sys.rowStart(rr.joint);
    // the rows it is a combination of, each weighed by its length (in that metric)
    C.dependency(i, multipliers[k], c);
    for (int r = 0; r < i; ++r)
      if (c[r] != 0.0 && std::abs(c[r]) * std::sqrt(diag[r]) > 1e-8 * std::sqrt(diag[i]))
        rr.partners.push_back(sys.jointOfRow(sc.modelRow(r)));
    std::sort(rr.partners.begin(), rr.partners.end());
    rr.partners.erase(std::unique(rr.partners.begin(), rr.partners.end()), rr.partners.end());
    rr.partners.erase(std::remove(rr.partners.begin(), rr.partners.end(), rr.joint), rr.partners.end());
    out.push_back(std::move(rr));
  }
  std::sort(out.begin(), out.end(), [](const RedundantRow& a, const RedundantRow& b) { return a.row < b.row; });
  return out;
}

namespace {

// Assembles x (in: the start, out: where it ends) with the rows of sys removed that the way
// there needs: where the matrix is singular, or the assembled state has dependent rows, they are
// removed and the assembly starts again from the start (every pass removes at least one row).
// True when x assembled; sys is left with those rows removed.
bool assembleRemoving(System& sys, std::vector<double>& x, const RedundancyOptions& o) {
  const std::vector<double> start = x;
  for (int pass = 0; pass <= sys.nc(); ++pass) {
    x = start;
    ProposedSolver ps("sloan");
    ps.analyze(sys);
    Analyzer an(sys, ps);
    const NewtonResult r = an.assemble(0.0, x.data(), o.assembly_tol, o.assembly_max_iter);
    if (r.flag == NewtonResult::Flag::not_converged) return false;  // for the analyses to report
    const std::vector<RedundantRow> d = findDependentRows(sys, 0.0, x.data(), o.tol);
    if (d.empty()) return r.ok();
    sys.removeRows(rowsOf(d));
  }
  return false;
}

}  // namespace

RedundancyReport removeRedundantConstraints(System& sys, const RedundancyOptions& o) {
  RedundancyReport rep;
  const std::vector<int> before = sys.removedRows();
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  const bool assembled = assembleRemoving(sys, q, o);
  if (sys.removedRows() == before) return rep;
  // the rows dependent where it ended, with every row back (a row found on the way, at a
  // singular iterate, and independent here is not redundant). When it did not assemble, they
  // stay removed, as found where it stopped: the analyses say why it does not assemble
  sys.setRemovedRows(before);
  std::vector<RedundantRow> found = findDependentRows(sys, 0.0, q.data(), o.tol);
  std::vector<int> with = before;
  for (int r : rowsOf(found)) with.push_back(r);
  if (assembled) {
    // ... and nearby: from a small displacement (1e-2 of the mechanism's size, 1e-2 rad),
    // assembled the same way with those rows removed. Where they are redundant, that is the
    // manifold again and they are dependent there too; rows dependent here but not there were
    // dependent at this state only: a singular configuration, not redundancy
    const double size = sizeOf(sys, q.data());
    // (in the tangent space: spatial bodies turned by rotation vectors, System::retract)
    std::vector<double> qn = q, dq(static_cast<std::size_t>(sys.nv()));
    const int width = sys.bodyWidth(), first_angle = width == 3 ? 2 : 3;
    std::uint64_t seed = 0x9e3779b97f4a7c15ull;
    for (std::size_t i = 0; i < dq.size(); ++i) {
      seed = seed * 6364136223846793005ull + 1442695040888963407ull;
      const double u = static_cast<double>(seed >> 11) * 0x1.0p-53 * 2.0 - 1.0;  // [-1, 1)
      dq[i] = 1e-2 * u * (static_cast<int>(i) % width >= first_angle ? 1.0 : size);
    }
    sys.retract(qn.data(), dq.data());
    sys.setRemovedRows(with);
    const bool near_assembled = assembleRemoving(sys, qn, o);
    sys.setRemovedRows(before);
    if (near_assembled) {
      const std::vector<int> nearby = rowsOf(findDependentRows(sys, 0.0, qn.data(), o.tol));
      std::vector<const RedundantRow*> only_here;
      for (const RedundantRow& f : found)
        if (!std::binary_search(nearby.begin(), nearby.end(), f.row)) only_here.push_back(&f);
      if (!only_here.empty()) {
        std::ostringstream os;
        os << "the initial state is a singular configuration: ";
        for (std::size_t k = 0; k < only_here.size(); ++k) {
          const RedundantRow& f = *only_here[k];
          os << (k ? "; " : "") << sys.elementLabel(f.joint) << " row " << f.local_row + 1;
          if (!f.partners.empty()) {
            os << " depends on";
            for (std::size_t p = 0; p < f.partners.size(); ++p) os << (p ? ", " : " ") << sys.elementLabel(f.partners[p]);
          }
        }
        os << " there but not nearby (links in line, a change point): start the model away from it";
        rep.singular = os.str();
        return rep;  // sys as it was
      }
    }
  }
  sys.setRemovedRows(with);
  rep.removed = std::move(found);
  return rep;
}

std::vector<std::string> describeRedundancy(const System& sys, const RedundancyReport& report, bool removed) {
  std::vector<std::string> lines;
  for (std::size_t k = 0; k < report.removed.size();) {
    const int j = report.removed[k].joint;
    std::vector<int> rows, partners;
    for (; k < report.removed.size() && report.removed[k].joint == j; ++k) {
      rows.push_back(report.removed[k].local_row + 1);
      partners.insert(partners.end(), report.removed[k].partners.begin(), report.removed[k].partners.end());
    }
    std::sort(partners.begin(), partners.end());
    partners.erase(std::unique(partners.begin(), partners.end()), partners.end());
    std::ostringstream os;
    os << sys.elementLabel(j) << " (" << sys.jointTypeName(j) << "): row" << (rows.size() > 1 ? "s " : " ");
    for (std::size_t r = 0; r < rows.size(); ++r) os << (r ? ", " : "") << rows[r];
    os << " of " << sys.jointRows(j) << (removed ? " removed as redundant" : " redundant");
    if (partners.empty()) {
      os << " (it constrains nothing at the initial state)";
    } else {
      os << " (dependent on";
      for (std::size_t p = 0; p < partners.size(); ++p) os << (p ? ", " : " ") << sys.elementLabel(partners[p]);
      os << ")";
    }
    if (removed) os << (j < sys.numModelJoints() ? "; its reactions are not determined" : "; its effort is not determined");
    lines.push_back(os.str());
  }
  return lines;
}

std::vector<bool> undeterminedReactions(const System& sys) {
  const int nj = sys.numModelJoints();
  const int per = sys.dimension() == 3 ? 12 : 3;  // reactionColumns: per joint
  std::vector<bool> out(static_cast<std::size_t>(per) * static_cast<std::size_t>(nj) +
                            static_cast<std::size_t>(sys.numJoints() - nj),
                        false);
  for (int r : sys.removedRows()) {
    const int j = sys.jointOfRow(r);
    if (j < nj)
      for (int c = 0; c < per; ++c) out[static_cast<std::size_t>(per) * j + c] = true;
    else
      out[static_cast<std::size_t>(per) * nj + (j - nj)] = true;
  }
  return out;
}

}  // namespace skymbd
