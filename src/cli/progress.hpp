// The progress line of `skymbd run` on a terminal: after the first second of wall time, at most
// ten times a second, one line on stderr redrawn in place (simulated time, percentage, steps,
// real-time factor, time left). Nothing when stderr is not a terminal (pipes, logs, CI).
#pragma once

#include <chrono>
#include <string>

namespace skymbd::cli {

class ProgressLine {
 public:
  /// enabled: draw at all (the caller's -q, and stderr a terminal: stderrIsTerminal()).
  ProgressLine(double t_end, bool enabled);
  ~ProgressLine() { clear(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// The run is at simulated time t after steps steps: redrawn when due.
  void update(double t, long steps);
  /// Erases the line (before the summary, a warning or an error is printed).
  void clear();
  bool shown() const { return shown_; }

  /// The text of the line (without the carriage return), for a terminal of width columns.
  static std::string format(double t, double t_end, long steps, double wall_seconds, int width);
  static bool stderrIsTerminal();

 private:
  double t_end_;
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace skymbd::cli
