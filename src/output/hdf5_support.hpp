// What the HDF5 writer and reader share (internal to skymbd_output, not installed): the library
// quiet (no error stack printed on stderr: each failure becomes one line of a message), the
// innermost message of the error stack, handles closed by scope, string attributes.
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

namespace skymbd::output::h5 {

/// Turns off HDF5's printing of its error stack (once; every use of the library calls it first).
void quiet();

/// The error stack's messages, innermost first, as one line ("" when the stack is empty); the
/// stack is cleared.
std::string lastError();

/// A handle closed when it goes out of scope (by the close function of its kind).
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  void reset();
  hid_t release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  hid_t id_ = -1;
};

/// Writes (replacing) attribute name of obj: a string, or a one-dimensional array of strings
/// (variable length, UTF-8). False when HDF5 refused (lastError() says why).
bool writeStringAttribute(hid_t obj, const std::string& name, const std::string& value);
bool writeStringsAttribute(hid_t obj, const std::string& name, const std::vector<std::string>& values);

/// Reads attribute name of obj as strings (a scalar string: one; variable or fixed length).
/// False when there is none or it is not strings; why then says which.
bool readStringsAttribute(hid_t obj, const std::string& name, std::vector<std::string>& values, std::string& why);

}  // namespace skymbd::output::h5
