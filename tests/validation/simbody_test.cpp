// skymbd against Simbody 3.7 (validation/simbody_ref: relative coordinates, RK Merson), both run as
// programs on the same mechanisms: angles to 1e-6 rad, accelerations to 1e-4 of each column's
// range, at every report time of a window over which both are converged.
//
// Windows, measured with skymbd tol = nr_tol = 1e-10 and Simbody accuracy 1e-10 (and 1e-12):
// - chain7 is chaotic. skymbd and Simbody 1e-10 agree to 1e-6 rad in all angles up to t = 8.2 s
//   (the same window as Simbody 1e-10 against Simbody 1e-12, validation/README.md: the limit is
//   Simbody's; skymbd 1e-10 against Simbody 1e-12 holds to 8.95 s), accelerations to 1e-4 of
//   their range up to 9.3 s. Over [0, 6] s (used here): 1.0e-8 rad, 3.6e-8 of the range.
// - fourbar (one degree of freedom, not chaotic): agreement holds over the whole [0, 10] s run:
//   1.6e-7 rad and 2.5e-7 of the range against Simbody 1e-10 (whose own error it is: skymbd 1e-10
//   against Simbody 1e-12 differs by 5.2e-9 rad).
// Both programs take about a second per case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;

const std::string kCli = SKYMBD_CLI;
const std::string kSource = SKYMBD_SOURCE_DIR;
const std::string kSimbody = SKYMBD_SIMBODY_REF;

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

Table readCsv(const fs::path& p) {
  Table t;
  std::ifstream in(p);
  std::string line;
  if (!std::getline(in, line)) return t;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) t.header.push_back(h);
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ls(line);
    for (std::string v; std::getline(ls, v, ',');) r.push_back(std::strtod(v.c_str(), nullptr));
    if (r.size() == t.header.size()) t.rows.push_back(std::move(r));
  }
  return t;
}

struct Agreement {
  double angle = 0.0;         // max |phi difference| [rad]
  double acceleration = 0.0;  // max |difference| / (max - min of Simbody's column)
  int times = 0;
};

// skymbd's rows matched by t to Simbody's, every body column of Simbody's header
Agreement agreement(const Table& sky, const Table& sim) {
  Agreement a;
  const auto ends = [](const std::string& s, const std::string& e) {
    return s.size() > e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
  };
  std::size_t k = 0;
  std::vector<std::pair<std::size_t, std::size_t>> match;
  for (std::size_t i = 0; i < sim.rows.size(); ++i) {
    while (k < sky.rows.size() && sky.rows[k][0] < sim.rows[i][0] - 1e-9) ++k;
    if (k < sky.rows.size() && std::abs(sky.rows[k][0] - sim.rows[i][0]) <= 1e-9) match.emplace_back(k, i);
  }
  a.times = static_cast<int>(match.size());
  for (std::size_t c = 1; c < sim.header.size(); ++c) {
    const std::string& name = sim.header[c];
    const int sc = sky.column(name);
    EXPECT_GE(sc, 0) << name;
    if (sc < 0) continue;
    const bool angle = ends(name, ".phi");
    const bool acc = ends(name, ".ax") || ends(name, ".ay") || ends(name, ".alpha");
    if (!angle && !acc) continue;
    double lo = INFINITY, hi = -INFINITY, diff = 0.0;
    for (const auto& [ks, ib] : match) {
      const double v = sim.rows[ib][c];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      diff = std::max(diff, std::abs(sky.rows[ks][static_cast<std::size_t>(sc)] - v));
    }
    if (angle) a.angle = std::max(a.angle, diff);
    if (acc) a.acceleration = std::max(a.acceleration, hi > lo ? diff / (hi - lo) : diff);
  }
  return a;
}

