#include "output/csv_reader.hpp"

#include "model/text.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace skymbd::output {

namespace {

[[noreturn]] void fail(const std::string& path, long line, const std::string& what) {
  throw std::invalid_argument(path + ":" + std::to_string(line) + ": " + what);
}

// user text inside a message: one printable line, cut when long
std::string show(const std::string& s) { return printable(s, 60, true); }

// one CSV line split into its cells (RFC 4180: a quoted cell may hold commas and doubled
// quotes; spaces around an unquoted cell are dropped); false when a quote is not closed on the line
bool splitCsv(const std::string& line, std::vector<std::string>& cells) {
  cells.clear();
  std::string cell;
  std::size_t i = 0;
  for (;;) {
    cell.clear();
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i < line.size() && line[i] == '"') {
      ++i;
      for (;;) {
        if (i >= line.size()) return false;
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            cell += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        cell += line[i++];
      }
      while (i < line.size() && line[i] != ',') cell += line[i++];  // text after the quote
      cells.push_back(cell);
    } else {
      const std::size_t end = std::min(line.find(',', i), line.size());
      cells.push_back(trim(line.substr(i, end - i)));
      i = end;
    }
    if (i >= line.size()) return true;
    ++i;  // the comma
  }
}

// a cell as a number (a leading + allowed; nan and inf as from_chars reads them); false when it is not one
bool parseNumber(const std::string& s, double& v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}

}  // namespace

int ResultTable::find(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

int ResultTable::require(const std::string& name) const {
  const int c = find(name);
  if (c >= 0) return c;
  std::string s;
  const std::vector<std::string> like = namesLike(name, names, 3);
  if (!like.empty()) {
    for (std::size_t k = 0; k < like.size(); ++k) s += (k ? ", " : "") + show(like[k]);
    s = "(columns like it: " + s + ")";
  } else {
    for (std::size_t k = 0; k < std::min<std::size_t>(names.size(), 6); ++k) s += (k ? ", " : "") + show(names[k]);
    if (names.size() > 6) s += ", ... " + std::to_string(names.size()) + " in all";
    s = "(its columns: " + s + ")";
  }
  throw std::invalid_argument(header() + ": no column '" + show(name) + "' " + s);
}

ResultTable readResultCsv(const std::string& path, const ReadOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw std::invalid_argument(path + ": cannot read the result file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot read the result file: " + std::strerror(errno));
  ResultTable t;
  t.path = path;
  std::string line;
  if (!std::getline(in, line)) fail(path, 1, "the file is empty: no header row (skymbd run -o writes one)");
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte order mark
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (trim(line).empty()) fail(path, 1, "the first line is empty: no header row (skymbd run -o writes one)");
  if (!splitCsv(line, t.names)) fail(path, 1, "a quoted column name is not closed");
  for (std::size_t c = 0; c < t.names.size(); ++c)
    if (t.names[c].empty()) fail(path, 1, "column " + std::to_string(c + 1) + " has no name");

  // the columns read: those asked for, or all
  std::vector<std::size_t> read;
  if (options.columns.empty()) {
    for (std::size_t c = 0; c < t.names.size(); ++c) read.push_back(c);
  } else {
    for (const std::string& n : options.columns) read.push_back(static_cast<std::size_t>(t.require(n)));
    std::sort(read.begin(), read.end());
    read.erase(std::unique(read.begin(), read.end()), read.end());
  }
  t.columns.assign(t.names.size(), {});

  std::vector<std::string> cells;
  long n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;  // a blank line (at the end, say)
    if (!splitCsv(line, cells)) fail(path, n, "a quoted cell is not closed");
    if (cells.size() != t.names.size())
      fail(path, n, std::to_string(cells.size()) + (cells.size() == 1 ? " cell" : " cells") + ", the header has " +
                        std::to_string(t.names.size()));
    for (const std::size_t c : read) {
      const std::string& s = cells[c];
      double v = std::numeric_limits<double>::quiet_NaN();
      if (!s.empty()) {
        if (!parseNumber(s, v))
          fail(path, n, "column '" + show(t.names[c]) + "': '" + show(s) + "' is not " +
                            (options.non_finite_as_gap ? "a number" : "a finite number"));
        if (!std::isfinite(v)) {
          if (!options.non_finite_as_gap)
            fail(path, n, "column '" + show(t.names[c]) + "': '" + show(s) + "' is not a finite number");
          v = std::numeric_limits<double>::quiet_NaN();
        }
      }
      t.columns[c].push_back(v);
    }
    ++t.row_count;
  }
  if (in.bad()) throw std::invalid_argument(path + ": read error after line " + std::to_string(n));
  return t;
}

}  // namespace skymbd::output
