// Model files (YAML; JSON is YAML too) and the canonical mechanisms of shared/mechanisms.md.
#pragma once

#include "model/model.hpp"

#include <iosfwd>
#include <string>

namespace skymbd::io {

/// Reads and validates a model file. Throws ModelError (file:line:col: message).
Model readModelFile(const std::string& path);
/// Same, from text; name stands for the file in messages.
Model readModelString(const std::string& text, const std::string& name = "<string>");
/// Writes a model as YAML in the documented schema (round-trips through readModelString).
std::string writeModelYaml(const Model& model);
/// Same, written into os as it goes (`skymbd gen`: a model of a million links is not held twice).
void writeModelYaml(const Model& model, std::ostream& os);

/// chainN of shared/mechanisms.md: N rods L = 1, m = 1, pinned end to end, horizontal at rest.
Model makeChain(int n);
/// The spatial twin of chainN (`skymbd gen spatial-chain N`): N uniform rods L = 1, m = 1 (thin
/// cylinders of radius 0.01: inertia [m r^2 / 2, m (3 r^2 + L^2) / 12, the same] about their centres,
/// the first along the rod), pinned end to end by revolute joints about axis (normalised; global,
/// the first joint's to the ground at the origin), at rest in a line from the origin along u, the
/// part of +x normal to axis normalised (perpendicularTo(axis) when axis is along x). Each rod's
/// body axes are (u, axis x u, axis), so that its joints' axes are +z in body axes.
Model makeSpatialChain(int n, Vec3 axis = Vec3::UnitZ());
/// chainN with a rotational spring-damper at every joint (stiffness k N m/rad, damping c
/// N m s/rad, free at the initial angles: the chain starts at rest in the springs' free shape
/// and sags under gravity): the stiff model of issue 10 (k = 1e5, c = 1).
Model makeSpringChain(int n, double k, double c);
/// fourbar of shared/mechanisms.md.
Model makeFourbar();
/// chain6-split of shared/mechanisms.md: chain6 with subsystems S1 = link1..3, S2 = link4..6
/// (J4 the interface joint).
Model makeChain6Split();

}  // namespace skymbd::io
