#include "solvers/schur.hpp"

#include <cstdio>
#include <string>

#include <unistd.h>

#include "linalg/ordering.hpp"

#include <algorithm>
#include <stdexcept>

namespace skymbd {

namespace {
constexpr int kC = elements::kBodyCoords;  // coordinates per body
}  // namespace

namespace {

// fixed-size kernels for the joints' 2- and 3-row blocks (R = 0: any size, given at run time),
// written out for the planar body's 3 columns
static_assert(kC == 3, "the kernels below unroll the 3 coordinates of a planar body");

// C(row r, col c) (+)= sum_k W(r, k) J_b(c, k), W = J_a M_k^-1, for every product of a run: RA
// rows of a against RB rows of b (the lower part when Diagonal); Assign writes, else adds. D: the
// skyline's diagonal positions (C(i, j) is C[D[i] - i + j]).
template <int RA, int RB, bool Diagonal, bool Assign, class Product>
void runProducts(const Product* p, const Product* end, const double* __restrict m_inv, const double* __restrict J,
                 const std::size_t* __restrict D, double* __restrict C) {
  for (; p != end; ++p) {
    const double* ja = J + p->ja_offset;
    const double* jb = J + p->jb_offset;
    const double* mi = m_inv + kC * static_cast<std::size_t>(p->body);
    const double m0 = mi[0], m1 = mi[1], m2 = mi[2];
    for (int r = 0; r < RA; ++r) {
      const int i = p->crow_a + r;
      double* Crow = C + (D[i] - static_cast<std::size_t>(i - p->crow_b));
      const double w0 = ja[kC * r] * m0, w1 = ja[kC * r + 1] * m1, w2 = ja[kC * r + 2] * m2;
      for (int c = 0; c < (Diagonal ? r + 1 : RB); ++c) {
        const double v = w0 * jb[kC * c] + w1 * jb[kC * c + 1] + w2 * jb[kC * c + 2];
        if constexpr (Assign) Crow[c] = v;
        else Crow[c] += v;
      }
    }
  }
}

// The diagonal products of a run: RA rows of end k's block against themselves (the lower part),
// as runProducts<RA, RA, true, Assign> (the same arithmetic), the end read for the Jacobian
// block, the body and the rows
template <int RA, bool Assign, class End>
void runDiagonal(const std::uint32_t* k, const std::uint32_t* end, const End* ends, const double* __restrict m_inv,
                 const double* __restrict J, const std::size_t* __restrict D, double* __restrict C) {
  for (; k != end; ++k) {
    const End& e = ends[*k];
    const double* ja = J + e.jac_offset;
    const double* mi = m_inv + kC * static_cast<std::size_t>(e.body);
    const double m0 = mi[0], m1 = mi[1], m2 = mi[2];
    for (int r = 0; r < RA; ++r) {
      const int i = e.crow0 + r;
      double* Crow = C + (D[i] - static_cast<std::size_t>(r));
      const double w0 = ja[kC * r] * m0, w1 = ja[kC * r + 1] * m1, w2 = ja[kC * r + 2] * m2;
      for (int c = 0; c <= r; ++c) {
        const double v = w0 * ja[kC * c] + w1 * ja[kC * c + 1] + w2 * ja[kC * c + 2];
        if constexpr (Assign) Crow[c] = v;
        else Crow[c] += v;
      }
    }
  }
}

template <bool Assign, class End>
void runDiagonalKind(int kind, const std::uint32_t* b, const std::uint32_t* e, const End* ends, const double* m_inv,
                     const double* J, const std::size_t* D, double* C) {
  switch (kind) {
    case 9: runDiagonal<1, Assign>(b, e, ends, m_inv, J, D, C); break;
    case 10: runDiagonal<2, Assign>(b, e, ends, m_inv, J, D, C); break;
    case 11: runDiagonal<3, Assign>(b, e, ends, m_inv, J, D, C); break;
    default: break;
  }
}

template <bool Assign, class Product>
void runKind(int kind, const Product* b, const Product* e, const double* m_inv, const double* J,
             const std::size_t* D, double* C) {
  switch (kind) {
    case 0: runProducts<1, 1, false, Assign>(b, e, m_inv, J, D, C); break;
    case 1: runProducts<1, 2, false, Assign>(b, e, m_inv, J, D, C); break;
    case 2: runProducts<1, 3, false, Assign>(b, e, m_inv, J, D, C); break;
    case 3: runProducts<2, 1, false, Assign>(b, e, m_inv, J, D, C); break;
    case 4: runProducts<2, 2, false, Assign>(b, e, m_inv, J, D, C); break;
    case 5: runProducts<2, 3, false, Assign>(b, e, m_inv, J, D, C); break;
    case 6: runProducts<3, 1, false, Assign>(b, e, m_inv, J, D, C); break;
    case 7: runProducts<3, 2, false, Assign>(b, e, m_inv, J, D, C); break;
    case 8: runProducts<3, 3, false, Assign>(b, e, m_inv, J, D, C); break;
    default: break;  // the diagonal kinds (9-11) are diag_runs_', run by runDiagonalKind
  }
}

// out(r) += J(r, :) . x
template <int R>
inline void addJx(const double* __restrict J, const double* __restrict x, double* __restrict out, int rows) {
  const int n = R ? R : rows;
  const double x0 = x[0], x1 = x[1], x2 = x[2];
  for (int r = 0; r < n; ++r) out[r] += J[kC * r] * x0 + J[kC * r + 1] * x1 + J[kC * r + 2] * x2;
}

// x -= M^-1 J^T y
template <int R>
inline void subMinvJty(const double* __restrict J, const double* __restrict y, const double* __restrict mi,
                       double* __restrict x, int rows) {
  const int n = R ? R : rows;
  double s0 = 0.0, s1 = 0.0, s2 = 0.0;
  for (int r = 0; r < n; ++r) {
    s0 += J[kC * r] * y[r];
    s1 += J[kC * r + 1] * y[r];
    s2 += J[kC * r + 2] * y[r];
  }
  x[0] -= mi[0] * s0;
  x[1] -= mi[1] * s1;
  x[2] -= mi[2] * s2;
}

// the spatial kernels: 6 columns (r', w'), M^-1 per body as 12 values (1/m three times, J^-1
// row-major, symmetric)
constexpr int kW = 6;    // velocities per spatial body
// a spatial product's translational part (Run6::trans), from the two blocks' jointPointRows:
// general; both 3 (both rows 0..2 +-I, the other rows zero: the diagonal of rows 0..2 only);
// one of them 0 (none)
constexpr int kTransGeneral = 0, kTransPoint = 1, kTransZero = 2;
constexpr int kMi = 12;  // values per body of a spatial M^-1

// W = J M^-1 for the R (or rows) rows of one block: the translational part times 1/m, the
// rotational part times J^-1
template <int R>
inline void blockTimesMinv(const double* __restrict J, const double* __restrict mi, double* __restrict W, int rows) {
  const int n = R ? R : rows;
  const double* Ji = mi + 3;
  for (int r = 0; r < n; ++r) {
    const double* j = J + kW * r;
    double* w = W + kW * r;
    w[0] = j[0] * mi[0];
    w[1] = j[1] * mi[1];
    w[2] = j[2] * mi[2];
    for (int k = 0; k < 3; ++k) w[3 + k] = j[3] * Ji[k] + j[4] * Ji[3 + k] + j[5] * Ji[6 + k];
  }
}

// C(row r, col c) (+)= sum_k W(r, k) J(c, k) for every product of a run: RA rows of a against
// RB rows of b (the lower part when Diagonal, RB = RA); both sizes known, so that the loops
// unroll whole
// Trans (kTrans*): the translational columns' part of each sum, which the
// blocks' structure (System::jointPointRows) makes known: general, a point's (the product of
// the two diagonals of rows 0..2 only) or none. The terms left are summed in the general
// order, so C is the same bits (up to the sign of a zero) at half the multiplications.
template <int RA, int RB, bool Diagonal, bool Assign, int Trans, class Product>
void runProducts6(const Product* p, const Product* end, const double* __restrict W, const double* __restrict J,
                  double* __restrict C) {
  for (; p != end; ++p) {
    const double* w = W + p->w_offset;
    const double* j = J + p->j_offset;
    double* C0 = C + p->c_offset;
    for (int r = 0; r < RA; ++r) {
      double* Crow = C0 + p->row_off[r];
      const double* wr = w + kW * r;
      const double w0 = wr[0], w1 = wr[1], w2 = wr[2], w3 = wr[3], w4 = wr[4], w5 = wr[5];
      for (int c = 0; c < (Diagonal ? r + 1 : RB); ++c) {
        const double* jc = j + kW * c;
        double v;
        if constexpr (Trans == kTransGeneral)
          v = w0 * jc[0] + w1 * jc[1] + w2 * jc[2] + w3 * jc[3] + w4 * jc[4] + w5 * jc[5];
        else if (Trans == kTransPoint && r < 3 && r == c)
          v = wr[r] * jc[r] + w3 * jc[3] + w4 * jc[4] + w5 * jc[5];
        else
          v = w3 * jc[3] + w4 * jc[4] + w5 * jc[5];
        if constexpr (Assign) Crow[c] = v;
        else Crow[c] += v;
      }
    }
  }
}

template <int RA, bool Diagonal, bool Assign, int Trans, class Product>
void runRowsB6(int rb, const Product* b, const Product* e, const double* W, const double* J, double* C) {
  if constexpr (Diagonal) {
    runProducts6<RA, RA, true, Assign, Trans>(b, e, W, J, C);
    return;
  }
  switch (rb) {
    case 1: runProducts6<RA, 1, false, Assign, Trans>(b, e, W, J, C); break;
    case 2: runProducts6<RA, 2, false, Assign, Trans>(b, e, W, J, C); break;
    case 3: runProducts6<RA, 3, false, Assign, Trans>(b, e, W, J, C); break;
    case 4: runProducts6<RA, 4, false, Assign, Trans>(b, e, W, J, C); break;
    case 5: runProducts6<RA, 5, false, Assign, Trans>(b, e, W, J, C); break;
    case 6: runProducts6<RA, 6, false, Assign, Trans>(b, e, W, J, C); break;
    default: break;
  }
}

template <bool Diagonal, bool Assign, int Trans, class Product>
void runRowsA6(int ra, int rb, const Product* b, const Product* e, const double* W, const double* J, double* C) {
  switch (ra) {
    case 1: runRowsB6<1, Diagonal, Assign, Trans>(rb, b, e, W, J, C); break;
    case 2: runRowsB6<2, Diagonal, Assign, Trans>(rb, b, e, W, J, C); break;
    case 3: runRowsB6<3, Diagonal, Assign, Trans>(rb, b, e, W, J, C); break;
    case 4: runRowsB6<4, Diagonal, Assign, Trans>(rb, b, e, W, J, C); break;
    case 5: runRowsB6<5, Diagonal, Assign, Trans>(rb, b, e, W, J, C); break;
    case 6: runRowsB6<6, Diagonal, Assign, Trans>(rb, b, e, W, J, C); break;
    default: break;
  }
}

template <bool Diagonal, bool Assign, class Product>
void runKind6(int trans, int ra, int rb, const Product* b, const Product* e, const double* W, const double* J,
              double* C) {
  switch (trans) {
    case kTransPoint: runRowsA6<Diagonal, Assign, kTransPoint>(ra, rb, b, e, W, J, C); break;
    case kTransZero: runRowsA6<Diagonal, Assign, kTransZero>(ra, rb, b, e, W, J, C); break;
    default: runRowsA6<Diagonal, Assign, kTransGeneral>(ra, rb, b, e, W, J, C); break;
  }
}

// out(r) += J(r, :) . x; P: System::jointPointRows of the block (3, 0, or -1: general), whose
// known zeros are skipped as in runProducts6
template <int R, int P0>
inline void addJx6(const double* __restrict J, const double* __restrict x, double* __restrict out, int rows) {
  constexpr int P = R != 0 && R < 3 && P0 == 3 ? -1 : P0;  // (a point block has 3 rows or more)
  const int n = R ? R : rows;
  const double x0 = x[0], x1 = x[1], x2 = x[2], x3 = x[3], x4 = x[4], x5 = x[5];
  for (int r = 0; r < n; ++r) {
    const double* j = J + kW * r;
    if constexpr (P < 0) out[r] += j[0] * x0 + j[1] * x1 + j[2] * x2 + j[3] * x3 + j[4] * x4 + j[5] * x5;
    else if (r < P) out[r] += j[r] * x[r] + j[3] * x3 + j[4] * x4 + j[5] * x5;
    else out[r] += j[3] * x3 + j[4] * x4 + j[5] * x5;
  }
}

// x -= M^-1 J^T y (P as in addJx6)
template <int R, int P0>
inline void subMinvJty6(const double* __restrict J, const double* __restrict y, const double* __restrict mi,
                        double* __restrict x, int rows) {
  constexpr int P = R != 0 && R < 3 && P0 == 3 ? -1 : P0;  // (a point block has 3 rows or more)
  const int n = R ? R : rows;
  double s[kW] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  if constexpr (P == 3)
    for (int k = 0; k < 3; ++k) s[k] = J[(kW + 1) * k] * y[k];
  for (int r = 0; r < n; ++r)
    for (int k = P < 0 ? 0 : 3; k < kW; ++k) s[k] += J[kW * r + k] * y[r];
  const double* Ji = mi + 3;
  x[0] -= mi[0] * s[0];
  x[1] -= mi[1] * s[1];
  x[2] -= mi[2] * s[2];
  for (int k = 0; k < 3; ++k) x[3 + k] -= Ji[3 * k] * s[3] + Ji[3 * k + 1] * s[4] + Ji[3 * k + 2] * s[5];
}

// x = M^-1 r1 on the bodies given (out of line: the planar callers keep their code as it was)
[[gnu::noinline]] void minvTimesSpatial(const std::vector<int>& bodies, const double* __restrict m_inv,
                                        const double* __restrict r1, double* __restrict x) {
  for (int b : bodies) {
    const double* mi = m_inv + kMi * b;
    const double* Ji = mi + 3;
    const double* rb = r1 + kW * b;
    double* xb = x + kW * b;
    xb[0] = mi[0] * rb[0];
    xb[1] = mi[1] * rb[1];
    xb[2] = mi[2] * rb[2];
    for (int k = 0; k < 3; ++k) xb[3 + k] = Ji[3 * k] * rb[3] + Ji[3 * k + 1] * rb[4] + Ji[3 * k + 2] * rb[5];
  }
}

}  // namespace

namespace {
// (key, value) pairs grouped by key, ascending, each key's values in the order given (CSR: the
// values of key k are items[start[k], start[k + 1])); in place of a std::map<int, vector<int>>,
// whose node and vector per key cost ~100 B and a few allocations a body at 10^6 bodies
struct Buckets {
  std::vector<int> start, items;
  Buckets(int nkeys, const std::vector<std::pair<int, int>>& pairs)
      : start(static_cast<std::size_t>(nkeys) + 1, 0), items(pairs.size()) {
    for (const auto& kv : pairs) ++start[static_cast<std::size_t>(kv.first) + 1];
    for (std::size_t k = 0; k < static_cast<std::size_t>(nkeys); ++k) start[k + 1] += start[k];
    std::vector<int> next(start.begin(), start.end() - 1);
    for (const auto& kv : pairs) items[static_cast<std::size_t>(next[static_cast<std::size_t>(kv.first)]++)] = kv.second;
  }
  int keys() const { return static_cast<int>(start.size()) - 1; }
  const int* begin(int k) const { return items.data() + start[static_cast<std::size_t>(k)]; }
  const int* end(int k) const { return items.data() + start[static_cast<std::size_t>(k) + 1]; }
};
// runs[2 kind + mode] (mode 0 the writing ones) laid one after another into items, writing runs
// first and kinds in order within each, each non-empty run's place in spans; runs emptied
// (span(kind, assign, begin, end) makes a run's entry of spans)
template <class Item, class Span, class MakeSpan>
void flattenRuns(std::vector<std::vector<Item>>& runs, std::vector<Item>& items, std::vector<Span>& spans,
                 MakeSpan&& span) {
  std::size_t total = 0;
  for (const std::vector<Item>& run : runs) total += run.size();
  std::vector<Item>().swap(items);
  items.reserve(total);
  spans.clear();
  const int kinds = static_cast<int>(runs.size()) / 2;
  for (int mode = 0; mode < 2; ++mode)
    for (int kind = 0; kind < kinds; ++kind) {
      std::vector<Item>& run = runs[static_cast<std::size_t>(2 * kind + mode)];
      if (run.empty()) continue;
      spans.push_back(span(kind, mode == 0, items.size(), items.size() + run.size()));
      items.insert(items.end(), run.begin(), run.end());
      std::vector<Item>().swap(run);
    }
}
}  // namespace

void SchurComplement::analyze(const System& sys, const std::vector<int>& joints, const std::vector<int>& bodies,
                              std::string_view ordering, const std::vector<int>& tail_bodies) {
  width_ = sys.bodyWidth();
  if (width_ != kC && width_ != kW) throw std::invalid_argument("SchurComplement: bodies of 3 or 6 velocities only");
  bodies_ = bodies;
  tail_bodies_ = tail_bodies;
  bodies_consecutive_ = consecutive(bodies_);
  tail_consecutive_ = consecutive(tail_bodies_);
  const int nj = static_cast<int>(joints.size());
  std::vector<char> in_body(static_cast<std::size_t>(sys.numBodies()), 0);
  for (int b : bodies) in_body[b] = 1;
  // joint graph of the set: joints adjacent when they share a body
  std::vector<std::pair<int, int>> body_joint;  // (body, local joint)
  for (int a = 0; a < nj; ++a)
    for (const JointEnd* e = sys.endsBegin(joints[a]); e != sys.endsEnd(joints[a]); ++e) {
      if (!in_body[e->body]) throw std::invalid_argument("SchurComplement: a joint reaches a body outside the set");
      body_joint.emplace_back(e->body, a);
    }
  std::vector<std::pair<int, int>> edges;
  {
    const Buckets on_body(sys.numBodies(), body_joint);  // body -> local joints
    std::vector<std::pair<int, int>>().swap(body_joint);
    for (int b = 0; b < on_body.keys(); ++b)
      for (const int* p = on_body.begin(b); p != on_body.end(b); ++p)
        for (const int* r = p + 1; r != on_body.end(b); ++r) edges.emplace_back(*p, *r);
  }
  const linalg::Graph g = linalg::Graph::fromEdges(nj, edges);
  std::vector<int> block(static_cast<std::size_t>(nj));
  for (int a = 0; a < nj; ++a) block[a] = sys.jointRows(joints[a]);
  std::vector<char> in_tail(static_cast<std::size_t>(sys.numBodies()), 0);
  for (int b : tail_bodies) {
    if (!in_body[b]) throw std::invalid_argument("SchurComplement: a tail body outside the set");
    in_tail[b] = 1;
  }
  std::vector<char> on_tail(static_cast<std::size_t>(nj), 0);  // joints with an end on a tail body
  std::vector<int> tail_joints;
  for (int a = 0; a < nj; ++a) {
    for (const JointEnd* e = sys.endsBegin(joints[a]); e != sys.endsEnd(joints[a]); ++e)
      if (in_tail[e->body]) on_tail[a] = 1;
    if (on_tail[a]) tail_joints.push_back(a);
  }
  // with a tail, Sloan is run towards the tail joints (so that they come last without long
  // rows), and whatever the ordering they are then moved behind the rest
  linalg::Ordering order = ordering == "sloan" && !tail_joints.empty() ? linalg::sloanOrdering(g, tail_joints)
                                                                        : linalg::orderingByName(ordering, g);
  if (!tail_joints.empty()) order = linalg::withNodesLast(g, order, on_tail, block);
  const std::vector<int> first = linalg::envelopeFirstColumns(g, order, block);
  {
    // the profile this ordering gives, refused before allocating where it cannot fit (a model
    // written in a scattered order with --order natural or shuffled: up to n^2 / 2 entries)
    double entries = 0.0;
    for (std::size_t i = 0; i < first.size(); ++i) entries += static_cast<double>(i) - first[i] + 1.0;
    const double ram = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
    if (ram > 0.0 && 8.0 * entries > ram) {
      char buf[240];
      std::snprintf(buf, sizeof buf,
                    "joint ordering '%.20s' gives C a profile of %.3g entries (%.3g GB), more than this machine's %.3g GB: "
                    "use sloan",
                    std::string(ordering).c_str(), entries, 8.0 * entries / 1e9, ram / 1e9);
      throw std::invalid_argument(buf);
    }
  }
  C_ = linalg::SkylineMatrix(first);

  // rows: the k-th joint in order takes the next block of C rows
  joint_order_.clear();
  c2m_.clear();
  std::vector<int> crow0(static_cast<std::size_t>(nj));
  for (int k = 0; k < nj; ++k) {
    const int a = order[k];
    joint_order_.push_back(joints[a]);
    crow0[a] = static_cast<int>(c2m_.size());
    for (int r = 0; r < block[a]; ++r) c2m_.push_back(sys.rowStart(joints[a]) + r);
  }
  // C rows in model order from some row on (a chain, whose Sloan order is its model order): the
  // gathers through c2m_ become plain copies
  c2m_offset_ = c2m_.empty() ? -1 : c2m_[0];
  for (std::size_t c = 1; c < c2m_.size() && c2m_offset_ >= 0; ++c)
    if (c2m_[c] != c2m_[0] + static_cast<int>(c)) c2m_offset_ = -1;
  // rows removed as redundant: zero in W and Phi_q, an identity row in C (their y is -r2)
  removed_diag_.clear();
  for (std::size_t c = 0; c < c2m_.size(); ++c)
    if (sys.rowRemoved(c2m_[c])) removed_diag_.push_back(C_.pos(static_cast<int>(c), static_cast<int>(c)));
  const std::size_t n_rows = c2m_.size();
  if (c2m_offset_ >= 0) std::vector<int>().swap(c2m_);  // said by the offset (8 MB at 10^6 links)

  // the ends (spatial: with their own W blocks); per body, the ends on it
  ends_.clear();
  {
    std::size_t n_ends = 0;
    for (int a = 0; a < nj; ++a) n_ends += static_cast<std::size_t>(sys.endsEnd(joints[a]) - sys.endsBegin(joints[a]));
    ends_.reserve(n_ends);
  }
  // in C order, so that the sweeps over the joints and their W blocks run forward in memory, and
  // grouped by block size (C order within), so that those sweeps dispatch on it once per size;
  // a run ends where the size or End::point changes (spatial: the sweeps dispatch on both; the
  // C order within a size is kept, so that the sums into a body's x are in the same order)
  for (int k = 0; k < nj; ++k) {
    const int a = order[k];
    for (const JointEnd* e = sys.endsBegin(joints[a]); e != sys.endsEnd(joints[a]); ++e) {
      if (e->offset + static_cast<std::size_t>(width_ * e->rows) > UINT32_MAX)
        throw std::invalid_argument("SchurComplement: Jacobian of 2^32 entries or more");
      ends_.push_back({static_cast<std::uint32_t>(e->offset), 0, e->body, e->rows,
                       static_cast<std::int16_t>(sys.jointPointRows(joints[a])), crow0[a]});
    }
  }
  const auto by_rows = [](const End& x, const End& y) { return x.rows < y.rows; };
  // (a model of one joint type is sorted already: no merge buffer as large as the ends)
  if (!std::is_sorted(ends_.begin(), ends_.end(), by_rows)) std::stable_sort(ends_.begin(), ends_.end(), by_rows);
  std::size_t w = 0;
  std::vector<std::pair<int, int>> body_end;  // (body, end)
  body_end.reserve(ends_.size());
  end_runs_.clear();
  for (std::size_t k = 0; k < ends_.size(); ++k) {
    End& e = ends_[k];
    e.w_offset = static_cast<std::uint32_t>(w);  // below 2^32: as the Jacobian, which is as large
    w += static_cast<std::size_t>(width_ * e.rows);
    body_end.emplace_back(e.body, static_cast<int>(k));
    if (end_runs_.empty() || end_runs_.back().rows != e.rows || end_runs_.back().point != e.point)
      end_runs_.push_back({e.rows, e.point, k, k});
    end_runs_.back().end = k + 1;
  }
  // planar products form W themselves (see Product)
  if (width_ == kW) W_.assign(w, 0.0);
  else std::vector<double>().swap(W_);
  rhs_.assign(n_rows, 0.0);
  if (tail_bodies_.empty()) std::vector<double>().swap(ytail_);
  else ytail_.assign(n_rows, 0.0);

  // the tail: from the first row of a joint on a tail body to the end
  tail_row_ = static_cast<int>(n_rows);
  for (int a = 0; a < nj; ++a)
    if (on_tail[a]) tail_row_ = std::min(tail_row_, crow0[a]);
  tail_body_ends_.clear();
  tail_row_ends_.clear();
  for (std::size_t k = 0; k < ends_.size(); ++k) {
    if (in_tail[ends_[k].body]) tail_body_ends_.push_back(static_cast<int>(k));
    if (ends_[k].crow0 >= tail_row_) tail_row_ends_.push_back(static_cast<int>(k));
  }

  // products: each ordered pair of blocks on a common body in the lower triangle of C, sorted
  // into runs by kind, the first into each block assigning (model order within a block).
  // Spatial kinds: off-diagonal (ra, rb) = 6 (ra - 1) + rb - 1, diagonal (r, r) = 36 + r - 1,
  // plus 42 trans (kTrans*)
  constexpr int kKinds6 = 3 * 42;
  std::vector<std::vector<Product>> runs(kRuns);
  std::vector<std::vector<std::uint32_t>> diag_runs(kRuns);
  std::vector<std::vector<Product6>> runs6(width_ == kW ? 2 * kKinds6 : 0);
  std::vector<char> covered(C_.profile(), 0);
  std::vector<char> block_seen(C_.profile(), 0);  // at the c_offset of each block written so far
  const Buckets ends_on_body(sys.numBodies(), body_end);
  std::vector<std::pair<int, int>>().swap(body_end);
  for (int b = 0; b < ends_on_body.keys(); ++b)
    for (const int* pa = ends_on_body.begin(b); pa != ends_on_body.end(b); ++pa)
      for (const int* pb = ends_on_body.begin(b); pb != ends_on_body.end(b); ++pb) {
        const int ia = *pa, ib = *pb;
        const End& ea = ends_[ia];
        const End& eb = ends_[ib];
        if (ea.crow0 < eb.crow0 || (ea.crow0 == eb.crow0 && ia != ib)) continue;
        const int max_rows = width_ == kW ? Product6::kMaxRows : Product::kMaxRows;
        if (ea.rows > max_rows || eb.rows > max_rows || ea.rows < 1 || eb.rows < 1)
          throw std::invalid_argument("SchurComplement: joint with too many rows");
        const bool diagonal = ea.crow0 == eb.crow0;
        // C(crow_a + r, crow_b + c) for the block's rows, marked covered
        const std::size_t c_offset = C_.pos(ea.crow0, eb.crow0);
        for (int r = 0; r < ea.rows; ++r)
          for (int c = 0; c < (diagonal ? r + 1 : eb.rows); ++c) covered[C_.pos(ea.crow0 + r, eb.crow0 + c)] = 1;
        const bool first = !block_seen[c_offset];
        block_seen[c_offset] = 1;
        // p into its run: kinds off-diagonal (ra, rb) = n (ra - 1) + rb - 1, diagonal (r, r) =
        // n^2 + r - 1 for blocks of up to n rows (3 planar, 6 spatial)
        const int n = max_rows;
        const int kind = diagonal ? n * n + ea.rows - 1 : n * (ea.rows - 1) + eb.rows - 1;
        if (width_ == kW) {
          Product6 p;
          p.w_offset = ea.w_offset;
          p.j_offset = eb.jac_offset;
          // C(crow_a + r, ccol_b + c) = C[c_offset + row_off[r] + c]
          p.c_offset = c_offset;
          for (int r = 0; r < ea.rows; ++r)
            p.row_off[r] = static_cast<std::int32_t>(C_.pos(ea.crow0 + r, eb.crow0) - p.c_offset);
          const int trans = ea.point == 0 || eb.point == 0  ? kTransZero
                            : ea.point == 3 && eb.point == 3 ? kTransPoint
                                                             : kTransGeneral;
          runs6[2 * (42 * trans + kind) + (first ? 0 : 1)].push_back(p);
        } else if (diagonal) {
          diag_runs[2 * kind + (first ? 0 : 1)].push_back(static_cast<std::uint32_t>(ia));
        } else {
          runs[2 * kind + (first ? 0 : 1)].push_back(
              {ea.jac_offset, eb.jac_offset, static_cast<std::uint32_t>(b), ea.crow0, eb.crow0});
        }
      }
  const auto run = [](int kind, bool assign, std::size_t b, std::size_t e) { return Run{kind, assign, b, e}; };
  flattenRuns(runs, products_, runs_, run);
  flattenRuns(diag_runs, diag_products_, diag_runs_, run);
  flattenRuns(runs6, products6_, runs6_, [](int kind_trans, bool assign, std::size_t b, std::size_t e) {
    const int trans = kind_trans / 42, kind = kind_trans % 42;
    const bool diagonal = kind >= 36;
    const int ra = diagonal ? kind - 35 : kind / 6 + 1, rb = diagonal ? ra : kind % 6 + 1;
    return Run6{ra, rb, trans, diagonal, assign, b, e};
  });
  gaps_.clear();
  for (std::size_t k = 0; k < covered.size();) {
    if (covered[k]) {
      ++k;
      continue;
    }
    std::size_t e = k;
    while (e < covered.size() && !covered[e]) ++e;
    gaps_.emplace_back(k, e);
    k = e;
  }
}

void SchurComplement::assemble(const Evaluation& ev, const double* m_inv) {
  if (width_ == kW) {
    assembleSpatial(ev, m_inv);  // (out of line, as the other spatial sweeps)
    return;
  }
  // STEPs 2-3: C = W Phi_q^T into the envelope (Eqs. 18-19), W = Phi_q M^-1 formed block by
  // block inside each product (M^-1 diagonal: three products a row): the writing runs of the
  // off-diagonal kinds, then the adding ones, then the same for the diagonal blocks; the envelope
  // entries outside every block are zero
  C_.markUnfactorized();
  double* Cv = C_.data();
  const std::size_t* D = C_.diagPositions().data();
  for (const auto& [b, e] : gaps_) std::fill(Cv + b, Cv + e, 0.0);
  for (const Run& r : runs_) {
    const Product* b = products_.data() + r.begin;
    const Product* e = products_.data() + r.end;
    if (r.assign) runKind<true>(r.kind, b, e, m_inv, ev.jac.data(), D, Cv);
    else runKind<false>(r.kind, b, e, m_inv, ev.jac.data(), D, Cv);
  }
  // the diagonal blocks (disjoint from the blocks above): writing runs, then adding ones
  for (const Run& r : diag_runs_) {
    const std::uint32_t* b = diag_products_.data() + r.begin;
    const std::uint32_t* e = diag_products_.data() + r.end;
    if (r.assign) runDiagonalKind<true>(r.kind, b, e, ends_.data(), m_inv, ev.jac.data(), D, Cv);
    else runDiagonalKind<false>(r.kind, b, e, ends_.data(), m_inv, ev.jac.data(), D, Cv);
  }
  for (std::size_t p : removed_diag_) Cv[p] = 1.0;
}

void SchurComplement::assembleSpatial(const Evaluation& ev, const double* m_inv) {
  // STEP 2 as in assemble(), with M^-1 per body a 6 x 6 block: diag(1/m I, J^-1)
  forEndRuns6([&](auto rows, auto, const End* b, const End* e) {
    for (; b != e; ++b)
      blockTimesMinv<rows()>(ev.jac.data() + b->jac_offset, m_inv + kMi * b->body, W_.data() + b->w_offset, b->rows);
  });
  // STEP 3 as in assemble()
  C_.markUnfactorized();
  double* Cv = C_.data();
  for (const auto& [b, e] : gaps_) std::fill(Cv + b, Cv + e, 0.0);
  for (const Run6& r : runs6_) {
    const Product6* b = products6_.data() + r.begin;
    const Product6* e = products6_.data() + r.end;
    const double* J = ev.jac.data();
    if (r.diagonal) {
      if (r.assign) runKind6<true, true>(r.trans, r.rows_a, r.rows_b, b, e, W_.data(), J, Cv);
      else runKind6<true, false>(r.trans, r.rows_a, r.rows_b, b, e, W_.data(), J, Cv);
    } else {
      if (r.assign) runKind6<false, true>(r.trans, r.rows_a, r.rows_b, b, e, W_.data(), J, Cv);
      else runKind6<false, false>(r.trans, r.rows_a, r.rows_b, b, e, W_.data(), J, Cv);
    }
  }
  for (std::size_t p : removed_diag_) Cv[p] = 1.0;
}

linalg::FactorStatus SchurComplement::factorize(const Evaluation& ev, const double* m_inv) {
  assemble(ev, m_inv);
  // STEP 6 (factor part): skyline LDL^T
  linalg::FactorStatus st = C_.factorize();
  if (!st.ok() && st.pivot >= 0) st.pivot = modelRow(st.pivot);
  if (st.min_row >= 0) st.min_row = modelRow(st.min_row);
  return st;
}

linalg::FactorStatus SchurComplement::factorizeSolve(const Evaluation& ev, const double* m_inv, const double* r1,
                                                     const double* r2, double* x, double* y) {
  // STEPs 4-5 first (they need Phi_q only), then C, its factors and the forward sweep in one
  // pass, then the rest of STEP 6 and STEPs 7-9 as solve() does them; x holds M^-1 r1 until then
  loadRhs(ev, m_inv, r1, r2, x);
  assemble(ev, m_inv);
  linalg::FactorStatus st = C_.factorizeForward(rhs_.data());
  if (!st.ok() && st.pivot >= 0) st.pivot = modelRow(st.pivot);
  if (st.min_row >= 0) st.min_row = modelRow(st.min_row);
  if (!st.ok()) return st;
  C_.diagonalSolve(rhs_.data());
  C_.backwardSolve(rhs_.data());
  unloadSolution(ev, m_inv, x, y);
  return st;
}

namespace {
// out(rows of e) += Phi_q^e x_body (width: velocities per body, 3 or 6)
template <class End>
inline void addEndJx(const End& e, int width, const double* jac, const double* x, double* out) {
  const double* J = jac + e.jac_offset;
  if (width == kW) {
    switch (e.point) {
      case 3: addJx6<0, 3>(J, x + kW * e.body, out, e.rows); break;
      case 0: addJx6<0, 0>(J, x + kW * e.body, out, e.rows); break;
      default: addJx6<0, -1>(J, x + kW * e.body, out, e.rows); break;
    }
    return;
  }
  switch (e.rows) {
    case 1: addJx<1>(J, x + kC * e.body, out, 1); break;
    case 2: addJx<2>(J, x + kC * e.body, out, 2); break;
    case 3: addJx<3>(J, x + kC * e.body, out, 3); break;
    default: addJx<0>(J, x + kC * e.body, out, e.rows); break;
  }
}
// x_body -= M^-1 (Phi_q^e)^T y(rows of e)
template <class End>
inline void subEndMinvJty(const End& e, int width, const double* jac, const double* y, const double* m_inv, double* x) {
  const double* J = jac + e.jac_offset;
  if (width == kW) {
    const double* mi = m_inv + kMi * e.body;
    switch (e.point) {
      case 3: subMinvJty6<0, 3>(J, y, mi, x + kW * e.body, e.rows); break;
      case 0: subMinvJty6<0, 0>(J, y, mi, x + kW * e.body, e.rows); break;
      default: subMinvJty6<0, -1>(J, y, mi, x + kW * e.body, e.rows); break;
    }
    return;
  }
  switch (e.rows) {
    case 2: subMinvJty<2>(J, y, m_inv + kC * e.body, x + kC * e.body, 2); break;
    case 3: subMinvJty<3>(J, y, m_inv + kC * e.body, x + kC * e.body, 3); break;
    default: subMinvJty<0>(J, y, m_inv + kC * e.body, x + kC * e.body, e.rows); break;
  }
}
}  // namespace

bool SchurComplement::consecutive(const std::vector<int>& bodies) {
  for (std::size_t k = 1; k < bodies.size(); ++k)
    if (bodies[k] != bodies[k - 1] + 1) return false;
  return !bodies.empty();
}

void SchurComplement::minvTimes(const std::vector<int>& bodies, bool consecutive, int width, const double* m_inv,
                                const double* r1, double* x) {
  if (width == kW) {
    minvTimesSpatial(bodies, m_inv, r1, x);
    return;
  }
  // bodies b0, b0 + 1, ... (the proposed solver's: all of them): one flat loop
  if (consecutive) {
    const int c1 = kC * (bodies.back() + 1);
    for (int c = kC * bodies.front(); c < c1; ++c) x[c] = m_inv[c] * r1[c];
    return;
  }
  for (int b : bodies)
    for (int c = kC * b; c < kC * b + kC; ++c) x[c] = m_inv[c] * r1[c];
}

void SchurComplement::loadRhs(const Evaluation& ev, const double* m_inv, const double* r1, const double* r2,
                              double* x) {
  // STEPs 4-5: rhs = Phi_q x - r2 with x = M^-1 r1. -r2 first: its stores are in the cache, not
  // in flight, when the products add to them (two rows at a time, a 16-byte load that two
  // 8-byte stores in flight cannot forward to)
  const int n = C_.size();
  if (c2m_offset_ >= 0)
    for (int i = 0; i < n; ++i) rhs_[i] = -r2[c2m_offset_ + i];
  else
    for (int i = 0; i < n; ++i) rhs_[i] = -r2[c2m_[i]];
  minvTimes(bodies_, bodies_consecutive_, width_, m_inv, r1, x);
  if (width_ == kW) {
    addJxSpatial(ev, x);
    return;
  }
  const double* jac = ev.jac.data();
  forEndRuns<3>([&](auto rows, const End* b, const End* e) {
    for (; b != e; ++b) addJx<rows()>(jac + b->jac_offset, x + kC * b->body, rhs_.data() + b->crow0, b->rows);
  });
}

void SchurComplement::addJxSpatial(const Evaluation& ev, const double* x) {
  const double* jac = ev.jac.data();
  forEndRuns6([&](auto rows, auto point, const End* b, const End* e) {
    for (; b != e; ++b)
      addJx6<rows(), point()>(jac + b->jac_offset, x + kW * b->body, rhs_.data() + b->crow0, b->rows);
  });
}

void SchurComplement::unloadSolution(const Evaluation& ev, const double* m_inv, double* x, double* y) const {
  const int n = C_.size();
  if (c2m_offset_ >= 0)
    for (int i = 0; i < n; ++i) y[c2m_offset_ + i] = rhs_[i];
  else
    for (int i = 0; i < n; ++i) y[c2m_[i]] = rhs_[i];
  // STEPs 7-9: x -= M^-1 Phi_q^T y
  if (width_ == kW) {
    subMinvJtySpatial(ev, m_inv, x);
    return;
  }
  const double* jac = ev.jac.data();
  forEndRuns<3>([&](auto rows, const End* b, const End* e) {
    for (; b != e; ++b)
      subMinvJty<rows()>(jac + b->jac_offset, rhs_.data() + b->crow0, m_inv + kC * b->body, x + kC * b->body, b->rows);
  });
}

void SchurComplement::subMinvJtySpatial(const Evaluation& ev, const double* m_inv, double* x) const {
  const double* jac = ev.jac.data();
  forEndRuns6([&](auto rows, auto point, const End* b, const End* e) {
    for (; b != e; ++b)
      subMinvJty6<rows(), point()>(jac + b->jac_offset, rhs_.data() + b->crow0, m_inv + kMi * b->body,
                                   x + kW * b->body, b->rows);
  });
}

void SchurComplement::finishTail(const Evaluation& ev, const double* m_inv, double* x) {
  // ytail_ holds the tail of the forward sweep: the tail of y, then x at the tail bodies
  const int p = tail_row_;
  C_.diagonalSolve(ytail_.data(), p);
  C_.backwardSolve(ytail_.data(), p);
  for (int k : tail_body_ends_)
    subEndMinvJty(ends_[k], width_, ev.jac.data(), ytail_.data() + ends_[k].crow0, m_inv, x);
}

void SchurComplement::solve(const Evaluation& ev, const double* m_inv, const double* r1, const double* r2, double* x,
                            double* y) {
  loadRhs(ev, m_inv, r1, r2, x);
  // STEP 6 (solve part)
  C_.solveInPlace(rhs_.data());
  unloadSolution(ev, m_inv, x, y);
}

void SchurComplement::solveZeroFirst(const Evaluation& ev, const double* m_inv, const double* r2, double* x,
                                     double* y) {
  for (int b : bodies_) std::fill(x + width_ * b, x + width_ * (b + 1), 0.0);
  const int n = C_.size();
  if (c2m_offset_ >= 0)
    for (int i = 0; i < n; ++i) rhs_[i] = -r2[c2m_offset_ + i];
  else
    for (int i = 0; i < n; ++i) rhs_[i] = -r2[c2m_[i]];
  C_.solveInPlace(rhs_.data());
  unloadSolution(ev, m_inv, x, y);
}

void SchurComplement::solveTail(const Evaluation& ev, const double* m_inv, const double* r1, double* x) {
  const int n = C_.size(), p = tail_row_;
  minvTimes(tail_bodies_, tail_consecutive_, width_, m_inv, r1, x);
  // Phi_q M^-1 r1 is zero above the tail; so is the forward sweep
  for (int i = p; i < n; ++i) ytail_[i] = 0.0;
  for (int k : tail_body_ends_) addEndJx(ends_[k], width_, ev.jac.data(), x, ytail_.data() + ends_[k].crow0);
  C_.forwardSolve(ytail_.data(), p, true);
  finishTail(ev, m_inv, x);
}

void SchurComplement::solveBegin(const Evaluation& ev, const double* m_inv, const double* r1, const double* r2,
                                 double* x) {
  const int n = C_.size(), p = tail_row_;
  loadRhs(ev, m_inv, r1, r2, x);
  // the whole forward sweep (kept in rhs_), the tail of y from a copy of its tail
  C_.forwardSolve(rhs_.data());
  for (int i = p; i < n; ++i) ytail_[i] = rhs_[i];
  finishTail(ev, m_inv, x);
}

void SchurComplement::solveFinish(const Evaluation& ev, const double* m_inv, const double* r1, const double* r2,
                                  double* x, double* y) {
  const int n = C_.size(), p = tail_row_;
  // M^-1 r1 at the tail bodies again (elsewhere x still holds it from solveBegin)
  minvTimes(tail_bodies_, tail_consecutive_, width_, m_inv, r1, x);
  // the tail rows of the right-hand side, and of the forward sweep, anew
  for (int i = p; i < n; ++i) rhs_[i] = -r2[modelRow(i)];
  for (int k : tail_row_ends_) addEndJx(ends_[k], width_, ev.jac.data(), x, rhs_.data() + ends_[k].crow0);
  C_.forwardSolve(rhs_.data(), p);
  C_.diagonalSolve(rhs_.data());
  C_.backwardSolve(rhs_.data());
  unloadSolution(ev, m_inv, x, y);
}

}  // namespace skymbd
