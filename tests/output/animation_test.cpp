// Result files read back (output::readResultCsv) and the animation page (output::writeAnimation):
// the numbers in the page are the CSV's, decoded here from its base64 as the page's script does;
// the page is thinned within its budget; every bad input is one line naming the file and row.
// The page in a real browser: tests/animation/browser_test.py.
#include "analysis/simulation.hpp"
#include "assembly/system.hpp"
#include "io/model_io.hpp"
#include "output/animation.hpp"
#include "output/csv_reader.hpp"
#include "output/csv_writer.hpp"
#include "solvers/linear_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace skymbd {
namespace {

namespace fs = std::filesystem;

fs::path tmp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("skymbd_animation_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

std::string write(const std::string& name, const std::string& text) {
  std::ofstream(tmp(name), std::ios::binary) << text;
  return tmp(name).string();
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// the text between <script id="ID" ...> and </script>
std::string scriptText(const std::string& page, const std::string& id) {
  const std::size_t a = page.find("<script id=\"" + id + "\"");
  EXPECT_NE(a, std::string::npos) << id;
  const std::size_t b = page.find('>', a) + 1, e = page.find("</script>", b);
  return page.substr(b, e - b);
}

std::vector<float> decodeFloats(const std::string& b64) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<unsigned char> bytes;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : b64) {
    const int v = val(c);
    if (v < 0) continue;
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes.push_back(static_cast<unsigned char>(acc >> bits));
    }
  }
  std::vector<float> f(bytes.size() / 4);
  std::memcpy(f.data(), bytes.data(), f.size() * 4);
  return f;
}

// a result of the model written by the CSV writer: body b at row r at (b + r/10, -b, r/100)
std::string writeResult(const Model& m, int rows, const std::string& name, double dt = 0.05) {
  const std::string p = tmp(name).string();
  output::CsvWriter w(p, m, {"J1.fx"});
  const std::size_t n = 3 * m.bodies.size();
  std::vector<double> q(n), zero(n, 0.0);
  for (int r = 0; r < rows; ++r) {
    for (std::size_t b = 0; b < m.bodies.size(); ++b) {
      q[3 * b] = static_cast<double>(b) + r / 10.0;
      q[3 * b + 1] = -static_cast<double>(b);
      q[3 * b + 2] = r / 100.0;
    }
    const double fx = 2.0 * r;
    w.row(r * dt, q.data(), zero.data(), zero.data(), &fx);
  }
  return p;
}

TEST(ResultCsv, ReadsTheWritersFileBackWithEmptyCellsAsNaN) {
  const std::string p = write("quoted.csv", "t,\"a,b\",\"say \"\"hi\"\"\",c\n0,1.5,,3\n0.5,-2e-3,+4,5\n\n");
  const output::ResultTable t = output::readResultCsv(p);
  ASSERT_EQ(t.names.size(), 4u);
  EXPECT_EQ(t.names[1], "a,b");
  EXPECT_EQ(t.names[2], "say \"hi\"");
  ASSERT_EQ(t.rows(), 2);
  EXPECT_EQ(t.columns[1][1], -2e-3);
  EXPECT_TRUE(std::isnan(t.columns[2][0]));
  EXPECT_EQ(t.columns[2][1], 4.0);
  EXPECT_EQ(t.find("c"), 3);
  EXPECT_EQ(t.find("d"), -1);
}

void expectError(const std::string& path, const std::string& starts, const std::string& has) {
  try {
    output::readResultCsv(path);
    FAIL() << "no error for " << path;
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_EQ(w.rfind(starts, 0), 0u) << w;
    EXPECT_NE(w.find(has), std::string::npos) << w;
    EXPECT_EQ(w.find('\n'), std::string::npos) << w;
  }
}

TEST(ResultCsv, EveryBadFileIsOneLineWithItsRow) {
  expectError(tmp("missing.csv").string(), tmp("missing.csv").string() + ": cannot read", "No such file");
  expectError(write("empty.csv", ""), tmp("empty.csv").string() + ":1: the file is empty", "");
  expectError(write("short.csv", "t,a,b\n0,1,2\n1,2\n"), tmp("short.csv").string() + ":3: 2 cells", "header has 3");
  expectError(write("word.csv", "t,a\n0,1\n1,nan\n"), tmp("word.csv").string() + ":3: column 'a'", "not a finite number");
  expectError(write("inf.csv", "t,a\n0,inf\n"), tmp("inf.csv").string() + ":2: column 'a'", "not a finite number");
  expectError(write("noname.csv", "t,,b\n"), tmp("noname.csv").string() + ":1: column 2 has no name", "");
}

TEST(ResultCsv, AMissingColumnNamesTheColumnsLikeIt) {
  const output::ResultTable t = output::readResultCsv(write("cols.csv", "t,link7.ax,link7.ay,link1.x\n0,1,2,3\n"));
  try {
    t.require("link7.axx");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no column 'link7.axx'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("columns like it: link7.ax, link7.ay"), std::string::npos) << e.what();
  }
}

