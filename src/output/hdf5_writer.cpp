#include "output/hdf5_writer.hpp"

#include "output/hdf5_support.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#ifndef SKYMBD_VERSION
#define SKYMBD_VERSION "0"
#endif

namespace skymbd::output {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// the column names of the bodies' quantities [first, first + n) (bodyQuantities)
std::vector<std::string> bodyColumns(const Model& m, const std::vector<int>& bodies, int first, int n) {
  std::vector<std::string> names;
  names.reserve(static_cast<std::size_t>(n) * bodies.size());
  const BodyQuantities& bq = bodyQuantities(m);
  for (const int k : bodies)
    for (int i = first; i < first + n; ++i) names.push_back(m.bodyName(k) + "." + bq.names[static_cast<std::size_t>(i)]);
  return names;
}

std::vector<std::string> unitsOf(const std::vector<std::string>& columns) {
  std::vector<std::string> u;
  u.reserve(columns.size());
  for (const std::string& c : columns) u.push_back(columnUnit(c));
  return u;
}

}  // namespace

int Hdf5Writer::chunkRows(int columns) {
  const std::size_t row = 8 * static_cast<std::size_t>(std::max(columns, 1));
  return static_cast<int>(std::clamp<std::size_t>(kChunkBytes / row, 1, 4096));
}

void Hdf5Writer::fail(const std::string& what) const { throw std::runtime_error(path_ + ": " + what); }

Hdf5Writer::Hdf5Writer(const std::string& path, const Model& model, const ResultLayout& layout)
    : path_(path), bodies_(bodiesWritten(model, layout)) {
  h5::quiet();
  const std::string cannot = "cannot write the result file: ";
  // the path first by the C library, for the plain reason (a directory, no permission, no such folder)
  if (std::FILE* f = std::fopen(path.c_str(), "w")) {
    std::fclose(f);
  } else {
    fail(cannot + std::strerror(errno));
  }
  if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0 || H5Zfilter_avail(H5Z_FILTER_SHUFFLE) <= 0)
    fail(cannot + "this HDF5 library has no deflate (zlib) or shuffle filter");
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  // the HDF5 1.8 file format: readable by every HDF5 since 1.8, and attributes of any size
  // (a chain of 10000 bodies has 30000 column names)
  if (!fapl || H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18) < 0) fail(cannot + h5::lastError());
#if H5_VERSION_GE(1, 10, 7)
  H5Pset_file_locking(fapl.get(), true, true);  // locked where the file system allows it
