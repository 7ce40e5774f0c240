// The inputs the fuzzers found (fuzz/findings/<target>/) and their seed corpora
// (fuzz/corpus/<target>/), through the fuzz targets' own entry points (fuzz/entry_points.hpp):
// each must end cleanly, an accepted model or a rejection with a one-line error, never an
// exception the CLI would not report as bad input, a broken invariant or a crash.
#include "fuzz/entry_points.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

namespace skymbd {
namespace {

namespace fs = std::filesystem;

const fs::path kFuzz = fs::path(SKYMBD_SOURCE_DIR) / "fuzz";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// the regular files of a folder, sorted (none when it does not exist)
std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> v;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().filename().string().front() != '.' && e.path().extension() != ".md")
      v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

// the verdict, or a failure naming the file and what went wrong
template <class Check>
fuzz::Verdict run(Check check, const fs::path& file) {
  const std::string bytes = slurp(file);
  try {
    return check(bytes);
  } catch (const fuzz::Finding& f) {
    ADD_FAILURE() << file << ": " << f.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << file << ": unexpected exception " << typeid(e).name() << ": " << e.what();
  }
  return fuzz::Verdict::skipped;
}

fuzz::Verdict model(const std::string& bytes) { return fuzz::checkModelText(bytes); }
fuzz::Verdict command(const std::string& bytes) { return fuzz::checkCommandLine(bytes); }

TEST(FuzzRegression, ModelReaderFindingsEndCleanly) {
  for (const fs::path& f : filesIn(kFuzz / "findings" / "model_reader")) {
    SCOPED_TRACE(f.string());
    EXPECT_NE(run(model, f), fuzz::Verdict::skipped);
  }
}

TEST(FuzzRegression, CliOptionsFindingsEndCleanly) {
  for (const fs::path& f : filesIn(kFuzz / "findings" / "cli_options")) {
    SCOPED_TRACE(f.string());
    EXPECT_NE(run(command, f), fuzz::Verdict::skipped);
  }
}

// the seeds reach past the reader: the examples and the generated models are accepted
TEST(FuzzRegression, ModelReaderSeedsEndCleanlyAndTheExamplesAreAccepted) {
  const std::vector<fs::path> seeds = filesIn(kFuzz / "corpus" / "model_reader");
  ASSERT_GE(seeds.size(), 20u);
  int accepted = 0;
  for (const fs::path& f : seeds) {
    SCOPED_TRACE(f.string());
    const fuzz::Verdict v = run(model, f);
    accepted += v == fuzz::Verdict::accepted;
    const std::string name = f.filename().string();
    if (name.rfind("example_", 0) == 0 || name.rfind("gen_", 0) == 0) {
      EXPECT_EQ(v, fuzz::Verdict::accepted);
    }
  }
  EXPECT_GE(accepted, 13);
}

TEST(FuzzRegression, CliOptionsSeedsEndCleanly) {
  const std::vector<fs::path> seeds = filesIn(kFuzz / "corpus" / "cli_options");
  ASSERT_GE(seeds.size(), 10u);
  for (const fs::path& f : seeds) {
    SCOPED_TRACE(f.string());
    run(command, f);
  }
  EXPECT_EQ(run(command, kFuzz / "corpus" / "cli_options" / "run_basic"), fuzz::Verdict::accepted);
  EXPECT_EQ(run(command, kFuzz / "corpus" / "cli_options" / "run_bad_tol"), fuzz::Verdict::rejected);
}

// the words of a fuzz input: NUL-separated when there is a NUL, else one a line
TEST(FuzzRegression, CommandWords) {
  using V = std::vector<std::string>;
  EXPECT_EQ(fuzz::commandWords(""), V{"skymbd"});
  EXPECT_EQ(fuzz::commandWords("gen\nchain\n"), (V{"skymbd", "gen", "chain"}));
  EXPECT_EQ(fuzz::commandWords("gen\n\nchain"), (V{"skymbd", "gen", "", "chain"}));
  EXPECT_EQ(fuzz::commandWords(std::string("run\0a\nb\0", 8)), (V{"skymbd", "run", "a\nb", ""}));
}

}  // namespace
}  // namespace skymbd
