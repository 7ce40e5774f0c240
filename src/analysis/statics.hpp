// Static equilibrium (ADAMS' STATICS): q and lambda with
//     Phi_q(q)^T lambda = Q(q, qd = 0, t)   and   Phi(q, t) = 0,
// by Newton's method with a backtracking line search, from a given q. The Newton matrix is
//     [ d(Phi_q^T lambda)/dq - dQ/dq   Phi_q^T ]
//     [ Phi_q                            0     ]
// with dQ/dq from the force elements (their stiffness, Evaluation::Kload) and the constraint
// curvature d(Phi_q^T lambda)/dq by central differences of the Jacobian, bodies coloured so that
// a handful of evaluations give all its columns; factorised by Eigen's SparseLU (statics is a
// one-off analysis, not the hot path). Drivers hold their value at the given t. An equilibrium
// found may be unstable (an inverted pendulum is one): Newton finds stationary points.
// Spatial models (dimension 3): the same residual with the 6-column blocks, solved for
// corrections in the tangent space (nv values: dr and a body-axis rotation vector per body, q
// moved by System::retract so that the quaternions stay unit), the whole stiffness
// d(Phi_q^T lambda - Q)/d(dv) by central differences along the retraction; once within tol, up
// to 3 more Newton steps while each reduces the residual tenfold (it ends near rounding).
#pragma once

#include "assembly/system.hpp"

#include <string>
#include <vector>

namespace skymbd {

struct StaticsResult {
  bool ok = false;
  int iterations = 0;
  double force_residual = 0.0;       ///< max |Phi_q^T lambda - Q| [N, N m]
  double constraint_residual = 0.0;  ///< max |Phi|
  std::string error;                 ///< when not ok: why (with the residuals)
};

struct StaticsOptions {
  double tol = 1e-10;   ///< relative to max(1, |Q|, |q|)
  int max_iter = 100;
};

/// q in: the start; out: the equilibrium. lambda out (nc). t: the time drivers are held at.
StaticsResult solveStatics(const System& sys, double t, std::vector<double>& q, std::vector<double>& lambda,
                           const StaticsOptions& options = {});

}  // namespace skymbd