TEST(Animation, ThePageHoldsTheResultsNumbers) {
  const Model m = io::makeChain(3);
  const int rows = 21;
  const std::string csv = writeResult(m, rows, "chain3.csv");
  const std::string html = tmp("chain3.html").string();
  output::AnimationOptions o;
  o.plot = {"J1.fx"};
  const output::AnimationSummary s = output::writeAnimation(html, m, output::readResultCsv(csv), o);
  EXPECT_EQ(s.frames, rows);
  EXPECT_EQ(s.stride, 1);
  const std::string page = slurp(html);
  EXPECT_EQ(s.bytes, page.size());
  EXPECT_EQ(page.find("{{"), std::string::npos) << "a placeholder is left";
  const std::vector<float> q = decodeFloats(scriptText(page, "skymbd-frames"));
  ASSERT_EQ(q.size(), static_cast<std::size_t>(rows) * 3 * 3);
  for (int r = 0; r < rows; ++r)
    for (int b = 0; b < 3; ++b) {
      const float* v = &q[(static_cast<std::size_t>(r) * 3 + b) * 3];
      EXPECT_EQ(v[0], static_cast<float>(b + r / 10.0));
      EXPECT_EQ(v[1], static_cast<float>(-b));
      EXPECT_EQ(v[2], static_cast<float>(r / 100.0));
    }
  const std::vector<float> series = decodeFloats(scriptText(page, "skymbd-series"));
  ASSERT_EQ(series.size(), static_cast<std::size_t>(rows));
  for (int r = 0; r < rows; ++r) EXPECT_EQ(series[r], 2.0f * r);
  const std::string json = scriptText(page, "skymbd-model");
  EXPECT_NE(json.find("\"bodies\":[\"link1\",\"link2\",\"link3\"]"), std::string::npos) << json.substr(0, 300);
  EXPECT_NE(json.find("\"times\":[0,0.050000000000000003,0.10000000000000001"), std::string::npos);
  // the chain's last link has one joint point, (-0.5, 0): its free end is traced
  EXPECT_EQ(s.trace_body, 2);
  EXPECT_EQ(s.trace_point, Vec2(0.5, 0.0));
  EXPECT_NE(json.find("\"trace\":[2,0.5,0]"), std::string::npos);
}

TEST(Animation, ALongResultIsThinnedWithinTheBudgetKeepingTheLastRow) {
  const Model m = io::makeChain(2);
  const int rows = 101;
  const std::string csv = writeResult(m, rows, "long.csv", 0.01);
  output::AnimationOptions o;
  o.max_frame_bytes = 2 * 3 * sizeof(float) * 30;  // 30 frames of 2 bodies
  const output::AnimationSummary s = output::writeAnimation(tmp("long.html").string(), m, output::readResultCsv(csv), o);
  EXPECT_LE(s.frames, 30);
  EXPECT_GE(s.frames, 20);
  EXPECT_EQ(s.stride, 4);
  const std::string page = slurp(tmp("long.html").string());
  const std::vector<float> q = decodeFloats(scriptText(page, "skymbd-frames"));
  ASSERT_EQ(q.size(), static_cast<std::size_t>(s.frames) * 6);
  EXPECT_EQ(q[q.size() - 6], static_cast<float>(0 + (rows - 1) / 10.0)) << "the last row is kept";
  EXPECT_NE(page.find("every 4th of the result's 101 report times"), std::string::npos);
}

TEST(Animation, ANameCannotEndThePagesScript) {
  Model m = io::makeChain(1);
  m.bodies[0].name = "a</script><b>";
  const std::string csv = writeResult(m, 2, "evil.csv");
  output::writeAnimation(tmp("evil.html").string(), m, output::readResultCsv(csv), {});
  const std::string page = slurp(tmp("evil.html").string());
  EXPECT_EQ(page.find("a</script>"), std::string::npos);
  EXPECT_NE(page.find("a\\u003c/script\\u003e\\u003cb\\u003e"), std::string::npos);
}

TEST(Animation, ANameHoldingAPlaceholderIsText) {
  Model m = io::makeChain(2);
  m.name = "{{MODEL_JSON}} {{TITLE}}";
  m.bodies[0].name = "{{FRAMES_B64}}";
  m.bodies[1].name = "{{SERIES_B64}}";
  const std::string csv = writeResult(m, 3, "placeholder.csv");
  output::writeAnimation(tmp("placeholder.html").string(), m, output::readResultCsv(csv), {});
  const std::string page = slurp(tmp("placeholder.html").string());
  const std::string json = scriptText(page, "skymbd-model");
  EXPECT_EQ(json.rfind("{\"name\":\"{{MODEL_JSON}} {{TITLE}}\",", 0), 0u) << json.substr(0, 200);
  EXPECT_NE(json.find("\"bodies\":[\"{{FRAMES_B64}}\",\"{{SERIES_B64}}\"]"), std::string::npos);
  EXPECT_EQ(decodeFloats(scriptText(page, "skymbd-frames")).size(), 3u * 2 * 3) << "the frames are where they belong";
}