class SimbodyReference : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("skymbd_simbody_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // runs both programs; model: examples/<model>.yaml, mech: simbody_ref's mechanism arguments
  Agreement compare(const std::string& model, const std::string& mech, double t_end, double dt, int times) {
    const fs::path sky = dir_ / "skymbd.csv", sim = dir_ / "simbody.csv";
    char opts[128];
    std::snprintf(opts, sizeof opts, " --t-end %g --report-step %g", t_end, dt);
    const std::string a = quote(kCli) + " run " + quote(kSource + "/examples/" + model + ".yaml") + " -o " +
                          quote(sky.string()) + " --tol 1e-10 --nr-tol 1e-10 -q" + opts;
    std::snprintf(opts, sizeof opts, " --accuracy 1e-10 --t-end %g --dt %g", t_end, dt);
    const std::string b = quote(kSimbody) + " " + mech + " -o " + quote(sim.string()) + opts + " >/dev/null 2>&1";
    EXPECT_EQ(std::system(a.c_str()), 0) << a;
    EXPECT_EQ(std::system(b.c_str()), 0) << b;
    const Agreement g = agreement(readCsv(sky), readCsv(sim));
    EXPECT_EQ(g.times, times);
    std::printf("%s over [0, %g] s: max angle difference %.3e rad, max acceleration difference %.3e of the range\n",
                model.c_str(), t_end, g.angle, g.acceleration);
    return g;
  }
  fs::path dir_;
};

TEST_F(SimbodyReference, Chain7AgreesOverSixSeconds) {
  const Agreement g = compare("chain7", "chain 7", 6.0, 0.05, 121);
  EXPECT_LE(g.angle, 1e-6);
  EXPECT_LE(g.acceleration, 1e-4);
}

TEST_F(SimbodyReference, FourbarAgreesOverTenSeconds) {
  const Agreement g = compare("fourbar", "fourbar", 10.0, 0.02, 501);
  EXPECT_LE(g.angle, 1e-6);
  EXPECT_LE(g.acceleration, 1e-4);
}

// ---- spatial models (issue 14): examples/spatial/, written by simbody_ref with its mechanism ----

// max differences of every column of Simbody's header: positions (x, y, z) [m], quaternions (up
// to sign, per row) and velocities (linear, angular in global axes) absolute, accelerations
// relative to each column's range
struct SpatialAgreement {
  double position = 0.0, orientation = 0.0, velocity = 0.0, acceleration = 0.0;
  int times = 0;
};

SpatialAgreement spatialAgreement(const Table& sky, const Table& sim) {
  SpatialAgreement a;
  std::vector<std::pair<std::size_t, std::size_t>> match;
  std::size_t k = 0;
  for (std::size_t i = 0; i < sim.rows.size(); ++i) {
    while (k < sky.rows.size() && sky.rows[k][0] < sim.rows[i][0] - 1e-9) ++k;
    if (k < sky.rows.size() && std::abs(sky.rows[k][0] - sim.rows[i][0]) <= 1e-9) match.emplace_back(k, i);
  }
  a.times = static_cast<int>(match.size());
  const auto suffix = [](const std::string& s) { return s.substr(s.rfind('.') + 1); };
  for (std::size_t c = 1; c < sim.header.size(); ++c) {
    const std::string& name = sim.header[c];
    const std::string q = suffix(name);
    const int sc = sky.column(name);
    EXPECT_GE(sc, 0) << name;
    if (sc < 0) continue;
    const bool quat = q == "qw" || q == "qx" || q == "qy" || q == "qz";
    const bool acc = q == "ax" || q == "ay" || q == "az" || q.rfind("alpha", 0) == 0;
    const bool vel = q[0] == 'v' || q[0] == 'w';
    const std::string body = name.substr(0, name.rfind('.'));
    const int sim_qw = sim.column(body + ".qw"), sky_qw = sky.column(body + ".qw");
    double lo = INFINITY, hi = -INFINITY, diff = 0.0;
    for (const auto& [ks, ib] : match) {
      const double v = sim.rows[ib][c];
      double x = sky.rows[ks][static_cast<std::size_t>(sc)];
      if (quat) {  // the sign of the whole quaternion: the one closer to Simbody's
        double dot = 0.0;
        for (int e = 0; e < 4; ++e) dot += sim.rows[ib][sim_qw + e] * sky.rows[ks][sky_qw + e];
        if (dot < 0) x = -x;
      }
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      diff = std::max(diff, std::abs(x - v));
    }
    if (acc) a.acceleration = std::max(a.acceleration, hi > lo ? diff / (hi - lo) : diff);
    else if (quat) a.orientation = std::max(a.orientation, diff);
    else if (vel) a.velocity = std::max(a.velocity, diff);
    else a.position = std::max(a.position, diff);
  }
  return a;
}

