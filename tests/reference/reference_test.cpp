// `skymbd run` at tolerance 1e-10 against the independent reference trajectories of
// tests/reference/data (chain6, chain7, chain16, fourbar; see its README.md), both solvers,
// checked by the reference's own comparison script (scripts/compare_reference.py): 1e-7 in
// positions, angles, velocities, 1e-5 in accelerations, over each reference's usable window.
// The default integrator (rkf45, paper norm) on every model and solver; the other adaptive
// integrators with the proposed solver on the smaller models.
//
// The rms norm holds the local error of each step to rtol, with no per-unit-step scaling: its
// global error over the 5 s runs is 10^2-10^4 rtol (dopri5 at rtol 1e-10: velocities 2.9e-8 on
// chain7, 4.8e-8 on fourbar, a margin of 2 only), so the rms cases run at 1e-11. Measured maximum
// errors (pos, vel, acc) and margins to the comparison's tolerances:
//   chain6  dopri5 rms 1e-11   6.4e-12, 7.6e-10, 1.7e-8
//   chain7  dopri5 rms 1e-11   1.2e-10, 2.8e-9, 6.3e-8   (angles 3.6e-10)
//   fourbar dopri5 rms 1e-11   7.0e-10, 4.4e-9, 2.7e-8   (angles 1.0e-9)
//   chain7  dopri5 paper 1e-10 9.0e-13, 2.0e-11, 5.4e-10
//   chain7  bs32 rms 1e-11     5.6e-10, 1.4e-8, 3.1e-7
//   fourbar bs32 rms 1e-11     8.8e-10, 5.5e-9, 5.0e-8
//   chain7  rkf45 rms 1e-11    3.4e-10, 8.9e-9, 1.7e-7
// (rkf45 with the rms norm on fourbar fails at 1e-11: velocities 1.0e-7; its 5th-order solution's
// error constant is larger than dopri5's.) A run 10^4 times looser (dopri5 rms at 1e-7) fails
// every class on chain7 and fourbar (LooseToleranceFails below): the comparison sees an integrator
// that is off by far less than a broken one would be.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct Case {
  const char* name;
  const char* solver;
  const char* integrator = "rkf45";
  const char* norm = "paper";
  const char* tol = "1e-10";
};
bool isDefault(const Case& c) { return std::string(c.integrator) == "rkf45" && std::string(c.norm) == "paper"; }
// the default integrator's cases keep their names: chain6_proposed
std::string caseName(const Case& c) {
  std::string n = std::string(c.name) + "_" + c.solver;
  if (!isDefault(c)) n += std::string("_") + c.integrator + "_" + c.norm;
  return n;
}
void PrintTo(const Case& c, std::ostream* os) { *os << caseName(c) << " tol " << c.tol; }

std::string run(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) {
    status = -1;
    return out;
  }
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int st = pclose(p);
  status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

