// Linear solvers of the augmented (KKT) system shared by the position, velocity and
// acceleration analyses (Eqs. 1, 9, 12 of the method: one coefficient-matrix pattern):
//
//     [ M     Phi_q^T ] [ x ]   [ r1 ]
//     [ Phi_q    0    ] [ y ] = [ r2 ]
//
// acceleration: r1 = Q, r2 = gamma        -> x = qdd, y = lambda
// position NR:  r1 = R1, r2 = R2 (Eq. 10) -> x = dZ,  y = dmu
// velocity:     r1 = M Y_init, r2 = -Phi_t -> x = Y,  y = mu'
//
// Implementations are chosen by name (makeLinearSolver). analyze() lays out all structure once;
// factorize() and solve() allocate nothing. Planar and spatial systems (x, r1 of nv() values:
// a spatial M is block diagonal, diag(m I, J) per body) alike.
#pragma once

#include "assembly/system.hpp"
#include "linalg/skyline.hpp"
#include "solvers/schur.hpp"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace skymbd {

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  virtual std::string name() const = 0;
  /// Orderings, envelopes, index maps: once per system. May allocate.
  void analyze(const System& sys) {
    ++revision_;
    doAnalyze(sys);
  }
  /// Factorises the coefficient matrix at the Jacobian held in ev.
  linalg::FactorStatus factorize(const System& sys, const Evaluation& ev) {
    ++revision_;
    return doFactorize(sys, ev);
  }
  /// Changes with every analyze(), factorize() and anything else that rewrites the matrix: a
  /// caller who factorised at revision r still has that factorisation while revision() == r
  /// (the Analyzer reuses it for the next analysis at the same Jacobian).
  std::uint64_t revision() const { return revision_; }
  /// Solves the augmented system with the last factorisation. x, r1: nv; y, r2: nc (model row order).
  /// x must not alias r1, nor y r2.
  virtual void solve(const System& sys, const Evaluation& ev, const double* r1, const double* r2, double* x,
                     double* y) = 0;
  /// factorize(), then solve() when it succeeds: the same results (the proposed solver runs the
  /// solve's forward sweep inside the factorisation). When it fails, x and y hold anything.
  linalg::FactorStatus factorizeSolve(const System& sys, const Evaluation& ev, const double* r1, const double* r2,
                                      double* x, double* y) {
    ++revision_;
    return doFactorizeSolve(sys, ev, r1, r2, x, y);
  }
  /// solve() with r1 = 0, where the solver has a cheaper path for it (the refinement of a spatial
  /// acceleration analysis: the residual of the constraint rows only). Returns false, and
  /// writes nothing, where it has none: the caller then calls solve() with a zero r1.
  virtual bool solveZeroFirst(const System&, const Evaluation&, const double* /*r2*/, double* /*x*/, double* /*y*/) {
    return false;
  }
  /// Dimension of the matrix this solver factorises (nc for proposed, nv + nc for conventional).
  virtual int matrixSize() const = 0;

 protected:
  virtual void doAnalyze(const System& sys) = 0;
  virtual linalg::FactorStatus doFactorize(const System& sys, const Evaluation& ev) = 0;
  virtual linalg::FactorStatus doFactorizeSolve(const System& sys, const Evaluation& ev, const double* r1,
                                                const double* r2, double* x, double* y) {
    const linalg::FactorStatus st = doFactorize(sys, ev);
    if (st.ok()) solve(sys, ev, r1, r2, x, y);
    return st;
  }
  /// For what rewrites the matrix outside factorize() (ProposedSolver::assemble).
  void touch() { ++revision_; }

 private:
  std::uint64_t revision_ = 0;
};

/// Throws std::invalid_argument unless sys is planar: for what takes blocks of 3 columns and a
/// diagonal M only so far (the implicit integrators' Newton matrix, solvers/newton.cpp; the
/// planar analyses). The linear solvers take spatial models.
inline void requirePlanar(const System& sys, const char* what) {
  if (sys.dimension() != 2)
    throw std::invalid_argument(std::string("the ") + what + " does not take spatial models (dimension 3) yet");
}

/// Names accepted by makeLinearSolver.
std::vector<std::string> linearSolverNames();
/// "proposed" (Schur complement C, Sloan ordering, skyline LDL^T) or "conventional" (dense LU of
/// the augmented matrix). ordering applies to proposed: natural, sloan, rcm or shuffled.
/// Throws std::invalid_argument for an unknown name ("partitioned" needs the overload below).
std::unique_ptr<LinearSolver> makeLinearSolver(std::string_view name, std::string_view ordering = "sloan");

struct SolverOptions {
  std::string ordering = "sloan";  ///< proposed: joint ordering
  int partition = 0;               ///< partitioned: 0 = the model's subsystems, K > 0 = automatic into K
  int threads = 0;                 ///< partitioned: OpenMP threads, 0 = all cores
};
/// Any solver by name, "partitioned" included (which needs the model for its subsystems).
std::unique_ptr<LinearSolver> makeLinearSolver(std::string_view name, const Model& model, const SolverOptions& options);

/// The proposed solver: C = Phi_q M^-1 Phi_q^T in skyline storage (STEPs 0-9, section 3).
class ProposedSolver final : public LinearSolver {
 public:
  explicit ProposedSolver(std::string ordering = "sloan") : ordering_(std::move(ordering)) {}
  std::string name() const override { return "proposed"; }
  void solve(const System& sys, const Evaluation& ev, const double* r1, const double* r2, double* x,
             double* y) override;
  bool solveZeroFirst(const System& sys, const Evaluation& ev, const double* r2, double* x, double* y) override;
  int matrixSize() const override { return schur_.rows(); }

  /// Assembles C at ev without factorising it (for inspection: matrix, pattern).
  void assemble(const System& sys, const Evaluation& ev);
  const linalg::SkylineMatrix& matrix() const { return schur_.matrix(); }
  /// C row of each model row (made on each call: for inspection).
  std::vector<int> rowOfModelRow() const;
  /// Joint order used: jointOrder()[k] is the joint placed k-th.
  const std::vector<int>& jointOrder() const { return schur_.jointOrder(); }

 private:
  void doAnalyze(const System& sys) override;
  linalg::FactorStatus doFactorize(const System& sys, const Evaluation& ev) override;
  linalg::FactorStatus doFactorizeSolve(const System& sys, const Evaluation& ev, const double* r1, const double* r2,
                                        double* x, double* y) override;

  std::string ordering_;
  SchurComplement schur_;
};

/// The conventional baseline: the augmented matrix of size nv + nc by dense LU (Eigen).
class ConventionalSolver final : public LinearSolver {
 public:
  ConventionalSolver();
  ~ConventionalSolver() override;
  std::string name() const override { return "conventional"; }
  void solve(const System& sys, const Evaluation& ev, const double* r1, const double* r2, double* x,
             double* y) override;
  int matrixSize() const override { return n_; }

 private:
  void doAnalyze(const System& sys) override;
  linalg::FactorStatus doFactorize(const System& sys, const Evaluation& ev) override;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  int n_ = 0;
};

}  // namespace skymbd
