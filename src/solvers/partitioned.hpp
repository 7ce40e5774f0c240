// The subsystem partitioning method (section 4 of the method, Eqs. 21-43). Each subsystem's
// augmented matrix M̄_Si = [M_Si Phi_IJ^T; Phi_IJ 0] is handled by a nested Schur complement
// C_Si = Phi_IJ M_Si^-1 Phi_IJ^T in skyline storage (SPD, so LDL^T needs no pivoting, where
// M̄_Si itself, with its zero block, would); the interface joints are solved by
//     S lambda_FJ = Phi_FJ M̄^-1 r̄1 - r2_FJ,   S = Phi_FJ M̄^-1 Phi_FJ^T     (Eq. 31)
// with S in skyline storage too. The joints on each subsystem's interface bodies are ordered
// last in C_Si (its tail), so S takes only tail sweeps (SchurComplement::solveTail), and a
// right-hand side costs one solve per subsystem split around the interface solve (solveBegin:
// the forward sweep and the tail of y; solveFinish: the tail of the forward sweep again with
// r̄ - Phi_FJ^T lambda_FJ, and the backward sweep). Subsystem work runs in parallel on OpenMP
// threads (static schedule); every sum is taken in a fixed order, so results do not depend on
// the thread count. Planar and spatial systems alike (M̄^-1 of a spatial subsystem through its
// 6-column SchurComplement); the partition comes from the model's subsystems (a planar or a
// spatial model file's section), from partitionAutomatic, or is built in code.
#pragma once

#include "partition/partition.hpp"
#include "solvers/linear_solver.hpp"
#include "solvers/schur.hpp"

namespace skymbd {

class PartitionedSolver final : public LinearSolver {
 public:
  /// threads <= 0: all cores.
  PartitionedSolver(Partition partition, int threads);
  std::string name() const override { return "partitioned"; }
  void solve(const System& sys, const Evaluation& ev, const double* r1, const double* r2, double* x,
             double* y) override;
  /// Size of the interface matrix S (Eq. 31).
  int matrixSize() const override { return S_.size(); }

  const Partition& partition() const { return partition_; }
  const JointClasses& jointClasses() const { return classes_; }
  int threads() const { return threads_; }
  const SchurComplement& subsystem(int s) const { return subs_[s].schur; }

 private:
  void doAnalyze(const System& sys) override;
  linalg::FactorStatus doFactorize(const System& sys, const Evaluation& ev) override;

  // an interface-joint block on a body of a subsystem
  struct InterfaceEnd {
    std::size_t jac_offset;
    int body, rows;
    int irow0;  // first interface row (index into frow_)
  };
  struct Sub {
    SchurComplement schur;
    std::vector<InterfaceEnd> iends;  // interface blocks on this subsystem's bodies
    std::vector<int> irows;           // interface rows touching it (sorted)
    std::vector<double> s_local;      // (|irows|^2) its share of S, row-major
    linalg::FactorStatus status;
  };
  void applyInterfaceRow(const Sub& sub, const Evaluation& ev, int irow, double scale, double* r1) const;
  double interfaceRowDot(const Sub& sub, const Evaluation& ev, int irow, const double* x) const;

  Partition partition_;
  JointClasses classes_;
  int threads_;
  int width_ = 3;             // velocities per body (3 or 6)
  bool parallel_ = false;
  static constexpr int kParallelMinBodies = 256;  // fewer: the subsystems run one after another
  std::vector<Sub> subs_;
  std::vector<int> frow_;     // (nf) model row of each interface row
  std::vector<int> srow_;     // (nf) S row of each interface row
  std::vector<int> removed_diag_;  // S rows of interface rows removed as redundant
  std::vector<int> s2m_;           // (nf) model row of each S row
  linalg::SkylineMatrix S_;
  std::vector<double> g_;     // (nf) interface right-hand side / lambda_FJ, S order
  std::vector<double> t1_, tx_;  // (nv) workspace, each subsystem touches its bodies only
};

}  // namespace skymbd
