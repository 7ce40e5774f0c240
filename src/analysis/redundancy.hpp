// Redundant constraints, found and removed the way ADAMS does at its initial-conditions
// analysis: a constraint row of Phi_q that is a linear combination of the rows before it (in
// model order: joints, then drivers) adds nothing to the constraint manifold but makes
// C = Phi_q M^-1 Phi_q^T singular. Such rows are found exactly by a rank-revealing LDL^T
// (SkylineMatrix::factorizeDroppingDependent) of G = Phi_q W Phi_q^T, the Gram matrix of the
// rows in the metric W = diag(1, 1, 1/L^2) per body (spatial diag(1, 1, 1, 1/L^2, 1/L^2, 1/L^2):
// L the mechanism's size; the masses left out, so that extreme mass ratios do not pass for
// dependence): its pivot d_i / G_ii is sin^2
// of the angle between row i and the span of the rows before it. They are removed from the
// System (System::removeRows) and reported with the joints they depend on. The removed rows' Phi is still evaluated, so a redundancy that is not consistent
// (a loop that cannot close with the row removed) still fails the residual checks.
//
// A configuration where rows are dependent only at that point (a change point: a
// parallelogram with its links in line) is not redundancy: the rows found at the assembled
// state are checked again at a nearby state on the manifold (1e-2 of the mechanism's size away); rows independent there make the
// initial state a singular configuration (reported, nothing removed).
#pragma once

#include "assembly/system.hpp"

#include <string>
#include <vector>

namespace skymbd {

struct RedundantRow {
  int row = -1;               ///< model row
  int joint = -1;             ///< its constraint element (a joint, or a driver past the joints)
  int local_row = 0;          ///< row within the element, 0-based
  std::vector<int> partners;  ///< the constraint elements whose rows it is a combination of
};

/// Rows of Phi_q at (t, q) that depend on earlier rows, in model order; rows the System has
/// removed already are skipped (they are zero). tol: on d_i / G_ii.
std::vector<RedundantRow> findDependentRows(const System& sys, double t, const double* q, double tol = 1e-10);

/// How close Phi_q at (t, q) is to losing rank: the smallest pivot ratio d_i / G_ii of G's
/// LDL^T (sin^2 of the angle between a row and the rows before it; 0 when some row depends on
/// the others) and its model row (-1 when there are no rows). Any solver's state can be
/// measured this way (the conventional solver's own factorisation gives no such ratio).
double minPivotRatio(const System& sys, double t, const double* q, int* row = nullptr);

struct RedundancyOptions {
  double tol = 1e-10;           ///< on d_i / G_ii (sin^2 of the angle to the earlier rows)
  double assembly_tol = 1e-10;  ///< position tolerance of the assembly, times max(1, |q|_inf)
  int assembly_max_iter = 200;
};

struct RedundancyReport {
  std::vector<RedundantRow> removed;  ///< rows removed, ascending
  /// Empty, or why the initial state is a singular configuration (rows dependent there but not
  /// nearby on the manifold); nothing is removed then.
  std::string singular;
};

/// The initial-conditions part: assembles the model's initial state (position analysis at
/// t = 0); where the matrix is singular there, or the assembled state has dependent rows,
/// removes them from sys and assembles again. Leaves sys with the rows removed (when the
/// report is not singular). A state that does not assemble for any other reason is left to the
/// analyses to report. Planar models only (std::invalid_argument for a spatial one):
/// findDependentRows and minPivotRatio take both.
RedundancyReport removeRedundantConstraints(System& sys, const RedundancyOptions& options = {});

/// One line per element with redundant rows, e.g. "joint 'pin2' (revolute): rows 1, 2 of 2
/// removed as redundant (dependent on joint 'pin1'); its reactions are not determined"
/// (removed), or "... rows 1, 2 of 2 redundant (dependent on joint 'pin1')" (not removed).
std::vector<std::string> describeRedundancy(const System& sys, const RedundancyReport& report, bool removed = true);

/// Reaction columns (reactionColumns order) that the removal leaves undetermined: every column
/// of an element with a removed row. (The elements it depends on carry its share.)
std::vector<bool> undeterminedReactions(const System& sys);

}  // namespace skymbd
