#include "model/text.hpp"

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

}  // namespace skymbd
