// Result files written by `skymbd run -o`: CSV (csv_writer.hpp) or HDF5 (hdf5_writer.hpp), chosen
// by the extension of the path (.h5 or .hdf5: HDF5; anything else: CSV). Both take the same rows
// and the same choice of columns (ResultLayout): the bodies written (--bodies), extra columns
// (reactions, energies) and, for HDF5, the Lagrange multipliers. docs/output.md is the layout.
#pragma once

#include "model/model.hpp"

#include <memory>
#include <string>
#include <vector>

namespace skymbd::output {

/// What a result file holds besides t.
struct ResultLayout {
  /// The bodies written, as indices into model.bodies in increasing (model) order; empty: every body.
  std::vector<int> bodies;
  /// Extra columns after the bodies' (reactions and efforts, energies), one value each per row.
  std::vector<std::string> extra_columns;
  /// The Lagrange multipliers' names, one per constraint row (HDF5 only; the CSV has none):
  /// empty when the rows carry no lambda.
  std::vector<std::string> lambda_columns;
  /// lambda rows left undetermined (removed as redundant): written as NaN. One flag per row, or empty.
  std::vector<bool> lambda_blank;
  /// The model file the run read (an HDF5 attribute; not in the CSV).
  std::string model_file;
};

/// The body indices a layout writes: layout.bodies, or 0..nb-1 when it is empty.
std::vector<int> bodiesWritten(const Model& model, const ResultLayout& layout);

/// The quantities of a body's columns (`<body>.<quantity>`), in the files' order, and how many
/// of them are positions and velocities (the rest are accelerations). Planar: x, y, phi, vx, vy,
/// w, ax, ay, alpha (3, 3). Spatial: x, y, z, qw, qx, qy, qz (the centre of mass and the
/// quaternion body -> global), vx, vy, vz, wx, wy, wz (the angular velocity in global axes),
/// ax, ay, az, alphax, alphay, alphaz (the angular acceleration in global axes) (7, 6).
struct BodyQuantities {
  std::vector<const char*> names;
  int positions = 3, velocities = 3;
  int size() const { return static_cast<int>(names.size()); }
};
const BodyQuantities& bodyQuantities(const Model& model);
/// The values of body b's columns (bodyQuantities order) at a state (q, qd, qdd as the analyses
/// hold them: spatial angular velocities and accelerations in body axes, turned here to global
/// axes: w = A(p) w', alpha = A(p) w'-dot).
void bodyValues(const Model& model, int b, const double* q, const double* qd, const double* qdd, double* out);

class ResultWriter {
 public:
  virtual ~ResultWriter() = default;
  /// Writes one report: t, the full state of every body (q of size nq, qd and qdd of size nv as
  /// the System holds them, model order; only the layout's bodies are written: bodyValues), one value per extra column (nullptr when there are
  /// none), lambda (one per constraint row, nullptr when the layout has no lambda columns).
  /// Throws std::runtime_error "path: ..." when the file cannot take it.
  virtual void row(double t, const double* q, const double* qd, const double* qdd, const double* extra,
                   const double* lambda) = 0;
  /// The rows written (given to row()) so far.
  virtual int rows() const = 0;
  /// Extra columns to leave empty (CSV) or NaN (HDF5) in every row from now on: one flag per
  /// extra column (a reaction the removal of redundant rows leaves undetermined).
  virtual void setBlankColumns(std::vector<bool> blank) = 0;
  /// Ends the file: every row in it, status (HDF5: the root attribute "status": "complete",
  /// "failed: ...", "interrupted ...") recorded. Throws std::runtime_error when it cannot.
  /// The destructor closes a file not finished (its status then "incomplete"), never throwing.
  virtual void finish(const std::string& status) = 0;
  /// "CSV" or "HDF5".
  virtual const char* format() const = 0;
};

/// The unit of a result column, from its name: s for t, m, rad, m/s, rad/s, m/s^2, rad/s^2 for a
/// body's x, y / phi / vx, vy / w / ax, ay / alpha, N and N m for a reaction's fx, fy and tz,
/// "N or N m" for a driver's effort, J for energy.*; "" when the name does not say.
std::string columnUnit(const std::string& column);

/// True when path names an HDF5 file by its extension (.h5, .hdf5, any case).
bool isHdf5Path(const std::string& path);

/// Opens path for writing as HDF5 or CSV (isHdf5Path) with the header or datasets of the layout.
/// Throws std::runtime_error "path: cannot write the result file: reason".
std::unique_ptr<ResultWriter> openResultWriter(const std::string& path, const Model& model, const ResultLayout& layout);

}  // namespace skymbd::output