#endif
  h5::Handle fcpl(H5Pcreate(H5P_FILE_CREATE));  // the root group without times either
  if (!fcpl || H5Pset_obj_track_times(fcpl.get(), false) < 0) fail(cannot + h5::lastError());
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get());
  if (file_ < 0) fail(cannot + h5::lastError());

  const std::vector<std::string> body_names = [&] {
    std::vector<std::string> n;
    for (const int b : bodies_) n.push_back(model.bodyName(b));
    return n;
  }();
  const hid_t root = static_cast<hid_t>(file_);
  const bool attrs = h5::writeStringAttribute(root, "format", "skymbd result") &&
                     h5::writeStringAttribute(root, "format_version", "1") &&
                     h5::writeStringAttribute(root, "creator", std::string("skymbd ") + SKYMBD_VERSION) &&
                     h5::writeStringAttribute(root, "model", model.name) &&
                     h5::writeStringAttribute(root, "model_file", layout.model_file) &&
                     h5::writeStringsAttribute(root, "bodies", body_names) &&
                     h5::writeStringAttribute(root, "status", "running (or stopped without closing the file)");
  if (!attrs) fail(cannot + h5::lastError());

  nextra_ = static_cast<int>(layout.extra_columns.size());
  nlambda_ = static_cast<int>(layout.lambda_columns.size());
  lambda_blank_ = layout.lambda_blank;
  lambda_blank_.resize(static_cast<std::size_t>(nlambda_), false);
  const BodyQuantities& bq = bodyQuantities(model);
  const int nq = bq.positions * static_cast<int>(bodies_.size()), nv = bq.velocities * static_cast<int>(bodies_.size());
  if (model.dimension == 3) {
    model_ = &model;
    values_.assign(static_cast<std::size_t>(bq.size()), 0.0);
  }
  capacity_ = std::min({chunkRows(0), chunkRows(nq), nextra_ ? chunkRows(nextra_) : 4096,
                        nlambda_ ? chunkRows(nlambda_) : 4096});

  const auto make = [&](Set& s, const char* name, int columns, const std::vector<std::string>& names,
                        const std::vector<std::string>& units) {
    s.columns = columns;
    const int rank = columns ? 2 : 1;
    const hsize_t dims[2] = {0, static_cast<hsize_t>(columns)};
    const hsize_t maxdims[2] = {H5S_UNLIMITED, static_cast<hsize_t>(columns)};
    const hsize_t chunk[2] = {static_cast<hsize_t>(chunkRows(columns)), static_cast<hsize_t>(columns)};
    h5::Handle space(H5Screate_simple(rank, dims, maxdims));
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    h5::Handle dapl(H5Pcreate(H5P_DATASET_ACCESS));
    const std::size_t chunk_bytes = 8 * chunk[0] * (columns ? chunk[1] : 1);
    const bool ok = space && dcpl && dapl && H5Pset_chunk(dcpl.get(), rank, chunk) >= 0 &&
                    H5Pset_shuffle(dcpl.get()) >= 0 && H5Pset_deflate(dcpl.get(), kDeflateLevel) >= 0 &&
                    H5Pset_attr_phase_change(dcpl.get(), 0, 0) >= 0 &&
                    H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER) >= 0 &&
                    // no creation and change times in the file: the same run, the same bytes
                    H5Pset_obj_track_times(dcpl.get(), false) >= 0 &&
                    H5Pset_chunk_cache(dapl.get(), 521, std::max<std::size_t>(1 << 20, 2 * chunk_bytes), 1.0) >= 0;
    if (!ok) fail(cannot + h5::lastError());
    s.id = H5Dcreate2(root, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(), dapl.get());
    if (s.id < 0) fail(cannot + h5::lastError());
    const hid_t d = static_cast<hid_t>(s.id);
    const bool named = columns ? h5::writeStringsAttribute(d, "columns", names) && h5::writeStringsAttribute(d, "units", units)
                               : h5::writeStringAttribute(d, "units", "s");
    if (!named) fail(cannot + h5::lastError());
    s.buf.assign(static_cast<std::size_t>(capacity_) * static_cast<std::size_t>(std::max(columns, 1)), 0.0);
  };
  const std::vector<std::string> qc = bodyColumns(model, bodies_, 0, bq.positions),
                                  qdc = bodyColumns(model, bodies_, bq.positions, bq.velocities),
                                  qddc = bodyColumns(model, bodies_, bq.positions + bq.velocities, bq.velocities);
  make(t_, "t", 0, {}, {});
  make(q_, "q", nq, qc, unitsOf(qc));
  make(qd_, "qd", nv, qdc, unitsOf(qdc));
  make(qdd_, "qdd", nv, qddc, unitsOf(qddc));
  if (nlambda_ > 0)
    make(lambda_, "lambda", nlambda_, layout.lambda_columns,
         std::vector<std::string>(static_cast<std::size_t>(nlambda_), "N or N m"));
  if (nextra_ > 0) make(extra_, "extra", nextra_, layout.extra_columns, unitsOf(layout.extra_columns));
  if (H5Fflush(root, H5F_SCOPE_GLOBAL) < 0) fail(cannot + h5::lastError());
  last_flush_ = std::chrono::steady_clock::now();
}

Hdf5Writer::~Hdf5Writer() {
  if (!finished_ && file_ >= 0) {
    try {
      writeGathered();
      h5::writeStringAttribute(static_cast<hid_t>(file_), "status",
                               "incomplete: the program stopped before the run ended (" + std::to_string(written_) +
                                   " rows)");
    } catch (...) {
    }
  }
  close();
}

void Hdf5Writer::close() noexcept {
  for (Set* s : {&t_, &q_, &qd_, &qdd_, &extra_, &lambda_})
    if (s->id >= 0) {
      H5Dclose(static_cast<hid_t>(s->id));
      s->id = -1;
    }
  if (file_ >= 0) H5Fclose(static_cast<hid_t>(file_));
  file_ = -1;
}

void Hdf5Writer::setBlankColumns(std::vector<bool> blank) {
  if (!blank.empty() && static_cast<int>(blank.size()) != nextra_)
    throw std::invalid_argument("Hdf5Writer::setBlankColumns: one flag per extra column");
  blank_ = std::move(blank);
}