void expectWriteError(const Model& m, const std::string& csv, const output::AnimationOptions& o, const std::string& has) {
  const std::string html = tmp("bad.html").string();
  std::filesystem::remove(html);
  try {
    output::writeAnimation(html, m, output::readResultCsv(csv), o);
    FAIL() << "no error, wanted: " << has;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(has), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(html)) << "a failed page is left behind";
  for (const auto& e : std::filesystem::directory_iterator(tmp(".").parent_path()))
    EXPECT_NE(e.path().filename().string().rfind("bad.html.part", 0), 0u) << "a temporary file is left: " << e.path();
}

TEST(Animation, AResultOfAnotherModelOrBrokenTimesIsRefused) {
  const Model chain = io::makeChain(3);
  const std::string csv = writeResult(chain, 5, "of_chain.csv");
  expectWriteError(io::makeFourbar(), csv, {}, ":1: no column 'crank.x': the result is not of model");
  expectWriteError(chain, write("norows.csv", output::csvHeader(chain) + "\n"), {}, "no rows to animate");
  std::string back = output::csvHeader(chain) + "\n";
  for (double t : {0.0, 0.1, 0.1}) {
    back += std::to_string(t);
    for (int k = 0; k < 27; ++k) back += ",0";
    back += "\n";
  }
  expectWriteError(chain, write("back.csv", back), {}, "back.csv:4: t = 0.10000000000000001 does not increase");
  expectWriteError(chain, write("notime.csv", "x,link1.x\n0,0\n"), {}, "the first column is 'x', not t");
  output::AnimationOptions o;
  o.plot = {"link9.x"};
  expectWriteError(chain, csv, o, "no column 'link9.x'");
}

TEST(Animation, AnUnwritablePageIsAnErrorNamingIt) {
  const Model m = io::makeChain(1);
  const std::string csv = writeResult(m, 2, "one.csv");
  try {
    output::writeAnimation("/nonexistent/dir/a.html", m, output::readResultCsv(csv), {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/dir/a.html: cannot write the animation", 0), 0u) << e.what();
  }
}

// the default trace point counts the body's points as the page draws them (its centre too): a
// link with a joint at its centre and one off it is drawn from the centre to that point, and that
// point is traced (not its mirror); equal lengths: the first point seen
TEST(Animation, TheDefaultTracePointCountsTheCentreAndTakesTheFirstOfEqualLengths) {
  Model m = io::makeChain(2);  // J1: ground - link1 (-0.5, 0); J2: link1 (0.5, 0) - link2 (-0.5, 0)
  ASSERT_EQ(m.joints.size(), 2u);
  EXPECT_EQ(output::defaultTracePoint(m, 1), Vec2(0.5, 0.0)) << "one point: mirrored";
  m.joints[0].point_j = Vec2::Zero();  // link1: its centre and (0.5, 0)
  EXPECT_EQ(output::defaultTracePoint(m, 0), Vec2(0.5, 0.0)) << "the centre is a point: two points, the farther";
  m.joints[1].point_j = Vec2::Zero();  // link2: its centre only
  EXPECT_EQ(output::defaultTracePoint(m, 1), Vec2(0.0, 0.0));
  m.joints[0].point_j = Vec2(0.0, -0.5);  // link1: (0, -0.5) then (0.5, 0): as long
  EXPECT_EQ(output::defaultTracePoint(m, 0), Vec2(0.0, -0.5)) << "the first of equal lengths";
  m.joints[0].point_j = Vec2(0.5, 1e-13);  // within 1e-12 of J2's (0.5, 0): one point, mirrored
  EXPECT_EQ(output::defaultTracePoint(m, 0), Vec2(-0.5, -1e-13));
  // the page: the trace given is the default, and the page's own rule (its script) is the same
  const std::string csv = writeResult(io::makeChain(2), 3, "centre.csv");
  Model c = io::makeChain(2);
  c.joints[1].point_j = Vec2::Zero();
  c.joints.push_back(c.joints[1]);
  c.joints[2].name = "J3";
  c.joints[2].body_i = 1;
  c.joints[2].body_j = -1;
  c.joints[2].point_i = Vec2(0.0, 0.75);
  c.joints[2].point_j = Vec2(5.0, 5.0);
  const output::AnimationSummary s = output::writeAnimation(tmp("centre.html").string(), c, output::readResultCsv(csv), {});
  EXPECT_EQ(s.trace_body, 1);
  EXPECT_EQ(s.trace_point, Vec2(0.0, 0.75)) << "link2: its centre and (0, 0.75)";
  const std::string page = slurp(tmp("centre.html").string());
  EXPECT_NE(scriptText(page, "skymbd-model").find("\"trace\":[1,0,0.75]"), std::string::npos);
  EXPECT_NE(page.find("if (L.length === 1 && len2(L[0]) > 0) return [-L[0][0], -L[0][1]];"), std::string::npos)
      << "the page's rule (its script) is the one above";
}

TEST(Animation, ATraceBodyOutOfRangeOrAValueBeyondFloatIsRefused) {
  const Model chain = io::makeChain(3);
  const std::string csv = writeResult(chain, 5, "range.csv");
  for (const int b : {3, 7, -3}) {
    output::AnimationOptions o;
    o.trace_body = b;
    expectWriteError(chain, csv, o, "the animation's trace body " + std::to_string(b) + " is not a body of the model (3 bodies");
  }
  output::AnimationOptions none;
  none.trace_body = -1;
  EXPECT_EQ(output::writeAnimation(tmp("none.html").string(), chain, output::readResultCsv(csv), none).trace_body, -1);
  // a position beyond float32: refused, not cast (undefined behaviour); FLT_MAX itself is kept
  output::ResultTable t = output::readResultCsv(csv);
  const int x = t.require("link2.x");
  t.columns[x][3] = 1e39;
  try {
    output::writeAnimation(tmp("big.html").string(), chain, t, {});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(":5: column 'link2.x' is 1e+39, beyond float32"), std::string::npos) << w;
    EXPECT_EQ(w.find('\n'), std::string::npos) << w;
  }
  t.columns[x][3] = -static_cast<double>(FLT_MAX);
  EXPECT_NO_THROW(output::writeAnimation(tmp("big.html").string(), chain, t, {}));
  output::ResultTable p = output::readResultCsv(csv);
  p.columns[p.require("J1.fx")][1] = -3e300;
  output::AnimationOptions plot;
  plot.plot = {"J1.fx"};
  try {
    output::writeAnimation(tmp("big.html").string(), chain, p, plot);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(":3: column 'J1.fx' is -3e+300, beyond float32"), std::string::npos) << e.what();
  }
}

