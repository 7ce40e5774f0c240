// `skymbd plot`: the result (CSV or HDF5) is read by output::readResult (only the columns asked for), the script and the
// data (inline datablocks, one per curve) go to gnuplot's standard input; gnuplot is started
// without a shell (posix_spawnp) and writes a temporary file next to the output, which is renamed
// to the output only when gnuplot succeeded. docs/plot.md is the user's documentation.
#include "cli/plot.hpp"

#include "output/csv_reader.hpp"
#include "output/files.hpp"
#include "output/result_reader.hpp"
#include "output/result_writer.hpp"

#include "cli/options.hpp"
#include "model/text.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace skymbd::cli {

namespace {

namespace fs = std::filesystem;

// user text inside a message: one printable line, cut when long
std::string show(const std::string& s) { return printable(s, 60, true); }

// the unit of a result column, from its name (docs/plot.md)
std::string plotUnit(const std::string& column) { return output::columnUnit(column); }

// an axis label: the columns (at most 3 named) and their unit
std::string axisLabel(const std::vector<std::string>& names, const std::string& unit) {
  std::string s;
  if (names.size() <= 3) {
    for (std::size_t k = 0; k < names.size(); ++k) s += (k ? ", " : "") + names[k];
  } else {
    s = names[0] + ", " + names[1] + ", ... (" + std::to_string(names.size()) + " columns)";
  }
  return unit.empty() ? s : s + " [" + unit + "]";
}

// a gnuplot string: single quotes, in which only a quote is special (doubled); text shown to
// the reader has its control bytes and bytes that are not UTF-8 made printable
std::string gpString(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}
std::string gpText(const std::string& s) { return gpString(printable(s, 200, true)); }

// Okabe and Ito's colour-blind safe colours (black last); after them, dashed lines
constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000"};
constexpr int kNumColours = static_cast<int>(sizeof kColours / sizeof kColours[0]);

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// removes a file when it goes out of scope, unless released
struct RemoveOnExit {
  std::string path;
  ~RemoveOnExit() {
    if (!path.empty()) ::unlink(path.c_str());
  }
};

struct Fd {
  int fd = -1;
  ~Fd() { close(); }
  void close() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

// SIGPIPE ignored while it lives (gnuplot may exit before it has read the whole script)
struct IgnoreSigpipe {
  struct sigaction old {};
  IgnoreSigpipe() {
    struct sigaction ign {};
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    ::sigaction(SIGPIPE, &ign, &old);
  }
  ~IgnoreSigpipe() { ::sigaction(SIGPIPE, &old, nullptr); }
  IgnoreSigpipe(const IgnoreSigpipe&) = delete;
  IgnoreSigpipe& operator=(const IgnoreSigpipe&) = delete;
};

// the line of gnuplot's standard error that says what went wrong: its first error (not a
// warning) or else its first line, trimmed
std::string gnuplotMessage(const std::string& err) {
  std::string first, error;
  std::size_t b = 0;
  while (b < err.size()) {
    std::size_t e = err.find('\n', b);
    if (e == std::string::npos) e = err.size();
    const std::string l = trim(err.substr(b, e - b));
    b = e + 1;
    if (l.empty() || l == "^") continue;
    if (first.empty()) first = l;
    if (error.empty() && l.find("warning") == std::string::npos && l.find("line ") != std::string::npos) error = l;
  }
  return error.empty() ? first : error;
}

// runs `gnuplot -d` (no initialisation files) with script on its standard input; throws
// std::runtime_error when it cannot be started or does not exit with 0
void runGnuplot(const std::string& script) {
  int in[2], err[2];
  if (::pipe2(in, O_CLOEXEC) != 0) throw std::runtime_error(std::string("cannot start gnuplot: ") + std::strerror(errno));
  Fd in_r{in[0]}, in_w{in[1]};
  if (::pipe2(err, O_CLOEXEC) != 0) throw std::runtime_error(std::string("cannot start gnuplot: ") + std::strerror(errno));
  Fd err_r{err[0]}, err_w{err[1]};

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in_r.fd, 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, err_w.fd, 2);
  char arg0[] = "gnuplot", arg1[] = "-d";
  char* argv[] = {arg0, arg1, nullptr};
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, "gnuplot", &fa, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc == ENOENT) throw std::runtime_error("gnuplot not found: install the Debian package gnuplot-nox");
  if (rc != 0) throw std::runtime_error(std::string("cannot start gnuplot: ") + std::strerror(rc));
  in_r.close();
  err_w.close();

