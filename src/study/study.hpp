// Design studies (`skymbd sweep`, docs/sweep.md): a study file names a base model and the numeric
// fields of it to vary (a grid, a list of rows, or random samples), the outputs wanted of every
// run (columns at given times, extrema, the final state) and settings for every run. Each run is
// the base model's YAML document with the run's values written into it, read again by
// io::readModelString (so every check of the reader applies) and simulated as `skymbd run`
// simulates it. Runs share nothing mutable: runStudy(study, i) may be called for different i
// on several threads at once, and gives the same bits alone or not.
#pragma once

#include "model/model.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace skymbd::study {

/// At most this many runs in a study (a grid's product, a list's rows, samples): a larger
/// study file is an error (split it into several studies).
inline constexpr std::size_t kMaxRuns = 100000;
/// At most this many outputs (table columns of results) and parameters.
inline constexpr std::size_t kMaxOutputs = 10000;
inline constexpr std::size_t kMaxParameters = 1000;

/// One step of a parameter's path in the model document: a key of a mapping, the element of a
/// list with that name (`bodies.crank`), or an index into a list (`gravity[1]`).
struct PathStep {
  enum Kind { key, name, index } kind = key;
  std::string text;
  std::size_t at = 0;
};

struct Parameter {
  std::string path;  ///< as written: bodies.crank.mass
  std::vector<PathStep> steps;
  SourceMark mark;   ///< of its entry in the study file
};

/// A value wanted of every run, one or two table columns.
struct Output {
  enum Kind { at, max, min, final } kind = final;
  /// a result column: body.x, .y, .phi, .vx, .vy, .w, .ax, .ay, .alpha (spatial models: body.x,
  /// .y, .z, .qw, .qx, .qy, .qz, .vx, .vy, .vz, .wx, .wy, .wz, .ax, .ay, .az, .alphax, .alphay, .alphaz)
  std::string column;
  int body = 0, field = 0;  ///< field: the quantity's place in output::bodyQuantities (0..8, spatial 0..18)
  double t = 0.0;      ///< at: the time
  std::string t_text;  ///< at: the time as written (in the column name)
  SourceMark mark;
};

struct Study {
  std::string file;        ///< the study file
  std::string model_file;  ///< the base model (the study's `model:`, relative to the study file)
  std::string design;      ///< grid, list or random
  std::vector<Parameter> parameters;
  std::vector<std::vector<double>> runs;  ///< the parameters' values of each run, in run order
  std::vector<Output> outputs;
  std::string base_text;   ///< the base model's document with the study's `simulation:` applied
  double t_end = 0.0;      ///< of the base model with the study's settings
  /// The table's column names: run, the parameters, the outputs, steps, status, error.
  std::vector<std::string> header() const;
};

/// Reads a study file and the base model, checks everything that can be checked before a run
/// (every path names a numeric field of the base model, the columns exist, the design is
/// complete and within kMaxRuns, the base model is valid with the study's settings). Throws
/// ModelError "file:line:col: message" at the place in the study file (or the model file's).
Study readStudyFile(const std::string& path);

/// What one run gives: its outputs (NaN where it failed before them), steps, wall time.
struct RunResult {
  bool ok = false;
  std::string error;  ///< one line
  std::vector<double> values;  ///< one per output column (an extremum: value, then its time)
  long steps = 0;
  double wall_seconds = 0.0;
};

/// The number of table columns the outputs take (an extremum two: value and time).
std::size_t outputColumns(const Study& s);

/// The model document of run i (YAML text): the base with run i's values written in.
std::string runModelText(const Study& s, std::size_t i);

/// Runs run i as `skymbd run` would run its model (redundant constraints removed). Never
/// throws for a failure of the run: a model the values make invalid, a failed analysis, a state
/// that is not finite are all a result with ok = false and the message.
RunResult runStudy(const Study& s, std::size_t i);

/// The table: a header line and one row per run in run order, numbers as %.17g, a failed run's
/// missing values empty; timing: a last column wall_s (which differs from one sweep to the next).
std::string tableCsv(const Study& s, const std::vector<RunResult>& results, bool timing = false);

/// Writes the same table to path as an HDF5 file (docs/sweep.md, "The table as HDF5"): datasets
/// run, parameters, outputs (NaN where a failed run has no value), steps, ok, error and, with
/// timing, wall_s; the same bytes for the same results. Whole or not at all (a temporary file
/// renamed into place); throws std::runtime_error "path: cannot write the table: reason".
void writeTableHdf5(const Study& s, const std::vector<RunResult>& results, const std::string& path, bool timing = false);

/// A result as bytes and back (for the results sent between processes).
std::string serialize(const RunResult& r);
RunResult deserialize(const std::string& bytes);

}  // namespace skymbd::study