// ---- spatial models (dimension: 3): the three.js page (output::writeSpatialAnimation) ----

// the orientation of spatial body b at row r: a turn of r/20 + b rad about (1, 2, 2)/3
Quat spatialQuat(int b, int r) {
  const double a = r / 20.0 + b;
  const Vec3 u = Vec3(1, 2, 2) / 3.0;
  return Quat(std::cos(a / 2), std::sin(a / 2) * u.x(), std::sin(a / 2) * u.y(), std::sin(a / 2) * u.z());
}

// a spatial result written by the CSV writer: body b at row r at (b + r/10, -b, b/2 - r/100),
// turned by spatialQuat(b, r)
std::string writeSpatialResult(const Model& m, int rows, const std::string& name, double dt = 0.05) {
  const std::string p = tmp(name).string();
  output::CsvWriter w(p, m);
  const std::size_t nb = m.spatial.bodies.size();
  std::vector<double> q(7 * nb), zero(6 * nb, 0.0);
  for (int r = 0; r < rows; ++r) {
    for (std::size_t b = 0; b < nb; ++b) {
      const Quat e = spatialQuat(static_cast<int>(b), r);
      const double v[7] = {static_cast<double>(b) + r / 10.0, -static_cast<double>(b), 0.5 * static_cast<double>(b) - r / 100.0,
                           e.w(), e.x(), e.y(), e.z()};
      for (int k = 0; k < 7; ++k) q[7 * b + k] = v[k];
    }
    w.row(r * dt, q.data(), zero.data(), zero.data());
  }
  return p;
}