  // write the script and read gnuplot's messages at once (either pipe may fill)
  const IgnoreSigpipe ignore;
  ::fcntl(in_w.fd, F_SETFL, ::fcntl(in_w.fd, F_GETFL) | O_NONBLOCK);
  std::string messages;
  std::size_t sent = 0;
  if (script.empty()) in_w.close();
  while (in_w.fd >= 0 || err_r.fd >= 0) {
    pollfd p[2];
    int n = 0;
    if (in_w.fd >= 0) p[n++] = {in_w.fd, POLLOUT, 0};
    if (err_r.fd >= 0) p[n++] = {err_r.fd, POLLIN, 0};
    if (::poll(p, static_cast<nfds_t>(n), -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < n; ++k) {
      if (p[k].revents == 0) continue;
      if (p[k].fd == in_w.fd) {
        const ssize_t w = ::write(in_w.fd, script.data() + sent, script.size() - sent);
        if (w > 0) sent += static_cast<std::size_t>(w);
        if ((w < 0 && errno != EAGAIN && errno != EINTR) || sent == script.size()) in_w.close();  // EPIPE: it stopped
      } else {
        char buf[4096];
        const ssize_t r = ::read(err_r.fd, buf, sizeof buf);
        if (r > 0 && messages.size() < (1u << 16)) messages.append(buf, static_cast<std::size_t>(r));
        if (r == 0 || (r < 0 && errno != EAGAIN && errno != EINTR)) err_r.close();
      }
    }
  }
  in_w.close();
  err_r.close();
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(std::string("gnuplot: waitpid: ") + std::strerror(errno));
  const std::string said = gnuplotMessage(messages);
  if (WIFSIGNALED(status))
    throw std::runtime_error("gnuplot was killed by signal " + std::to_string(WTERMSIG(status)) +
                             (said.empty() ? "" : ": " + said));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("gnuplot failed (exit status " + std::to_string(WEXITSTATUS(status)) + ")" +
                             (said.empty() ? "" : ": " + said));
}

}  // namespace

