// libFuzzer target: the bytes as a model file (io::readModelString), then, when the reader
// accepts them, the writer's round trip, the System, one evaluation and, for small models, the
// initial assembly (fuzz/entry_points.hpp). A Finding aborts with its message; an exception the
// CLI would not report as bad input escapes (std::terminate: the stack names where it was thrown).
#include "fuzz/entry_points.hpp"

#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    skymbd::fuzz::checkModelText(text);
  } catch (const skymbd::fuzz::Finding& f) {
    std::fprintf(stderr, "FINDING (model reader): %s\n", f.what());
    std::abort();
  }
  return 0;
}