void Hdf5Writer::row(double t, const double* q, const double* qd, const double* qdd, const double* extra,
                     const double* lambda) {
  if (finished_ || file_ < 0) throw std::logic_error("Hdf5Writer::row after finish");
  const std::size_t r = static_cast<std::size_t>(gathered_);
  t_.buf[r] = t;
  const std::size_t nq = static_cast<std::size_t>(q_.columns), nv = static_cast<std::size_t>(qd_.columns);
  double* a = q_.buf.data() + r * nq;
  double* b = qd_.buf.data() + r * nv;
  double* c = qdd_.buf.data() + r * nv;
  for (const int body : bodies_) {
    if (model_) {  // spatial: the columns of bodyValues (angular ones in global axes)
      bodyValues(*model_, body, q, qd, qdd, values_.data());
      const double* v = values_.data();
      a = std::copy(v, v + 7, a);
      b = std::copy(v + 7, v + 13, b);
      c = std::copy(v + 13, v + 19, c);
      continue;
    }
    const std::size_t i = 3 * static_cast<std::size_t>(body);
    for (std::size_t k = 0; k < 3; ++k) {
      *a++ = q[i + k];
      *b++ = qd[i + k];
      *c++ = qdd[i + k];
    }
  }
  if (nextra_ > 0) {
    double* e = extra_.buf.data() + r * static_cast<std::size_t>(nextra_);
    for (int k = 0; k < nextra_; ++k) e[k] = (!blank_.empty() && blank_[k]) || !extra ? kNaN : extra[k];
  }
  if (nlambda_ > 0) {
    double* l = lambda_.buf.data() + r * static_cast<std::size_t>(nlambda_);
    for (int k = 0; k < nlambda_; ++k) l[k] = lambda_blank_[k] || !lambda ? kNaN : lambda[k];
  }
  ++gathered_;
  ++rows_;
  if (gathered_ == capacity_) writeGathered();
  if (std::chrono::steady_clock::now() - last_flush_ >= std::chrono::seconds(1)) flush();
}

void Hdf5Writer::writeGathered() {
  if (gathered_ == 0 || file_ < 0) return;
  const hsize_t n = static_cast<hsize_t>(written_) + static_cast<hsize_t>(gathered_);
  const hsize_t rows = static_cast<hsize_t>(gathered_);
  for (Set* s : {&t_, &q_, &qd_, &qdd_, &extra_, &lambda_}) {
    if (s->id < 0) continue;
    const hid_t d = static_cast<hid_t>(s->id);
    const int rank = s->columns ? 2 : 1;
    const hsize_t dims[2] = {n, static_cast<hsize_t>(s->columns)};
    const hsize_t start[2] = {static_cast<hsize_t>(written_), 0};
    const hsize_t count[2] = {rows, static_cast<hsize_t>(s->columns)};
    bool ok = H5Dset_extent(d, dims) >= 0;
    h5::Handle file_space(ok ? H5Dget_space(d) : -1);
    h5::Handle mem_space(ok ? H5Screate_simple(rank, count, nullptr) : -1);
    ok = ok && file_space && mem_space &&
         H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) >= 0 &&
         H5Dwrite(d, H5T_NATIVE_DOUBLE, mem_space.get(), file_space.get(), H5P_DEFAULT, s->buf.data()) >= 0;
    if (!ok) {
      gathered_ = 0;  // (not tried again when the file is closed)
      fail("write error after " + std::to_string(written_) + " rows: " + h5::lastError());
    }
  }
  written_ = static_cast<std::int64_t>(n);
  gathered_ = 0;
}

void Hdf5Writer::flush() {
  writeGathered();
  if (file_ >= 0 && H5Fflush(static_cast<hid_t>(file_), H5F_SCOPE_GLOBAL) < 0)
    fail("write error after " + std::to_string(written_) + " rows: " + h5::lastError());
  last_flush_ = std::chrono::steady_clock::now();
}

void Hdf5Writer::finish(const std::string& status) {
  if (finished_) return;
  writeGathered();
  if (!h5::writeStringAttribute(static_cast<hid_t>(file_), "status", status.empty() ? "complete" : status))
    fail("cannot write the result file: " + h5::lastError());
  finished_ = true;
  for (Set* s : {&t_, &q_, &qd_, &qdd_, &extra_, &lambda_})
    if (s->id >= 0) {
      H5Dclose(static_cast<hid_t>(s->id));
      s->id = -1;
    }
  const herr_t r = H5Fclose(static_cast<hid_t>(file_));
  file_ = -1;
  if (r < 0) fail("cannot close the result file: " + h5::lastError());
}

}  // namespace skymbd::output
