// Solvers by name.
#include "solvers/linear_solver.hpp"
#include "solvers/partitioned.hpp"

#include <stdexcept>

namespace skymbd {

std::vector<std::string> linearSolverNames() { return {"proposed", "conventional", "partitioned"}; }

std::unique_ptr<LinearSolver> makeLinearSolver(std::string_view name, std::string_view ordering) {
  if (name == "proposed") return std::make_unique<ProposedSolver>(std::string(ordering));
  if (name == "conventional") return std::make_unique<ConventionalSolver>();
  if (name == "partitioned")
    throw std::invalid_argument("solver 'partitioned' needs the model: use makeLinearSolver(name, model, options)");
  throw std::invalid_argument("unknown solver '" + std::string(name) + "' (proposed, conventional, partitioned)");
}

std::unique_ptr<LinearSolver> makeLinearSolver(std::string_view name, const Model& model, const SolverOptions& o) {
  if (name != "partitioned") return makeLinearSolver(name, o.ordering);
  Partition p = o.partition > 0 ? partitionAutomatic(model, o.partition)
                : model.subsystems.empty() ? partitionAutomatic(model, std::min(2, model.numBodies()))
                                           : partitionFromModel(model);
  return std::make_unique<PartitionedSolver>(std::move(p), o.threads);
}

}  // namespace skymbd
