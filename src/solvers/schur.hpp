// The Schur complement C = Phi_q M^-1 Phi_q^T of a set of joints over a set of bodies, in
// skyline storage, and the solution of their augmented system through it:
//     C y = Phi_q M^-1 r1 - r2,   x = M^-1 (r1 - Phi_q^T y)
// (STEPs 2-9 of section 3). The proposed solver uses one over the whole system; the
// partitioned solver one per subsystem over its inboard joints. It reads and writes the
// global arrays (coordinates of its bodies, rows of its joints) only, so instances over
// disjoint sets can run concurrently.
//
// Tail bodies (the partitioned solver's interface bodies): the joints on them are ordered last,
// rows [p, n) of C, so that a right-hand side that changes on those bodies only changes those
// rows of the forward sweep, and x on those bodies depends only on those rows of y. solveTail,
// solveBegin and solveFinish use this: M̄^-1 applied to such a vector costs the tail only, and
// a solve whose r1 changes on the tail bodies half way through costs one full solve, not two.
//
// Planar and spatial systems (System::bodyWidth() 3 or 6): m_inv is System::massInverse(), the
// diagonal of M^-1 (3 per body) or its blocks (12 per body: 1/m three times, J^-1 row-major);
// r1 and x have nv() entries. The planar kernels unroll 3 columns and a diagonal M^-1; the
// spatial ones 6 columns, the rotational part times J^-1.
#pragma once

#include "assembly/system.hpp"
#include "linalg/skyline.hpp"

#include <cstdint>
#include <type_traits>
#include <string_view>
#include <utility>
#include <vector>

namespace skymbd {

class SchurComplement {
 public:
  /// joints: model joints (all their non-ground ends must be on `bodies`); bodies: the
  /// bodies solved for. ordering: natural, sloan, rcm or shuffled. Lays out everything.
  /// tail_bodies: a subset of bodies whose joints are ordered last (see above).
  void analyze(const System& sys, const std::vector<int>& joints, const std::vector<int>& bodies,
               std::string_view ordering, const std::vector<int>& tail_bodies = {});
  /// C at the Jacobian in ev (STEPs 2-3).
  void assemble(const Evaluation& ev, const double* m_inv);
  /// assemble + skyline LDL^T; a failed pivot is reported as a model row.
  linalg::FactorStatus factorize(const Evaluation& ev, const double* m_inv);
  /// factorize() then solve(), with the solve's forward sweep inside the factorisation
  /// (SkylineMatrix::factorizeForward): the same bits. When a pivot fails, y is not written and
  /// x holds M^-1 r1.
  linalg::FactorStatus factorizeSolve(const Evaluation& ev, const double* m_inv, const double* r1, const double* r2,
                                      double* x, double* y);
  /// Reads r1 at its bodies and r2 at its rows; writes x at its bodies and y at its rows.
  void solve(const Evaluation& ev, const double* m_inv, const double* r1, const double* r2, double* x, double* y);
  /// solve() with r1 = 0 (not read): C y = -r2, x = -M^-1 Phi_q^T y; half the sweeps.
  void solveZeroFirst(const Evaluation& ev, const double* m_inv, const double* r2, double* x, double* y);

  /// x at the tail bodies of M̄^-1 [r1; 0] for r1 zero off the tail bodies (read there only).
  /// Costs the trailing rows of C only.
  void solveTail(const Evaluation& ev, const double* m_inv, const double* r1, double* x);
  /// solve() in two halves around a change of r1 on the tail bodies. solveBegin: x final at the
  /// tail bodies, M^-1 r1 elsewhere (keep it there). solveFinish: r1 read at the tail bodies only
  /// (the changed values; elsewhere the values given to solveBegin still hold), r2 as given to
  /// solveBegin; x and y final everywhere, equal to solve() with the changed r1.
  void solveBegin(const Evaluation& ev, const double* m_inv, const double* r1, const double* r2, double* x);
  void solveFinish(const Evaluation& ev, const double* m_inv, const double* r1, const double* r2, double* x,
                   double* y);
  /// First C row of the tail (rows() when there is none).
  int tailRow() const { return tail_row_; }
  const std::vector<int>& tailBodies() const { return tail_bodies_; }

