// `skymbd pattern` as a user meets it: the built binary writes a PNG of C with its skyline.
// Checked: exit code 0, the PNG signature, the size in the IHDR chunk, the pixels (decompressed
// IDAT: the three colours of nonzeros, envelope and skyline are there), the printed profile equal
// to that of `skymbd matrix` for the same order; bad input: one line on stderr, exit code 2.
#include <gtest/gtest.h>

#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

const std::string kCli = SKYMBD_CLI;
const std::string kSource = SKYMBD_SOURCE_DIR;

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Outcome {
  int code = -1;
  std::string out, err;
};

class Pattern : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("skymbd_pattern_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static fs::path path(const std::string& name) { return dir_ / name; }

  static Outcome run(const std::string& args) {
    const fs::path out = path("stdout.txt"), err = path("stderr.txt");
    const std::string cmd = "timeout 120 " + quote(kCli) + " " + args + " >" + quote(out.string()) + " 2>" +
                            quote(err.string()) + " </dev/null";
    const int status = std::system(cmd.c_str());
    Outcome o;
    if (WIFEXITED(status)) o.code = WEXITSTATUS(status);
    o.out = slurp(out);
    o.err = slurp(err);
    return o;
  }

  static fs::path dir_;
};
fs::path Pattern::dir_;

std::uint32_t be32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = v << 8 | static_cast<unsigned char>(s[at + k]);
  return v;
}

struct Png {
  std::uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = 0;
  std::string idat;  // concatenated IDAT data
  bool iend = false;
  bool crc_ok = true;
};

// splits a PNG file into its chunks; fails the test on a bad signature
Png parsePng(const std::string& s) {
  Png p;
  const std::string signature("\x89PNG\r\n\x1a\n", 8);
  EXPECT_EQ(s.substr(0, 8), signature);
  std::size_t at = 8;
  while (at + 12 <= s.size()) {
    const std::uint32_t len = be32(s, at);
    if (at + 12 + len > s.size()) break;
    const std::string type = s.substr(at + 4, 4);
    const auto* bytes = reinterpret_cast<const Bytef*>(s.data() + at + 4);
    p.crc_ok &= crc32(0L, bytes, len + 4) == be32(s, at + 8 + len);
    if (type == "IHDR") {
      p.width = be32(s, at + 8);
      p.height = be32(s, at + 12);
      p.bit_depth = static_cast<unsigned char>(s[at + 16]);
      p.colour_type = static_cast<unsigned char>(s[at + 17]);
    } else if (type == "IDAT") {
      p.idat += s.substr(at + 8, len);
    } else if (type == "IEND") {
      p.iend = true;
    }
    at += 12 + len;
  }
  return p;
}

std::size_t printedProfile(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(R"(profile ([0-9]+))"))) return 0;
  return std::stoul(m[1]);
}

TEST_F(Pattern, WritesPngOfTheSizeItPrintsWithTheProfileOfMatrix) {
  const std::string model = kSource + "/examples/chain7.yaml";
  for (const std::string order : {"natural", "sloan", "shuffled", "rcm"}) {
    SCOPED_TRACE(order);
    const fs::path png = path("chain7-" + order + ".png");
    const Outcome o =
        run("pattern " + quote(model) + " -o " + quote(png.string()) + " --order " + order + " --cell 10");
    ASSERT_EQ(o.code, 0) << o.err;
    EXPECT_TRUE(o.err.empty()) << o.err;
    EXPECT_NE(o.out.find("C: 14 x 14"), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("(160 x 160 pixels)"), std::string::npos) << o.out;  // 14 * 10 + 2 * max(8, 10)

    const Png p = parsePng(slurp(png));
    EXPECT_EQ(p.width, 160u);
    EXPECT_EQ(p.height, 160u);
    EXPECT_EQ(p.bit_depth, 8);
    EXPECT_EQ(p.colour_type, 2);
    EXPECT_TRUE(p.iend);
    EXPECT_TRUE(p.crc_ok);

    // the pixels: one filter byte then 3 bytes per pixel per row
    const std::size_t row = 1 + 3 * std::size_t{p.width};
    std::vector<unsigned char> raw(row * p.height + 1);
    uLongf n = raw.size();
    ASSERT_EQ(uncompress(raw.data(), &n, reinterpret_cast<const Bytef*>(p.idat.data()), p.idat.size()), Z_OK);
    ASSERT_EQ(n, row * p.height);
    int nonzero = 0, envelope = 0, skyline = 0;
    for (std::size_t y = 0; y < p.height; ++y) {
      EXPECT_EQ(raw[row * y], 0);
      for (std::size_t x = 0; x < p.width; ++x) {
        const unsigned char* c = &raw[row * y + 1 + 3 * x];
        nonzero += c[0] == 33 && c[1] == 66 && c[2] == 138;
        envelope += c[0] == 220 && c[1] == 233 && c[2] == 247;
        skyline += c[0] == 208 && c[1] == 28 && c[2] == 28;
      }
    }
    EXPECT_GT(nonzero, 0);
    EXPECT_GT(skyline, 0);
    if (order == "natural" || order == "sloan") {
      EXPECT_GT(envelope, 0);  // the 2x2 blocks hold zeros at the horizontal initial state
    }

    const fs::path mtx = path("chain7-" + order + ".mtx");
    const Outcome m = run("matrix " + quote(model) + " -o " + quote(mtx.string()) + " --order " + order);
    ASSERT_EQ(m.code, 0) << m.err;
    EXPECT_GT(printedProfile(o.out), 0u) << o.out;
    EXPECT_EQ(printedProfile(o.out), printedProfile(m.out)) << o.out << m.out;
  }
}

