// CSV result files: every number as printf's %.17g, read back as the double written, in rows
// longer than the writer's buffer.
#include "io/model_io.hpp"
#include "output/csv_reader.hpp"
#include "output/csv_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace skymbd;

std::string temporaryPath(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("skymbd_csv_") + name + ".csv")).string();
}

// doubles of every kind: random bit patterns (subnormals among them), integers, decimals,
// signed zeros, the extremes
std::vector<double> awkwardNumbers(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  const double special[] = {0.0, -0.0, 1.0, -1.0, 0.1, 1e21, 1e-5, 123456789012345678.0,
                            std::numeric_limits<double>::max(), std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::denorm_min()};
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    switch (i % 4) {
      case 0: {
        double d;
        do {
          const std::uint64_t bits = g();
          std::memcpy(&d, &bits, sizeof d);
        } while (!std::isfinite(d));
        v[i] = d;
        break;
      }
      case 1: v[i] = u(g); break;
      case 2: v[i] = std::round(u(g) * 1000.0); break;
      default: v[i] = special[(i / 4) % (sizeof special / sizeof special[0])];
    }
  }
  return v;
}

std::vector<std::string> splitLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) cells.push_back(c);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

TEST(CsvWriter, RowsLongerThanItsBufferHoldPrintfsTextOfEveryDouble) {
  // 3000 bodies: 27 001 numbers a row, about 600 kB, against the writer's 64 kB pieces
  const Model m = io::makeChain(3000);
  const int nq = 3 * static_cast<int>(m.bodies.size());
  const std::vector<std::string> extra = {"e.a", "e.b", "e.c"};
  const std::string path = temporaryPath("long_rows");
  std::vector<std::vector<double>> written;
  {
    output::CsvWriter w(path, m, extra);
    w.setBlankColumns({false, true, false});
    for (int r = 0; r < 3; ++r) {
      const std::vector<double> v = awkwardNumbers(static_cast<std::size_t>(1 + 3 * nq + 3), 11 + r);
      w.row(v[0], v.data() + 1, v.data() + 1 + nq, v.data() + 1 + 2 * nq, v.data() + 1 + 3 * nq);
      written.push_back(v);
    }
    w.finish("ok");
  }
  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));  // the header
  for (int r = 0; r < 3; ++r) {
    ASSERT_TRUE(std::getline(in, line)) << "row " << r;
    const std::vector<std::string> cells = splitLine(line);
    const std::vector<double>& v = written[static_cast<std::size_t>(r)];
    ASSERT_EQ(cells.size(), 1 + 9 * m.bodies.size() + extra.size());
    // t, then per body x, y, phi, vx, vy, w, ax, ay, alpha: q, qd, qdd by body
    auto expected = [&](std::size_t c) -> double {
      if (c == 0) return v[0];
      if (c > 9 * m.bodies.size()) return v[1 + 3 * static_cast<std::size_t>(nq) + (c - 1 - 9 * m.bodies.size())];
      const std::size_t b = (c - 1) / 9, k = (c - 1) % 9;
      return v[1 + (k / 3) * static_cast<std::size_t>(nq) + 3 * b + k % 3];
    };
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c == 1 + 9 * m.bodies.size() + 1) {
        EXPECT_EQ(cells[c], "") << "the blank column, row " << r;
        continue;
      }
      char text[64];
      std::snprintf(text, sizeof text, "%.17g", expected(c));
      ASSERT_EQ(cells[c], text) << "row " << r << ", cell " << c;
    }
  }
  EXPECT_FALSE(std::getline(in, line) && !line.empty());
  // and the reader's doubles are the ones written, to the bit
  const output::ResultTable t = output::readResultCsv(path);
  ASSERT_EQ(t.rows(), 3);
  for (int r = 0; r < 3; ++r) {
    const double a = t.columns[0][static_cast<std::size_t>(r)], b = written[static_cast<std::size_t>(r)][0];
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
    const double x = t.columns[t.require("link3000.alpha")][static_cast<std::size_t>(r)];
    const double y = written[static_cast<std::size_t>(r)][1 + 2 * static_cast<std::size_t>(nq) + 3 * 2999 + 2];
    EXPECT_EQ(std::memcmp(&x, &y, sizeof x), 0);
  }
  std::filesystem::remove(path);
}

TEST(CsvWriter, ARowAfterFinishIsRefusedNotACrash) {
  const Model m = io::makeChain(2);
  const std::string path = temporaryPath("after_finish");
  output::CsvWriter w(path, m);
  const std::vector<double> z(6, 0.0);
  w.row(0.0, z.data(), z.data(), z.data());
  w.finish("ok");
  EXPECT_THROW(w.row(0.1, z.data(), z.data(), z.data()), std::logic_error);
  EXPECT_EQ(w.rows(), 1);
  std::filesystem::remove(path);
}

}  // namespace
