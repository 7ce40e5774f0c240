// The skymbd command line as a user meets it: the built binary run on good and bad files.
// Bad model files: exit code 2, one line "skymbd: FILE:LINE:COL: message" on stderr, no crash,
// no CSV with NaN. Bad option values: non-zero, one line naming the option. A model that
// cannot be assembled: exit code 3 naming the residual and a joint.
#include "assembly/system.hpp"
#include "io/ladder.hpp"
#include "io/model_io.hpp"
#include "output/animation.hpp"
#include "output/csv_writer.hpp"
#include "output/result_reader.hpp"
#include "output/result_writer.hpp"

#include "cli/cli_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace skymbd {
namespace {

namespace fs = std::filesystem;
using namespace skymbd::test;


class Cli : public CliFixture<Cli> {
 public:
  static constexpr const char* kName = "cli";
};

// stderr is exactly one line "skymbd: FILE:LINE:COL: message"; returns LINE
int expectFileLineError(const Outcome& o, const std::string& file) {
  const auto lines = linesOf(o.err);
  EXPECT_EQ(lines.size(), 1u) << o.err;
  EXPECT_TRUE(!o.err.empty() && o.err.back() == '\n') << o.err;
  if (lines.empty()) return -1;
  const std::string prefix = "skymbd: " + file + ":";
  EXPECT_EQ(lines[0].rfind(prefix, 0), 0u) << lines[0];
  std::smatch m;
  const std::string rest = lines[0].substr(std::min(prefix.size(), lines[0].size()));
  if (!std::regex_match(rest, m, std::regex(R"(([0-9]+):([0-9]+): (.+))"))) {
    ADD_FAILURE() << "not FILE:LINE:COL: message: " << lines[0];
    return -1;
  }
  EXPECT_GE(std::stoi(m[2]), 1) << lines[0];
  return std::stoi(m[1]);
}

void expectNoNanCsv(const fs::path& csv) {
  if (!fs::exists(csv)) return;
  const std::string text = slurp(csv);
  EXPECT_EQ(text.find("nan"), std::string::npos) << csv;
  EXPECT_EQ(text.find("inf"), std::string::npos) << csv;
}

const char* const kBase =
    "name: t\n"                  // 1
    "bodies:\n"                  // 2
    "  - name: a\n"              // 3
    "    mass: 1\n"              // 4
    "    inertia: 0.1\n"         // 5
    "    position: [0.5, 0]\n"   // 6
    "  - name: b\n"              // 7
    "    mass: 1\n"              // 8
    "    inertia: 0.1\n"         // 9
    "    position: [1.5, 0]\n"   // 10
    "joints:\n"                  // 11
    "  - name: J1\n"             // 12
    "    type: revolute\n"       // 13
    "    body_i: ground\n"       // 14
    "    point_i: [0, 0]\n"      // 15
    "    body_j: a\n"            // 16
    "    point_j: [-0.5, 0]\n"   // 17
    "  - name: J2\n"             // 18
    "    type: revolute\n"       // 19
    "    body_i: a\n"            // 20
    "    point_i: [0.5, 0]\n"    // 21
    "    body_j: b\n"            // 22
    "    point_j: [-0.5, 0]\n";  // 23

// the base with line n (1-based) replaced by text (several lines or none)
std::string withLine(int n, const std::string& text) {
  const auto lines = linesOf(kBase);
  std::string s;
  for (int i = 1; i <= static_cast<int>(lines.size()); ++i) {
    if (i != n) {
      s += lines[i - 1] + "\n";
    } else if (!text.empty()) {
      s += text + "\n";
    }
  }
  return s;
}

struct BadFile {
  const char* name;
  std::string text;
  int line;
  const char* message;
};

TEST_F(Cli, BadModelFilesExit2WithOneLineFileLineCol) {
  const std::vector<BadFile> cases = {
      {"syntax.yaml", withLine(5, "    inertia: 0.1: 2"), 5, "not valid YAML"},
      {"garbage.yaml", withLine(5, "@@@ %%% !!!"), 5, "not valid YAML"},
      {"binary.yaml", std::string("\x7f" "ELF\x02\x01\x01\0\0\0\n\x03\0>\0\x01", 17), 1, ""},
      {"text.yaml", "this is not a model\n", 1, "must be a mapping"},
      {"empty.yaml", "", 1, "empty"},
      {"missing_mass.yaml", withLine(8, ""), 7, "missing field 'mass'"},
      {"unknown_body.yaml", withLine(22, "    body_j: c"), 22, "unknown body 'c'"},
      {"negative_mass.yaml", withLine(8, "    mass: -2"), 8, "mass must be positive"},
      {"zero_inertia.yaml", withLine(9, "    inertia: 0"), 9, "inertia must be positive"},
      {"duplicate_body.yaml", withLine(7, "  - name: a"), 7, "duplicate body name"},
      {"duplicate_joint.yaml", withLine(18, "  - name: J1"), 18, "duplicate joint name"},
      {"self_joint.yaml", withLine(22, "    body_j: a"), 22, "to itself"},
      {"non_numeric.yaml", withLine(15, "    point_i: [a, 0]"), 15, "must be a number"},
      {"three_numbers.yaml", withLine(21, "    point_i: [0.5, 0, 0]"), 21, "two numbers"},
      {"joint_type.yaml", withLine(19, "    type: hinge"), 19, "unknown joint type"},
      {"typo.yaml", withLine(8, "    mas: 1"), 8, "unknown field 'mas'"},
      {"axis.yaml", withLine(19, "    type: translational\n    axis: [0, 0]"), 20, "nonzero"},
      {"solver.yaml", std::string(kBase) + "simulation: {solver: fastest}\n", 24, "unknown solver"},
      {"ordering.yaml", std::string(kBase) + "simulation: {ordering: best}\n", 24, "unknown ordering"},
      {"tol.yaml", std::string(kBase) + "simulation:\n  tol: -1\n", 25, "tol"},
      {"comma.yaml", ",\n" + std::string(kBase), 1, "unexpected ','"},  // yaml-cpp 0.7 alone would loop
      {"deep.yaml", "bodies: " + std::string(100000, '['), 1, "not valid YAML"},
  };
  for (const BadFile& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string file = write(c.name, c.text);
    const fs::path csv = path(std::string(c.name) + ".csv");
    const Outcome o = run("run " + quote(file) + " -o " + quote(csv.string()));
    EXPECT_FALSE(o.signaled) << o.err;
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_EQ(expectFileLineError(o, file), c.line) << o.err;
    EXPECT_NE(o.err.find(c.message), std::string::npos) << o.err;
    expectNoNanCsv(csv);
    // the same file through the other commands that read models
    for (const std::string& cmd : {"matrix " + quote(file) + " -o " + quote(path("m.mtx").string()),
                                   "bench " + quote(file) + " --evals 1"}) {
      const Outcome p = run(cmd);
      EXPECT_FALSE(p.signaled) << cmd;
      EXPECT_EQ(p.code, 2) << cmd << ": " << p.err;
      EXPECT_EQ(expectFileLineError(p, file), c.line) << cmd;
    }
  }
}

TEST_F(Cli, MissingFileExit2OneLine) {
  const std::string file = path("does_not_exist.yaml").string();
  const Outcome o = run("run " + quote(file) + " -o " + quote(path("x.csv").string()));
  EXPECT_EQ(o.code, 2);
  ASSERT_EQ(linesOf(o.err).size(), 1u) << o.err;
  EXPECT_EQ(o.err, "skymbd: " + file + ": cannot open the file: No such file or directory\n");
}

TEST_F(Cli, RunChain7WritesHeaderAnd101Rows) {
  const fs::path csv = path("chain7.csv");
  const Outcome o = run("run " + quote(kSource + "/examples/chain7.yaml") + " -o " + quote(csv.string()));
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(o.err.empty()) << o.err;
  EXPECT_NE(o.out.find("wrote 101 rows"), std::string::npos) << o.out;
  const auto lines = linesOf(slurp(csv));
  ASSERT_EQ(lines.size(), 102u);
  EXPECT_EQ(lines[0], output::csvHeader(io::makeChain(7)));
  for (std::size_t r = 1; r < lines.size(); ++r) {
    std::istringstream row(lines[r]);
    std::vector<double> v;
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 1u + 9u * 7u) << "row " << r;
    EXPECT_NEAR(v[0], 0.05 * static_cast<double>(r - 1), 1e-12) << "row " << r;
    for (double x : v) EXPECT_TRUE(std::isfinite(x)) << "row " << r;
  }
  expectNoNanCsv(csv);
}