TEST_F(Pattern, ShuffledOrderHasTheLargerProfileOnAChain) {
  const fs::path model = path("chain16.yaml");
  ASSERT_EQ(std::system((quote(kCli) + " gen chain 16 > " + quote(model.string())).c_str()), 0);
  const Outcome s = run("pattern " + quote(model.string()) + " -o " + quote(path("s.png").string()));
  const Outcome r = run("pattern " + quote(model.string()) + " -o " + quote(path("r.png").string()) +
                        " --order shuffled");
  ASSERT_EQ(s.code, 0) << s.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_LT(printedProfile(s.out), printedProfile(r.out)) << s.out << r.out;
  EXPECT_NE(s.out.find("joint order: "), std::string::npos) << s.out;
}

TEST_F(Pattern, BadInputIsOneLineAndExitCode2) {
  const std::string model = kSource + "/examples/chain7.yaml";
  const fs::path bad_yaml = path("bad.yaml");
  std::ofstream(bad_yaml) << "bodies: [\n";
  const std::vector<std::string> cases = {
      "pattern " + quote(path("missing.yaml").string()) + " -o " + quote(path("m.png").string()),
      "pattern " + quote(bad_yaml.string()) + " -o " + quote(path("b.png").string()),
      "pattern " + quote(model) + " -o " + quote(path("o.png").string()) + " --order best",
      "pattern " + quote(model) + " -o " + quote(path("c.png").string()) + " --cell 0",
      "pattern " + quote(model) + " -o " + quote((path("no-such-dir") / "p.png").string()),
  };
  for (const std::string& args : cases) {
    SCOPED_TRACE(args);
    const Outcome o = run(args);
    EXPECT_EQ(o.code, 2) << o.err;
    ASSERT_FALSE(o.err.empty());
    EXPECT_EQ(o.err.rfind("skymbd: ", 0), 0u) << o.err;
    EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << o.err;  // exactly one line
  }
  EXPECT_FALSE(fs::exists(path("o.png")));
}

}  // namespace

namespace {

// A picture too large to draw is an option error naming the largest --cell that fits, not an
// out-of-memory failure
TEST(PatternSize, ImageTooLargeIsAnOptionErrorThatSaysWhatFits) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  const std::string model = dir + "/skymbd_pattern_c10000.yaml", png = dir + "/skymbd_pattern_big.png";
  ASSERT_EQ(std::system((std::string(SKYMBD_CLI) + " gen chain 10000 > " + model).c_str()), 0);
  const std::string err = dir + "/skymbd_pattern_err.txt";
  const int status = std::system((std::string(SKYMBD_CLI) + " pattern " + model + " -o " + png + " --cell 64 2>" + err).c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream in(err);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("use --cell 4 or less"), std::string::npos) << text;
  std::filesystem::remove(model);
}

}  // namespace
