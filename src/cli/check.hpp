// `skymbd check MODEL`: what the model is and whether it will run. Bodies, joints by type,
// constraint rows, degrees of freedom by Grübler's count and by the rank of Phi_q at the initial
// state (redundant rows named), the assembly residual before and after the initial position
// analysis, the size and profile of C under the natural, Sloan and RCM orders, and the partition
// the partitioned solver would use.
#pragma once

#include <string>

namespace skymbd::cli {

struct CheckArgs {
  std::string model;
};

/// Prints the report on stdout. Returns 0 when the model will run, kExitBadInput (2) with the
/// reasons (one line each, on stderr) when it will not; throws ModelError for a model that cannot
/// be read.
int cmdCheck(const CheckArgs& a);

}  // namespace skymbd::cli