class SimbodySpatial : public SimbodyReference {
 protected:
  // skymbd on examples/spatial/<model>.yaml at tol, Simbody's mechanism at accuracy 1e-12
  SpatialAgreement compareSpatial(const std::string& model, const std::string& mech, double tol, double t_end,
                                  double dt, int times) {
    const fs::path sky = dir_ / "skymbd.csv", sim = dir_ / "simbody.csv";
    char opts[160];
    std::snprintf(opts, sizeof opts, " --tol %g --nr-tol %g --t-end %g --report-step %g", tol, tol, t_end, dt);
    const std::string a = quote(kCli) + " run " + quote(kSource + "/examples/spatial/" + model + ".yaml") + " -o " +
                          quote(sky.string()) + " -q" + opts;
    std::snprintf(opts, sizeof opts, " --accuracy 1e-12 --t-end %g --dt %g", t_end, dt);
    const std::string b = quote(kSimbody) + " " + mech + " -o " + quote(sim.string()) + opts + " >/dev/null 2>&1";
    EXPECT_EQ(std::system(a.c_str()), 0) << a;
    EXPECT_EQ(std::system(b.c_str()), 0) << b;
    const SpatialAgreement g = spatialAgreement(readCsv(sky), readCsv(sim));
    EXPECT_EQ(g.times, times);
    std::printf("%s over [0, %g] s at tol %g: positions %.3e m, quaternions %.3e, velocities %.3e, accelerations "
                "%.3e of the range\n",
                model.c_str(), t_end, tol, g.position, g.orientation, g.velocity, g.acceleration);
    return g;
  }
};

void expectWithin(const SpatialAgreement& g, double tol) {
  EXPECT_LE(g.position, tol);
  EXPECT_LE(g.orientation, tol);
  EXPECT_LE(g.velocity, tol);
  EXPECT_LE(g.acceleration, tol);
}

TEST_F(SimbodySpatial, DoublePendulumOnSphericalJointsAgreesOverFiveSeconds) {
  const SpatialAgreement g = compareSpatial("double_pendulum", "spatial-double-pendulum", 1e-12, 5.0, 0.01, 501);
  expectWithin(g, 1e-7);
}

TEST_F(SimbodySpatial, SpatialFourbarRssrAgreesOverFiveSeconds) {
  const SpatialAgreement g = compareSpatial("rssr", "spatial-fourbar", 1e-12, 5.0, 0.01, 501);
  expectWithin(g, 1e-7);
}

TEST_F(SimbodySpatial, ChainOnRevoluteJointsWithTurnedAxesAgrees) {
  // at 1e-12: without the acceleration analysis' refinement of spatial solves (Analyzer), the
  // rounding of the rods' spin accelerations (J_xx = 5e-5 kg m^2: C's entries span 2e4) met the
  // paper norm's error per unit step from 1e-11 on as the chain whips, and the steps collapsed
  const SpatialAgreement g = compareSpatial("spatial_chain7_revolute", "spatial-chain 7", 1e-12, 5.0, 0.01, 501);
  expectWithin(g, 1e-7);
}

}  // namespace
