// What `skymbd run` does before it runs, shared with `skymbd check` (which says whether the run
// would start): the settings the run takes from the model and the command line, checked; the
// linear solver the settings name, with the partition the partitioned solver would use.
#pragma once

#include "assembly/system.hpp"
#include "cli/options.hpp"
#include "solvers/linear_solver.hpp"
#include "solvers/partitioned.hpp"

#include <memory>
#include <optional>
#include <string>

namespace skymbd::cli {

/// The model file (io::readModelFile) for a command that works on a System: the one place the
/// commands load their model (planar and spatial models alike; every command takes both).
Model readModelFor(const std::string& path);

/// The heap's free memory given back to the system (glibc's malloc_trim), between the set-up's
/// stages: after reading (the reader's tree) and after the solver's analysis (the ordering's
/// working arrays). The program leaves glibc's own threshold for mapping large blocks as it is,
/// so that one stage's freed blocks are used again by the next without the kernel clearing
/// fresh pages for it (a third of a 10^6-link chain's set-up went to that); the trims keep the
/// peak where mapping every block of 1 MiB and more by itself had it (docs/performance.md,
/// "Loading large models", session 14).
void releaseFreeMemory();

/// The command line's settings over the model's, then the checks of the combination (an
/// integrator without an error estimate needs a fixed step, ...) and Model::validate().
/// Throws std::invalid_argument (or ModelError).
void applyOverrides(Model& m, const RunArgs& a);

/// What `skymbd run --solver partitioned` prints of its partition: a heading (where the
/// partition comes from, the threads) and describePartition's lines. partition: --partition K.
std::string describeSolverPartition(const Model& model, const PartitionedSolver& p, std::optional<int> partition);

/// The solver the settings name, analyzed for sys; for partitioned, the partition is printed
/// (print) and the evaluation gets the same threads.
std::unique_ptr<LinearSolver> makeSolver(System& sys, const Settings& s, std::optional<int> partition,
                                         std::optional<int> threads, bool print);

}  // namespace skymbd::cli
