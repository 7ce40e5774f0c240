// `skymbd run` at tolerance 1e-10 against the independent reference trajectories of
// tests/reference/data (chain6, chain7, chain16, fourbar; see its README.md), both solvers,
// checked by the reference's own comparison script (scripts/compare_reference.py): 1e-7 in
// positions, angles, velocities, 1e-5 in accelerations, over each reference's usable window.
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
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name << "/" << c.solver; }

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

class Reference : public ::testing::TestWithParam<Case> {};

TEST_P(Reference, MatchesTheReferenceTrajectory) {
  const Case c = GetParam();
  const fs::path ref = fs::path(SKYMBD_REFERENCE_DIR);
  const fs::path compare = fs::path(SKYMBD_SOURCE_DIR) / "scripts" / "compare_reference.py";
  ASSERT_TRUE(fs::exists(ref / (std::string(c.name) + ".csv"))) << "missing " << ref;
  ASSERT_TRUE(fs::exists(ref / (std::string(c.name) + ".meta.json"))) << "missing " << ref;
  ASSERT_TRUE(fs::exists(compare)) << "missing " << compare;
  // one folder per process: other build trees' runs of this test may write the same names at the same time
  const fs::path dir = fs::temp_directory_path() / ("skymbd_reference_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string stem = std::string(c.name) + "_" + c.solver;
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
    ASSERT_EQ(st, 0);
    model_path = model.string();
  }
  const std::string log = run(cli + " run " + model_path + " -o " + out.string() + " --solver " + c.solver +
                                  " --tol 1e-10 --nr-tol 1e-10",
                              st);
  ASSERT_EQ(st, 0) << log;
  const std::string cmp = run("/usr/bin/python3 " + compare.string() + " " + out.string() + " " +
                                  (ref / (std::string(c.name) + ".csv")).string() + " --tol 1e-7 --tol-acc 1e-5",
                              st);
  EXPECT_EQ(st, 0) << cmp;
  EXPECT_NE(cmp.find(" PASS"), std::string::npos) << cmp;
  std::printf("%s %s: %s", c.name, c.solver, cmp.substr(cmp.rfind("max_err")).c_str());
}

INSTANTIATE_TEST_SUITE_P(Cases, Reference,
                         ::testing::Values(Case{"chain6", "proposed"}, Case{"chain6", "conventional"},
                                           Case{"chain7", "proposed"}, Case{"chain7", "conventional"},
                                           Case{"chain16", "proposed"}, Case{"chain16", "conventional"},
                                           Case{"fourbar", "proposed"}, Case{"fourbar", "conventional"}),
                         [](const auto& info) { return std::string(info.param.name) + "_" + info.param.solver; });

}  // namespace
