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
// Spatial models (dimension 3): per joint the force and the torque it applies to each of its two
// bodies, global axes: on body_i (i.fx, i.fy, i.fz, i.tx, i.ty, i.tz: the force, and the torque
// about P_i = r_i + A_i point_i) and on body_j (j.fx .. j.tz, about P_j). For a body b of the
// joint, -(Phi_q^{c,b})^T lambda is a force F (global axes) at its centre and a torque (body
// axes) about it, turned into global axes and moved to the joint point: T_P = A_b T' + (r_b - P)
// x F. The ground's share (a joint end on the ground) is minus the other body's, moved to the
// ground's joint point: a joint's constraint forces have no net force or moment (Phi does not
// change when both bodies move together). So F_i = -F_j and T_i = -T_j - (P_j - P_i) x F_j always.
// Driver effort as planar: -lambda, the torque about the revolute's axis [N m] or the force along
// the translational joint's axis [N] that the driver applies to body_j.
#pragma once

#include "assembly/system.hpp"

#include <string>
#include <vector>

namespace skymbd {

/// Column names: <joint>.fx, .fy, .tz per joint, <driver>.effort per driver, in model order.
/// Spatial: <joint>.i.fx, .i.fy, .i.fz, .i.tx, .i.ty, .i.tz, .j.fx, ..., .j.tz per joint.
std::vector<std::string> reactionColumns(const Model& m);
/// Reaction columns per joint: 3 (planar), 12 (spatial).
inline int reactionColumnsPerJoint(const Model& m) { return m.dimension == 3 ? 12 : 3; }
/// Values for those columns at q, from the Jacobian in ev (evaluated at q) and lambda (nc).
/// out: reactionColumns(m).size() values. Allocates nothing.
void computeReactions(const System& sys, const Evaluation& ev, const double* q, const double* lambda, double* out);

}  // namespace skymbd
