// The table as HDF5 (docs/sweep.md, "The table as HDF5"). Written whole as the CSV is: into a
// temporary file beside the table, closed, then renamed into place (never half a table). Object
// times are off, so the bytes depend on the results only: the same whatever --jobs or the
// number of MPI ranks. (Not made in memory by HDF5's core driver and taken by H5Fget_file_image:
// with HDF5 1.10.8 that image, of a file still open, failed to open: "incorrect metadata checksum".)
#include "study/study.hpp"

#include "output/files.hpp"
#include "output/hdf5_support.hpp"
#include "output/hdf5_writer.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace skymbd::study {

namespace {

namespace h5 = output::h5;
using h5::Handle;

void check(bool ok) {
  if (!ok) throw std::runtime_error(h5::lastError());
}

// a dataset's or the file's creation properties without object times (HDF5 stamps every object
// with its creation and change times by default: no two tables of the same runs would be alike)
Handle creationProperties(hid_t cls) {
  Handle p(H5Pcreate(cls));
  check(p && H5Pset_obj_track_times(p.get(), false) >= 0);
  return p;
}

// the dataset name (rows, or rows x cols when cols >= 0) of file_type, written from data
// (mem_type); one with values chunked, shuffled and deflated as a run's result datasets, an
// empty one contiguous (a chunk cannot have a dimension 0)
Handle writeDataset(hid_t file, const char* name, hid_t file_type, hid_t mem_type, std::size_t rows, long cols,
                    const void* data) {
  const int rank = cols >= 0 ? 2 : 1;
  const hsize_t dims[2] = {rows, static_cast<hsize_t>(std::max(cols, 0L))};
  const bool empty = rows == 0 || cols == 0;
  Handle space(H5Screate_simple(rank, dims, nullptr));
  Handle dcpl = creationProperties(H5P_DATASET_CREATE);
  check(static_cast<bool>(space));
  if (!empty) {
    const int width = static_cast<int>(std::min<hsize_t>(std::max<hsize_t>(dims[1], 1), std::numeric_limits<int>::max()));
    const hsize_t chunk[2] = {std::min<hsize_t>(rows, static_cast<hsize_t>(output::Hdf5Writer::chunkRows(width))), dims[1]};
    check(H5Pset_chunk(dcpl.get(), rank, chunk) >= 0 && H5Pset_shuffle(dcpl.get()) >= 0 &&
          H5Pset_deflate(dcpl.get(), output::Hdf5Writer::kDeflateLevel) >= 0);
  }
  Handle set(H5Dcreate2(file, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
  check(static_cast<bool>(set));
  if (!empty) check(H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
  return set;
}

Handle utf8Strings() {
  Handle type(H5Tcopy(H5T_C_S1));
  check(type && H5Tset_size(type.get(), H5T_VARIABLE) >= 0 && H5Tset_cset(type.get(), H5T_CSET_UTF8) >= 0);
  return type;
}

// the table into the file at path (made anew); throws std::runtime_error with HDF5's reason
void writeTable(const std::string& path, const Study& s, const std::vector<RunResult>& results, bool timing) {
  const std::size_t n = results.size(), np = s.parameters.size(), no = outputColumns(s);
  std::vector<std::string> header = s.header();
  if (timing) header.push_back("wall_s");

  // the columns of the datasets, row by row (a result without its values: NaN, as a failed run's)
  std::vector<std::int64_t> run(n), steps(n);
  std::vector<std::uint8_t> ok(n);
  std::vector<double> params(n * np), outputs(n * no, std::numeric_limits<double>::quiet_NaN()), wall(n);
  std::vector<const char*> errors(n);
  for (std::size_t i = 0; i < n; ++i) {
    const RunResult& r = results[i];
    run[i] = static_cast<std::int64_t>(i);
    std::copy_n(s.runs[i].begin(), np, params.begin() + static_cast<std::ptrdiff_t>(i * np));
    std::copy_n(r.values.begin(), std::min(no, r.values.size()), outputs.begin() + static_cast<std::ptrdiff_t>(i * no));
    steps[i] = r.steps;
    ok[i] = r.ok ? 1 : 0;
    errors[i] = r.error.c_str();
    wall[i] = r.wall_seconds;
  }

  // the HDF5 1.8 file format and file locking where the file system has it, as the result files
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  check(fapl && H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18) >= 0);
#if H5_VERSION_GE(1, 10, 7)
  H5Pset_file_locking(fapl.get(), true, true);
#endif
  Handle fcpl = creationProperties(H5P_FILE_CREATE);
  Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()));
  check(static_cast<bool>(file));
  const hid_t root = file.get();
  check(h5::writeStringAttribute(root, "format", "skymbd sweep table") &&
        h5::writeStringAttribute(root, "format_version", "1") && h5::writeStringAttribute(root, "study", s.file) &&
        h5::writeStringAttribute(root, "model", s.model_file) && h5::writeStringAttribute(root, "design", s.design) &&
        h5::writeStringsAttribute(root, "columns", header));

  {  // the datasets closed before the file: its close then writes everything, or fails here
    writeDataset(root, "run", H5T_STD_I64LE, H5T_NATIVE_INT64, n, -1, run.data());
    const Handle p = writeDataset(root, "parameters", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, static_cast<long>(np), params.data());
    check(h5::writeStringsAttribute(p.get(), "columns", {header.begin() + 1, header.begin() + 1 + static_cast<std::ptrdiff_t>(np)}));
    const Handle o = writeDataset(root, "outputs", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, static_cast<long>(no), outputs.data());
    const auto first = header.begin() + 1 + static_cast<std::ptrdiff_t>(np);
    check(h5::writeStringsAttribute(o.get(), "columns", {first, first + static_cast<std::ptrdiff_t>(no)}));
    writeDataset(root, "steps", H5T_STD_I64LE, H5T_NATIVE_INT64, n, -1, steps.data());
    writeDataset(root, "ok", H5T_STD_U8LE, H5T_NATIVE_UINT8, n, -1, ok.data());
    const Handle text = utf8Strings();
    writeDataset(root, "error", text.get(), text.get(), n, -1, errors.data());
    if (timing) writeDataset(root, "wall_s", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, -1, wall.data());
  }
  check(H5Fclose(file.release()) >= 0);
}

}  // namespace

void writeTableHdf5(const Study& s, const std::vector<RunResult>& results, const std::string& path, bool timing) {
  h5::quiet();
  const std::string tmp = output::temporaryFor(path, "the table");
  try {
    writeTable(tmp, s, results, timing);
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write the table: " + e.what());
  }
  output::moveIntoPlace(tmp, path, "the table");
}

}  // namespace skymbd::study
