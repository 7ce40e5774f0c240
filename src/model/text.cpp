#include "model/text.hpp"

#include <algorithm>
#include <cctype>

namespace skymbd {

namespace {
// length of the valid UTF-8 sequence starting at s[i] (multi-byte), 0 when there is none
std::size_t utf8Length(const std::string& s, std::size_t i) {
  const auto c = static_cast<unsigned char>(s[i]);
  const std::size_t n = c >= 0xf0 && c <= 0xf4 ? 4 : c >= 0xe0 ? (c <= 0xef ? 3 : 0) : c >= 0xc2 ? 2 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80) return 0;
  return n;
}
}  // namespace

std::string printable(const std::string& s, std::size_t max_len, bool spaces) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (out.size() >= max_len) {
      out += "...";
      break;
    }
    if (c >= 0x80) {
      if (const std::size_t n = utf8Length(s, i)) {
        out.append(s, i, n);
        i += n - 1;
        continue;
      }
    }
    if (spaces && (c == '\n' || c == '\r' || c == '\t')) {
      out += ' ';
    } else if (c < 0x20 || c >= 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (spaces)
    while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
  return std::string(s.substr(b, e - b));
}

std::size_t editDistance(std::string_view a, std::string_view b, bool ignore_case) {
  const auto same = [ignore_case](char x, char y) {
    if (!ignore_case) return x == y;
    return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
  };
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, diag + (same(a[i - 1], b[j - 1]) ? 0 : 1)});
      diag = up;
    }
  }
  return d[b.size()];
}

std::vector<std::string> namesLike(std::string_view name, const std::vector<std::string>& names, std::size_t max) {
  struct Candidate {
    std::size_t distance, prefix, index;
  };
  std::vector<Candidate> c;
  const std::size_t limit = std::max<std::size_t>(2, name.size() / 3);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::size_t d = editDistance(name, names[k], true);
    if (d > limit) continue;
    std::size_t p = 0;
    while (p < name.size() && p < names[k].size() && name[p] == names[k][p]) ++p;
    c.push_back({d, p, k});
  }
  std::sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) {
    if (a.distance != b.distance) return a.distance < b.distance;
    if (a.prefix != b.prefix) return a.prefix > b.prefix;
    return a.index < b.index;
  });
  std::vector<std::string> like;
  for (std::size_t k = 0; k < c.size() && k < max; ++k) like.push_back(names[c[k].index]);
  return like;
}

}  // namespace skymbd
