// `skymbd pattern` as a user meets it: the built binary writes a PNG of C with its skyline.
// Checked: exit code 0, the PNG signature, the size and format in the IHDR chunk, the pixels
// (read back by output::readPng: the three colours of nonzeros, envelope and skyline are there),
// the printed profile equal to that of `skymbd matrix` for the same order; bad input: one line on
// stderr, exit code 2. And output::writePng / readPng themselves: a round trip keeps every pixel,
// an unwritable path or a file that is not a PNG is a one-line std::runtime_error naming the file.
#include "output/png.hpp"

#include "cli/cli_support.hpp"

#include <gtest/gtest.h>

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
using namespace skymbd::test;


class Pattern : public CliFixture<Pattern> {
 public:
  static constexpr const char* kName = "pattern";
};

std::uint32_t be32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = v << 8 | static_cast<unsigned char>(s[at + k]);
  return v;
}

// the IHDR fields of a PNG file; fails the test on a bad signature or a missing IHDR
struct PngHeader {
  std::uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = 0;
};

PngHeader pngHeader(const std::string& s) {
  PngHeader h;
  const std::string signature("\x89PNG\r\n\x1a\n", 8);
  EXPECT_EQ(s.substr(0, 8), signature);
  if (s.size() < 8 + 8 + 13 || s.substr(12, 4) != "IHDR") {
    ADD_FAILURE() << "no IHDR chunk first";
    return h;
  }
  h.width = be32(s, 16);
  h.height = be32(s, 20);
  h.bit_depth = static_cast<unsigned char>(s[24]);
  h.colour_type = static_cast<unsigned char>(s[25]);
  return h;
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

    const std::string bytes = slurp(png);
    const PngHeader h = pngHeader(bytes);
    EXPECT_EQ(h.width, 160u);
    EXPECT_EQ(h.height, 160u);
    EXPECT_EQ(h.bit_depth, 8);
    EXPECT_EQ(h.colour_type, 2);  // RGB
    EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND");

    const skymbd::output::Image img = skymbd::output::readPng(png.string());
    ASSERT_EQ(img.width, 160);
    ASSERT_EQ(img.height, 160);
    ASSERT_EQ(img.rgb.size(), 3u * 160u * 160u);
    int nonzero = 0, envelope = 0, skyline = 0;
    for (std::size_t k = 0; k < img.rgb.size(); k += 3) {
      const unsigned char* c = &img.rgb[k];
      nonzero += c[0] == 33 && c[1] == 66 && c[2] == 138;
      envelope += c[0] == 220 && c[1] == 233 && c[2] == 247;
      skyline += c[0] == 208 && c[1] == 28 && c[2] == 28;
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

namespace {

namespace fs = std::filesystem;

fs::path pngTestDir() {
  const fs::path d = fs::temp_directory_path() / ("skymbd_png_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// every pixel value 0..255 in each channel, in a size that is not a multiple of anything
skymbd::output::Image testImage(int w, int h) {
  skymbd::output::Image img;
  img.width = w;
  img.height = h;
  img.rgb.resize(3 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (std::size_t k = 0; k < img.rgb.size(); ++k) img.rgb[k] = static_cast<unsigned char>((k * 7 + k / 3 * 13) % 256);
  return img;
}

TEST(PngIo, RoundTripKeepsEveryPixel) {
  const fs::path d = pngTestDir();
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{37, 19}, std::pair{256, 3}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const skymbd::output::Image img = testImage(w, h);
    const fs::path p = d / ("rt_" + std::to_string(w) + "x" + std::to_string(h) + ".png");
    skymbd::output::writePng(p.string(), img);
    const PngHeader hd = pngHeader(slurp(p));
    EXPECT_EQ(hd.width, static_cast<std::uint32_t>(w));
    EXPECT_EQ(hd.height, static_cast<std::uint32_t>(h));
    EXPECT_EQ(hd.bit_depth, 8);
    EXPECT_EQ(hd.colour_type, 2);
    const skymbd::output::Image back = skymbd::output::readPng(p.string());
    EXPECT_EQ(back.width, w);
    EXPECT_EQ(back.height, h);
    EXPECT_TRUE(back.rgb == img.rgb);
  }
  fs::remove_all(d);
}

// the what() of the std::runtime_error f throws: one line that names the file
template <class F>
std::string runtimeError(F f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error";
  return {};
}

TEST(PngIo, UnwritablePathIsARuntimeErrorNamingTheFileAndLeavesNothing) {
  const fs::path d = pngTestDir();
  const skymbd::output::Image img = testImage(4, 4);
  const std::string missing_dir = (d / "no-such-dir" / "x.png").string();
  std::string e = runtimeError([&] { skymbd::output::writePng(missing_dir, img); });
  EXPECT_EQ(e.rfind(missing_dir + ": ", 0), 0u) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_NE(e.find("No such file or directory"), std::string::npos) << e;
  // a directory in the way of the file
  e = runtimeError([&] { skymbd::output::writePng(d.string(), img); });
  EXPECT_EQ(e.rfind(d.string() + ": ", 0), 0u) << e;
  // a malformed image: nothing written
  skymbd::output::Image bad = img;
  bad.rgb.pop_back();
  const fs::path p = d / "bad.png";
  e = runtimeError([&] { skymbd::output::writePng(p.string(), bad); });
  EXPECT_EQ(e.rfind(p.string() + ": ", 0), 0u) << e;
  EXPECT_FALSE(fs::exists(p));
  e = runtimeError([&] { skymbd::output::writePng(p.string(), skymbd::output::Image{}); });
  EXPECT_EQ(e.rfind(p.string() + ": ", 0), 0u) << e;
  EXPECT_FALSE(fs::exists(p));
  fs::remove_all(d);
}

TEST(PngIo, ReadingAMissingFileOrNotAPngIsARuntimeErrorNamingTheFile) {
  const fs::path d = pngTestDir();
  const std::string missing = (d / "missing.png").string();
  std::string e = runtimeError([&] { skymbd::output::readPng(missing); });
  EXPECT_EQ(e.rfind(missing + ": ", 0), 0u) << e;
  const fs::path text = d / "text.png";
  std::ofstream(text) << "not a PNG file\n";
  e = runtimeError([&] { skymbd::output::readPng(text.string()); });
  EXPECT_EQ(e.rfind(text.string() + ": ", 0), 0u) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  // a PNG cut short
  skymbd::output::writePng((d / "whole.png").string(), testImage(64, 64));
  const std::string whole = slurp(d / "whole.png");
  std::ofstream(d / "cut.png", std::ios::binary) << whole.substr(0, whole.size() / 2);
  e = runtimeError([&] { skymbd::output::readPng((d / "cut.png").string()); });
  EXPECT_EQ(e.rfind((d / "cut.png").string() + ": ", 0), 0u) << e;
  fs::remove_all(d);
}

}  // namespace
