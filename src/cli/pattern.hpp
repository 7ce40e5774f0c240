// `skymbd pattern`: the pattern of C = Phi_q M^-1 Phi_q^T at the initial state with its skyline
// (envelope) drawn, as a PNG (Figs. 2 and 3 of the method; written by output::writePng, libpng).
#pragma once

#include "assembly/system.hpp"
#include "output/png.hpp"
#include "solvers/linear_solver.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace skymbd::cli {

/// Every command that reads a model and writes -o: the output must not be the model file.
inline void refuseOverwritingModel(const std::string& model, const std::string& out) {
  std::error_code ec;
  if (std::filesystem::equivalent(model, out, ec))
    throw std::invalid_argument(out + ": the output would overwrite the model file; give another -o");
}

/// Assembles the model's initial state (position and velocity analyses, in Sloan order) and C at
/// it in the solver's joint order; solver.matrix() then holds C. solver must be analyzed for sys.
/// Throws AssemblyError.
void assembleInitialMatrix(const System& sys, ProposedSolver& solver);

/// An 8-bit RGB image, rows top to bottom (output/png.hpp).
using output::Image;

/// Blocks of rows of C (a joint's constraint equations) and which of them are coupled.
struct BlockPattern {
  std::vector<int> start;                    ///< (blocks + 1) first C row of each block, then n
  std::vector<std::pair<int, int>> coupled;  ///< block pairs whose entries may be nonzero
};

/// The drawing of a skyline matrix: every nonzero of the lower and the (mirrored) upper triangle a
/// filled dark square, entries of coupled blocks that are zero at this state a lighter square,
/// the rest of the envelope shaded, its boundary (the skyline) a bold red line, thin lines between
/// the blocks when a square is at least 10 pixels (blocks may be empty: no lines, no coupled squares).
/// cell: pixels per entry (1..64); above 2048 rows, one square stands for ceil(n / 2048) entries
/// each way. The image is square, of side ceil(n / entries per square) * cell + 2 * max(8, cell).
Image drawPattern(const linalg::SkylineMatrix& C, const BlockPattern& blocks, int cell);

struct PatternArgs {
  std::string model;
  std::string out;
  std::string order = "sloan";
  int cell = 0;  ///< pixels per entry, 0 = automatic: 720 / rows, from 1 to 48
};

/// Draws C of the model in the given joint order into a PNG and prints its size, profile,
/// bandwidth and the joint order on stdout. Returns the exit code; throws ModelError,
/// std::invalid_argument (bad input, unwritable output) and AssemblyError.
int cmdPattern(const PatternArgs& a);

}  // namespace skymbd::cli