TEST(SpatialAnimation, ThePageHoldsThePositionsAndQuaternionsAndThreeJs) {
  const Model m = io::makeSpatialChain(3);
  ASSERT_EQ(m.dimension, 3);
  const int rows = 21;
  const std::string csv = writeSpatialResult(m, rows, "spatial3.csv");
  const std::string html = tmp("spatial3.html").string();
  const output::AnimationSummary s = output::writeAnimation(html, m, output::readResultCsv(csv), {});
  EXPECT_EQ(s.frames, rows);
  EXPECT_EQ(s.stride, 1);
  const std::string page = slurp(html);
  EXPECT_EQ(s.bytes, page.size());
  for (const char* p : {"{{TITLE}}", "{{MODEL_JSON}}", "{{FRAMES_B64}}", "{{SERIES_B64}}", "{{THREE_JS}}"})
    EXPECT_EQ(page.find(p), std::string::npos) << "placeholder " << p << " is left";
  // three.js, whole, in its own script (the page loads nothing)
  const std::string three = scriptText(page, "skymbd-three");
  EXPECT_EQ(three, std::string(output::kThreeJs));
  EXPECT_GT(three.size(), 400000u) << "not three.js";
  // its licence (MIT, which three.min.js does not carry) just before it, outside the script
  const std::size_t three_at = page.find("<script id=\"skymbd-three\""), series_end = page.find("</script>", page.find("<script id=\"skymbd-series\""));
  const std::string before = page.substr(series_end, three_at - series_end);
  EXPECT_NE(before.find("<!-- The script below is three.js"), std::string::npos) << before;
  EXPECT_NE(before.find("Copyright: \u00a9 2010-2017 three.js authors"), std::string::npos) << before;
  EXPECT_NE(before.find("License: Expat (MIT)"), std::string::npos) << before;
  EXPECT_NE(before.find("The above copyright notice and this permission notice shall be included in all copies"), std::string::npos);
  EXPECT_LT(before.find("-->"), before.size()) << "the comment is closed before the script";
  EXPECT_GT(before.find("-->"), before.find("SOFTWARE."));
  // its REVISION, in either quote (three.min.js: "111"; the unminified three.js: '111'), within
  // the range CMakeLists.txt accepts: r110 (BufferGeometry.setAttribute) to r143 (r144 removed
  // the *BufferGeometry names the page uses)
  const std::string rev = output::kThreeJsRevision;
  EXPECT_TRUE(three.find("REVISION=\"" + rev + "\"") != std::string::npos || three.find("REVISION = '" + rev + "'") != std::string::npos ||
              three.find("REVISION='" + rev + "'") != std::string::npos || three.find("REVISION = \"" + rev + "\"") != std::string::npos)
      << "r" << rev;
  ASSERT_FALSE(rev.empty());
  EXPECT_EQ(rev.find_first_not_of("0123456789"), std::string::npos) << rev;
  EXPECT_GE(std::atoi(rev.c_str()), 110) << "the page calls BufferGeometry.setAttribute (r110)";
  EXPECT_LE(std::atoi(rev.c_str()), 143) << "the page uses *BufferGeometry, removed in r144";
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  // every frame: x, y, z, qw, qx, qy, qz per body, the CSV's numbers as float32
  const std::vector<float> q = decodeFloats(scriptText(page, "skymbd-frames"));
  ASSERT_EQ(q.size(), static_cast<std::size_t>(rows) * 3 * 7);
  for (int r = 0; r < rows; ++r)
    for (int b = 0; b < 3; ++b) {
      const float* v = &q[(static_cast<std::size_t>(r) * 3 + b) * 7];
      const Quat e = spatialQuat(b, r);
      EXPECT_EQ(v[0], static_cast<float>(b + r / 10.0));
      EXPECT_EQ(v[1], static_cast<float>(-b));
      EXPECT_EQ(v[2], static_cast<float>(0.5 * b - r / 100.0));
      EXPECT_EQ(v[3], static_cast<float>(e.w())) << "row " << r << " body " << b;
      EXPECT_EQ(v[4], static_cast<float>(e.x()));
      EXPECT_EQ(v[5], static_cast<float>(e.y()));
      EXPECT_EQ(v[6], static_cast<float>(e.z()));
    }
  // the default plots: the traced (last) body's x, y, z
  const std::vector<float> series = decodeFloats(scriptText(page, "skymbd-series"));
  ASSERT_EQ(series.size(), static_cast<std::size_t>(rows) * 3);
  for (int r = 0; r < rows; ++r) {
    EXPECT_EQ(series[r], static_cast<float>(2 + r / 10.0));
    EXPECT_EQ(series[rows + r], -2.0f);
    EXPECT_EQ(series[2 * rows + r], static_cast<float>(1.0 - r / 100.0));
  }
  const std::string json = scriptText(page, "skymbd-model");
  EXPECT_EQ(json.find("NaN"), std::string::npos);
  EXPECT_EQ(json.find("nan"), std::string::npos);
  EXPECT_NE(json.find("\"dimension\":3,\"gravity\":[0,-9.8100000000000005,0]"), std::string::npos) << json.substr(0, 300);
  EXPECT_NE(json.find("\"bodies\":[\"link1\",\"link2\",\"link3\"]"), std::string::npos) << json.substr(0, 300);
  // the chain's joints: revolute about body z, the first to the ground at the origin
  EXPECT_NE(json.find("{\"name\":\"J1\",\"type\":\"revolute\",\"bi\":-1,\"bj\":0,\"pi\":[0,0,0],\"pj\":[-0.5,0,0],"
                      "\"ai\":[0,0,1],\"aj\":[0,0,1]"),
            std::string::npos)
      << json.substr(0, 600);
  EXPECT_NE(json.find("\"times\":[0,0.050000000000000003,0.10000000000000001"), std::string::npos);
  EXPECT_NE(json.find("\"series\":[\"link3.x\",\"link3.y\",\"link3.z\"]"), std::string::npos);
  // the last link has one joint point, (-0.5, 0, 0) in its frame: its free end is traced
  EXPECT_EQ(s.trace_body, 2);
  EXPECT_EQ(s.trace_point3, Vec3(0.5, 0.0, 0.0));
  EXPECT_NE(json.find("\"trace\":[2,0.5,0,0]"), std::string::npos);
  EXPECT_NE(json.find("\"three\":\"" + rev + "\"}"), std::string::npos);
}

