// `skymbd sweep STUDY -o TABLE [--jobs K]`: the runs of a design study (src/study), K at a time on
// threads of this process and, started by mpirun, spread over the ranks (static, cyclic: run i on
// rank i mod size), the results gathered on rank 0, which writes the table (docs/sweep.md).
#pragma once

#include "cli/options.hpp"

namespace skymbd::cli {

/// Exit code: 0 every run ok, 3 some run failed (each recorded in the table), 2 a bad study file
/// or output (nothing run). MPI is initialised here only, and only when mpirun started the
/// process (its environment says so); otherwise the sweep runs in this process alone.
int cmdSweep(const SweepArgs& a);

}  // namespace skymbd::cli