  const linalg::SkylineMatrix& matrix() const { return C_; }
  /// C as assembled, to be factorised some other way (analysis/redundancy.cpp).
  linalg::SkylineMatrix& matrix() { return C_; }
  /// Model row of C row c.
  int modelRow(int c) const { return c2m_offset_ >= 0 ? c2m_offset_ + c : c2m_[static_cast<std::size_t>(c)]; }
  /// Model row of each C row (made on each call).
  std::vector<int> modelRowOfRow() const {
    std::vector<int> m(static_cast<std::size_t>(rows()));
    for (int c = 0; c < rows(); ++c) m[static_cast<std::size_t>(c)] = modelRow(c);
    return m;
  }
  /// Model joints in C order.
  const std::vector<int>& jointOrder() const { return joint_order_; }
  const std::vector<int>& bodies() const { return bodies_; }
  int rows() const { return C_.size(); }
  /// Velocities per body of the system analysed: 3 (planar) or 6 (spatial).
  int width() const { return width_; }

 private:
  // 20 bytes: at 10^6 links the ends are 2 10^6 of them (analyze() refuses a Jacobian of 2^32
  // entries or more; W, spatial only, is never larger than the Jacobian)
  struct End {
    std::uint32_t jac_offset, w_offset;  // block in Evaluation::jac, in W_ (spatial)
    int body;
    std::int16_t rows;                   // block rows
    std::int16_t point;                  // System::jointPointRows (spatial; -1 planar)
    int crow0;                           // first C row of the joint
  };
  // W^{a,k} (Phi_q^{b,k})^T into the block (a, b) of C, body k shared by joints a and b. The
  // products are kept in runs of one kind (rows of a, rows of b, diagonal or not) and one mode:
  // the first product into a block writes it, the others add to it in model order, so C needs
  // no zeroing but of the envelope entries no product reaches (gaps_).
  // Planar: W^{a,k} = Phi_q^{a,k} M_k^-1 (a diagonal M_k^-1) is formed inside the product, not
  // stored (STEPs 2 and 3 in one sweep: 96 MB less at 10^6 links, the same arithmetic), and
  // C(i, j) is found through the skyline's diagonal positions: 20 bytes a product.
  struct Product {
    static constexpr int kMaxRows = 3;  // rows of the largest joint type
    std::uint32_t ja_offset, jb_offset; // Jacobian blocks of joints a and b on body k
    std::uint32_t body;                 // k
    std::int32_t crow_a, crow_b;        // first C rows of a and b: the block's first entry is C(crow_a, crow_b)
  };
  // kinds: off-diagonal (ra, rb) = 3 (ra - 1) + rb - 1, diagonal (r, r) = 9 + r - 1; runs: kind,
  // then assign (0) or add (1)
  static constexpr int kKinds = 12;
  static constexpr int kRuns = 2 * kKinds;
  // spatial models: the same for 6-column blocks of up to 6 rows, in runs of one (rows of a,
  // rows of b, diagonal or not) and one mode, writing ones first
  struct Product6 {
    static constexpr int kMaxRows = 6;
    std::size_t c_offset;
    std::uint32_t w_offset, j_offset;
    std::int32_t row_off[kMaxRows];
  };
  // trans: the translational columns' products, from the two blocks' System::jointPointRows
  // (schur.cpp: kTransGeneral, kTransPoint, kTransZero)
  struct Run6 {
    int rows_a, rows_b, trans;
    bool diagonal, assign;
    std::size_t begin, end;  // products6_[begin, end)
  };
  // the pieces of solve(), shared by the tail solves
  static bool consecutive(const std::vector<int>& bodies);  // b0, b0 + 1, ..., not empty
  static void minvTimes(const std::vector<int>& bodies, bool consecutive, int width, const double* m_inv,
                        const double* r1, double* x);
  // x = M^-1 r1 on the bodies, rhs = Phi_q x - r2
  void loadRhs(const Evaluation& ev, const double* m_inv, const double* r1, const double* r2, double* x);
  void unloadSolution(const Evaluation& ev, const double* m_inv, double* x, double* y) const;
  void finishTail(const Evaluation& ev, const double* m_inv, double* x);
  // the spatial sweeps (assemble, rhs_ += Phi_q x, x -= M^-1 Phi_q^T rhs_), out of line so that
  // the planar ones compile as they did alone
  [[gnu::noinline]] void assembleSpatial(const Evaluation& ev, const double* m_inv);
  [[gnu::noinline]] void addJxSpatial(const Evaluation& ev, const double* x);
  [[gnu::noinline]] void subMinvJtySpatial(const Evaluation& ev, const double* m_inv, double* x) const;