TEST(SpatialAnimation, TheTracedPointAndPlotsAreThoseAsked) {
  const Model m = io::makeSpatialChain(2);
  const std::string csv = writeSpatialResult(m, 4, "spatial2.csv");
  output::AnimationOptions o;
  o.trace_body = 0;
  o.trace_point3 = Vec3(0.25, -0.5, 0.125);
  o.plot = {"link1.qz", "link2.y"};
  const output::AnimationSummary s = output::writeAnimation(tmp("spatial2.html").string(), m, output::readResultCsv(csv), o);
  EXPECT_EQ(s.trace_body, 0);
  EXPECT_EQ(s.trace_point3, Vec3(0.25, -0.5, 0.125));
  const std::string page = slurp(tmp("spatial2.html").string());
  EXPECT_NE(scriptText(page, "skymbd-model").find("\"series\":[\"link1.qz\",\"link2.y\"],\"trace\":[0,0.25,-0.5,0.125]"),
            std::string::npos);
  const std::vector<float> series = decodeFloats(scriptText(page, "skymbd-series"));
  ASSERT_EQ(series.size(), 8u);
  for (int r = 0; r < 4; ++r) {
    EXPECT_EQ(series[r], static_cast<float>(spatialQuat(0, r).z()));
    EXPECT_EQ(series[4 + r], -1.0f);
  }
  // the default trace point of a body with two joint points: the farther one
  Model two = io::makeSpatialChain(2);
  two.spatial.joints[1].geometry.point_i = Vec3(0.5, 0.25, 0.0);
  EXPECT_EQ(output::defaultTracePoint3(two, 0), Vec3(0.5, 0.25, 0.0));
  EXPECT_EQ(output::defaultTracePoint3(two, 1), Vec3(0.5, 0.0, 0.0)) << "one point: mirrored";
}

TEST(SpatialAnimation, ALongResultIsThinnedWithinTheBudget) {
  const Model m = io::makeSpatialChain(2);
  const int rows = 101;
  const std::string csv = writeSpatialResult(m, rows, "spatial_long.csv", 0.01);
  output::AnimationOptions o;
  o.max_frame_bytes = 2 * 7 * sizeof(float) * 30;  // 30 frames of 2 bodies
  const output::AnimationSummary s = output::writeAnimation(tmp("spatial_long.html").string(), m, output::readResultCsv(csv), o);
  EXPECT_EQ(s.stride, 4);
  EXPECT_EQ(s.frames, 26);
  const std::vector<float> q = decodeFloats(scriptText(slurp(tmp("spatial_long.html").string()), "skymbd-frames"));
  ASSERT_EQ(q.size(), static_cast<std::size_t>(s.frames) * 14);
  EXPECT_EQ(q[7], static_cast<float>(1 + 0.0)) << "frame 0, body 2's x";
  EXPECT_EQ(q[14 + 0], static_cast<float>(4 / 10.0)) << "frame 1 is row 4";
  EXPECT_EQ(q[q.size() - 14], static_cast<float>((rows - 1) / 10.0)) << "the last row is kept";
  EXPECT_EQ(q[q.size() - 14 + 6], static_cast<float>(spatialQuat(0, rows - 1).z()));
}

TEST(SpatialAnimation, ANameCannotEndThePagesScript) {
  Model m = io::makeSpatialChain(1);
  m.spatial.bodies[0].name = "a</script><b>";
  const std::string csv = writeSpatialResult(m, 2, "spatial_evil.csv");
  output::writeAnimation(tmp("spatial_evil.html").string(), m, output::readResultCsv(csv), {});
  const std::string page = slurp(tmp("spatial_evil.html").string());
  EXPECT_EQ(page.find("a</script>"), std::string::npos);
  EXPECT_NE(page.find("a\\u003c/script\\u003e\\u003cb\\u003e"), std::string::npos);
}

