#include "output/csv_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace skymbd::output {

namespace {

[[noreturn]] void fail(const std::string& path, long line, const std::string& what) {
  throw std::invalid_argument(path + ":" + std::to_string(line) + ": " + what);
}

// the fields of one CSV line (RFC 4180: quoted fields, doubled quotes inside)
bool splitLine(const std::string& s, std::vector<std::string>& out) {
  out.clear();
  std::string f;
  bool quoted = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quoted) {
      if (c == '"' && i + 1 < s.size() && s[i + 1] == '"') f += '"', ++i;
      else if (c == '"') quoted = false;
      else f += c;
    } else if (c == '"' && f.empty()) {
      quoted = true;
    } else if (c == ',') {
      out.push_back(f);
      f.clear();
    } else {
      f += c;
    }
  }
  out.push_back(f);
  return !quoted;
}

// edit distance, to name the columns like a missing one
std::size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

}  // namespace

int ResultTable::find(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

int ResultTable::require(const std::string& name) const {
  const int c = find(name);
  if (c >= 0) return c;
  std::vector<std::pair<std::size_t, std::string>> near;
  for (const std::string& n : names) near.emplace_back(distance(name, n), n);
  std::stable_sort(near.begin(), near.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string like;
  for (std::size_t k = 0; k < near.size() && k < 3 && near[k].first <= std::max<std::size_t>(2, name.size() / 3); ++k)
    like += (like.empty() ? "" : ", ") + near[k].second;
  throw std::invalid_argument(path + ": no column '" + name + "'" +
                              (like.empty() ? " (the columns: t, then <body>.x, .y, .phi, ... per body)"
                                            : " (columns like it: " + like + ")"));
}

ResultTable readResultCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the result file: " + std::strerror(errno));
  ResultTable t;
  t.path = path;
  std::string line;
  long n = 0;
  std::vector<std::string> cells;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      if (line.empty()) fail(path, 1, "empty header: not a result file (skymbd run -o writes one)");
      if (!splitLine(line, t.names)) fail(path, 1, "a quoted column name is not closed");
      for (std::size_t c = 0; c < t.names.size(); ++c)
        if (t.names[c].empty()) fail(path, 1, "column " + std::to_string(c + 1) + " has no name");
      t.columns.assign(t.names.size(), {});
      continue;
    }
    if (line.empty()) continue;  // a blank line (at the end, say)
    splitLine(line, cells);
    if (cells.size() != t.names.size())
      fail(path, n, std::to_string(cells.size()) + " cells where the header has " + std::to_string(t.names.size()) +
                        " (a row cut short, or not this file's)");
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string& s = cells[c];
      double v = std::numeric_limits<double>::quiet_NaN();
      if (!s.empty()) {
        const char* b = s.data();
        const char* e = b + s.size();
        if (*b == '+') ++b;
        const auto r = std::from_chars(b, e, v);
        if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
          fail(path, n, "column '" + t.names[c] + "': '" + s.substr(0, 40) + "' is not a finite number");
      }
      t.columns[c].push_back(v);
    }
  }
  if (n == 0) fail(path, 1, "the file is empty: not a result file (skymbd run -o writes one)");
  return t;
}

}  // namespace skymbd::output