int cmdPlot(const PlotArgs& a) {
  // the output: .png or .svg, not the CSV, not a directory
  std::string ext = fs::path(a.out).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".png" && ext != ".svg")
    throw std::invalid_argument("-o " + show(a.out) + ": the image must be a .png or an .svg file" +
                                (ext.empty() ? std::string() : " (not " + show(ext) + ")"));
  std::error_code ec;
  if (fs::equivalent(a.csv, a.out, ec))
    throw std::invalid_argument(a.out + ": the output would overwrite the result file; give another -o");
  if (fs::is_directory(a.out, ec)) throw std::invalid_argument(a.out + ": cannot write the image: it is a directory");

  // the columns: x, then each curve (a column named twice is drawn once)
  std::vector<std::string> ys;
  for (const std::string& y : a.y) {
    if (y.empty()) throw std::invalid_argument("--y: an empty column name (two commas, or a comma at an end)");
    if (std::find(ys.begin(), ys.end(), y) == ys.end()) ys.push_back(y);
  }
  if (ys.empty()) throw std::invalid_argument("--y: no column to plot");
  if (a.x.empty()) throw std::invalid_argument("--x: an empty column name");
  std::vector<std::string> names{a.x};
  names.insert(names.end(), ys.begin(), ys.end());
  output::ReadOptions read;
  read.columns = names;
  read.non_finite_as_gap = true;  // nan and inf cells: gaps in the curve
  const output::ResultTable table = output::readResult(a.csv, read);
  if (table.rows() == 0) throw std::invalid_argument(table.header() + (table.hdf5 ? ": no data rows" : ": no data rows after the header"));
  const int nrows = table.rows();
  const auto column = [&](const std::string& n) -> const std::vector<double>& {
    return table.columns[static_cast<std::size_t>(table.find(n))];
  };
  const std::vector<double>& x = column(a.x);

  // the curves: finite points in runs (a blank line between runs: a gap); the first unit on y1,
  // the others on y2
  const std::string unit1 = plotUnit(ys[0]);
  std::vector<std::string> on_y1, y2_units;
  std::vector<std::vector<std::string>> on_y2;  // per unit of y2_units
  std::string data, plot;
  for (std::size_t c = 0; c < ys.size(); ++c) {
    const std::vector<double>& y = column(ys[c]);
    std::string block = "$c" + std::to_string(c + 1) + " << EOD\n", lone;
    const auto finite_at = [&](int r) {
      return r >= 0 && r < nrows && std::isfinite(x[static_cast<std::size_t>(r)]) &&
             std::isfinite(y[static_cast<std::size_t>(r)]);
    };
    int points = 0;
    bool gap = false;
    for (int r = 0; r < nrows; ++r) {
      if (!finite_at(r)) {
        gap = points > 0;
        continue;
      }
      const std::string point = number(x[static_cast<std::size_t>(r)]) + " " + number(y[static_cast<std::size_t>(r)]) + "\n";
      if (gap) block += "\n";
      gap = false;
      block += point;
      if (!finite_at(r - 1) && !finite_at(r + 1)) lone += point;  // a line of no length: drawn as a dot
      ++points;
    }
    if (points == 0) {
      const auto finite = [](const std::vector<double>& v) {
        return std::any_of(v.begin(), v.end(), [](double e) { return std::isfinite(e); });
      };
      const std::string rows = std::to_string(nrows) + (nrows == 1 ? " row" : " rows");
      const std::string why = !finite(y)   ? "column '" + show(ys[c]) + "' has no finite value in its " + rows
                              : !finite(x) ? "column '" + show(a.x) + "' has no finite value in its " + rows
                                           : "no row where both '" + show(a.x) + "' and '" + show(ys[c]) +
                                                 "' are finite (" + rows + ")";
      throw std::invalid_argument(table.header() + ": " + why + ": nothing to draw");
    }
    data += block + "EOD\n";
    if (!lone.empty()) data += "$p" + std::to_string(c + 1) + " << EOD\n" + lone + "EOD\n";
    const std::string unit = plotUnit(ys[c]);
    bool y2 = unit != unit1;
    if (!y2) {
      on_y1.push_back(ys[c]);
    } else {
      const auto u = std::find(y2_units.begin(), y2_units.end(), unit);
      if (u == y2_units.end()) {
        y2_units.push_back(unit);
        on_y2.push_back({ys[c]});
      } else {
        on_y2[static_cast<std::size_t>(u - y2_units.begin())].push_back(ys[c]);
      }
    }
    const int k = static_cast<int>(c);
    plot += std::string(c ? ", \\\n     " : "plot ") + "$c" + std::to_string(c + 1) + " using 1:2 with lines axes " +
            (y2 ? "x1y2" : "x1y1") + " lw 2 dt " + std::to_string(1 + k / kNumColours) + " lc rgb '" +
            kColours[k % kNumColours] + "' title " + gpText(ys[c]);
    if (!lone.empty())
      plot += std::string(", \\\n     ") + "$p" + std::to_string(c + 1) + " using 1:2 with points axes " +
              (y2 ? "x1y2" : "x1y1") + " pt 7 ps 0.6 lc rgb '" + kColours[k % kNumColours] + "' notitle";
  }
  std::string y2_label;
  for (std::size_t u = 0; u < y2_units.size(); ++u) y2_label += (u ? "; " : "") + axisLabel(on_y2[u], y2_units[u]);

  // the temporary image next to the output, renamed to it when gnuplot has succeeded
  const fs::path out(a.out);
  const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::string tmpl = (dir / ("." + out.filename().string() + ".partial-XXXXXX")).string();
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw std::invalid_argument(a.out + ": cannot write the image: " + std::strerror(errno));
  RemoveOnExit tmp{std::string(name.data())};
  const mode_t mask = ::umask(0);  // the image gets the permissions of a file made by fopen
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);
  if (std::any_of(tmp.path.begin(), tmp.path.end(), [](char c) { return c == '\n' || c == '\r' || c == '\0'; }))
    throw std::invalid_argument(show(a.out) + ": a line break in the path, which gnuplot cannot take");

  const bool png = ext == ".png";
  const double scale = std::clamp(std::min(a.width / 800.0, a.height / 500.0), 0.7, 4.0);
  const int font = static_cast<int>(std::lround((png ? 11.0 : 12.0) * scale));
  std::string s;
  s += "set encoding utf8\n";
  s += std::string("set terminal ") + (png ? "pngcairo" : "svg") + " size " + std::to_string(a.width) + "," +
       std::to_string(a.height) + " noenhanced font 'sans-serif," + std::to_string(font) +
       "' background rgb 'white'" + (png ? "" : " standalone") + "\n";
  s += "set output " + gpString(tmp.path) + "\n";
  s += "set termoption noenhanced\n";
  s += "set title " + gpText(a.title.empty() ? fs::path(a.csv).filename().string() : a.title) + " noenhanced\n";
  s += "set xlabel " + gpText(axisLabel({a.x}, plotUnit(a.x))) + " noenhanced\n";
  s += "set ylabel " + gpText(axisLabel(on_y1, unit1)) + " noenhanced\n";
  if (!y2_label.empty()) {
    s += "set y2label " + gpText(y2_label) + " noenhanced\n";
    s += "set ytics nomirror\nset y2tics\nset autoscale y2\n";
  }
  s += "set border lw 1 lc rgb '#000000'\n";
  s += "set tics scale 0.75\n";
  s += "set style line 100 lc rgb '#d0d0d0' lw 1 dt 1\n";
  s += "set grid xtics ytics back ls 100, ls 100\n";
  s += "set key outside below center horizontal noenhanced samplen 3 spacing 1.2\n";
  s += "set autoscale xfix\n";
  s += "set offsets 0, 0, 0, 0\n";
  s += data;
  s += plot + "\n";
  s += "unset output\n";

  runGnuplot(s);
  std::error_code size_ec;
  if (fs::file_size(tmp.path, size_ec) == 0 || size_ec) throw std::runtime_error("gnuplot wrote no image");
  try {
    output::moveIntoPlace(tmp.path, a.out, "the image");  // (a device such as /dev/full is written into, not replaced)
  } catch (const std::runtime_error& e) {
    tmp.path.clear();
    throw std::invalid_argument(e.what());
  }
  tmp.path.clear();
  std::printf("wrote %s (%zu %s, %d %s)\n", a.out.c_str(), ys.size(), ys.size() == 1 ? "curve" : "curves", nrows,
              nrows == 1 ? "point" : "points");
  return 0;
}

}  // namespace skymbd::cli