// bench times its set-up by phase (what a large model costs before its first step): one line
// with wall and CPU time and the peak memory after each of load, system, setup, first.
TEST_F(Cli, BenchReportsItsPhases) {
  const Outcome o = run("bench " + quote(kSource + "/examples/chain7.yaml") + " --evals 5");
  ASSERT_EQ(o.code, 0) << o.err;
  const auto lines = linesOf(o.out);
  ASSERT_EQ(lines.size(), 3u) << o.out;
  EXPECT_EQ(lines[0].rfind("model=chain7 solver=proposed nq=21 nc=14 matrix=14 evals=5", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("us_per_eval=", 0), 0u) << lines[1];
  std::istringstream in(lines[2]);
  std::string word;
  in >> word;
  EXPECT_EQ(word, "phases");
  double last_peak = 0.0;
  for (const char* name : {"load:", "system:", "setup:", "first:"}) {
    double wall = -1, cpu = -1, peak = -1;
    std::string w1, w2, w3, w4, w5, w6, w7;
    in >> w1 >> wall >> w2 >> w3 >> cpu >> w4 >> w5 >> peak >> w6 >> w7;
    EXPECT_EQ(w1, name) << lines[2];
    EXPECT_EQ(w2 + w3 + w4 + w5 + w6, "swallscpu" "MB") << lines[2];
    EXPECT_GE(wall, 0.0) << name;
    EXPECT_GE(cpu, 0.0) << name;
    EXPECT_LT(wall, 60.0) << name;
    EXPECT_GE(peak, last_peak) << name << ": the peak never falls";
    EXPECT_GT(peak, 1.0) << name;
    last_peak = peak;
  }
}

// The partitioned solver prints the partition it uses: from the model file, or automatic (METIS)
// with --partition K; K larger than the bodies is a one-line error, exit 2.
TEST_F(Cli, PartitionedRunPrintsItsPartition) {
  Outcome o = run("run " + quote(kSource + "/examples/chain6-split.yaml") + " --t-end 0.1 --threads 2 -o " +
                  quote(path("c6.csv").string()));
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("partition (from the model, 2 threads):"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("subsystem S1: 3 bodies, 3 inboard joints\n"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("subsystem S2: 3 bodies, 2 inboard joints\n"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("interface joints (1): J4\n"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("solver partitioned (matrix 2 x 2)"), std::string::npos) << o.out;

  o = run("run " + quote(kSource + "/examples/fourbar.yaml") + " --solver partitioned --partition 3 --threads 1 " +
          "--t-end 0.1 -o " + quote(path("fb3.csv").string()));
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("partition (automatic, METIS, 1 thread):"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find(": 1 body, 1 inboard joint\n"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find(": 1 body, 0 inboard joints\n"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("interface joints (2):"), std::string::npos) << o.out;

  o = run("run " + quote(kSource + "/examples/chain7.yaml") + " --solver partitioned --partition 8 -o " +
          quote(path("c7.csv").string()));
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.err.find("cannot partition 7 bodies into 8 subsystems"), std::string::npos) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
}

TEST_F(Cli, QuietRunPrintsNothing) {
  const Outcome o = run("run " + quote(kSource + "/examples/fourbar.yaml") + " -q --t-end 0.1 -o " +
                        quote(path("q.csv").string()));
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(o.out.empty()) << o.out;
  EXPECT_TRUE(o.err.empty()) << o.err;
  EXPECT_EQ(linesOf(slurp(path("q.csv"))).size(), 7u);  // header, t = 0, 0.02, ..., 0.1
}

TEST_F(Cli, SliderCrankConservesEnergy) {
  const Outcome o = run("run " + quote(kSource + "/examples/slider_crank.yaml") + " --tol 1e-8 --nr-tol 1e-10 -o " +
                        quote(path("sc.csv").string()));
  ASSERT_EQ(o.code, 0) << o.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.out, m, std::regex(R"(energy change ([-+.0-9e]+) of ([-+.0-9e]+))"))) << o.out;
  EXPECT_LT(std::stod(m[1]), 1e-6 * std::abs(std::stod(m[2]))) << o.out;
  EXPECT_EQ(linesOf(slurp(path("sc.csv"))).size(), 502u);
}

struct BadOption {
  const char* args;
  const char* option;  // named in the message
};

TEST_F(Cli, BadOptionValuesExitNonZeroWithOneLine) {
  const std::string model = quote(kSource + "/examples/chain7.yaml");
  const std::vector<BadOption> cases = {
      {"--tol -1", "--tol"},           {"--tol 0", "--tol"},
      {"--tol 1", "--tol"},            {"--tol abc", "--tol"},
      {"--nr-tol 2", "--nr-tol"},      {"--report-step 0", "--report-step"},
      {"--report-step -0.1", "--report-step"}, {"--t-end -1", "--t-end"},
      {"--t-end nan", "--t-end"},      {"--t-end inf", "--t-end"},
      {"--max-steps 0", "--max-steps"}, {"--max-steps 2.5", "--max-steps"},
      {"--solver fastest", "--solver"}, {"--order best", "--order"},
      {"--t-end 1e9 --report-step 1e-9", "--report-step"},
      {"--integrator rk5", "--integrator"}, {"--error-norm max", "--error-norm"},
      {"--projection never", "--projection"},
      {"--rtol 0", "--rtol"},          {"--atol 1.5", "--atol"},
      {"--fixed-step 0", "--fixed-step"}, {"--fixed-step -1e-3", "--fixed-step"},
      {"--integrator rk4", "--fixed-step"},  // no error estimate: it needs a fixed step
      {"--integrator bdf --fixed-step 1e-3", "fixed step"},
      {"--fixed-step 10", "fixed step"},  // longer than the run
  };
  for (const BadOption& c : cases) {
    SCOPED_TRACE(c.args);
    const fs::path csv = path("opt.csv");
    fs::remove(csv);
    const Outcome o = run("run " + model + " -o " + quote(csv.string()) + " " + c.args);
    EXPECT_FALSE(o.signaled);
    EXPECT_EQ(o.code, 2) << o.err;
    const auto lines = linesOf(o.err);
    ASSERT_EQ(lines.size(), 1u) << o.err;
    EXPECT_EQ(lines[0].rfind("skymbd: ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(c.option), std::string::npos) << lines[0];
    EXPECT_EQ(lines[0].find(":1:1:"), std::string::npos) << "not a model-file position: " << lines[0];
    EXPECT_FALSE(fs::exists(csv)) << "nothing runs on a bad option";
  }
}

TEST_F(Cli, UsageErrorsExit1WithOneLine) {
  for (const std::string& args : {std::string(""), std::string("frobnicate"), std::string("run"),
                                  "run " + quote(kSource + "/examples/chain7.yaml"),
                                  "run " + quote(kSource + "/examples/chain7.yaml") + " -o x.csv --bogus", std::string("--bogus")}) {
    SCOPED_TRACE(args);
    const Outcome o = run(args);
    EXPECT_EQ(o.code, 1) << o.err;
    EXPECT_EQ(linesOf(o.err).size(), 1u) << o.err;
    EXPECT_EQ(o.err.rfind("skymbd: ", 0), 0u) << o.err;
  }
  // an option without its value, another option after it: said so, not "--quiet not in {...}"
  const std::string chain7 = quote(kSource + "/examples/chain7.yaml");
  for (const auto& [args, said] :
       {std::pair<std::string, std::string>{"run " + chain7 + " -o x.csv --order --quiet", "--order needs a value, but '--quiet' follows it"},
        {"run " + chain7 + " --t-end -o x.csv", "--t-end needs a value, but '-o' follows it"},
        {"statics " + chain7 + " -o --quiet", "-o needs a value, but '--quiet' follows it"},
        {"bench " + chain7 + " --evals --order natural", "--evals needs a value, but '--order' follows it"}}) {
    const Outcome o = run(args);
    EXPECT_EQ(o.code, 1) << args << ": " << o.err;
    EXPECT_NE(o.err.find(said), std::string::npos) << o.err;
    EXPECT_EQ(linesOf(o.err).size(), 1u) << o.err;
  }
}

TEST_F(Cli, FourbarThatCannotCloseExit3NamingResidualAndJoint) {
  std::string text = slurp(kSource + "/examples/fourbar.yaml");
  const std::string from = "point_j: [3, 0]";
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "point_j: [10, 0]");  // pivots 10 m apart: links of 1 + 3 + 2.5 m
  const std::string file = write("far_fourbar.yaml", text);
  const fs::path csv = path("far.csv");
  const Outcome o = run("run " + quote(file) + " -o " + quote(csv.string()));
  EXPECT_FALSE(o.signaled);
  EXPECT_EQ(o.code, 3) << o.err;
  const auto lines = linesOf(o.err);
  ASSERT_EQ(lines.size(), 1u) << o.err;
  EXPECT_EQ(lines[0].rfind("skymbd: " + file + ": ", 0), 0u) << lines[0];
  EXPECT_TRUE(std::regex_search(lines[0], std::regex(R"(\|Phi\| = [0-9.e+-]+)"))) << lines[0];
  EXPECT_TRUE(std::regex_search(lines[0], std::regex(R"(joint '[ABCD]')"))) << lines[0];
  expectNoNanCsv(csv);
  for (const std::string& cmd : {"matrix " + quote(file) + " -o " + quote(path("far.mtx").string()),
                                 "bench " + quote(file) + " --evals 1"}) {
    const Outcome p = run(cmd);
    EXPECT_EQ(p.code, 3) << cmd << ": " << p.err;
    EXPECT_EQ(linesOf(p.err).size(), 1u) << p.err;
  }
}

TEST_F(Cli, OverflowingModelExit3WithoutNanInCsv) {
  const std::string file =
      write("overflow.yaml", "gravity: [0, -1e300]\nbodies:\n  - {name: a, mass: 1e300, inertia: 1e300, position: [0, 0]}\n");
  const fs::path csv = path("overflow.csv");
  const Outcome o = run("run " + quote(file) + " -o " + quote(csv.string()));
  EXPECT_FALSE(o.signaled);
  EXPECT_EQ(o.code, 3) << o.err;
  EXPECT_EQ(linesOf(o.err).size(), 1u) << o.err;
  EXPECT_NE(o.err.find("not finite"), std::string::npos) << o.err;
  expectNoNanCsv(csv);
  // overflow while assembling: said to be one, at its joint, without a nan
  const std::string far = write("overflow2.yaml", R"(bodies:
  - {name: a, mass: 1, inertia: 1, position: [1e300, 1e300], angle: 0}
  - {name: b, mass: 1, inertia: 1, position: [1, 0], angle: 1e300}
joints:
  - {name: J, type: revolute, body_i: ground, body_j: a, point_i: [0, 0], point_j: [-0.5, 0]}
  - {name: K, type: revolute, body_i: a, body_j: b, point_i: [1e300, 0], point_j: [-0.5, 0]}
)");
  const Outcome a = run("run " + quote(far) + " -q -o " + quote(path("overflow2.csv").string()));
  EXPECT_EQ(a.code, 3) << a.err;
  EXPECT_NE(a.err.find("initial conditions: position analysis: the constraint matrix is not finite"), std::string::npos)
      << a.err;
  EXPECT_NE(a.err.find("the model's numbers overflow, at joint 'K'"), std::string::npos) << a.err;
  EXPECT_EQ(a.err.find("nan"), std::string::npos) << a.err;
}

TEST_F(Cli, UnwritableOutputExit2) {
  const Outcome o = run("run " + quote(kSource + "/examples/chain7.yaml") + " -o " +
                        quote(path("no/such/dir/x.csv").string()));
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_EQ(linesOf(o.err).size(), 1u) << o.err;
  EXPECT_NE(o.err.find("cannot write"), std::string::npos) << o.err;
}

TEST_F(Cli, AConventionalSolveThatCannotFitIsRefusedBeforeAllocating) {
  // 12000 links: the augmented matrix is 60000 x 60000, two dense copies 57.6 GB
  const std::string model = write("c12k.yaml", io::writeModelYaml(io::makeChain(12000)));
  const Outcome o = run("run " + quote(model) + " --solver conventional -q -o " +
                        quote(path("c12k.csv").string()));
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find("the conventional solver needs two dense 60000 x 60000 matrices (57.6 GB)"), std::string::npos)
      << o.err;
  EXPECT_EQ(linesOf(o.err).size(), 1u) << o.err;
}

TEST_F(Cli, HelpListsEveryOption) {
  const Outcome top = run("--help");
  EXPECT_EQ(top.code, 0);
  for (const char* s : {"run", "matrix", "gen", "bench", "--help", "--help-all", "--version"})
    EXPECT_NE(top.out.find(s), std::string::npos) << s << "\n" << top.out;

  const Outcome run_help = run("run --help");
  EXPECT_EQ(run_help.code, 0);
  for (const char* s : {"model", "-o,--output", "--solver", "--order", "--t-end", "--report-step", "--tol", "--nr-tol",
                        "--max-steps", "-q,--quiet", "--help", "--integrator", "--error-norm", "--rtol", "--atol",
                        "--fixed-step", "genalpha", "implicit"})
    EXPECT_NE(run_help.out.find(s), std::string::npos) << s << "\n" << run_help.out;

  const Outcome matrix_help = run("matrix --help");
  EXPECT_EQ(matrix_help.code, 0);
  for (const char* s : {"model", "-o,--output", "--order"})
    EXPECT_NE(matrix_help.out.find(s), std::string::npos) << s << "\n" << matrix_help.out;

  const Outcome gen_help = run("gen --help");
  EXPECT_EQ(gen_help.code, 0);
  for (const char* s : {"kind", "N"}) EXPECT_NE(gen_help.out.find(s), std::string::npos) << s;

  const Outcome bench_help = run("bench --help");
  EXPECT_EQ(bench_help.code, 0);
  for (const char* s : {"model", "--solver", "--order", "--evals"})
    EXPECT_NE(bench_help.out.find(s), std::string::npos) << s << "\n" << bench_help.out;

  const Outcome all = run("--help-all");
  EXPECT_EQ(all.code, 0);
  for (const char* s : {"run", "matrix", "gen", "bench", "-o,--output", "--solver", "--order", "--t-end", "--report-step",
                        "--tol", "--nr-tol", "--max-steps", "-q,--quiet", "--evals", "kind"})
    EXPECT_NE(all.out.find(s), std::string::npos) << s << "\n" << all.out;

  const Outcome version = run("--version");
  EXPECT_EQ(version.code, 0);
  EXPECT_NE(version.out.find("skymbd"), std::string::npos);
}

// Every integrator by name runs chain7 for 1 s and says what it did on its summary line: the
// method, its error control or fixed step, the real-time factor and the worst step.
TEST_F(Cli, EveryIntegratorRunsAndReportsItsRealTimeFactor) {
  const std::string model = quote(kSource + "/examples/chain7.yaml");
  const std::pair<const char*, const char*> cases[] = {
      {"--integrator rkf45", "integrator rkf45, paper norm tol 0.0001"},
      {"--integrator dopri5 --error-norm rms --rtol 1e-6 --atol 1e-8", "integrator dopri5, rms norm rtol 1e-06 atol 1e-08"},
      {"--integrator bs32 --error-norm rms", "integrator bs32, rms norm rtol 0.0001 atol 0.0001"},
      {"--integrator rk4 --fixed-step 1e-3", "integrator rk4, fixed step 0.001 s"},
      {"--integrator genalpha --fixed-step 1e-3", "integrator genalpha, fixed step 0.001 s"},
      {"--integrator implicit --tol 1e-5", "integrator genalpha, rms norm rtol 1e-05 atol 1e-05"},
      {"--integrator bdf --tol 1e-5", "integrator bdf, rms norm rtol 1e-05 atol 1e-05"}};
  for (const auto& [args, said] : cases) {
    SCOPED_TRACE(args);
    const fs::path csv = path("integrator.csv");
    const Outcome o = run("run " + model + " -o " + quote(csv.string()) + " --t-end 1 --report-step 0.1 --nr-tol 1e-10 " + args);
    ASSERT_EQ(o.code, 0) << o.err;
    EXPECT_NE(o.out.find(said), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("real-time factor"), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("worst step"), std::string::npos) << o.out;
    EXPECT_EQ(linesOf(slurp(csv)).size(), 12u);  // header and t = 0, 0.1, ..., 1
  }
  // a model file that names rk4 gets its fixed step from the command line
  {
    const fs::path m = path("rk4.yaml");
    std::ofstream(m) << slurp(kSource + "/examples/chain7.yaml") << "\n";
    std::string text = slurp(m);
    text.replace(text.find("simulation: {"), 13, "simulation: {integrator: rk4, ");
    std::ofstream(m) << text;
    const Outcome without = run("run " + quote(m.string()) + " -o " + quote(path("r.csv").string()) + " --t-end 0.1");
    EXPECT_EQ(without.code, 2) << without.err;
    EXPECT_NE(without.err.find("--fixed-step H, or the model's simulation: fixed_step"), std::string::npos) << without.err;
    const Outcome with = run("run " + quote(m.string()) + " -o " + quote(path("r.csv").string()) + " --t-end 0.1 --fixed-step 1e-3");
    EXPECT_EQ(with.code, 0) << with.err;
    EXPECT_NE(with.out.find("integrator rk4, fixed step 0.001 s"), std::string::npos) << with.out;
  }
  // options that would do nothing are said to: --rtol with the paper norm, the paper norm with
  // an implicit method
  for (const char* args : {"--rtol 1e-6", "--integrator genalpha --error-norm paper"}) {
    const Outcome w = run("run " + model + " -o " + quote(path("w.csv").string()) + " --t-end 0.1 " + args);
    EXPECT_EQ(w.code, 0) << w.err;
    EXPECT_NE(w.err.find("warning: "), std::string::npos) << args << ": " << w.err;
  }
  // fixed steps of 1 ms: 1000 accepted steps, none rejected
  const Outcome o = run("run " + model + " -o " + quote(path("rk4.csv").string()) + " --t-end 1 --integrator rk4 --fixed-step 1e-3");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("steps 1000 accepted, 0 rejected"), std::string::npos) << o.out;
}

TEST_F(Cli, MatrixOfChain7IsMatrixMarket14) {
  const fs::path mtx = path("C.mtx");
  const Outcome o = run("matrix " + quote(kSource + "/examples/chain7.yaml") + " -o " + quote(mtx.string()));
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("C: 14 x 14"), std::string::npos) << o.out;

  // parse the file
  const auto lines = linesOf(slurp(mtx));
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], "%%MatrixMarket matrix coordinate real symmetric");
  std::size_t k = 1;
  while (k < lines.size() && !lines[k].empty() && lines[k][0] == '%') ++k;
  ASSERT_LT(k, lines.size());
  int rows = 0, cols = 0;
  long nnz = -1;
  {
    std::istringstream size(lines[k]);
    size >> rows >> cols >> nnz;
  }
  EXPECT_EQ(rows, 14);
  EXPECT_EQ(cols, 14);
  ASSERT_EQ(static_cast<long>(lines.size() - k - 1), nnz);
  double trace = 0.0;
  std::vector<bool> diagonal(14, false);
  for (std::size_t e = k + 1; e < lines.size(); ++e) {
    std::istringstream entry(lines[e]);
    int i = 0, j = 0;
    double v = 0.0;
    ASSERT_TRUE(static_cast<bool>(entry >> i >> j >> v)) << lines[e];
    EXPECT_TRUE(1 <= j && j <= i && i <= 14) << lines[e];  // lower triangle
    EXPECT_TRUE(std::isfinite(v) && v != 0.0) << lines[e];
    if (i == j) {
      EXPECT_GT(v, 0.0) << lines[e];
      diagonal[static_cast<std::size_t>(i - 1)] = true;
      trace += v;
    }
  }
  for (int i = 0; i < 14; ++i) EXPECT_TRUE(diagonal[static_cast<std::size_t>(i)]) << "diagonal " << i + 1;

  // the same C formed densely, C = Phi_q M^-1 Phi_q^T: a reordering keeps the number of nonzeros
  // of its lower triangle and its trace
  const System sys(io::makeChain(7));
  std::vector<double> q, qd;
  sys.initialState(q, qd);
  Evaluation ev = sys.makeEvaluation();
  sys.evaluate(0.0, q.data(), qd.data(), System::kJacobian, ev);
  const int nq = sys.nq(), nc = sys.nc();
  ASSERT_EQ(nc, 14);
  std::vector<double> J(static_cast<std::size_t>(nc * nq)), x(static_cast<std::size_t>(nq)), y(static_cast<std::size_t>(nc));
  for (int c = 0; c < nq; ++c) {
    std::fill(x.begin(), x.end(), 0.0);
    x[static_cast<std::size_t>(c)] = 1.0;
    sys.multiplyJacobian(ev, x.data(), y.data());
    for (int r = 0; r < nc; ++r) J[static_cast<std::size_t>(r * nq + c)] = y[static_cast<std::size_t>(r)];
  }
  long expected_nnz = 0;
  double expected_trace = 0.0;
  for (int r = 0; r < nc; ++r)
    for (int s = 0; s <= r; ++s) {
      double v = 0.0;
      for (int c = 0; c < nq; ++c)
        v += J[static_cast<std::size_t>(r * nq + c)] * sys.massInvDiag()[static_cast<std::size_t>(c)] *
             J[static_cast<std::size_t>(s * nq + c)];
      expected_nnz += std::abs(v) > 1e-14;
      if (r == s) expected_trace += v;
    }
  EXPECT_EQ(nnz, expected_nnz);
  EXPECT_NEAR(trace, expected_trace, 1e-12 * expected_trace);
}