TEST(SpatialAnimation, AResultThatIsNotOfTheModelIsRefused) {
  const Model spatial = io::makeSpatialChain(3), planar = io::makeChain(3);
  const std::string scsv = writeSpatialResult(spatial, 5, "of_spatial.csv"), pcsv = writeResult(planar, 5, "of_planar.csv");
  // the same body names: a planar result for the spatial model and the other way round
  expectWriteError(spatial, pcsv, {}, "of_planar.csv:1: no column 'link1.z': the result is not of model");
  expectWriteError(spatial, pcsv, {}, "(it is a planar result: its bodies have phi, not a quaternion)");
  expectWriteError(planar, scsv, {}, "of_spatial.csv:1: no column 'link1.phi': the result is not of model");
  expectWriteError(planar, scsv, {}, "(it is a spatial result: its bodies have a quaternion, not phi)");
  expectWriteError(io::makeSpatialChain(4), scsv, {}, "no columns of body 'link4' (3 of the model's 4 bodies are in the result");
  Model renamed = io::makeSpatialChain(3);
  for (int b = 0; b < 3; ++b) renamed.spatial.bodies[b].name = "arm" + std::to_string(b + 1);
  expectWriteError(renamed, scsv, {}, ":1: no column 'arm1.x': the result is not of model");
  expectWriteError(spatial, write("spatial_norows.csv", output::csvHeader(spatial) + "\n"), {}, "no rows to animate");
  output::AnimationOptions o;
  o.plot = {"link1.phi"};
  expectWriteError(spatial, scsv, o, "no column 'link1.phi'");
  // a quaternion that is not of norm 1, a cell empty, times that go back: the row named
  const std::string text = slurp(scsv);
  const auto header_end = text.find('\n');
  const std::string header = text.substr(0, header_end);
  const auto withRow3 = [&](const std::string& name, int column, const std::string& cell, double t = -1) {
    std::istringstream in(text);
    std::string line, out;
    for (int k = 0; std::getline(in, line); ++k) {
      if (k == 3) {
        std::vector<std::string> cells;
        std::istringstream row(line);
        for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
        if (column >= 0) cells[column] = cell;
        if (t >= 0) cells[0] = std::to_string(t);
        line.clear();
        for (std::size_t c = 0; c < cells.size(); ++c) line += (c ? "," : "") + cells[c];
      }
      out += line + "\n";
    }
    return write(name, out);
  };
  const int qw2 = 1 + 19 + 3;  // link2.qw
  ASSERT_EQ(output::readResultCsv(scsv).names[qw2], "link2.qw");
  expectWriteError(spatial, withRow3("spatial_quat.csv", qw2, "0.2"), {},
                   "spatial_quat.csv:4: the quaternion of body 'link2' (link2.qw ... .qz) has norm");
  expectWriteError(spatial, withRow3("spatial_quat.csv", qw2, "0.2"), {}, ", not 1: not an orientation");
  expectWriteError(spatial, withRow3("spatial_empty.csv", 1 + 2, ""), {}, "spatial_empty.csv:4: column 'link1.z' is empty");
  expectWriteError(spatial, withRow3("spatial_back.csv", -1, "", 0.0), {}, "spatial_back.csv:4: t = 0 does not increase");
}

// the default trace point of a spatial body: the same rule as the planar one (and the page's)
TEST(SpatialAnimation, TheDefaultTracePointCountsTheCentreAndTakesTheFirstOfEqualLengths) {
  Model m = io::makeSpatialChain(2);  // J1: ground - link1 (-0.5, 0, 0); J2: link1 (0.5, 0, 0) - link2 (-0.5, 0, 0)
  m.spatial.joints[0].geometry.point_j = Vec3::Zero();  // link1: its centre and (0.5, 0, 0)
  EXPECT_EQ(output::defaultTracePoint3(m, 0), Vec3(0.5, 0.0, 0.0)) << "the centre is a point: not mirrored";
  EXPECT_EQ(output::defaultTracePoint3(m, 1), Vec3(0.5, 0.0, 0.0)) << "one point: mirrored";
  m.spatial.joints[1].geometry.point_j = Vec3::Zero();
  EXPECT_EQ(output::defaultTracePoint3(m, 1), Vec3(0.0, 0.0, 0.0)) << "its centre only";
  m.spatial.joints[0].geometry.point_j = Vec3(0.0, 0.0, -0.5);  // then (0.5, 0, 0): as long
  EXPECT_EQ(output::defaultTracePoint3(m, 0), Vec3(0.0, 0.0, -0.5)) << "the first of equal lengths";
  // in the page: the default given, and the page's own rule the same
  Model c = io::makeSpatialChain(2);
  c.spatial.joints[1].geometry.point_j = Vec3::Zero();
  c.spatial.joints.push_back(c.spatial.joints[1]);
  c.spatial.joints[2].name = "J3";
  c.spatial.joints[2].type = JointType3::spherical;
  c.spatial.joints[2].body_i = 1;
  c.spatial.joints[2].body_j = -1;
  c.spatial.joints[2].geometry.point_i = Vec3(0.0, 0.75, 0.0);
  c.spatial.joints[2].geometry.point_j = Vec3(5.0, 5.0, 0.0);
  const std::string csv = writeSpatialResult(io::makeSpatialChain(2), 3, "spatial_centre.csv");
  const output::AnimationSummary s = output::writeAnimation(tmp("spatial_centre.html").string(), c, output::readResultCsv(csv), {});
  EXPECT_EQ(s.trace_point3, Vec3(0.0, 0.75, 0.0)) << "link2: its centre and (0, 0.75, 0)";
  const std::string page = slurp(tmp("spatial_centre.html").string());
  EXPECT_NE(scriptText(page, "skymbd-model").find("\"trace\":[1,0,0.75,0]"), std::string::npos);
  EXPECT_NE(page.find("if (L.length === 1 && len2(L[0]) > 0) return [-L[0][0], -L[0][1], -L[0][2]];"), std::string::npos);
}

