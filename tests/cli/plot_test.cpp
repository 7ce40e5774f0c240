// `skymbd plot` as a user meets it: the built binary draws a CSV's columns with gnuplot.
// Checked: a PNG of --width x --height pixels whose curves lie where the data puts them (the
// plot frame found in the picture, the data mapped to its pixels: y = t and y = 1 - t over
// 0 <= t <= 1), empty cells a gap in the curve (not a zero), the success line; an SVG with the
// labels and units (a y2 axis for a second unit) and the names drawn literally (noenhanced);
// bad input: exit code 2 and one line "skymbd: FILE:LINE: message"; gnuplot missing or failing:
// exit code 3, the output left as it was and no temporary file left behind. The drawing tests
// are skipped where gnuplot is not installed.
#include "output/png.hpp"

#include "cli/cli_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using namespace skymbd::test;
using skymbd::output::Image;


bool haveGnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

class Plot : public CliFixture<Plot> {
 public:
  static constexpr const char* kName = "plot";

 protected:
  // no temporary image of skymbd plot is left in the test directory
  static void expectNoPartialFiles() {
    for (const auto& e : fs::directory_iterator(dir_))
      EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
  }
};

// t from 0 to 1 in 100 steps, link_1.x = t and link_1.y = 1 - t, link_1.phi = 2 t; data rows
// gap_first..gap_last (1-based) of link_1.x left empty but for row kept
std::string signalCsv(int gap_first = 0, int gap_last = -1, int kept = -1) {
  std::string s = "t,link_1.x,link_1.y,link_1.phi\n";
  char buf[128];
  for (int k = 0; k <= 100; ++k) {
    const double t = k / 100.0;
    const bool gap = k + 1 >= gap_first && k + 1 <= gap_last && k + 1 != kept;
    if (gap) {
      std::snprintf(buf, sizeof buf, "%.17g,,%.17g,%.17g\n", t, 1.0 - t, 2.0 * t);
    } else {
      std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g\n", t, t, 1.0 - t, 2.0 * t);
    }
    s += buf;
  }
  return s;
}

const unsigned char* pixel(const Image& img, int x, int y) {
  return &img.rgb[3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x))];
}
bool dark(const unsigned char* p) { return p[0] < 100 && p[1] < 100 && p[2] < 100; }
bool near(const unsigned char* p, int r, int g, int b) {
  return std::abs(p[0] - r) + std::abs(p[1] - g) + std::abs(p[2] - b) < 60;
}

// gnuplot's border box: the outermost rows and columns that are mostly dark
struct Frame {
  int left = -1, right = -1, top = -1, bottom = -1;
};
Frame findFrame(const Image& img) {
  Frame f;
  for (int y = 0; y < img.height; ++y) {
    int n = 0;
    for (int x = 0; x < img.width; ++x) n += dark(pixel(img, x, y));
    if (n > img.width / 2) {
      if (f.top < 0) f.top = y;
      f.bottom = y;
    }
  }
  for (int x = 0; x < img.width; ++x) {
    int n = 0;
    for (int y = 0; y < img.height; ++y) n += dark(pixel(img, x, y));
    if (n > img.height * 2 / 5) {
      if (f.left < 0) f.left = x;
      f.right = x;
    }
  }
  return f;
}

// rows of pixels of the colour in column x, strictly inside the frame
std::vector<int> colourRows(const Image& img, const Frame& f, int x, int r, int g, int b) {
  std::vector<int> rows;
  for (int y = f.top + 2; y <= f.bottom - 2; ++y)
    if (near(pixel(img, x, y), r, g, b)) rows.push_back(y);
  return rows;
}

constexpr int kBlue[] = {0, 114, 178};   // the first curve (#0072B2)
constexpr int kOrange[] = {213, 94, 0};  // the second (#D55E00)

