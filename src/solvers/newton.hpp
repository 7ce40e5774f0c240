// The Newton matrix of an implicit step on the constrained equations of motion, solved through
// the structure of the proposed solver (issue 10).
//
// An implicit method on y = (q, v), y' = f = (v, a(q, v)), asks for x = (I - gamma J)^-1 b with
// J = df/dy (BDF), or for (I - c_v da/dv - c_q da/dq)^-1 r (generalized-alpha's Newton on the
// accelerations: [M + E, Phi_q^T; Phi_q, 0] [z; mu] = [M r; Phi_q r], E = -(c_v D + c_q K)). Taking a = qdd of  M qdd + Phi_q^T lambda = Q(q, v),  Phi_q qdd = gamma_c  and
// differentiating Q only (K = dQ/dq, D = dQ/dv of the force elements; the derivatives of the
// constraint terms are left out, as in a modified Newton: they are not what makes a model stiff),
// x_q = b_q + gamma x_v and x_v = z solve
//
//     [ M + E   Phi_q^T ] [ z  ]   [ M b_v + gamma K b_q ]
//     [ Phi_q      0    ] [ mu ] = [ Phi_q b_v           ],     E = -(gamma D + gamma^2 K).
//
// E couples the two bodies of a spring, so M + E is no longer the diagonal that makes the Schur
// complement cheap. Each force element's symmetric part of E (6 x 6 over its bodies) is written
// as G^T G, G = sqrt(l_k) v_k^T over its positive eigenpairs (negative ones, a compressed
// spring's geometric softening, are left out: the Newton matrix stays positive definite), and G
// enters as extra rows, a compliant constraint with the identity as its compliance:
//
//     C_ext = [Phi_q; G] M^-1 [Phi_q; G]^T + diag(0, I),
//     C_ext [mu; nu] = [Phi_q M^-1 r1 - r2; G M^-1 r1],   z = M^-1 (r1 - Phi_q^T mu - G^T nu).
//
// C_ext is symmetric positive definite with the block pattern of C plus a block row per force
// element, between the same bodies as a joint; it is ordered by Sloan over the constraint and
// force elements and factorised by the skyline LDL^T, like C. A force element gets one row per
// coordinate its K or D reaches (probed at analysis: two for a rotational spring); rows of zero
// eigenvalues are zero rows, with 1 on the diagonal.
//
// Spatial models (6 velocities per body, M^-1 per body diag(1/m I, J^-1)): the same matrix with
// 6-column blocks, K and D those of System::loadJacobiansSpatial (in the tangent space, given to
// setup), the velocity-level solve solveKkt; the step's kinematics (the quaternions' rate) are
// the caller's (Simulation::spatialNewtonSolve).
#pragma once

#include "assembly/system.hpp"
#include "linalg/skyline.hpp"

#include <array>
#include <vector>

namespace skymbd {

class ImplicitNewton {
 public:
  /// Lays out the rows, the ordering and the envelope (allocates; once).
  explicit ImplicitNewton(const System& sys);
  /// C_ext at ev (Phi_q, and Kload, Dload: evaluated with kForceJacobians) for
  /// E = -(c_d D + c_k K), assembled and factorised. Allocates nothing. K, D: the loads'
  /// Jacobians (2 bodyWidth() squared values each) where not ev's (spatial models:
  /// System::loadJacobiansSpatial's).
  linalg::FactorStatus setup(const Evaluation& ev, double c_d, double c_k, const double* K = nullptr,
                             const double* D = nullptr);
  /// z of [M + E_psd, Phi_q^T; Phi_q, 0] [z; mu] = [r1; r2] with the last setup (ev: the one
  /// given to it; r2 in model rows). Allocates nothing; z must not alias r1.
  void solveKkt(const Evaluation& ev, const double* r1, const double* r2, double* z);
  /// out += c K x (K = dQ/dq of the force elements with rows, at ev; planar).
  void addK(const Evaluation& ev, double c, const double* x, double* out) const;
  /// BDF: (x_q, x_v) = (I - gamma J)^-1 (b_q, b_v), the setup made with (gamma, gamma^2).
  /// Allocates nothing; x must not alias b. Planar.
  void solve(const Evaluation& ev, double gamma, const double* bq, const double* bv, double* xq, double* xv);
  /// Rows of C_ext: the constraint rows and the force elements' rows.
  int size() const { return C_.size(); }
  int forceRows() const { return static_cast<int>(C_.size()) - sys_.nc(); }
  const linalg::SkylineMatrix& matrix() const { return C_; }

 private:
  struct Block {          // a rows x bodyWidth() block of [Phi_q; G] on one body
    int body, rows;
    int crow;             // first C_ext row of its element
    bool own;             // G (in G_) or Phi_q (in Evaluation::jac)
    std::size_t offset;   // of its rows x bodyWidth() values
  };
  struct ForceRows {      // a force element with rows in C_ext
    int load, rows, crow;
    int nbody;            // non-ground bodies (1 or 2)
    int slot[2];          // its slot (0: body_i, 1: body_j) of each non-ground body
    int body[2];
    int coord[12];        // its active coordinates (slot w k + c, w = bodyWidth())
    std::size_t block[2]; // index into blocks_ of each body's block
  };
  const double* values(const Evaluation& ev, const Block& b) const {
    return b.own ? G_.data() + b.offset : ev.jac.data() + b.offset;
  }

  const System& sys_;
  int w_, slot_;                        // velocities of a body (3, 6), of a load's two bodies
  std::vector<int> crow_;               // (nc) C_ext row of each model row
  std::vector<Block> blocks_;
  std::vector<std::vector<int>> body_blocks_;  // (bodies) blocks on each body
  std::vector<ForceRows> forces_;
  std::vector<double> G_;               // the force elements' blocks
  std::vector<double> W_;               // block M^-1 per block, as blocks_
  std::vector<std::size_t> wofs_;       // offset of each block's W
  linalg::SkylineMatrix C_;
  std::vector<double> r1_, u_, acc_, rhs_, r2_;  // workspace
};

}  // namespace skymbd