TEST_F(Cli, GenWritesTheExamples) {
  for (const auto& [args, file] : {std::pair{"gen chain 7", "chain7.yaml"}, std::pair{"gen fourbar", "fourbar.yaml"}}) {
    const Outcome o = run(args);
    EXPECT_EQ(o.code, 0) << o.err;
    EXPECT_EQ(o.out, slurp(kSource + "/examples/" + file)) << args;
  }
  const Outcome bad = run("gen chain 0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(linesOf(bad.err).size(), 1u) << bad.err;
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

TEST_F(Cli, FailingRunKeepsEveryRowWrittenBeforeTheFailure) {
  // the step budget runs out part way: exit 3, one line, and the rows up to then are in the CSV
  const fs::path csv = path("stopped.csv");
  const Outcome o = run("run " + quote(kSource + "/examples/chain7.yaml") + " -o " + quote(csv.string()) +
                        " --tol 1e-8 --max-steps 300");
  EXPECT_EQ(o.code, 3) << o.out << o.err;
  EXPECT_FALSE(o.signaled);
  ASSERT_EQ(linesOf(o.err).size(), 1u) << o.err;
  EXPECT_NE(o.err.find("more than 300 steps"), std::string::npos) << o.err;
  const auto lines = linesOf(slurp(csv));
  ASSERT_GE(lines.size(), 3u);    // header, t = 0 and at least one later report
  ASSERT_LT(lines.size(), 102u);  // but not all of them
  // the rows are complete and continue the report times without a gap
  for (std::size_t r = 1; r < lines.size(); ++r) {
    std::istringstream row(lines[r]);
    std::vector<double> v;
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 1u + 9u * 7u) << "row " << r;
    EXPECT_NEAR(v[0], 0.05 * static_cast<double>(r - 1), 1e-12);
  }
  expectNoNanCsv(csv);
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// --reactions and --energy add their columns; a driven four-bar (no degrees of freedom) runs as
// a kinematic analysis and says so; its motor torque is in the CSV
TEST_F(Cli, DrivenFourbarRunsKinematicallyWithReactionAndEnergyColumns) {
  std::string text = slurp(kSource + "/examples/fourbar.yaml");
  text = text.substr(0, text.find("simulation:"));
  text += "drivers:\n  - {name: motor, type: joint, joint: A, position: \"pi/2 + 2*pi*t\"}\n"
          "simulation: {t_end: 1, report_step: 0.01}\n";
  const std::string file = write("driven.yaml", text);
  const fs::path csv = path("driven.csv");
  const Outcome o = run("run " + quote(file) + " -o " + quote(csv.string()) + " --reactions --energy");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("kinematic analysis"), std::string::npos) << o.out;
  const auto lines = linesOf(slurp(csv));
  ASSERT_EQ(lines.size(), 102u);
  const std::string& header = lines[0];
  for (const char* c : {",A.fx,A.fy,A.tz,B.fx", ",D.tz,motor.effort,energy.kinetic,energy.potential,energy.dissipated,energy.input"})
    EXPECT_NE(header.find(c), std::string::npos) << header;
  // columns per row: t, 9 per body, 3 per joint, 1 per driver, 4 energies
  for (std::size_t k = 1; k < lines.size(); ++k)
    EXPECT_EQ(std::count(lines[k].begin(), lines[k].end(), ','), 3 * 9 + 4 * 3 + 1 + 4) << lines[k];
}

TEST_F(Cli, StaticsWritesOneRowAndFailsWithExit3WhenThereIsNoEquilibrium) {
  const std::string model = write("spring_pendulum.yaml",
                                  "bodies:\n  - {name: rod, mass: 2, inertia: 0.1667, position: [0.5, 0]}\n"
                                  "joints:\n  - {name: O, type: revolute, body_i: ground, body_j: rod, point_i: [0, 0], "
                                  "point_j: [-0.5, 0]}\n"
                                  "forces:\n  - {name: k, type: rotational_spring_damper, body_i: ground, body_j: rod, "
                                  "stiffness: 50, free_angle: 0.3}\n");
  const fs::path csv = path("eq.csv");
  const Outcome o = run("statics " + quote(model) + " -o " + quote(csv.string()));
  ASSERT_EQ(o.code, 0) << o.err;
  const auto lines = linesOf(slurp(csv));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[0].find(",O.fx,O.fy,O.tz"), std::string::npos) << lines[0];
  // the spring balances gravity: 50 (0.3 - phi) = 9.81 cos(phi)
  std::vector<double> v;
  std::stringstream ss(lines[1]);
  for (std::string x; std::getline(ss, x, ',');) v.push_back(std::stod(x));
  ASSERT_EQ(v.size(), 13u);
  EXPECT_NEAR(50 * (0.3 - v[3]), 9.81 * std::cos(v[3]), 1e-9);
  EXPECT_NEAR(v[11], 2 * 9.81, 1e-9);  // the pin carries the weight
  // a free body under gravity has no equilibrium: exit 3, one line
  const std::string free_body = write("free.yaml", "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n");
  const Outcome f = run("statics " + quote(free_body) + " -o " + quote(path("free.csv").string()));
  EXPECT_EQ(f.code, 3) << f.out << f.err;
  EXPECT_EQ(linesOf(f.err).size(), 1u) << f.err;
  EXPECT_NE(f.err.find("statics"), std::string::npos) << f.err;
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// Every example of the new elements runs, with its energy balance closing to the integration
// error: kinetic + potential + dissipated - input stays at its start
TEST_F(Cli, ElementExamplesRunAndBalanceTheirEnergy) {
  for (const char* name : {"slider_crank_spring", "crank_rocker_driven", "gear_train", "quick_return", "suspension"}) {
    SCOPED_TRACE(name);
    const fs::path csv = path(std::string(name) + ".csv");
    const Outcome o = run("run " + quote(kSource + "/examples/" + name + ".yaml") + " -q --reactions --energy -o " +
                          quote(csv.string()));
    ASSERT_EQ(o.code, 0) << o.err;
    const auto lines = linesOf(slurp(csv));
    ASSERT_GT(lines.size(), 10u);
    auto values = [](const std::string& line) {
      std::vector<double> v;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) v.push_back(std::stod(x));
      return v;
    };
    double scale = 1.0, worst = 0.0, e0 = 0.0;
    for (std::size_t k = 1; k < lines.size(); ++k) {
      const auto v = values(lines[k]);
      ASSERT_GE(v.size(), 5u);
      const double* e = v.data() + v.size() - 4;  // kinetic, potential, dissipated, input
      const double balance = e[0] + e[1] + e[2] - e[3];
      if (k == 1) e0 = balance;
      for (int c = 0; c < 4; ++c) scale = std::max(scale, std::abs(e[c]));
      worst = std::max(worst, std::abs(balance - e0));
    }
    EXPECT_LT(worst, 1e-3 * scale) << "energy balance drifts by " << worst << " of " << scale;
  }
  // and statics settles the suspension and the sprung slider-crank
  for (const char* name : {"suspension", "slider_crank_spring"}) {
    const Outcome s = run("statics " + quote(kSource + "/examples/" + name + ".yaml") + " -q -o " +
                          quote(path(std::string(name) + "-eq.csv").string()));
    EXPECT_EQ(s.code, 0) << name << ": " << s.err;
  }
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// Issue 9's findings, each a test: a subsystem listing a body twice (it crashed the reader), a
// joint that cannot close at the scale of the coordinates (it exited 0), a t_end far below the
// report step (no simulation), names in the CSV header, output to a full or closed stdout
TEST_F(Cli, SubsystemListingABodyTwiceIsAnErrorNotACrash) {
  const std::string f = write("dupsub.yaml",
                              "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n"
                              "subsystems: [{name: S, bodies: [a, a]}]\n");
  const Outcome o = run("run " + quote(f) + " -o " + quote(path("d.csv").string()));
  EXPECT_FALSE(o.signaled);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_EQ(expectFileLineError(o, f), 3);
  EXPECT_NE(o.err.find("listed twice"), std::string::npos) << o.err;
}

TEST_F(Cli, ConstraintsThatDoNotCloseNeverExit0) {
  // a body given 1e17 m away on a ground pin is pulled in and held to the scale where it ends up
  const std::string near = write("far.yaml",
                                 "bodies:\n  - {name: a, mass: 1, inertia: 0.1, position: [1e17, 0]}\n"
                                 "joints:\n  - {name: J, type: revolute, body_i: ground, body_j: a, point_i: [0, 0], "
                                 "point_j: [-0.5, 0]}\nsimulation: {t_end: 0.2}\n");
  const Outcome a = run("run " + quote(near) + " -o " + quote(path("far.csv").string()));
  EXPECT_EQ(a.code, 0) << a.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(a.out, m, std::regex(R"(largest constraint residual ([-+.0-9e]+))"))) << a.out;
  EXPECT_LT(std::stod(m[1]), 1e-8) << a.out;
  // two bodies both 1e17 m out: double precision cannot close their pin (it resolves ~90 m there)
  const std::string far = write("far2.yaml",
                                "bodies:\n  - {name: a, mass: 1, inertia: 0.1, position: [1e17, 0]}\n"
                                "  - {name: b, mass: 1, inertia: 0.1, position: [1e17, 0]}\n"
                                "joints:\n  - {name: J, type: revolute, body_i: a, body_j: b, point_i: [0.5, 0], "
                                "point_j: [-0.5, 0]}\nsimulation: {t_end: 0.2}\n");
  const Outcome b = run("run " + quote(far) + " -o " + quote(path("far2.csv").string()));
  EXPECT_EQ(b.code, 3) << b.out << b.err;
  EXPECT_EQ(linesOf(b.err).size(), 1u) << b.err;
  EXPECT_NE(b.err.find("constraints are violated"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("'J'"), std::string::npos) << b.err;
}

TEST_F(Cli, EndTimeFarBelowTheReportStepStillSimulates) {
  const fs::path csv = path("tiny.csv");
  const Outcome o = run("run " + quote(kSource + "/examples/chain7.yaml") + " -q --t-end 1e-12 -o " + quote(csv.string()));
  ASSERT_EQ(o.code, 0) << o.err;
  const auto lines = linesOf(slurp(csv));
  ASSERT_EQ(lines.size(), 3u);  // header, t = 0, t = t_end
  EXPECT_EQ(lines[2].rfind("9.9999999999999998e-13,", 0), 0u) << lines[2];
}

TEST_F(Cli, NamesInTheCsvHeaderAreQuotedAndControlCharactersRejected) {
  const std::string f = write("names.yaml",
                              "bodies:\n  - {name: \"a,\\\"b\", mass: 1, inertia: 1, position: [0, 0]}\n"
                              "simulation: {t_end: 0.1}\n");
  const fs::path csv = path("names.csv");
  const Outcome o = run("run " + quote(f) + " -q -o " + quote(csv.string()));
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string header = linesOf(slurp(csv))[0];
  EXPECT_EQ(header.rfind("t,\"a,\"\"b.x\",\"a,\"\"b.y\",", 0), 0u) << header;  // RFC 4180
  for (const char* bad : {"a\\nb", "a\\tb", "a\\x1b[31mb", "a\\0b"}) {
    const std::string g = write("bad_name.yaml", std::string("bodies:\n  - {name: \"") + bad +
                                                     "\", mass: 1, inertia: 1, position: [0, 0]}\n");
    const Outcome b = run("run " + quote(g) + " -o " + quote(path("bad.csv").string()));
    EXPECT_EQ(b.code, 2) << bad << ": " << b.err;
    EXPECT_EQ(expectFileLineError(b, g), 2) << bad;
    EXPECT_NE(b.err.find("control character"), std::string::npos) << b.err;
  }
}

TEST_F(Cli, OutputToAFullOrClosedStdoutFails) {
  for (const std::string& args : std::vector<std::string>{"gen chain 7", "--help-all",
                                                           "bench " + quote(kSource + "/examples/chain7.yaml") + " --evals 10"})
    for (const char* redirect : {">/dev/full", ">&-"}) {
      SCOPED_TRACE(args + " " + redirect);
      const std::string err = path("full_err.txt").string();
      const int status = std::system(("timeout 60 " + quote(kCli) + " " + args + " " + redirect + " 2>" + quote(err)).c_str());
      ASSERT_TRUE(WIFEXITED(status));
      EXPECT_EQ(WEXITSTATUS(status), 2);
      EXPECT_EQ(linesOf(slurp(err)).size(), 1u) << slurp(err);
    }
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// More of issue 9: a tolerance the arithmetic cannot reach is refused up front (it used to run
// to the step limit), counts are decimal (010 is ten), partition options without the
// partitioned solver are an error, and -o cannot overwrite the model
TEST_F(Cli, UnreachableToleranceOctalCountsStrayOptionsAndOverwritingTheModelAreRefused) {
  const std::string chain7 = quote(kSource + "/examples/chain7.yaml");
  for (const char* opt : {"--tol 1e-16", "--nr-tol 1e-15"}) {
    const Outcome o = run("run " + chain7 + " -o " + quote(path("t.csv").string()) + " " + opt);
    EXPECT_EQ(o.code, 2) << opt << ": " << o.err;
    EXPECT_NE(o.err.find("double precision"), std::string::npos) << o.err;
  }
  std::string text = slurp(kSource + "/examples/chain7.yaml");
  text.replace(text.find("tol: 1e-04"), 10, "tol: 1e-15");
  const std::string f = write("tight_tol.yaml", text);
  const Outcome m = run("run " + quote(f) + " -o " + quote(path("t.csv").string()));
  EXPECT_EQ(m.code, 2) << m.err;
  EXPECT_NE(m.err.find("double precision"), std::string::npos) << m.err;
  const Outcome g = run("gen chain 010");
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_NE(g.out.find("name: link10,"), std::string::npos);
  EXPECT_EQ(g.out.find("name: link11,"), std::string::npos);
  for (const char* opt : {"--threads 2", "--partition 2"}) {
    const Outcome o = run("run " + chain7 + " -o " + quote(path("t.csv").string()) + " " + opt);
    EXPECT_EQ(o.code, 2) << opt << ": " << o.err;
    EXPECT_NE(o.err.find("partitioned solver only"), std::string::npos) << o.err;
  }
  const std::string model = write("self.yaml", slurp(kSource + "/examples/chain7.yaml"));
  const Outcome o = run("run " + quote(model) + " -o " + quote(model));
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_EQ(slurp(model), slurp(kSource + "/examples/chain7.yaml")) << "the model was overwritten";
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// A model "file" without end is refused at the size limit, not read until memory runs out
TEST_F(Cli, EndlessInputIsRefusedAtTheSizeLimit) {
  const Outcome o = run("run /dev/zero -o " + quote(path("z.csv").string()));
  EXPECT_FALSE(o.signaled);
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_NE(o.err.find("larger than 512 MiB"), std::string::npos) << o.err;
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// SIGINT and SIGTERM stop a run at its next report: exit 130 / 143, every row complete
TEST_F(Cli, SignalsStopARunWithEveryRowComplete) {
  const std::string model = path("c256.yaml").string();
  ASSERT_EQ(run("gen chain 256").code, 0);
  fs::copy_file(path("stdout.txt"), model, fs::copy_options::overwrite_existing);
  for (const auto& [sig, code] : {std::pair{"INT", 130}, std::pair{"TERM", 143}}) {
    SCOPED_TRACE(sig);
    const fs::path csv = path(std::string("sig") + sig + ".csv");
    // the signal once the CSV has a few rows (a loaded machine may take seconds to get there;
    // after 60 s it is sent anyway)
    const std::string script = write(std::string("sig") + sig + ".sh",
                                     quote(kCli) + " run " + quote(model) + " -q --t-end 100 --report-step 0.001 -o " +
                                         quote(csv.string()) + " 2>" + quote(path("sig_err.txt").string()) +
                                         " &\np=$!\nn=0\nwhile [ $n -lt 1200 ] && [ \"$(wc -l < " + quote(csv.string()) +
                                         " 2>/dev/null || echo 0)\" -lt 4 ]; do sleep 0.05; n=$((n+1)); done\nkill -" + sig +
                                         " $p\nwait $p\n");
    const std::string cmd = "sh " + quote(script);
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), code) << slurp(path("sig_err.txt"));
    EXPECT_NE(slurp(path("sig_err.txt")).find("interrupted"), std::string::npos);
    const std::string text = slurp(csv);
    ASSERT_FALSE(text.empty());
    EXPECT_EQ(text.back(), '\n');
    const auto lines = linesOf(text);
    ASSERT_GT(lines.size(), 2u);
    const auto commas = std::count(lines[0].begin(), lines[0].end(), ',');
    for (const auto& l : lines) ASSERT_EQ(std::count(l.begin(), l.end(), ','), commas) << l;
  }
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// Messages that say what went wrong: an overflow names itself (no empty reason), a mass ratio
// beyond double precision is named as such, a redundant joint is named without an unrelated
// "worst joint" first
TEST_F(Cli, FailureMessagesNameTheirCause) {
  const std::string overflow = write("of.yaml",
                                     "gravity: [0, -1e200]\nbodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n"
                                     "  - {name: b, mass: 1, inertia: 1, position: [1, 0]}\njoints:\n"
                                     "  - {name: J, type: revolute, body_i: a, body_j: b, point_i: [0.5, 0], point_j: [-0.5, 0]}\n"
                                     "forces:\n  - {name: s, type: spring_damper, body_i: ground, body_j: b, stiffness: 1e300}\n");
  const Outcome a = run("run " + quote(overflow) + " -q -o " + quote(path("of.csv").string()));
  EXPECT_EQ(a.code, 3) << a.err;
  EXPECT_NE(a.err.find("not finite"), std::string::npos) << a.err;
  EXPECT_EQ(a.err.find(": \n"), std::string::npos) << a.err;
  const std::string ratio = write("ratio.yaml",
                                  "bodies:\n  - {name: a, mass: 1e-9, inertia: 1e-9, position: [0.5, 0]}\n"
                                  "  - {name: b, mass: 1e9, inertia: 1e9, position: [1.5, 0]}\njoints:\n"
                                  "  - {name: A, type: revolute, body_i: ground, body_j: a, point_i: [0, 0], point_j: [-0.5, 0]}\n"
                                  "  - {name: B, type: revolute, body_i: a, body_j: b, point_i: [0.5, 0], point_j: [-0.5, 0]}\n");
  const Outcome b = run("run " + quote(ratio) + " -q -o " + quote(path("ratio.csv").string()));
  EXPECT_EQ(b.code, 3) << b.err;
  EXPECT_NE(b.err.find("masses and inertias span 1e+18"), std::string::npos) << b.err;
  std::string text = slurp(kSource + "/examples/fourbar.yaml");
  text.insert(text.find("simulation:"),
              "  - {name: A2, type: revolute, body_i: ground, body_j: crank, point_i: [0, 0], point_j: [-0.5, 0]}\n");
  const std::string twice = write("pin_twice.yaml", text);
  // a pin given twice is redundant: removed with a warning naming both pins, as ADAMS does; the
  // duplicate's reactions are left empty; --redundant error makes it an error
  const Outcome c = run("run " + quote(twice) + " -q --reactions --t-end 0.1 -o " + quote(path("twice.csv").string()));
  EXPECT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.err.find("skymbd: warning: " + twice +
                       ": joint 'A2' (revolute): rows 1, 2 of 2 removed as redundant (dependent on joint 'A'); its "
                       "reactions are not determined\n"),
            std::string::npos)
      << c.err;
  const std::string csv = slurp(path("twice.csv").string());
  const std::string row = csv.substr(csv.find('\n') + 1, csv.find('\n', csv.find('\n') + 1) - csv.find('\n') - 1);
  EXPECT_EQ(row.substr(row.size() - 3), ",,,") << row;  // A2.fx, A2.fy, A2.tz
  EXPECT_EQ(row.find("nan"), std::string::npos) << row;
  const Outcome e = run("run " + quote(twice) + " -q --redundant error -o " + quote(path("twice2.csv").string()));
  EXPECT_EQ(e.code, 2) << e.err;
  EXPECT_NE(e.err.find("redundant constraints (--redundant error"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("joint 'A2' (revolute): rows 1, 2 of 2 redundant (dependent on joint 'A')"), std::string::npos)
      << e.err;
  const Outcome f = run("statics " + quote(twice) + " -q --redundant error -o " + quote(path("twice3.csv").string()));
  EXPECT_EQ(f.code, 2) << f.err;
  const Outcome g = run("run " + quote(twice) + " -q --redundant maybe -o " + quote(path("twice4.csv").string()));
  EXPECT_EQ(g.code, 2) << g.err;
  EXPECT_NE(g.err.find("--redundant"), std::string::npos) << g.err;
}

TEST_F(Cli, LockedMechanismsAreNamedWithTheirTimeAndJoints) {
  // a triangle of bars pinned to the ground at two corners that are 2.2 apart, its side 2: the
  // redundant support cannot close
  const std::string triangle = write("triangle.yaml", R"(name: triangle
bodies:
  - {name: ab, mass: 1, inertia: 0.1, position: [0.5, 0.8660254037844386], angle: 1.0471975511965976}
  - {name: bc, mass: 1, inertia: 0.1, position: [1.5, 0.8660254037844386], angle: -1.0471975511965976}
  - {name: ca, mass: 1, inertia: 0.1, position: [1, 0], angle: 0}
joints:
  - {name: A, type: revolute, body_i: ab, body_j: ca, point_i: [-1, 0], point_j: [-1, 0]}
  - {name: B, type: revolute, body_i: ab, body_j: bc, point_i: [1, 0], point_j: [-1, 0]}
  - {name: C, type: revolute, body_i: bc, body_j: ca, point_i: [1, 0], point_j: [1, 0]}
  - {name: GA, type: revolute, body_i: ground, body_j: ab, point_i: [0, 0], point_j: [-1, 0]}
  - {name: GC, type: revolute, body_i: ground, body_j: bc, point_i: [2.2, 0], point_j: [1, 0]}
)");
  for (const char* solver : {"proposed", "conventional", "partitioned"}) {
    const Outcome t = run("run " + quote(triangle) + " -q --solver " + solver + " -o " + quote(path("tri.csv").string()));
    EXPECT_EQ(t.code, 3) << solver << ": " << t.err;
    // the warning names the loop, the error the support that cannot close
    EXPECT_NE(t.err.find("joint 'GC' (revolute): row 1 of 2 removed as redundant (dependent on joint 'A', joint 'C', "
                         "joint 'GA')"),
              std::string::npos)
        << t.err;
    EXPECT_NE(t.err.find("initial conditions: the joints cannot all close (|Phi| = 0.2 at a row removed as redundant, "
                         "joint 'GC'): the over-constraint is not consistent\n"),
              std::string::npos)
        << t.err;
    EXPECT_EQ(std::count(t.err.begin(), t.err.end(), '\n'), 2) << t.err;
  }
  // a driven non-Grashof four-bar locks at t = acos(3/8) - pi/3 = 0.13918 s: stopped there with
  // the time and the joints, every row before it kept
  const std::string toggle = kSource + "/tests/models/toggle_lock.yaml";

  for (const char* solver : {"proposed", "conventional"}) {
    const Outcome t = run("run " + quote(toggle) + " -q --solver " + solver + " -o " + quote(path("tog.csv").string()));
    EXPECT_EQ(t.code, 3) << solver << ": " << t.err;
    EXPECT_NE(t.err.find("singular configuration at t = 0.1392"), std::string::npos) << t.err;
    EXPECT_NE(t.err.find("driver 'motor' depends on 'A', 'B', 'C', 'D'"), std::string::npos) << t.err;
    const std::string csv = slurp(path("tog.csv").string());
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 15) << csv;  // the header, t = 0 ... 0.13
    EXPECT_EQ(csv.find("nan"), std::string::npos);
  }
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// No command overwrites the model it reads
TEST_F(Cli, NoCommandOverwritesItsModel) {
  for (const char* cmd : {"statics", "matrix", "pattern", "run"}) {
    SCOPED_TRACE(cmd);
    const std::string model = write(std::string("own_") + cmd + ".yaml", slurp(kSource + "/examples/fourbar.yaml"));
    const Outcome o = run(std::string(cmd) + " " + quote(model) + " -o " + quote(model));
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_NE(o.err.find("overwrite the model file"), std::string::npos) << o.err;
    EXPECT_EQ(slurp(model), slurp(kSource + "/examples/fourbar.yaml"));
  }
}

// the progress line: on a terminal only (a pseudo-terminal from script(1)), after a second, and
// gone before the summary; nothing on stderr in a pipe or with -q
TEST_F(Cli, ProgressLineOnATerminalOnly) {
  const std::string model = path("chain400.yaml").string();
  ASSERT_EQ(std::system((quote(kCli) + " gen chain 400 > " + quote(model)).c_str()), 0);
  if (std::system("command -v script >/dev/null") != 0) GTEST_SKIP() << "script(1) is not installed";
  const std::string args = "run " + quote(model) + " -o " + quote(path("chain400.csv").string()) + " --t-end 12";
  const fs::path tty = path("tty.txt");
  const std::string cmd = "timeout 300 script -qfec " + quote(quote(kCli) + " " + args) + " /dev/null > " +
                          quote(tty.string()) + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string screen = slurp(tty);
  const std::size_t bar = screen.find("\r[");
  ASSERT_NE(bar, std::string::npos) << "no progress line on the terminal:\n" << screen;
  for (const char* s : {"%  t ", " / 12 s  ", " steps  real-time ", "x  left "})
    EXPECT_NE(screen.find(s, bar), std::string::npos) << s << "\n" << screen.substr(bar, 200);
  // erased before the summary, which starts a clean line
  const std::size_t summary = screen.find("model chain400:");
  ASSERT_NE(summary, std::string::npos) << screen;
  EXPECT_GT(summary, bar);
  EXPECT_EQ(screen.rfind("\r\033[K", summary), summary - 4) << "the line is not erased before the summary";
  // a pipe: the summary on stdout, nothing at all on stderr (as long a run: the line would be due)
  const Outcome piped = run(args);
  EXPECT_EQ(piped.code, 0) << piped.err;
  EXPECT_EQ(piped.err, "");
  EXPECT_NE(piped.out.find("model chain400:"), std::string::npos);
  // -q on a terminal: nothing
  const std::string quiet = "timeout 300 script -qfec " + quote(quote(kCli) + " run " + quote(model) + " -o " + quote(path("chain400.csv").string()) + " --t-end 4 -q") + " /dev/null > " +
                            quote(tty.string()) + " 2>&1";
  ASSERT_EQ(std::system(quiet.c_str()), 0);
  EXPECT_EQ(slurp(tty), "");
}

// skymbd animate and run --animate: the page is written, its errors are one line naming the input
TEST_F(Cli, AnimateWritesThePageAndRefusesWhatDoesNotFit) {
  const std::string fourbar = kSource + "/examples/fourbar.yaml", chain7 = kSource + "/examples/chain7.yaml";
  const std::string csv = path("fb.csv").string(), html = path("fb.html").string();
  const Outcome r = run("run " + quote(fourbar) + " -o " + quote(csv) + " --animate " + quote(html));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + html + ": 3 bodies, 251 frames"), std::string::npos) << r.out;
  EXPECT_NE(slurp(html).find("<canvas id=\"view\">"), std::string::npos);
  fs::remove(html);
  const Outcome a = run("animate " + quote(fourbar) + " " + quote(csv) + " -o " + quote(html) +
                        " --plot crank.phi,coupler.w --trace coupler@1.5,0");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(slurp(html).find("\"series\":[\"crank.phi\",\"coupler.w\"],\"trace\":[1,1.5,0]"), std::string::npos);
  const auto fails = [&](const std::string& args, const std::string& has) {
    const Outcome o = run(args);
    EXPECT_EQ(o.code, 2) << args << "\n" << o.err;
    EXPECT_EQ(linesOf(o.err).size(), 1u) << o.err;
    EXPECT_NE(o.err.find(has), std::string::npos) << args << "\n" << o.err;
  };
  const std::string base = "animate " + quote(fourbar) + " " + quote(csv) + " -o " + quote(path("x.html").string());
  fails(base + " --trace rocker", "--trace: no body 'rocker' in the model (its bodies: crank, coupler, follower)");
  fails(base + " --trace crank@1,x", "--trace: 'crank@1,x' is not BODY@sx,sy");
  fails(base + " --trace ''", "--trace: no body '' in the model");
  fails(base + " --trace crank@nan,0", "--trace: 'crank@nan,0' is not BODY@sx,sy");
  // --animate that cannot work is said before the run, which writes nothing
  fails("run " + quote(fourbar) + " -o /dev/null --animate " + quote(path("x.html").string()),
        "--animate reads the result back: -o /dev/null must be a file");
  fails("run " + quote(fourbar) + " -o " + quote(path("never.csv").string()) + " --animate " +
            quote(path("no/such/dir/a.html").string()),
        "a.html: cannot write the animation there: No such file or directory");
  EXPECT_FALSE(fs::exists(path("never.csv")));
  fails(base + " --plot crank.vv", "no column 'crank.vv' (columns like it: crank.vx, crank.vy");
  fails("animate " + quote(chain7) + " " + quote(csv) + " -o " + quote(path("x.html").string()),
        csv + ":1: no column 'link1.x': the result is not of model");
  fails("animate " + quote(fourbar) + " " + quote(csv) + " -o " + quote(csv), "would overwrite the result file");
  fails("animate " + quote(fourbar) + " " + quote(path("none.csv").string()) + " -o " + quote(path("x.html").string()),
        "none.csv: cannot read the result file");
  fails("run " + quote(fourbar) + " -o " + quote(csv) + " --animate " + quote(csv), "--animate would overwrite the result file");
  EXPECT_FALSE(fs::exists(path("x.html")));
  // a device is written into, never replaced by a file or removed (as root, rename or remove would)
  if (fs::exists("/dev/full")) {
    const Outcome full = run(base.substr(0, base.rfind(" -o ")) + " -o /dev/full");
    EXPECT_EQ(full.code, 2) << full.err;
    EXPECT_NE(full.err.find("/dev/full: cannot write the animation: No space left on device"), std::string::npos) << full.err;
    EXPECT_TRUE(fs::is_character_file("/dev/full"));
  }
  // a run that fails part way: its animation holds the rows written up to the failure
  const Outcome stopped = run("run " + quote(chain7) + " -o " + quote(path("c7.csv").string()) + " --tol 1e-8 --max-steps 300 --animate " +
                              quote(path("c7.html").string()));
  EXPECT_EQ(stopped.code, 3) << stopped.err;
  const int rows = static_cast<int>(linesOf(slurp(path("c7.csv"))).size()) - 1;
  EXPECT_NE(stopped.out.find("wrote " + path("c7.html").string() + ": 7 bodies, " + std::to_string(rows) + " frames"),
            std::string::npos)
      << stopped.out;
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// Spatial models (dimension: 3): `gen spatial-chain` writes one; every command takes them (run,
// bench, check, statics, matrix, pattern, animate: SpatialRun, SpatialCommands and SpatialAnimate
// below); a bad spatial file gives its own error (file:line:col, exit 2) in every one of them
TEST_F(Cli, SpatialModelFilesAreReadAndCheckedByEveryCommand) {
  const Outcome g = run("gen spatial-chain 3");
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_NE(g.out.find("\ndimension: 3\n"), std::string::npos) << g.out;
  const std::string file = write("spatial.yaml", g.out);
  EXPECT_EQ(run("check " + quote(file)).code, 0);
  // a bad spatial file: its error
  const std::string bad = write("spatial_bad.yaml", "dimension: 3\nbodies:\n  - {name: a, mass: 1, inertia: [1, 1, 3], "
                                                    "position: [0, 0, 0]}\n");
  for (const std::string& cmd : {"run " + quote(bad) + " -o " + quote(path("b.csv").string()), "check " + quote(bad),
                                 "statics " + quote(bad) + " -o " + quote(path("b.csv").string()),
                                 "matrix " + quote(bad) + " -o " + quote(path("b.mtx").string()),
                                 "pattern " + quote(bad) + " -o " + quote(path("b.png").string()),
                                 "animate " + quote(bad) + " " + quote(write("b_result.csv", "t\n0\n")) + " -o " +
                                     quote(path("b.html").string())}) {
    const Outcome o = run(cmd);
    EXPECT_EQ(o.code, 2) << cmd;
    EXPECT_EQ(expectFileLineError(o, bad), 3) << o.err;
    EXPECT_NE(o.err.find("triangle inequality"), std::string::npos) << o.err;
  }
  const Outcome zero = run("gen spatial-chain 0");
  EXPECT_EQ(zero.code, 2);
  EXPECT_EQ(linesOf(zero.err).size(), 1u) << zero.err;
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// skymbd run on a spatial model: the 19 columns per body (docs/output.md), unit quaternions,
// the angular velocity in global axes (about the chain's z axes: wz only), every row finite; the
// HDF5 result holds the same numbers; the implicit methods, bdf too, follow the same motion
// (--animate: SpatialAnimate below)
TEST_F(Cli, SpatialRunWritesItsColumnsAndTakesEveryIntegrator) {
  const Outcome g = run("gen spatial-chain 3");
  ASSERT_EQ(g.code, 0) << g.err;
  const std::string file = write("spatial_run.yaml", g.out);
  const fs::path csv = path("spatial_run.csv"), h5 = path("spatial_run.h5");
  const Outcome o = run("run " + quote(file) + " -o " + quote(csv.string()) + " --t-end 1");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(o.err.empty()) << o.err;
  EXPECT_NE(o.out.find("wrote 21 rows"), std::string::npos) << o.out;
  const auto lines = linesOf(slurp(csv));
  ASSERT_EQ(lines.size(), 22u);
  std::string header = "t";
  for (const char* b : {"link1", "link2", "link3"})
    for (const char* q : {"x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz", "ax", "ay", "az",
                          "alphax", "alphay", "alphaz"})
      header += std::string(",") + b + "." + q;
  EXPECT_EQ(lines[0], header);
  std::vector<std::vector<double>> rows;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    std::istringstream row(lines[r]);
    std::vector<double> v;
    for (std::string cell; std::getline(row, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 1u + 19u * 3u) << "row " << r;
    for (int b = 0; b < 3; ++b) {
      const double* x = v.data() + 1 + 19 * b;
      EXPECT_NEAR(std::hypot(std::hypot(x[3], x[4]), std::hypot(x[5], x[6])), 1.0, 1e-14);
      for (int k : {2, 4, 5, 9, 10, 11, 15, 16, 17}) EXPECT_NEAR(x[k], 0.0, 1e-9) << "row " << r << " column " << k;
      if (r > 1) {
        EXPECT_GT(std::abs(x[12]), 1e-3) << "row " << r;  // wz: it swings
      }
    }
    rows.push_back(v);
  }
  // the same run into HDF5, read back (as plot reads it): the CSV's columns and values
  const Outcome oh = run("run " + quote(file) + " -o " + quote(h5.string()) + " --t-end 1");
  ASSERT_EQ(oh.code, 0) << oh.err;
  const output::ResultTable t = output::readResult(h5.string());
  ASSERT_EQ(t.rows(), 21);
  // (then the Lagrange multipliers, which the CSV has not)
  ASSERT_EQ(t.names.size(), 1u + 57u + 15u);
  EXPECT_EQ(t.names.back(), "J3.lambda5");
  std::string names = "t";
  for (std::size_t c = 1; c < 58; ++c) names += "," + t.names[c];
  EXPECT_EQ(names, header);
  for (std::size_t c = 0; c < 58; ++c)
    for (int r = 0; r < t.rows(); ++r) ASSERT_EQ(t.columns[c][r], rows[r][c]) << t.names[c] << " row " << r;
  const Outcome p = run("plot " + quote(h5.string()) + " --y link3.qz,link3.wz -o " + quote(path("s.png").string()));
  EXPECT_EQ(p.code, 0) << p.err;
  // the implicit methods, bdf included, on the spatial model: the default run's motion to their
  // tolerance, unit quaternions
  for (const char* method : {"bdf", "genalpha"}) {
    SCOPED_TRACE(method);
    const fs::path out = path(std::string("spatial_") + method + ".csv");
    const Outcome r = run("run " + quote(file) + " -o " + quote(out.string()) + " --t-end 1 --integrator " + method +
                          " --error-norm rms --rtol 1e-8 --atol 1e-8 --nr-tol 1e-10");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find(std::string("integrator ") + method), std::string::npos) << r.out;
    const auto got = linesOf(slurp(out));
    ASSERT_EQ(got.size(), lines.size());
    for (std::size_t row = 1; row < got.size(); ++row) {
      std::istringstream in(got[row]);
      std::vector<double> v;
      for (std::string cell; std::getline(in, cell, ',');) v.push_back(std::stod(cell));
      ASSERT_EQ(v.size(), rows[row - 1].size());
      for (int b = 0; b < 3; ++b) {
        const double* x = v.data() + 1 + 19 * b;
        EXPECT_NEAR(std::hypot(std::hypot(x[3], x[4]), std::hypot(x[5], x[6])), 1.0, 1e-14);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(x[k], rows[row - 1][1 + 19 * b + k], 1e-4) << "row " << row;
      }
    }
  }
  // bench on a spatial model
  const Outcome b = run("bench " + quote(file) + " --evals 3");
  EXPECT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.out.find("nq=21 nc=15"), std::string::npos) << b.out;
}

// a spatial model file's subsystems: the partitioned solver's partition, said by run; the
// same rows as the proposed solver to 1e-12 of their size; bad sections exit 2 in one line at
// the place
TEST_F(Cli, SpatialSubsystemsFromTheFile) {
  const Outcome g = run("gen spatial-chain 4");
  ASSERT_EQ(g.code, 0) << g.err;
  const std::size_t at = g.out.find("simulation:");
  ASSERT_NE(at, std::string::npos);
  const int line = static_cast<int>(std::count(g.out.begin(), g.out.begin() + static_cast<std::ptrdiff_t>(at), '\n')) + 1;
  const auto with = [&](const std::string& subs) {
    std::string m = g.out;
    m.insert(at, "subsystems:\n" + subs);
    return m;
  };
  const std::string file =
      write("spatial_split.yaml", with("  - {name: S1, bodies: [link1, link2]}\n  - {name: S2, bodies: [link3, link4]}\n"));
  const fs::path a = path("split_part.csv"), b = path("split_prop.csv");
  const std::string common = " --t-end 0.5 --tol 1e-10 --nr-tol 1e-10";
  const Outcome op = run("run " + quote(file) + " -o " + quote(a.string()) + " --solver partitioned" + common);
  ASSERT_EQ(op.code, 0) << op.err;
  EXPECT_NE(op.out.find("partition (from the model"), std::string::npos) << op.out;
  EXPECT_NE(op.out.find("subsystem S1: 2 bodies, 2 inboard joints"), std::string::npos) << op.out;
  EXPECT_NE(op.out.find("interface joints (1): J3"), std::string::npos) << op.out;
  ASSERT_EQ(run("run " + quote(file) + " -o " + quote(b.string()) + " -q --solver proposed" + common).code, 0);
  const std::vector<std::string> la = linesOf(slurp(a)), lb = linesOf(slurp(b));
  ASSERT_EQ(la.size(), lb.size());
  ASSERT_GT(la.size(), 10u);
  EXPECT_EQ(la[0], lb[0]);
  double worst = 0.0, scale = 1.0;
  for (std::size_t r = 1; r < la.size(); ++r) {
    std::stringstream sa(la[r]), sb(lb[r]);
    for (std::string x, y; std::getline(sa, x, ',') && std::getline(sb, y, ',');) {
      worst = std::max(worst, std::abs(std::stod(x) - std::stod(y)));
      scale = std::max(scale, std::abs(std::stod(y)));
    }
  }
  EXPECT_LT(worst, 1e-12 * scale);
  const struct {
    std::string section;
    int line;
    const char* message;
  } bad[] = {
      {"  - {name: S1, bodies: [link1, link2]}\n  - {name: S2, bodies: [link3, link5]}\n", 2,
       "subsystem 'S2': unknown body 'link5'"},
      {"  - {name: S1, bodies: [link1, link2, J1]}\n  - {name: S2, bodies: [link3, link4]}\n", 1,
       "unknown body 'J1' (it is a joint or driver"},
      {"  - {name: S1, bodies: [link1, link2, link3]}\n  - {name: S2, bodies: [link3, link4]}\n", 2,
       "body 'link3' is in subsystems 'S1' and 'S2'"},
      {"  - {name: S1, bodies: [link1, link2]}\n  - {name: S2, bodies: [link3]}\n", 1, "body 'link4' is in no subsystem"},
      {"  - {name: S1, bodies: [link1, link2]}\n  - {name: S1, bodies: [link3, link4]}\n", 2, "duplicate subsystem name 'S1'"},
  };
  for (const auto& c : bad) {
    SCOPED_TRACE(c.message);
    const std::string f = write("spatial_split_bad.yaml", with(c.section));
    const Outcome r = run("run " + quote(f) + " -o " + quote(path("bad_split.csv").string()) + " --solver partitioned");
    EXPECT_EQ(r.code, 2) << r.err;
    ASSERT_EQ(linesOf(r.err).size(), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("skymbd: " + f + ":" + std::to_string(line + c.line) + ":", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace skymbd

namespace skymbd {
namespace {

// skymbd animate and run --animate on a spatial model: the three.js page with the result's
// positions and quaternions; its errors are one line, exit 2, as the planar page's
TEST_F(Cli, SpatialAnimateWritesThePageAndRefusesWhatDoesNotFit) {
  const std::string pendulum = kSource + "/examples/spatial/double_pendulum.yaml", rssr = kSource + "/examples/spatial/rssr.yaml";
  const std::string fourbar = kSource + "/examples/fourbar.yaml";
  const std::string csv = path("sp.csv").string(), html = path("sp.html").string(), h5 = path("sp.h5").string();
  const Outcome r = run("run " + quote(pendulum) + " -o " + quote(csv) + " --t-end 1 --animate " + quote(html));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + html + ": 2 bodies, 101 frames"), std::string::npos) << r.out;
  const std::string page = slurp(html);
  EXPECT_NE(page.find("<script id=\"skymbd-three\">"), std::string::npos);
  EXPECT_NE(page.find(output::kThreeJs), std::string::npos) << "three.js embedded";
  EXPECT_NE(page.find("\"dimension\":3"), std::string::npos);
  // the default trace: the lower link's free end, J2's point on it mirrored
  EXPECT_NE(page.find("\"series\":[\"lower.x\",\"lower.y\",\"lower.z\"],\"trace\":[1,0.44316333230624444,"
                      "0.20094189999995463,-0.11501571076871792]"),
            std::string::npos);
  const Outcome a = run("animate " + quote(pendulum) + " " + quote(csv) + " -o " + quote(html) +
                        " --plot upper.qw,lower.wz --trace upper@0.5,0,0.25");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.out.find("wrote " + html + ": 2 bodies, 101 frames"), std::string::npos) << a.out;
  EXPECT_NE(slurp(html).find("\"series\":[\"upper.qw\",\"lower.wz\"],\"trace\":[0,0.5,0,0.25]"), std::string::npos);
  // from the HDF5 result of the same run: the same page
  ASSERT_EQ(run("run " + quote(pendulum) + " -o " + quote(h5) + " --t-end 1 -q").code, 0);
  const std::string from_h5 = path("sp_h5.html").string();
  const Outcome b = run("animate " + quote(pendulum) + " " + quote(h5) + " -o " + quote(from_h5) +
                        " --plot upper.qw,lower.wz --trace upper@0.5,0,0.25");
  ASSERT_EQ(b.code, 0) << b.err;
  const auto frames = [](const std::string& p) {
    const std::size_t at = p.find("<script id=\"skymbd-frames\"");
    return p.substr(at, p.find("</script>", at) - at);
  };
  const std::string fc = frames(slurp(html)), fh = frames(slurp(from_h5));
  EXPECT_GT(fc.size(), 101u * 2 * 7 * 4);
  EXPECT_EQ(fc, fh) << "the HDF5 result's page holds the CSV's numbers";
  const auto fails = [&](const std::string& args, const std::string& has) {
    const Outcome o = run(args);
    EXPECT_EQ(o.code, 2) << args << "\n" << o.err;
    EXPECT_EQ(linesOf(o.err).size(), 1u) << o.err;
    EXPECT_NE(o.err.find(has), std::string::npos) << args << "\n" << o.err;
  };
  const std::string base = "animate " + quote(pendulum) + " " + quote(csv) + " -o " + quote(path("x.html").string());
  fails(base + " --trace middle", "--trace: no body 'middle' in the model (its bodies: upper, lower)");
  fails(base + " --trace lower@0.1,0.2", "--trace: 'lower@0.1,0.2' is not BODY@sx,sy,sz with three numbers");
  fails(base + " --trace lower@0.1,0.2,0.3,0.4", "is not BODY@sx,sy,sz with three numbers");
  fails(base + " --trace lower@0.1,x,0.3", "is not BODY@sx,sy,sz with three numbers");
  fails(base + " --plot lower.phi", "no column 'lower.phi'");
  // a result of another model: a planar one, another spatial one; a spatial result for a planar model
  const std::string fb_csv = path("fb_for_sp.csv").string();
  ASSERT_EQ(run("run " + quote(fourbar) + " -o " + quote(fb_csv) + " --t-end 0.1 -q").code, 0);
  fails("animate " + quote(pendulum) + " " + quote(fb_csv) + " -o " + quote(path("x.html").string()),
        fb_csv + ":1: no column 'upper.x': the result is not of model");
  fails("animate " + quote(rssr) + " " + quote(csv) + " -o " + quote(path("x.html").string()),
        csv + ":1: no column 'crank.x': the result is not of model");
  fails("animate " + quote(fourbar) + " " + quote(csv) + " -o " + quote(path("x.html").string()),
        csv + ":1: no column 'crank.x': the result is not of model");
  // a CSV of this model without the orientation columns
  {
    std::istringstream in(slurp(csv));
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    std::string h, v;
    std::istringstream hs(header), rs(row);
    for (std::string cn, cv; std::getline(hs, cn, ',') && std::getline(rs, cv, ',');)
      if (cn.find(".q") == std::string::npos) h += (h.empty() ? "" : ",") + cn, v += (v.empty() ? "" : ",") + cv;
    const std::string noq = write("sp_noq.csv", h + "\n" + v + "\n");
    fails("animate " + quote(pendulum) + " " + quote(noq) + " -o " + quote(path("x.html").string()),
          noq + ":1: no column 'upper.qw': the result is not of model");
  }
  fails("run " + quote(pendulum) + " -o " + quote(csv) + " --animate " + quote(csv), "--animate would overwrite the result file");
  fails("run " + quote(pendulum) + " -o " + quote(path("sp2.csv").string()) + " --bodies lower --animate " +
            quote(path("x.html").string()),
        "--animate draws every body: not with --bodies");
  EXPECT_FALSE(fs::exists(path("x.html")));
}

// the columns of a spatial table (CSV), by name
std::map<std::string, std::vector<double>> readColumns(const fs::path& csv) {
  const auto lines = linesOf(slurp(csv));
  std::map<std::string, std::vector<double>> cols;
  std::vector<std::string> names;
  if (lines.empty()) return cols;
  std::istringstream h(lines[0]);
  for (std::string c; std::getline(h, c, ',');) names.push_back(c);
  for (std::size_t r = 1; r < lines.size(); ++r) {
    std::istringstream row(lines[r]);
    std::size_t k = 0;
    for (std::string cell; std::getline(row, cell, ','); ++k) cols[names.at(k)].push_back(std::stod(cell));
    EXPECT_EQ(k, names.size()) << "row " << r;
  }
  return cols;
}

// skymbd run --reactions on spatial models: 12 columns per joint after the bodies' (docs/output.md),
// every value finite; two bodies hanging at rest from a hinge and a ball joint: each joint
// carries the weight below it, nothing else; a swinging double pendulum: the third law at its
// ball joint and no torque there; the HDF5 file has the same columns, with their units
TEST_F(Cli, SpatialRunWritesReactionsOfBothBodiesOfEveryJoint) {
  const std::string file = write("hang.yaml", R"yaml(dimension: 3
name: hang
bodies:
  - {name: a, mass: 2, inertia: [0.1, 0.1, 0.1], position: [0, -0.5, 0]}
  - {name: b, mass: 3, inertia: [0.1, 0.2, 0.2], position: [0, -1.5, 0]}
joints:
  - {name: J1, type: revolute, body_i: ground, body_j: a, point_i: [0, 0, 0], point_j: [0, 0.5, 0], axis_i: [0, 0, 1]}
  - {name: J2, type: spherical, body_i: a, body_j: b, point_i: [0, -0.5, 0], point_j: [0, 0.5, 0]}
simulation: {t_end: 0.2, report_step: 0.05}
)yaml");
  const fs::path csv = path("hang.csv");
  const Outcome o = run("run " + quote(file) + " --reactions -q -o " + quote(csv.string()));
  ASSERT_EQ(o.code, 0) << o.err;
  auto cols = readColumns(csv);
  ASSERT_EQ(cols.size(), 1u + 2u * 19u + 2u * 12u);
  ASSERT_EQ(cols["t"].size(), 5u);
  const double g = 9.81;
  for (std::size_t r = 0; r < 5; ++r) {
    EXPECT_NEAR(cols["J1.j.fy"][r], 5 * g, 1e-9);
    EXPECT_NEAR(cols["J1.i.fy"][r], -5 * g, 1e-9);
    EXPECT_NEAR(cols["J2.j.fy"][r], 3 * g, 1e-9);
    EXPECT_NEAR(cols["J2.i.fy"][r], -3 * g, 1e-9);
    for (const char* c : {"fx", "fz", "tx", "ty", "tz"})
      for (const char* j : {"J1.i.", "J1.j.", "J2.i.", "J2.j."}) EXPECT_NEAR(cols[std::string(j) + c][r], 0.0, 1e-9) << j << c;
  }
  // a moving double pendulum: finite, the third law at the ball joint J2 (P_i = P_j)
  const fs::path dp = path("dp.csv");
  const Outcome d = run("run " + quote(kSource + "/examples/spatial/double_pendulum.yaml") +
                        " --reactions --t-end 0.5 -q -o " + quote(dp.string()));
  ASSERT_EQ(d.code, 0) << d.err;
  cols = readColumns(dp);
  ASSERT_EQ(cols["t"].size(), 51u);
  for (std::size_t r = 0; r < 51; ++r)
    for (const char* c : {"fx", "fy", "fz"}) {
      EXPECT_NEAR(cols[std::string("J2.i.") + c][r], -cols[std::string("J2.j.") + c][r], 1e-12);
      EXPECT_NEAR(cols[std::string("J2.j.t") + c[1]][r], 0.0, 1e-9);  // a ball joint: no torque
    }
  EXPECT_GT(std::abs(cols["J1.j.fx"][50]), 0.1);  // it swings
  // HDF5: the same columns, and their units
  const fs::path h5 = path("dp.h5");
  const Outcome dh = run("run " + quote(kSource + "/examples/spatial/double_pendulum.yaml") +
                         " --reactions --t-end 0.5 -q -o " + quote(h5.string()));
  ASSERT_EQ(dh.code, 0) << dh.err;
  const output::ResultTable t = output::readResult(h5.string());
  for (const char* c : {"J1.i.fx", "J2.j.tz"}) {
    const auto at = std::find(t.names.begin(), t.names.end(), c);
    ASSERT_NE(at, t.names.end()) << c;
    const auto k = static_cast<std::size_t>(at - t.names.begin());
    for (int r = 0; r < t.rows(); ++r) EXPECT_EQ(t.columns[k][r], cols[c][r]) << c;
  }
  EXPECT_EQ(output::columnUnit("J1.i.fz"), "N");
  EXPECT_EQ(output::columnUnit("J1.i.tx"), "N m");
  EXPECT_EQ(output::columnUnit("J1.j.ty"), "N m");
}

// skymbd statics, matrix and pattern on spatial models: the equilibrium of a hinged rod with a
// rotational spring (k psi = m g l cos psi) with its residuals at rounding; C of the RSSR four-bar
// nc x nc (16) as Matrix Market, its PNG of the printed size; bad input exit 2 in one line
TEST_F(Cli, SpatialStaticsMatrixAndPattern) {
  const double m = 2.0, l = 0.6, k = 9.0, g = 9.81;
  double psi = 0.5;
  for (int it = 0; it < 50; ++it) psi -= (k * psi - m * g * l * std::cos(psi)) / (k + m * g * l * std::sin(psi));
  const std::string file = write("spring_rod.yaml", R"yaml(dimension: 3
name: spring_rod
bodies:
  - {name: rod, mass: 2, inertia: [0.01, 0.06, 0.06], position: [0.6, 0, 0]}
joints:
  - {name: H, type: revolute, body_i: ground, body_j: rod, point_i: [0, 0, 0], point_j: [-0.6, 0, 0], axis_i: [0, 0, 1]}
forces:
  - {name: k, type: rotational_spring_damper, joint: H, stiffness: 9, free_angle: 0}
)yaml");
  const fs::path eq = path("eq.csv");
  const Outcome s = run("statics " + quote(file) + " -o " + quote(eq.string()));
  ASSERT_EQ(s.code, 0) << s.err;
  std::smatch mm;
  ASSERT_TRUE(std::regex_search(s.out, mm, std::regex(R"(\|Phi_q\^T lambda - Q\| = (\S+), \|Phi\| = (\S+) ->)"))) << s.out;
  EXPECT_LT(std::stod(mm[1]), 1e-12) << s.out;
  EXPECT_LT(std::stod(mm[2]), 1e-12) << s.out;
  auto cols = readColumns(eq);
  ASSERT_EQ(cols["t"].size(), 1u);
  EXPECT_NEAR(std::atan2(-cols["rod.y"][0], cols["rod.x"][0]), psi, 1e-11);
  EXPECT_NEAR(std::hypot(std::hypot(cols["rod.qw"][0], cols["rod.qx"][0]), std::hypot(cols["rod.qy"][0], cols["rod.qz"][0])),
              1.0, 1e-15);
  EXPECT_NEAR(cols["H.j.fy"][0], m * g, 1e-10);
  EXPECT_NEAR(cols["H.j.tz"][0], 0.0, 1e-10);  // the spring's moment is not the hinge's
  EXPECT_EQ(cols["rod.vx"][0], 0.0);
  // matrix: C is nc x nc
  const std::string rssr = kSource + "/examples/spatial/rssr.yaml";
  const fs::path mtx = path("rssr.mtx");
  const Outcome x = run("matrix " + quote(rssr) + " -o " + quote(mtx.string()));
  ASSERT_EQ(x.code, 0) << x.err;
  EXPECT_EQ(x.out.rfind("C: 16 x 16, profile ", 0), 0u) << x.out;
  const auto ml = linesOf(slurp(mtx));
  ASSERT_GE(ml.size(), 3u);
  EXPECT_EQ(ml[0], "%%MatrixMarket matrix coordinate real symmetric");
  EXPECT_EQ(ml[2].rfind("16 16 ", 0), 0u) << ml[2];
  // the diagonal of C = Phi_q M^-1 Phi_q^T is positive
  for (std::size_t r = 3; r < ml.size(); ++r) {
    std::istringstream in(ml[r]);
    int i = 0, j = 0;
    double v = 0.0;
    in >> i >> j >> v;
    EXPECT_TRUE(std::isfinite(v));
    if (i == j) {
      EXPECT_GT(v, 0.0) << ml[r];
    }
  }
  const fs::path png = path("rssr.png");
  const Outcome p = run("pattern " + quote(rssr) + " -o " + quote(png.string()));
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(p.out.rfind("C: 16 x 16, profile ", 0), 0u) << p.out;
  EXPECT_NE(p.out.find("joint order: A B C D"), std::string::npos) << p.out;
  EXPECT_TRUE(fs::file_size(png) > 100);
  // a spatial model that cannot be assembled: statics exit 3 with one line, nothing not finite
  const std::string apart = write("apart.yaml", R"yaml(dimension: 3
bodies:
  - {name: a, mass: 1, inertia: [1, 1, 1], position: [0, 0, 0]}
joints:
  - {name: D1, type: distance, body_i: ground, body_j: a, point_i: [0, 0, 0], point_j: [0, 0, 0], distance: 1}
  - {name: D2, type: distance, body_i: ground, body_j: a, point_i: [5, 0, 0], point_j: [0, 0, 0], distance: 1}
)yaml");
  for (const std::string& cmd : {"statics " + quote(apart) + " -o " + quote(path("a.csv").string()),
                                 "matrix " + quote(apart) + " -o " + quote(path("a.mtx").string())}) {
    SCOPED_TRACE(cmd);
    const Outcome a = run(cmd);
    EXPECT_EQ(a.code, 3) << a.err;
    EXPECT_EQ(linesOf(a.err).size(), 1u) << a.err;
    EXPECT_EQ(a.err.find("nan"), std::string::npos) << a.err;
  }
}

}  // namespace
}  // namespace skymbd