TEST_F(Plot, PngCurvesLieWhereTheDataPutsThem) {
  if (!haveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const std::string csv = write("signal.csv", signalCsv());
  const fs::path png = path("signal.png");
  const Outcome o = run("plot " + quote(csv) + " --y link_1.x,link_1.y -o " + quote(png.string()) +
                        " --width 640 --height 480");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "wrote " + png.string() + " (2 curves, 101 points)\n");
  EXPECT_TRUE(o.err.empty()) << o.err;
  expectNoPartialFiles();

  const Image img = skymbd::output::readPng(png.string());
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 480);
  std::size_t non_white = 0;
  for (std::size_t k = 0; k < img.rgb.size(); k += 3) non_white += img.rgb[k] + img.rgb[k + 1] + img.rgb[k + 2] < 3 * 250;
  EXPECT_GT(non_white, 2000u);  // not blank

  const Frame f = findFrame(img);
  ASSERT_GE(f.left, 0);
  ASSERT_GE(f.top, 0);
  EXPECT_GT(f.right - f.left, img.width / 2) << f.left << " " << f.right;
  EXPECT_GT(f.bottom - f.top, img.height / 3) << f.top << " " << f.bottom;
  // the data: x from 0 to 1 exactly (the x range fits the data), y autoscaled to [0, 1]
  for (const double t : {0.05, 0.1, 0.2, 0.3, 0.4, 0.6, 0.7, 0.8, 0.9, 0.95}) {
    SCOPED_TRACE("t = " + std::to_string(t));
    const int x = static_cast<int>(std::lround(f.left + t * (f.right - f.left)));
    for (int curve = 0; curve < 2; ++curve) {
      const double value = curve == 0 ? t : 1.0 - t;
      const double expected = f.bottom - value * (f.bottom - f.top);
      const int* c = curve == 0 ? kBlue : kOrange;
      const std::vector<int> rows = colourRows(img, f, x, c[0], c[1], c[2]);
      ASSERT_FALSE(rows.empty()) << "curve " << curve << " has no pixel in column " << x;
      double mean = 0;
      for (const int y : rows) {
        EXPECT_NEAR(y, expected, 5.0) << "curve " << curve << " column " << x;
        mean += y;
      }
      EXPECT_NEAR(mean / static_cast<double>(rows.size()), expected, 2.5) << "curve " << curve;
    }
  }
}

TEST_F(Plot, EmptyCellsAreAGapInTheCurveNotZeros) {
  if (!haveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  // link_1.x empty in data rows 41..61 (t = 0.40 .. 0.60) but for row 51 (t = 0.5): a lone point
  const std::string csv = write("gap.csv", signalCsv(41, 61, 51));
  const fs::path png = path("gap.png");
  const Outcome o = run("plot " + quote(csv) + " --y link_1.x -o " + quote(png.string()) + " --width 640 --height 480");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "wrote " + png.string() + " (1 curve, 101 points)\n");
  const Image img = skymbd::output::readPng(png.string());
  const Frame f = findFrame(img);
  ASSERT_GE(f.left, 0);
  ASSERT_GE(f.top, 0);
  const auto column = [&](double t) { return static_cast<int>(std::lround(f.left + t * (f.right - f.left))); };
  const auto on_curve = [&](double t) {
    std::vector<int> rows = colourRows(img, f, column(t), kBlue[0], kBlue[1], kBlue[2]);
    const double expected = f.bottom - t * (f.bottom - f.top);
    for (const int y : rows) EXPECT_NEAR(y, expected, 6.0) << "t = " << t;  // not at zero
    return !rows.empty();
  };
  for (const double t : {0.2, 0.3, 0.38, 0.62, 0.7, 0.8}) EXPECT_TRUE(on_curve(t)) << t;
  for (const double t : {0.43, 0.46, 0.54, 0.57}) EXPECT_FALSE(on_curve(t)) << "a line across the gap at t = " << t;
  EXPECT_TRUE(on_curve(0.5)) << "the lone point at t = 0.5 is not drawn";
}

