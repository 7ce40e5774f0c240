// Reading an HDF5 result in the tests through the HDF5 C API itself (not skymbd's reader): a
// dataset's shape and doubles, integers or strings, string attributes, the creation properties
// (chunk, filters).
#pragma once

#include <hdf5.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace skymbd::test {

struct H5Set {
  bool ok = false;
  int rank = 0;
  hsize_t dims[2] = {0, 1};
  hsize_t maxdims[2] = {0, 0};
  std::vector<double> values;  ///< row-major
  double at(hsize_t r, hsize_t c) const { return values[r * (rank == 2 ? dims[1] : 1) + c]; }
};

/// A string attribute (variable length; a scalar gives one string) of the object at path in the file.
inline std::vector<std::string> h5Strings(hid_t file, const std::string& object, const std::string& name) {
  std::vector<std::string> out;
  const hid_t obj = H5Oopen(file, object.c_str(), H5P_DEFAULT);
  if (obj < 0) return out;
  const hid_t attr = H5Aopen(obj, name.c_str(), H5P_DEFAULT);
  if (attr >= 0) {
    const hid_t space = H5Aget_space(attr);
    const hssize_t n = H5Sget_simple_extent_npoints(space);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    std::vector<char*> p(static_cast<std::size_t>(n > 0 ? n : 0), nullptr);
    if (n > 0 && H5Aread(attr, type, p.data()) >= 0) {
      for (char* s : p) out.emplace_back(s ? s : "");
      H5Dvlen_reclaim(type, space, H5P_DEFAULT, p.data());
    }
    H5Tclose(type);
    H5Sclose(space);
    H5Aclose(attr);
  }
  H5Oclose(obj);
  return out;
}

/// The dataset name of the file, whole.
inline H5Set h5Read(hid_t file, const std::string& name) {
  H5Set s;
  const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (d < 0) return s;
  const hid_t space = H5Dget_space(d);
  s.rank = H5Sget_simple_extent_ndims(space);
  H5Sget_simple_extent_dims(space, s.dims, s.maxdims);
  s.values.resize(static_cast<std::size_t>(s.dims[0] * (s.rank == 2 ? s.dims[1] : 1)));
  s.ok = s.values.empty() || H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.values.data()) >= 0;
  H5Sclose(space);
  H5Dclose(d);
  return s;
}

/// The one-dimensional integer dataset name of the file, whole, as int64 (empty when it cannot be read).
inline std::vector<std::int64_t> h5ReadInts(hid_t file, const std::string& name) {
  std::vector<std::int64_t> out;
  const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (d < 0) return out;
  const hid_t space = H5Dget_space(d);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  out.resize(static_cast<std::size_t>(n > 0 ? n : 0));
  if (!out.empty() && H5Dread(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) out.clear();
  H5Sclose(space);
  H5Dclose(d);
  return out;
}

/// The one-dimensional dataset name of variable-length strings, whole.
inline std::vector<std::string> h5ReadStrings(hid_t file, const std::string& name) {
  std::vector<std::string> out;
  const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (d < 0) return out;
  const hid_t space = H5Dget_space(d);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  std::vector<char*> p(static_cast<std::size_t>(n > 0 ? n : 0), nullptr);
  if (n > 0 && H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) >= 0) {
    for (char* s : p) out.emplace_back(s ? s : "");
    H5Dvlen_reclaim(type, space, H5P_DEFAULT, p.data());
  }
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(d);
  return out;
}

/// The dataset's chunk rows (0 when not chunked) and whether shuffle and deflate are on it.
struct H5Layout {
  hsize_t chunk_rows = 0, chunk_cols = 0;
  bool chunked = false, deflate = false, shuffle = false;
  unsigned deflate_level = 0;
};
inline H5Layout h5Layout(hid_t file, const std::string& name) {
  H5Layout l;
  const hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (d < 0) return l;
  const hid_t dcpl = H5Dget_create_plist(d);
  l.chunked = H5Pget_layout(dcpl) == H5D_CHUNKED;
  hsize_t chunk[2] = {0, 0};
  if (l.chunked) H5Pget_chunk(dcpl, 2, chunk);
  l.chunk_rows = chunk[0];
  l.chunk_cols = chunk[1];
  const int n = H5Pget_nfilters(dcpl);
  for (int k = 0; k < n; ++k) {
    unsigned flags = 0, values[8] = {};
    std::size_t nvalues = 8;
    char fname[64];
    const H5Z_filter_t f = H5Pget_filter2(dcpl, static_cast<unsigned>(k), &flags, &nvalues, values, sizeof fname, fname, nullptr);
    if (f == H5Z_FILTER_DEFLATE) {
      l.deflate = true;
      l.deflate_level = nvalues > 0 ? values[0] : 0;
    }
    if (f == H5Z_FILTER_SHUFFLE) l.shuffle = true;
  }
  H5Pclose(dcpl);
  H5Dclose(d);
  return l;
}

/// The file opened read-only (the test fails when it cannot be).
inline hid_t h5Open(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << path << " cannot be opened as HDF5";
  return f;
}

/// The doubles' bits equal (NaN equal to NaN).
inline bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace skymbd::test
