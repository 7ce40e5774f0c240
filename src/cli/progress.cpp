#include "cli/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <sys/ioctl.h>
#include <unistd.h>

namespace skymbd::cli {

namespace {

constexpr double kFirstAfter = 1.0;   // s of wall time before the line appears
constexpr double kEvery = 0.1;        // s between redraws

int terminalWidth() {
  winsize w{};
  if (ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col >= 20) return w.ws_col;
  return 80;
}

std::string duration(double s) {
  char b[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) std::snprintf(b, sizeof b, "%.0f s", std::ceil(s));
  else if (s < 3600) std::snprintf(b, sizeof b, "%d min %02d s", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  else std::snprintf(b, sizeof b, "%d h %02d min", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
  return b;
}

}  // namespace

ProgressLine::ProgressLine(double t_end, bool enabled)
    : t_end_(t_end), enabled_(enabled), start_(std::chrono::steady_clock::now()), last_(start_) {}

bool ProgressLine::stderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

std::string ProgressLine::format(double t, double t_end, long steps, double wall, int width) {
  const double f = t_end > 0 ? std::clamp(t / t_end, 0.0, 1.0) : 0.0;
  char tail[160];
  std::snprintf(tail, sizeof tail, " %3.0f%%  t %.4g / %.4g s  %ld steps  real-time %.3gx  left %s", 100 * f, t, t_end,
                steps, wall > 0 ? t / wall : 0.0, f > 0 ? duration(wall * (1 - f) / f).c_str() : "?");
  const int bar = std::min(30, width - 3 - static_cast<int>(std::char_traits<char>::length(tail)));
  std::string s;
  if (bar >= 5) {
    const int full = static_cast<int>(std::floor(f * bar));
    s += '[';
    s.append(static_cast<std::size_t>(full), '#');
    s.append(static_cast<std::size_t>(bar - full), '.');
    s += ']';
  }
  s += tail;
  if (static_cast<int>(s.size()) > width - 1) s.resize(static_cast<std::size_t>(std::max(0, width - 1)));
  return s;
}

void ProgressLine::update(double t, long steps) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(now - start_).count();
  if (wall < kFirstAfter || std::chrono::duration<double>(now - last_).count() < kEvery) return;
  last_ = now;
  const std::string line = format(t, t_end_, steps, wall, terminalWidth());
  std::fprintf(stderr, "\r%s\033[K", line.c_str());  // (ESC [ K: the rest of the line erased)
  std::fflush(stderr);
  shown_ = true;
}

void ProgressLine::clear() {
  if (!shown_) return;
  std::fputs("\r\033[K", stderr);
  std::fflush(stderr);
  shown_ = false;
}

}  // namespace skymbd::cli