TEST_F(Plot, SvgHasTheLabelsWithUnitsAndASecondAxisForASecondUnit) {
  if (!haveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const std::string csv = write("svg.csv", signalCsv());
  const fs::path svg = path("fig.svg");
  const Outcome o = run("plot " + quote(csv) + " --y link_1.x,link_1.y,link_1.phi -o " + quote(svg.string()) +
                        " --width 700 --height 400");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "wrote " + svg.string() + " (3 curves, 101 points)\n");
  const std::string s = slurp(svg);
  EXPECT_EQ(s.rfind("<?xml", 0), 0u) << s.substr(0, 100);
  EXPECT_NE(s.find("<svg"), std::string::npos);
  EXPECT_NE(s.find("width=\"700\""), std::string::npos);
  EXPECT_NE(s.find("height=\"400\""), std::string::npos);
  EXPECT_NE(s.find("<path"), std::string::npos);
  const std::size_t end = s.rfind("</svg>");
  ASSERT_NE(end, std::string::npos);
  EXPECT_EQ(s.find_first_not_of(" \n", end + 6), std::string::npos);  // nothing after the root element
  // the labels, drawn as written (no enhanced-text subscripts from the underscores)
  EXPECT_NE(s.find(">t [s]<"), std::string::npos);
  EXPECT_NE(s.find(">link_1.x, link_1.y [m]<"), std::string::npos);
  EXPECT_NE(s.find(">link_1.phi [rad]<"), std::string::npos);  // the y2 label
  EXPECT_NE(s.find(">svg.csv<"), std::string::npos);           // the default title
  for (const char* key : {">link_1.x<", ">link_1.y<", ">link_1.phi<"}) EXPECT_NE(s.find(key), std::string::npos) << key;
  EXPECT_EQ(s.find("<tspan"), std::string::npos);  // enhanced text would make sub- and superscripts
  // the three colours (gnuplot's svg terminal writes them as rgb(r, g, b))
  for (const char* colour : {R"(rgb\(\s*0,\s*114,\s*178\))", R"(rgb\(\s*213,\s*94,\s*0\))", R"(rgb\(\s*0,\s*158,\s*115\))"})
    EXPECT_TRUE(std::regex_search(s, std::regex(colour))) << colour;

  // a title and a column name with gnuplot's special characters reach the picture unchanged
  const std::string odd = write("odd.csv", "t,it's_{a}@^b.x\n0,1\n1,2\n");
  const fs::path svg2 = path("odd.svg");
  const Outcome o2 = run("plot " + quote(odd) + " --y " + quote("it's_{a}@^b.x") + " -o " + quote(svg2.string()) +
                         " --title " + quote("a 'quoted' $title_1 \\n"));
  ASSERT_EQ(o2.code, 0) << o2.err;
  const std::string s2 = slurp(svg2);
  EXPECT_TRUE(s2.find("it's_{a}@^b.x [m]") != std::string::npos ||
              s2.find("it&apos;s_{a}@^b.x [m]") != std::string::npos ||
              s2.find("it&#39;s_{a}@^b.x [m]") != std::string::npos)
      << s2;
  EXPECT_TRUE(s2.find("a 'quoted' $title_1 \\n") != std::string::npos ||
              s2.find("a &apos;quoted&apos; $title_1 \\n") != std::string::npos ||
              s2.find("a &#39;quoted&#39; $title_1 \\n") != std::string::npos)
      << s2;
}

// stderr is one line "skymbd: PREFIX..." holding every part of what
void expectOneLineError(const Outcome& o, int code, const std::string& prefix, const std::vector<std::string>& what) {
  EXPECT_EQ(o.code, code) << o.err;
  EXPECT_TRUE(o.out.empty()) << o.out;
  ASSERT_FALSE(o.err.empty());
  EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << o.err;  // exactly one line
  EXPECT_EQ(o.err.rfind("skymbd: " + prefix, 0), 0u) << o.err;
  for (const std::string& w : what) EXPECT_NE(o.err.find(w), std::string::npos) << "'" << w << "' not in " << o.err;
}

