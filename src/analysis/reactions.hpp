// Joint reactions and driver efforts from the Lagrange multipliers of an acceleration (or
// static) analysis. With M q'' + Phi_q^T lambda = Q, constraint element c applies the
// generalised force -(Phi_q^{c,b})^T lambda_c to each of its bodies b. Reported:
//   joint:  fx, fy, tz — the force and moment the joint applies to body_j, global axes, the
//           moment about point_j of body_j (P_j in global axes when body_j is the ground; then
//           minus the sum over the joint's other bodies of their forces and moments about P_j:
//           a joint's constraint forces are in equilibrium with the ground's share).
//   driver: effort — the generalised force the driver applies to its body along its coordinate:
//           -lambda (the motor torque for an angle, counter-clockwise positive; the actuator force
//           along the axis for a slide). With drivers this is inverse dynamics.
#pragma once

#include "assembly/system.hpp"

#include <string>
#include <vector>

namespace skymbd {

/// Column names: <joint>.fx, .fy, .tz per joint, <driver>.effort per driver, in model order.
std::vector<std::string> reactionColumns(const Model& m);
/// Values for those columns at q, from the Jacobian in ev (evaluated at q) and lambda (nc).
/// out: reactionColumns(m).size() values. Allocates nothing.
void computeReactions(const System& sys, const Evaluation& ev, const double* q, const double* lambda, double* out);

}  // namespace skymbd