// Runs the CLI on the case's model and compares with the reference: the comparison's exit status
// and output (empty with a failure recorded when the run itself fails)
std::string compareRun(const Case& c, int& cmp_status) {
  const fs::path ref = fs::path(SKYMBD_REFERENCE_DIR);
  const fs::path compare = fs::path(SKYMBD_SOURCE_DIR) / "scripts" / "compare_reference.py";
  cmp_status = -1;
  EXPECT_TRUE(fs::exists(ref / (std::string(c.name) + ".csv"))) << "missing " << ref;
  EXPECT_TRUE(fs::exists(ref / (std::string(c.name) + ".meta.json"))) << "missing " << ref;
  EXPECT_TRUE(fs::exists(compare)) << "missing " << compare;
  if (::testing::Test::HasFailure()) return {};
  // one folder per process: other build trees' runs of this test may write the same names at the same time
  const fs::path dir = fs::temp_directory_path() / ("skymbd_reference_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string stem = caseName(c) + "_" + c.tol;
  const fs::path model = dir / (stem + ".yaml"), out = dir / (stem + ".csv");
  int st = 0;
  const std::string cli = SKYMBD_CLI;
  // the model file: the canonical examples, chain6 and chain16 generated
  std::string model_path;
  if (std::string(c.name) == "chain7" || std::string(c.name) == "fourbar") {
    model_path = std::string(SKYMBD_SOURCE_DIR) + "/examples/" + c.name + ".yaml";
  } else {
    const std::string n = std::string(c.name).substr(5);
    run(cli + " gen chain " + n + " > " + model.string(), st);
    EXPECT_EQ(st, 0);
    if (st != 0) return {};
    model_path = model.string();
  }
  const std::string log = run(cli + " run " + model_path + " -o " + out.string() + " --solver " + c.solver +
                                  " --integrator " + c.integrator + " --error-norm " + c.norm + " --tol " + c.tol +
                                  " --nr-tol 1e-10",
                              st);
  EXPECT_EQ(st, 0) << log;
  if (st != 0) return {};
  return run("/usr/bin/python3 " + compare.string() + " " + out.string() + " " +
                 (ref / (std::string(c.name) + ".csv")).string() + " --tol 1e-7 --tol-acc 1e-5",
             cmp_status);
}

std::string summary(const std::string& cmp) {
  const std::size_t at = cmp.rfind("max_err");
  return at == std::string::npos ? cmp : cmp.substr(at);
}

class Reference : public ::testing::TestWithParam<Case> {};

TEST_P(Reference, MatchesTheReferenceTrajectory) {
  const Case c = GetParam();
  int st = 0;
  const std::string cmp = compareRun(c, st);
  if (HasFailure()) return;
  EXPECT_EQ(st, 0) << cmp;
  EXPECT_NE(cmp.find(" PASS"), std::string::npos) << cmp;
  std::printf("%s tol %s: %s", caseName(c).c_str(), c.tol, summary(cmp).c_str());
}

// The comparison is sharp enough to see an integrator far less wrong than a broken one: dopri5
// with the rms norm at 1e-7 (measured: chain7 pos 1.8e-6, vel 4.0e-5, acc 1.1e-3; fourbar pos
// 1.6e-5, vel 1.0e-4, acc 6.3e-4) fails.
TEST(ReferenceComparison, LooseToleranceFails) {
  for (const char* name : {"chain7", "fourbar"}) {
    const Case c{name, "proposed", "dopri5", "rms", "1e-7"};
    int st = 0;
    const std::string cmp = compareRun(c, st);
    if (HasFailure()) return;
    EXPECT_EQ(st, 1) << cmp;
    EXPECT_NE(cmp.find(" FAIL"), std::string::npos) << cmp;
    std::printf("%s tol %s: %s", caseName(c).c_str(), c.tol, summary(cmp).c_str());
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, Reference,
                         ::testing::Values(Case{"chain6", "proposed"}, Case{"chain6", "conventional"},
                                           Case{"chain7", "proposed"}, Case{"chain7", "conventional"},
                                           Case{"chain16", "proposed"}, Case{"chain16", "conventional"},
                                           Case{"fourbar", "proposed"}, Case{"fourbar", "conventional"},
                                           Case{"chain6", "proposed", "dopri5", "rms", "1e-11"},
                                           Case{"chain7", "proposed", "dopri5", "rms", "1e-11"},
                                           Case{"fourbar", "proposed", "dopri5", "rms", "1e-11"},
                                           Case{"chain7", "proposed", "dopri5", "paper", "1e-10"},
                                           Case{"chain7", "proposed", "tsit5", "rms", "1e-11"},
                                           Case{"fourbar", "proposed", "tsit5", "rms", "1e-11"},
                                           Case{"chain7", "proposed", "bs32", "rms", "1e-11"},
                                           Case{"fourbar", "proposed", "bs32", "rms", "1e-11"},
                                           Case{"chain7", "proposed", "rkf45", "rms", "1e-11"},
                                           // CVODE's BDF: measured on chain7 pos 2.0e-9, vel 3.4e-8, acc 1.0e-6
                                           // (10 239 evaluations, 0.11 s). Not fourbar: at rms 1e-12 its
                                           // velocities are 1.3e-7 off (BDF's error per tolerance is large
                                           // there); genalpha (second order) is 6.5e-6 off on chain7 at 1e-12
                                           Case{"chain7", "proposed", "bdf", "rms", "1e-11"}),
                         [](const auto& info) { return caseName(info.param); });

}  // namespace