  int width_ = 3;  // velocities per body (3 or 6), from analyze()
  std::vector<int> bodies_;
  bool bodies_consecutive_ = false, tail_consecutive_ = false;
  std::vector<int> joint_order_;
  std::vector<int> c2m_;        // (rows) model row of each C row; empty when c2m_offset_ says it
  int c2m_offset_ = -1;         // the model row of C row i is c2m_offset_ + i for every i, or -1
  std::vector<End> ends_;       // grouped by rows, C order within (runs: end_runs_)
  struct EndRun {
    int rows, point;
    std::size_t begin, end;     // ends_[begin, end) have this many rows and this End::point
  };
  std::vector<EndRun> end_runs_;
  /// The spatial sweeps: f(rows, point, first, last) for each run of ends, rows as forEndRuns<6>
  /// gives it and point an integral constant 3, 0 or -1 (End::point; -1 for any other value).
  template <class F>
  void forEndRuns6(F&& f) const {
    for (const EndRun& r : end_runs_) {
      const End* b = ends_.data() + r.begin;
      const End* e = ends_.data() + r.end;
      const auto withRows = [&](auto point) {
        [&]<int... R>(std::integer_sequence<int, R...>) {
          if (!((r.rows == R + 1 ? (f(std::integral_constant<int, R + 1>{}, point, b, e), true) : false) || ...))
            f(std::integral_constant<int, 0>{}, point, b, e);
        }(std::make_integer_sequence<int, 6>{});
      };
      if (r.point == 3) withRows(std::integral_constant<int, 3>{});
      else if (r.point == 0) withRows(std::integral_constant<int, 0>{});
      else withRows(std::integral_constant<int, -1>{});
    }
  }
  /// f(rows, first, last) for each run of ends of one block size, rows an integral constant
  /// 1 ... kMax (3: the planar sweeps' three cases; the spatial ones take forEndRuns6), 0 for
  /// any other size (read End::rows)
  template <int kMax, class F>
  void forEndRuns(F&& f) const {
    for (const EndRun& r : end_runs_) {
      const End* b = ends_.data() + r.begin;
      const End* e = ends_.data() + r.end;
      [&]<int... R>(std::integer_sequence<int, R...>) {
        if (!((r.rows == R + 1 ? (f(std::integral_constant<int, R + 1>{}, b, e), true) : false) || ...))
          f(std::integral_constant<int, 0>{}, b, e);
      }(std::make_integer_sequence<int, kMax>{});
    }
  }
  std::vector<int> tail_bodies_;
  std::vector<int> tail_body_ends_;  // ends on tail bodies
  std::vector<int> tail_row_ends_;   // ends of the joints whose rows are in the tail
  int tail_row_ = 0;
  std::vector<double> ytail_;        // (rows, only with tail bodies) tail of y in solveBegin
  std::vector<Product> products_;                 // the runs, one after another
  struct Run {
    int kind;
    bool assign;
    std::size_t begin, end;  // products_[begin, end)
  };
  std::vector<Run> runs_;                          // the runs that are not empty, writing ones first
  // planar diagonal products (a == b: W^{a,k} (Phi_q^{a,k})^T, one per end) as the index of their
  // end (4 bytes, not a Product's 20: two of a chain link's three products), in runs of kind
  // 9 + rows - 1 as runs_, writing ones first (products_ has no diagonal kinds)
  std::vector<std::uint32_t> diag_products_;
  std::vector<Run> diag_runs_;
  std::vector<Product6> products6_;                // spatial: the runs, one after another
  std::vector<Run6> runs6_;                        // spatial: as runs_
  std::vector<std::pair<std::size_t, std::size_t>> gaps_;  // [begin, end) of C entries no product writes
  std::vector<double> W_;       // spatial: Phi_q M^-1 per end (STEP 2), 6 columns; planar: empty
  std::vector<double> rhs_;     // (rows)
  std::vector<std::size_t> removed_diag_;  // C positions of the diagonals of removed rows
  linalg::SkylineMatrix C_;
};

}  // namespace skymbd
