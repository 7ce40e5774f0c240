// User text inside a message: one printable line.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace skymbd {

/// s as one printable line: control bytes and bytes that are not UTF-8 become \xNN (line
/// breaks and tabs a space when spaces is true), cut with "..." after max_len characters.
std::string printable(const std::string& s, std::size_t max_len = std::string::npos, bool spaces = false);

/// s without the spaces and tabs at its ends.
std::string trim(std::string_view s);

/// Levenshtein distance between a and b (insertions, deletions and substitutions of bytes), letters
/// compared without case when ignore_case is true.
std::size_t editDistance(std::string_view a, std::string_view b, bool ignore_case = false);

/// The names like name, for "did you mean" and "columns like it": those at an edit distance (case
/// ignored) of at most max(2, name.size() / 3), the closest first, then the longest common start,
/// then in the order given; at most max of them.
std::vector<std::string> namesLike(std::string_view name, const std::vector<std::string>& names, std::size_t max);

}  // namespace skymbd
