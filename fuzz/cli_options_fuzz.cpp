// libFuzzer target: the bytes as command-line words (split on NUL, else on line breaks) given to
// the CLI's option parser (cli::parseCommandLine, src/cli/options.hpp), which runs nothing. The
// invariants: fuzz/entry_points.hpp (checkCommandLine). A Finding aborts with its message.
#include "fuzz/entry_points.hpp"

#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    skymbd::fuzz::checkCommandLine(bytes);
  } catch (const skymbd::fuzz::Finding& f) {
    std::fprintf(stderr, "FINDING (cli options): %s\n", f.what());
    std::abort();
  }
  return 0;
}
