#include "output/hdf5_support.hpp"

#include <mutex>

namespace skymbd::output::h5 {

void quiet() {
  static std::once_flag once;
  std::call_once(once, [] {
    H5open();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  });
}

namespace {
herr_t collect(unsigned, const H5E_error2_t* e, void* data) {
  auto& out = *static_cast<std::vector<std::string>*>(data);
  if (e && e->desc && *e->desc) out.emplace_back(e->desc);
  return 0;
}
}  // namespace

std::string lastError() {
  std::vector<std::string> msgs;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect, &msgs);
  H5Eclear2(H5E_DEFAULT);
  // innermost first: the cause ("truncated file: eof = ...") before what failed of it
  std::string s;
  for (auto it = msgs.rbegin(); it != msgs.rend(); ++it) {
    if (!s.empty()) {
      if (s.find(*it) != std::string::npos) continue;
      s += "; ";
    }
    s += *it;
    if (s.size() > 300) break;
  }
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return s.empty() ? std::string("HDF5 error") : s;
}

void Handle::reset() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    case H5I_GENPROP_LST: H5Pclose(id_); break;
    default: break;
  }
  id_ = -1;
}

namespace {
Handle stringType() {
  Handle type(H5Tcopy(H5T_C_S1));
  if (type && (H5Tset_size(type.get(), H5T_VARIABLE) < 0 || H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0)) return {};
  return type;
}

bool writeAttribute(hid_t obj, const std::string& name, hid_t space, const std::vector<const char*>& p) {
  if (H5Aexists(obj, name.c_str()) > 0 && H5Adelete(obj, name.c_str()) < 0) return false;
  Handle type = stringType();
  if (!type) return false;
  Handle attr(H5Acreate2(obj, name.c_str(), type.get(), space, H5P_DEFAULT, H5P_DEFAULT));
  return attr && H5Awrite(attr.get(), type.get(), p.data()) >= 0;
}
}  // namespace

bool writeStringAttribute(hid_t obj, const std::string& name, const std::string& value) {
  Handle space(H5Screate(H5S_SCALAR));
  return space && writeAttribute(obj, name, space.get(), {value.c_str()});
}

bool writeStringsAttribute(hid_t obj, const std::string& name, const std::vector<std::string>& values) {
  const hsize_t n = values.size();
  Handle space(n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_NULL));
  if (!space) return false;
  std::vector<const char*> p;
  p.reserve(values.size());
  for (const std::string& v : values) p.push_back(v.c_str());
  if (n == 0) {
    if (H5Aexists(obj, name.c_str()) > 0 && H5Adelete(obj, name.c_str()) < 0) return false;
    Handle type = stringType();
    return type && Handle(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT));
  }
  return writeAttribute(obj, name, space.get(), p);
}

bool readStringsAttribute(hid_t obj, const std::string& name, std::vector<std::string>& values, std::string& why) {
  values.clear();
  const htri_t has = H5Aexists(obj, name.c_str());
  if (has <= 0) {
    why = has < 0 ? lastError() : "no attribute '" + name + "'";
    return false;
  }
  Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  Handle type(attr ? H5Aget_type(attr.get()) : -1);
  Handle space(attr ? H5Aget_space(attr.get()) : -1);
  if (!attr || !type || !space) {
    why = lastError();
    return false;
  }
  if (H5Tget_class(type.get()) != H5T_STRING) {
    why = "attribute '" + name + "' is not text";
    return false;
  }
  const H5S_class_t cls = H5Sget_simple_extent_type(space.get());
  if (cls == H5S_NULL) return true;
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0 || (cls == H5S_SIMPLE && H5Sget_simple_extent_ndims(space.get()) != 1) || n > (hssize_t(1) << 26)) {
    why = "attribute '" + name + "' is not a list of strings";
    return false;
  }
  const std::size_t count = static_cast<std::size_t>(n);
  const htri_t variable = H5Tis_variable_str(type.get());
  if (variable < 0) {
    why = lastError();
    return false;
  }
  if (variable) {
    Handle mem = stringType();
    std::vector<char*> p(count, nullptr);
    if (!mem || H5Aread(attr.get(), mem.get(), p.data()) < 0) {
      why = lastError();
      return false;
    }
    for (char* s : p) values.emplace_back(s ? s : "");
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, p.data());
    return true;
  }
  const std::size_t size = H5Tget_size(type.get());
  if (size == 0 || size > (std::size_t(1) << 20) || count * size > (std::size_t(1) << 28)) {
    why = "attribute '" + name + "' has strings of an unusable size";
    return false;
  }
  std::vector<char> buf(count * size);
  Handle mem(H5Tcopy(type.get()));
  if (!mem || H5Aread(attr.get(), mem.get(), buf.data()) < 0) {
    why = lastError();
    return false;
  }
  for (std::size_t k = 0; k < count; ++k) {
    const char* s = buf.data() + k * size;
    std::size_t len = 0;
    while (len < size && s[len] != '\0') ++len;
    values.emplace_back(s, len);
  }
  return true;
}

}  // namespace skymbd::output::h5
