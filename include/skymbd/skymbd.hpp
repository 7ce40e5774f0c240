// skymbd: the headers a program that embeds skymbd needs (docs/api.md). After
// find_package(skymbd) and target_link_libraries(app PRIVATE skymbd::skymbd):
//   #include <skymbd/skymbd.hpp>
// The data flows one way: Model (built in code or io::readModelFile) -> System -> a linear solver
// by name (makeLinearSolver) -> Simulation (run with a sink, or start/advance step by step) ->
// results; Analyzer for one analysis at a given state, computeReactions, solveStatics.
#pragma once

#include "model/model.hpp"            // Model, Body, Joint, Driver, Load, Settings, ModelError
#include "io/model_io.hpp"            // readModelFile, writeModelYaml, makeChain, makeFourbar
#include "assembly/system.hpp"        // System, Evaluation, AssemblyError
#include "solvers/linear_solver.hpp"  // makeLinearSolver(name), LinearSolver
#include "analysis/analysis.hpp"      // Analyzer: position, velocity, acceleration analyses
#include "analysis/simulation.hpp"    // Simulation, SimulationOptions, SimulationResult
#include "analysis/reactions.hpp"     // computeReactions, reactionColumns
#include "analysis/redundancy.hpp"    // removeRedundantConstraints, describeRedundancy
#include "analysis/statics.hpp"       // solveStatics
#include "output/csv_writer.hpp"      // CsvWriter, csvHeader
#include "output/result_writer.hpp"   // ResultWriter, openResultWriter: CSV or HDF5 by the extension
#include "output/result_reader.hpp"   // readResult: a CSV or HDF5 result read back
