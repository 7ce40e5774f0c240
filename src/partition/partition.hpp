// Subsystems for the partitioned solver (section 4 of the method): which subsystem each body
// is in, and from that the inboard joints of each subsystem and the interface joints. Planar
// and spatial models alike (Model::numBodies, constraintBodies, and the subsystems section of
// either kind of model file).
#pragma once

#include "model/model.hpp"

#include <string>
#include <vector>

namespace skymbd {

struct Partition {
  std::vector<std::string> names;   ///< (K) subsystem names
  std::vector<int> body_subsystem;  ///< (nb) subsystem of each body
  int count() const { return static_cast<int>(names.size()); }
};

/// The joints of a partition: inboard joints join bodies of one subsystem (or one body to the
/// ground), interface joints bodies of two.
struct JointClasses {
  std::vector<std::vector<int>> inboard;  ///< (K) inboard joints of each subsystem
  std::vector<int> interface;             ///< interface joints
};

/// The model's own subsystems section. Throws std::invalid_argument when it has none.
Partition partitionFromModel(const Model& model);
/// K balanced subsystems with few interface joints: METIS (k-way, contiguous where the body
/// graph is connected, seeded) on the body graph. K = 1 puts every body in one subsystem.
/// Throws std::invalid_argument when K < 1 or K > bodies.
Partition partitionAutomatic(const Model& model, int k);
JointClasses classifyJoints(const Model& model, const Partition& p);
/// One line per subsystem (bodies, inboard joints) and one for the interface joints.
std::string describePartition(const Model& model, const Partition& p);

}  // namespace skymbd