TEST_F(Plot, BadInputIsOneLineFileLineAndExitCode2) {
  struct Case {
    const char* name;
    std::string csv;  // the file's text; nullptr name: no file
    std::string y;
    std::string line;  // the line of the message ("" none)
    std::vector<std::string> what;
  };
  const std::string good = signalCsv();
  const std::vector<Case> cases = {
      {"empty.csv", "", "link_1.x", "1", {"the file is empty", "no header"}},
      {"blank.csv", "\n1,2\n", "link_1.x", "1", {"no header"}},
      {"typo.csv", good, "link_1.xx", "1", {"no column 'link_1.xx'", "columns like it: link_1.x"}},
      {"far.csv", good, "energy.kinetic", "1", {"no column 'energy.kinetic'", "its columns: t, link_1.x"}},
      {"cells.csv", "t,link_1.x\n0,1\n0.5\n1,2\n", "link_1.x", "3", {"1 cell, the header has 2"}},
      {"many.csv", "t,link_1.x\n0,1\n0.5,1,2\n", "link_1.x", "3", {"3 cells, the header has 2"}},
      {"text.csv", "t,link_1.x\n0,1\n0.5,1\n1,abc\n", "link_1.x", "4", {"column 'link_1.x'", "'abc' is not a number"}},
      {"xtext.csv", "t,link_1.x\n0,1\n0.5e,1\n", "link_1.x", "3", {"column 't'", "'0.5e' is not a number"}},
      {"header.csv", "t,link_1.x\n", "link_1.x", "1", {"no data rows"}},
      {"header_blank.csv", "t,link_1.x\n\n\n", "link_1.x", "1", {"no data rows"}},
      {"nan.csv", "t,J1.fx\n0,\n1,nan\n2,inf\n", "J1.fx", "1", {"column 'J1.fx' has no finite value", "3 rows"}},
      {"quote.csv", "t,\"link_1.x\n0,1\n", "link_1.x", "1", {"not closed"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string csv = write(c.name, c.csv);
    const fs::path png = path(std::string(c.name) + ".png");
    const Outcome o = run("plot " + quote(csv) + " --y " + quote(c.y) + " -o " + quote(png.string()));
    expectOneLineError(o, 2, csv + ":" + c.line + ": ", c.what);
    EXPECT_FALSE(fs::exists(png));
  }
  const std::string csv = write("good.csv", good);
  // a missing file
  Outcome o = run("plot " + quote(path("missing.csv").string()) + " --y link_1.x -o " + quote(path("m.png").string()));
  expectOneLineError(o, 2, path("missing.csv").string() + ": ", {"cannot read", "No such file"});
  // an --x column that is not there
  o = run("plot " + quote(csv) + " --y link_1.x --x time -o " + quote(path("x.png").string()));
  expectOneLineError(o, 2, csv + ":1: ", {"no column 'time'"});
  // neither .png nor .svg
  o = run("plot " + quote(csv) + " --y link_1.x -o " + quote(path("fig.pdf").string()));
  expectOneLineError(o, 2, csv + ": ", {".png", ".svg", "not .pdf"});
  EXPECT_FALSE(fs::exists(path("fig.pdf")));
  // an output that cannot be written, and one that is the CSV
  o = run("plot " + quote(csv) + " --y link_1.x -o " + quote((path("no-such-dir") / "p.png").string()));
  expectOneLineError(o, 2, csv + ": ", {"p.png", "cannot write"});
  const std::string svg_named = write("result.svg", good);  // a CSV whose name ends in .svg
  o = run("plot " + quote(svg_named) + " --y link_1.x -o " + quote(svg_named));
  expectOneLineError(o, 2, svg_named + ": ", {"overwrite the result file"});
  EXPECT_EQ(slurp(svg_named), good);
  expectNoPartialFiles();
}

TEST_F(Plot, GnuplotMissingOrFailingIsExitCode3AndLeavesTheOutputAsItWas) {
  const std::string csv = write("g.csv", signalCsv());
  const fs::path png = path("kept.png");
  std::ofstream(png) << "the old picture";
  // gnuplot not on the PATH
  const fs::path empty = path("empty-bin");
  fs::create_directories(empty);
  Outcome o = run("plot " + quote(csv) + " --y link_1.x -o " + quote(png.string()), "PATH=" + quote(empty.string()));
  expectOneLineError(o, 3, "gnuplot not found", {"install the Debian package gnuplot-nox"});
  EXPECT_EQ(slurp(png), "the old picture");

  // a gnuplot that fails after writing part of the image, and one that writes nothing
  const fs::path bad = path("bad-bin"), lazy = path("lazy-bin");
  fs::create_directories(bad);
  fs::create_directories(lazy);
  std::ofstream(bad / "gnuplot") << "#!/bin/sh\n"
                                    "out=$(sed -n \"s/^set output '\\(.*\\)'$/\\1/p\")\n"
                                    "printf 'half' > \"$out\"\n"
                                    "echo 'warning: first a warning' >&2\n"
                                    "echo '         line 12: something broke' >&2\n"
                                    "echo 'and more' >&2\n"
                                    "exit 1\n";
  std::ofstream(lazy / "gnuplot") << "#!/bin/sh\ncat >/dev/null\nexit 0\n";
  fs::permissions(bad / "gnuplot", fs::perms::owner_all);
  fs::permissions(lazy / "gnuplot", fs::perms::owner_all);
  o = run("plot " + quote(csv) + " --y link_1.x -o " + quote(png.string()), "PATH=" + quote(bad.string()));
  expectOneLineError(o, 3, "gnuplot failed (exit status 1)", {"line 12: something broke"});
  EXPECT_EQ(slurp(png), "the old picture");
  o = run("plot " + quote(csv) + " --y link_1.x -o " + quote(png.string()), "PATH=" + quote(lazy.string()));
  expectOneLineError(o, 3, "gnuplot wrote no image", {});
  EXPECT_EQ(slurp(png), "the old picture");
  expectNoPartialFiles();

  // the real gnuplot replaces the old file, with the permissions of a new file
  if (!haveGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  o = run("plot " + quote(csv) + " --y link_1.x -o " + quote(png.string()));
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(skymbd::output::readPng(png.string()).width, 800);  // the default size
  const mode_t mask = ::umask(0);
  ::umask(mask);
  struct stat st {};
  ASSERT_EQ(::stat(png.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
  expectNoPartialFiles();
}

}  // namespace
