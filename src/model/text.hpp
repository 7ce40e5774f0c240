// User text inside a message: one printable line.
#pragma once

#include <cstddef>
#include <string>

namespace skymbd {

/// s as one printable line: control bytes and bytes that are not UTF-8 become \xNN (line
/// breaks and tabs a space when spaces is true), cut with "..." after max_len characters.
std::string printable(const std::string& s, std::size_t max_len = std::string::npos, bool spaces = false);

}  // namespace skymbd
