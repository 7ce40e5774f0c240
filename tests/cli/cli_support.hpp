// What the tests of the built CLI share (cli_test, pattern_test, plot_test, check_test): the
// binary's path, shell quoting, reading a file whole, its lines, running skymbd with a timeout, and
// a fixture with a temporary directory of its own.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

namespace skymbd::test {

inline const std::string kCli = SKYMBD_CLI;
inline const std::string kSource = SKYMBD_SOURCE_DIR;

/// s as one word of the shell (single quotes)
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// the file's bytes ("" when it cannot be read)
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::vector<std::string> linesOf(const std::string& s) {
  std::vector<std::string> lines;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

struct Outcome {
  int code = -1;  // exit code
  bool signaled = false;
  std::string out, err;
};

/// Runs skymbd with the arguments (already quoted where needed), standard input /dev/null, its
/// standard output and error caught in dir/stdout.txt and dir/stderr.txt; env: assignments for
/// its environment ("" none). A hang ends after 120 s (signaled).
inline Outcome runCli(const std::filesystem::path& dir, const std::string& args, const std::string& env = "") {
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = "timeout 120 " + (env.empty() ? std::string() : "env " + env + " ") + quote(kCli) + " " +
                          args + " >" + quote(out.string()) + " 2>" + quote(err.string()) + " </dev/null";
  const int status = std::system(cmd.c_str());
  Outcome o;
  if (WIFEXITED(status)) {
    o.code = WEXITSTATUS(status);
    o.signaled = o.code >= 124;  // timeout (124) or the shell's 128 + signal
  } else {
    o.signaled = true;
  }
  o.out = slurp(out);
  o.err = slurp(err);
  return o;
}

/// The fixture of a suite of CLI tests: a directory of its own, skymbd_NAME_test_PID in the
/// temporary directory (made before the suite's first test, removed after its last; NAME is
/// Self::kName, public in Self), files written there, and skymbd run with its output caught there.
template <class Self>
class CliFixture : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::filesystem::temp_directory_path() /
           ("skymbd_" + std::string(Self::kName) + "_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  static std::filesystem::path path(const std::string& name) { return dir_ / name; }
  static std::string write(const std::string& name, const std::string& text) {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name).string();
  }
  // runs skymbd with the arguments (already quoted where needed): runCli in the suite's directory
  static Outcome run(const std::string& args, const std::string& env = "") { return runCli(dir_, args, env); }

  static inline std::filesystem::path dir_;
};

}  // namespace skymbd::test