TEST(SpatialAnimation, APlanarModelATraceBodyOutOfRangeOrAValueBeyondFloatIsRefused) {
  const Model m = io::makeSpatialChain(2);
  const std::string csv = writeSpatialResult(m, 4, "spatial_range.csv");
  try {
    output::writeSpatialAnimation(tmp("sp_planar.html").string(), io::makeChain(2), output::readResultCsv(csv), {});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("which is not spatial (dimension 2, not 3)"), std::string::npos) << e.what();
  }
  for (const int b : {2, -3}) {
    output::AnimationOptions o;
    o.trace_body = b;
    expectWriteError(m, csv, o, "the animation's trace body " + std::to_string(b) + " is not a body of the model (2 bodies: 0 to 1");
  }
  output::ResultTable t = output::readResultCsv(csv);
  t.columns[t.require("link1.z")][2] = 4e38;
  try {
    output::writeAnimation(tmp("sp_big.html").string(), m, t, {});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(":4: column 'link1.z' is 4e+38, beyond float32"), std::string::npos) << e.what();
  }
}

// the double pendulum run, its CSV and its page: at every row each joint's point on body i, from
// the body's position and quaternion [w, x, y, z] (scalar first, body axes to global; Eigen's
// rotation, no formula of the page), is its point on body j: the convention of the columns, and
// of the page's frames (float32: within 1e-6 too), checked on a real motion
TEST(SpatialAnimation, EachJointsTwoPointsMeetInEveryRowAndFrame) {
  const Model m = io::readModelFile(std::string(SKYMBD_SOURCE_DIR) + "/examples/spatial/double_pendulum.yaml");
  ASSERT_EQ(m.dimension, 3);
  ASSERT_EQ(m.spatial.joints.size(), 2u);
  System sys(m);
  auto solver = makeLinearSolver("proposed");
  solver->analyze(sys);
  SimulationOptions so = SimulationOptions::fromSettings(m.settings);
  so.t_end = 2.0;
  so.tol = 1e-10;
  so.nr_tol = 1e-12;
  const std::string csv = tmp("joints_pendulum.csv").string();
  {
    output::CsvWriter w(csv, m);
    Simulation sim(sys, *solver, so);
    sim.run([&](double t, const double* q, const double* qd, const double* qdd, const double*) {
      w.row(t, q, qd, qdd);
      return true;
    });
    w.finish("complete");
  }
  const output::ResultTable t = output::readResultCsv(csv);
  ASSERT_EQ(t.rows(), 201);
  const std::string html = tmp("joints_pendulum.html").string();
  output::writeAnimation(html, m, t, {});
  const std::vector<float> frames = decodeFloats(scriptText(slurp(html), "skymbd-frames"));
  ASSERT_EQ(frames.size(), 201u * 2 * 7);
  const char* const q7[] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  // body b's point s (body axes; b < 0: the ground, s global) from v = x, y, z, qw, qx, qy, qz;
  // conjugate: the quaternion's conjugate (a wrong convention, for the check that this can fail)
  const auto world = [](const double* v, int b, const Vec3& s, bool conjugate = false) -> Vec3 {
    if (b < 0) return s;
    Eigen::Quaterniond e(v[0 + 3], v[1 + 3], v[2 + 3], v[3 + 3]);
    if (conjugate) e = e.conjugate();
    return Vec3(v[0], v[1], v[2]) + e.normalized().toRotationMatrix() * s;
  };
  double worst = 0, worst_frame = 0, wrong = 0;
  for (int r = 0; r < t.rows(); ++r) {
    double row[2][7], frame[2][7];
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 7; ++c) {
        row[b][c] = t.columns[t.require(m.spatial.bodies[b].name + "." + q7[c])][r];
        frame[b][c] = frames[(static_cast<std::size_t>(r) * 2 + b) * 7 + c];
      }
    for (const Joint3& j : m.spatial.joints) {
      const double* ri = j.body_i >= 0 ? row[j.body_i] : nullptr;
      const double* rj = j.body_j >= 0 ? row[j.body_j] : nullptr;
      const Vec3 pi = world(ri, j.body_i, j.geometry.point_i), pj = world(rj, j.body_j, j.geometry.point_j);
      EXPECT_LT((pi - pj).norm(), 1e-6) << "row " << r << " joint " << j.name;
      worst = std::max(worst, (pi - pj).norm());
      wrong = std::max(wrong, (world(ri, j.body_i, j.geometry.point_i, true) - world(rj, j.body_j, j.geometry.point_j, true)).norm());
      const double* fi = j.body_i >= 0 ? frame[j.body_i] : nullptr;
      const double* fj = j.body_j >= 0 ? frame[j.body_j] : nullptr;
      const double d = (world(fi, j.body_i, j.geometry.point_i) - world(fj, j.body_j, j.geometry.point_j)).norm();
      EXPECT_LT(d, 1e-6) << "the page's frame " << r << " joint " << j.name;
      worst_frame = std::max(worst_frame, d);
    }
  }
  EXPECT_GT(wrong, 1e-2) << "with the quaternion's conjugate the joints come apart (the check can fail)";
  std::printf("joint points apart by at most %.3g (CSV), %.3g (the page's float32 frames); %.3g conjugated\n", worst, worst_frame,
              wrong);
}

}  // namespace
}  // namespace skymbd
