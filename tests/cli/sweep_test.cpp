// `skymbd sweep` as a user meets it (docs/sweep.md): a grid sweep of the fourbar whose table
// equals, to the last bit, separate `skymbd run`s of the same modified models; list and random
// designs (the same seed the same table, values within bounds); a run the values make invalid
// and a run that fails are recorded with their errors while the others complete (exit 3); bad
// study files: one line "file:line:col: message", exit 2, nothing run; --jobs 2 gives the table
// of --jobs 1, byte for byte; the table as HDF5 (-o *.h5) holds the CSV's values to the last
// bit, its errors, and is the same bytes for any --jobs. The same for spatial base models (dimension: 3): their columns
// (x .. alphaz), paths into their bodies, joints, forces, gravity and settings.
#include "cli/cli_support.hpp"
#include "output/h5_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace skymbd::test;

const std::string kFourbar = kSource + "/examples/fourbar.yaml";

class Sweep : public CliFixture<Sweep> {
 public:
  static constexpr const char* kName = "sweep";
};

// a CSV line's cells (RFC 4180: "" in a quoted cell is one quote)
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (c == '"' && quoted && k + 1 < line.size() && line[k + 1] == '"') {
      cur += c;
      ++k;
    } else if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else cur += c;
  }
  out.push_back(cur);
  return out;
}

// a CSV as its header and rows of cells (by column name)
struct Table {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
};
Table readTable(const fs::path& p) {
  Table t;
  const std::vector<std::string> lines = linesOf(slurp(p));
  if (lines.empty()) return t;
  t.header = split(lines[0]);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> cells = split(lines[i]);
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < cells.size() && k < t.header.size(); ++k) row[t.header[k]] = cells[k];
    t.rows.push_back(row);
  }
  return t;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// the grid: coupler mass x gravity, t_end 1 for every run; the outputs of every kind
const char* kGridStudy = R"(# a grid over two parameters
model: MODEL
design: grid
parameters:
  - {path: bodies.coupler.mass, values: [3, 3.5]}
  - {path: "gravity[1]", from: -9.81, to: -5, count: 3}
outputs:
  - {column: crank.phi, at: [0.5, 1]}
  - {column: follower.vy, at: [0.33]}
  - {column: crank.w, max: true}
  - {column: coupler.x, min: true}
  - final: [crank.phi, crank.w]
simulation: {t_end: 1}
)";

std::string withModel(const std::string& study, const std::string& model = kFourbar) {
  return replaced(study, "MODEL", model);
}

TEST_F(Sweep, GridEqualsSeparateRunsToTheLastBit) {
  const std::string study = write("grid.yaml", withModel(kGridStudy));
  const Outcome o = run("sweep " + quote(study) + " -o " + quote(path("grid.csv").string()));
  ASSERT_EQ(o.code, 0) << o.err << o.out;
  const Table t = readTable(path("grid.csv"));
  const std::vector<std::string> want = {"run", "bodies.coupler.mass", "gravity[1]", "crank.phi@0.5", "crank.phi@1",
                                         "follower.vy@0.33", "max(crank.w)", "t_max(crank.w)", "min(coupler.x)",
                                         "t_min(coupler.x)", "final(crank.phi)", "final(crank.w)", "steps", "status", "error"};
  EXPECT_EQ(t.header, want);
  ASSERT_EQ(t.rows.size(), 6u);
  const std::string base = slurp(kFourbar);
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& row = t.rows[i];
    EXPECT_EQ(row.at("run"), std::to_string(i));
    EXPECT_EQ(row.at("status"), "ok") << row.at("error");
    EXPECT_EQ(row.at("bodies.coupler.mass"), i < 3 ? "3" : "3.5");  // the last parameter varies fastest
    if (i % 3 != 1) {
      EXPECT_EQ(row.at("gravity[1]"), i % 3 == 0 ? "-9.81" : "-5");  // from and to as written
    }
    // the same model by hand, run by skymbd run
    std::string m = replaced(base, "mass: 3,", "mass: " + row.at("bodies.coupler.mass") + ",");
    m = replaced(m, "gravity: [0, -9.81]", "gravity: [0, " + row.at("gravity[1]") + "]");
    m = replaced(m, "simulation: {t_end: 5,", "simulation: {t_end: 1,");
    const std::string model = write("model" + std::to_string(i) + ".yaml", m);
    const fs::path out = path("run" + std::to_string(i) + ".csv");
    const Outcome r = run("run " + quote(model) + " -o " + quote(out.string()) + " -q");
    ASSERT_EQ(r.code, 0) << r.err;
    const Table res = readTable(out);
    ASSERT_GT(res.rows.size(), 2u);
    const auto col = [&](std::size_t k, const std::string& c) { return std::strtod(res.rows[k].at(c).c_str(), nullptr); };
    const auto cell = [&](const std::string& c) { return std::strtod(row.at(c).c_str(), nullptr); };
    const auto rowAt = [&](double when) {
      for (std::size_t k = 0; k < res.rows.size(); ++k)
        if (std::abs(col(k, "t") - when) < 1e-9) return k;
      ADD_FAILURE() << "no report at t = " << when;
      return std::size_t{0};
    };
    EXPECT_EQ(cell("crank.phi@0.5"), col(rowAt(0.5), "crank.phi"));
    EXPECT_EQ(cell("crank.phi@1"), col(rowAt(1.0), "crank.phi"));
    // 0.33 lies between the reports 0.32 and 0.34: linear between them
    const std::size_t a = rowAt(0.32), b = rowAt(0.34);
    const double w = (0.33 - col(a, "t")) / (col(b, "t") - col(a, "t"));
    EXPECT_EQ(cell("follower.vy@0.33"), col(a, "follower.vy") + (col(b, "follower.vy") - col(a, "follower.vy")) * w);
    std::size_t imax = 0, imin = 0;
    for (std::size_t k = 1; k < res.rows.size(); ++k) {
      if (col(k, "crank.w") > col(imax, "crank.w")) imax = k;
      if (col(k, "coupler.x") < col(imin, "coupler.x")) imin = k;
    }
    EXPECT_EQ(cell("max(crank.w)"), col(imax, "crank.w"));
    EXPECT_EQ(cell("t_max(crank.w)"), col(imax, "t"));
    EXPECT_EQ(cell("min(coupler.x)"), col(imin, "coupler.x"));
    EXPECT_EQ(cell("t_min(coupler.x)"), col(imin, "t"));
    EXPECT_EQ(row.at("final(crank.phi)"), res.rows.back().at("crank.phi"));
    EXPECT_EQ(row.at("final(crank.w)"), res.rows.back().at("crank.w"));
    EXPECT_EQ(res.rows.back().at("t"), "1");
  }
}

TEST_F(Sweep, JobsTwoGivesTheTableOfJobsOne) {
  const std::string study = write("jobs.yaml", withModel(kGridStudy));
  const Outcome a = run("sweep " + quote(study) + " -o " + quote(path("j1.csv").string()) + " -q");
  const Outcome b = run("sweep " + quote(study) + " -o " + quote(path("j2.csv").string()) + " -q --jobs 2");
  const Outcome c = run("sweep " + quote(study) + " -o " + quote(path("j5.csv").string()) + " -q --jobs 5");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(a.out, "");
  const std::string one = slurp(path("j1.csv"));
  EXPECT_EQ(linesOf(one).size(), 7u);
  EXPECT_EQ(one, slurp(path("j2.csv")));
  EXPECT_EQ(one, slurp(path("j5.csv")));
}

TEST_F(Sweep, ListDesign) {
  const std::string study = write("list.yaml", withModel(R"(model: MODEL
design: list
parameters:
  - {path: bodies.crank.mass}
  - {path: "joints.B.point_i[0]"}
runs:
  - [1, 0.5]
  - [2, 0.5]
  - [1.5, 0.45]
outputs:
  - final: crank.phi
simulation: {t_end: 0.2, report_step: 0.1}
)"));
  const Outcome o = run("sweep " + quote(study) + " -o " + quote(path("list.csv").string()));
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.out.find("3 runs"), std::string::npos) << o.out;
  const Table t = readTable(path("list.csv"));
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[1].at("bodies.crank.mass"), "2");
  EXPECT_EQ(t.rows[2].at("joints.B.point_i[0]"), "0.45");
  for (const auto& r : t.rows) {
    EXPECT_EQ(r.at("status"), "ok") << r.at("error");
    EXPECT_FALSE(r.at("final(crank.phi)").empty());
  }
  EXPECT_NE(t.rows[0].at("final(crank.phi)"), t.rows[1].at("final(crank.phi)"));
}

TEST_F(Sweep, RandomDesignSameSeedSameTableWithinBounds) {
  const std::string text = withModel(R"(model: MODEL
design: random
samples: 8
seed: 42
parameters:
  - {path: bodies.crank.mass, uniform: [0.5, 1.5]}
  - {path: bodies.follower.inertia, normal: [1.3, 0.05]}
outputs:
  - {column: crank.w, max: true}
simulation: {t_end: 0.2, report_step: 0.05}
)");
  const std::string s1 = write("random.yaml", text);
  const std::string s2 = write("random7.yaml", replaced(text, "seed: 42", "seed: 7"));
  ASSERT_EQ(run("sweep " + quote(s1) + " -o " + quote(path("r1.csv").string()) + " -q").code, 0);
  ASSERT_EQ(run("sweep " + quote(s1) + " -o " + quote(path("r2.csv").string()) + " -q --jobs 2").code, 0);
  ASSERT_EQ(run("sweep " + quote(s2) + " -o " + quote(path("r3.csv").string()) + " -q").code, 0);
  EXPECT_EQ(slurp(path("r1.csv")), slurp(path("r2.csv")));
  EXPECT_NE(slurp(path("r1.csv")), slurp(path("r3.csv")));
  const Table t = readTable(path("r1.csv"));
  ASSERT_EQ(t.rows.size(), 8u);
  std::vector<std::string> seen;
  for (const auto& r : t.rows) {
    const double m = std::stod(r.at("bodies.crank.mass")), j = std::stod(r.at("bodies.follower.inertia"));
    EXPECT_GE(m, 0.5);
    EXPECT_LE(m, 1.5);
    EXPECT_NEAR(j, 1.3, 0.05 * 6);
    EXPECT_EQ(r.at("status"), "ok");
    seen.push_back(r.at("bodies.crank.mass"));
  }
  EXPECT_NE(seen[0], seen[1]);
}

// runs that fail three ways: run 1 a mass the reader rejects; run 2 a ground pivot the linkage
// cannot reach (the assembly fails, skymbd run's exit 3); run 3 an output past the run's own
// end (t_end a parameter); and outputs of every kind (an extremum: two columns)
const char* kFailingStudy = R"(model: MODEL
design: list
parameters:
  - {path: bodies.crank.mass}
  - {path: "joints.D.point_j[0]"}
  - {path: simulation.t_end}
runs:
  - [1, 3, 0.2]
  - [-1, 3, 0.2]
  - [1, 10, 0.2]
  - [2, 3, 0.05]
  - [2.5, 3, 0.2]
outputs:
  - {column: crank.phi, at: [0.1, 0.15]}
  - {column: crank.w, max: true}
  - final: [crank.phi, follower.vy]
simulation: {report_step: 0.01}
)";

TEST_F(Sweep, FailingRunsAreRecordedAndTheOthersComplete) {
  const std::string study = write("fail.yaml", withModel(kFailingStudy));
  const Outcome o = run("sweep " + quote(study) + " -o " + quote(path("fail.csv").string()) + " -q --jobs 2");
  EXPECT_EQ(o.code, 3) << o.err;
  EXPECT_EQ(linesOf(o.err).size(), 1u) << o.err;
  EXPECT_NE(o.err.find("3 of 5 runs failed"), std::string::npos) << o.err;
  const Table t = readTable(path("fail.csv"));
  ASSERT_EQ(t.rows.size(), 5u);
  for (std::size_t i : {0u, 4u}) {
    EXPECT_EQ(t.rows[i].at("status"), "ok") << t.rows[i].at("error");
    EXPECT_EQ(t.rows[i].at("error"), "");
    EXPECT_FALSE(t.rows[i].at("final(crank.phi)").empty());
  }
  for (std::size_t i : {1u, 2u, 3u}) {
    EXPECT_EQ(t.rows[i].at("status"), "failed");
    EXPECT_EQ(t.rows[i].at("final(crank.phi)"), "");
    EXPECT_EQ(t.rows[i].at("crank.phi@0.1"), "");
  }
  EXPECT_NE(t.rows[1].at("error").find("mass"), std::string::npos) << t.rows[1].at("error");
  EXPECT_NE(t.rows[2].at("error").find("position analysis did not converge"), std::string::npos) << t.rows[2].at("error");
  EXPECT_NE(t.rows[3].at("error").find("outside the run"), std::string::npos) << t.rows[3].at("error");
}

TEST_F(Sweep, TimingAddsAWallColumn) {
  const std::string study = write("timing.yaml", withModel(R"(model: MODEL
design: grid
parameters:
  - {path: bodies.crank.mass, values: [1]}
simulation: {t_end: 0.1}
)"));
  ASSERT_EQ(run("sweep " + quote(study) + " -o " + quote(path("timing.csv").string()) + " -q --timing").code, 0);
  const Table t = readTable(path("timing.csv"));
  EXPECT_EQ(t.header.back(), "wall_s");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_GT(std::stod(t.rows[0].at("wall_s")), 0.0);
  EXPECT_GT(std::stol(t.rows[0].at("steps")), 0);
}

// ---- the table as HDF5 (-o *.h5) --------------------------------------------------------


// a cell of the CSV as the double it reads back as (%.17g and the shortest text both round-trip)
double cellValue(const std::string& cell) { return std::strtod(cell.c_str(), nullptr); }

TEST_F(Sweep, Hdf5TableHoldsTheCsvToTheLastBit) {
  const std::string study = write("h5fail.yaml", withModel(kFailingStudy));
  const std::string csv = path("h5fail.csv").string(), h5 = path("h5fail.h5").string();
  const Outcome c = run("sweep " + quote(study) + " -o " + quote(csv) + " -q --jobs 2");
  const Outcome o = run("sweep " + quote(study) + " -o " + quote(h5) + " -q --jobs 2");
  EXPECT_EQ(c.code, 3) << c.err;
  ASSERT_EQ(o.code, 3) << o.err;
  EXPECT_EQ(linesOf(o.err).size(), 1u) << o.err;
  EXPECT_NE(o.err.find("3 of 5 runs failed (ok 0, the reason in the dataset error of " + h5 + ")"), std::string::npos) << o.err;
  const Table t = readTable(csv);
  ASSERT_EQ(t.rows.size(), 5u);
  const std::size_t np = 3, no = 6;  // the outputs: two at, max and t_max, two final
  ASSERT_EQ(t.header.size(), 1 + np + no + 3);

  const hid_t f = h5Open(h5);
  ASSERT_GE(f, 0);
  EXPECT_EQ(h5Strings(f, "/", "columns"), t.header);
  EXPECT_EQ(h5Strings(f, "/", "study"), std::vector<std::string>{study});
  EXPECT_EQ(h5Strings(f, "/", "model"), std::vector<std::string>{fs::path(kFourbar).lexically_normal().string()});
  EXPECT_EQ(h5Strings(f, "/", "design"), std::vector<std::string>{"list"});
  EXPECT_EQ(H5Lexists(f, "wall_s", H5P_DEFAULT), 0);  // only with --timing
  const H5Set params = h5Read(f, "parameters"), outs = h5Read(f, "outputs");
  ASSERT_TRUE(params.ok && outs.ok);
  ASSERT_EQ(params.rank, 2);
  ASSERT_EQ(outs.rank, 2);
  EXPECT_EQ(params.dims[0], 5u);
  EXPECT_EQ(params.dims[1], np);
  EXPECT_EQ(outs.dims[0], 5u);
  EXPECT_EQ(outs.dims[1], no);
  EXPECT_EQ(h5Strings(f, "parameters", "columns"), std::vector<std::string>(t.header.begin() + 1, t.header.begin() + 1 + np));
  EXPECT_EQ(h5Strings(f, "outputs", "columns"),
            std::vector<std::string>(t.header.begin() + 1 + np, t.header.begin() + 1 + np + no));
  const std::vector<std::int64_t> runs = h5ReadInts(f, "run"), steps = h5ReadInts(f, "steps"), ok = h5ReadInts(f, "ok");
  const std::vector<std::string> errors = h5ReadStrings(f, "error");
  ASSERT_EQ(runs.size(), 5u);
  ASSERT_EQ(steps.size(), 5u);
  ASSERT_EQ(ok.size(), 5u);
  ASSERT_EQ(errors.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const auto& row = t.rows[i];
    EXPECT_EQ(runs[i], static_cast<std::int64_t>(i));
    for (std::size_t k = 0; k < np; ++k)
      EXPECT_TRUE(sameBits(params.at(i, k), cellValue(row.at(t.header[1 + k])))) << i << " " << t.header[1 + k];
    for (std::size_t k = 0; k < no; ++k) {
      const std::string& cell = row.at(t.header[1 + np + k]);
      const double v = outs.at(i, k);
      if (cell.empty()) {
        EXPECT_TRUE(std::isnan(v)) << i << " " << t.header[1 + np + k] << ": " << v;
      } else {
        EXPECT_TRUE(sameBits(v, cellValue(cell))) << i << " " << t.header[1 + np + k] << ": " << v << " vs " << cell;
      }
    }
    EXPECT_EQ(std::to_string(steps[i]), row.at("steps"));
    EXPECT_EQ(ok[i], row.at("status") == "ok" ? 1 : 0) << i;
    EXPECT_EQ(errors[i], row.at("error")) << i;
  }
  // the runs that fail, failed in the file too, their outputs NaN; the others with every value
  EXPECT_EQ(ok, (std::vector<std::int64_t>{1, 0, 0, 0, 1}));
  EXPECT_NE(errors[1].find("mass"), std::string::npos) << errors[1];
  EXPECT_NE(errors[2].find("position analysis did not converge"), std::string::npos) << errors[2];
  EXPECT_NE(errors[3].find("outside the run"), std::string::npos) << errors[3];
  EXPECT_EQ(errors[0], "");
  for (std::size_t k = 0; k < no; ++k) {
    EXPECT_TRUE(std::isfinite(outs.at(4, k))) << k;
    EXPECT_TRUE(std::isnan(outs.at(1, k))) << k;
  }
  EXPECT_GT(steps[4], 0);
  // chunked and compressed as a run's result datasets
  const H5Layout l = h5Layout(f, "outputs");
  EXPECT_TRUE(l.chunked && l.shuffle && l.deflate);
  H5Fclose(f);

  // the same bytes with one job, and again (no time in the file)
  const std::string one = path("h5fail1.h5").string(), again = path("h5fail1b.h5").string();
  EXPECT_EQ(run("sweep " + quote(study) + " -o " + quote(one) + " -q").code, 3);
  EXPECT_EQ(run("sweep " + quote(study) + " -o " + quote(again) + " -q --jobs 5").code, 3);
  const std::string bytes = slurp(h5);
  EXPECT_GT(bytes.size(), 0u);
  EXPECT_TRUE(bytes == slurp(one)) << "--jobs 2 and --jobs 1 give different HDF5 tables";
  EXPECT_TRUE(bytes == slurp(again)) << "--jobs 2 and --jobs 5 give different HDF5 tables";
}

TEST_F(Sweep, Hdf5TableWithTimingAndNoOutputs) {
  const std::string study = write("h5timing.yaml", withModel(R"(model: MODEL
design: grid
parameters:
  - {path: bodies.crank.mass, values: [1, 2]}
simulation: {t_end: 0.1}
)"));
  const std::string h5 = path("h5timing.hdf5").string();  // .hdf5 too
  const Outcome o = run("sweep " + quote(study) + " -o " + quote(h5) + " -q --timing");
  ASSERT_EQ(o.code, 0) << o.err;
  const hid_t f = h5Open(h5);
  ASSERT_GE(f, 0);
  const std::vector<std::string> columns = h5Strings(f, "/", "columns");
  EXPECT_EQ(columns, (std::vector<std::string>{"run", "bodies.crank.mass", "steps", "status", "error", "wall_s"}));
  const H5Set wall = h5Read(f, "wall_s"), outs = h5Read(f, "outputs"), params = h5Read(f, "parameters");
  ASSERT_TRUE(wall.ok && outs.ok && params.ok);
  ASSERT_EQ(wall.values.size(), 2u);
  EXPECT_GT(wall.values[0], 0.0);
  EXPECT_GT(wall.values[1], 0.0);
  // no outputs: a 2 x 0 dataset, its columns none
  EXPECT_EQ(outs.rank, 2);
  EXPECT_EQ(outs.dims[0], 2u);
  EXPECT_EQ(outs.dims[1], 0u);
  EXPECT_TRUE(h5Strings(f, "outputs", "columns").empty());
  EXPECT_EQ(params.values, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(h5ReadInts(f, "ok"), (std::vector<std::int64_t>{1, 1}));
  EXPECT_EQ(h5ReadStrings(f, "error"), (std::vector<std::string>{"", ""}));
  H5Fclose(f);
}

TEST_F(Sweep, Hdf5TableThatCannotBeWrittenSaysWhy) {
  const std::string study = write("h5bad.yaml", withModel(R"(model: MODEL
design: grid
parameters:
  - {path: bodies.crank.mass, values: [1]}
simulation: {t_end: 0.05}
)"));
  const auto expectOneLine = [&](const Outcome& o, const std::string& says) {
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_EQ(linesOf(o.err).size(), 1u) << o.err;
    EXPECT_EQ(o.err.rfind("skymbd: " + study + ": ", 0), 0u) << o.err;
    EXPECT_NE(o.err.find(says), std::string::npos) << o.err;
  };
  // before any run: a folder that is not there, a directory
  const Outcome none = run("sweep " + quote(study) + " -o /nonexistent/dir/t.h5");
  expectOneLine(none, "/nonexistent/dir/t.h5: the table cannot be written there: No such file or directory");
  EXPECT_EQ(none.out, "");  // nothing run: no summary
  fs::create_directories(path("dir.h5"));
  expectOneLine(run("sweep " + quote(study) + " -o " + quote(path("dir.h5").string())), "it is a directory");
  // after the runs: a device that takes no bytes (full.h5 -> /dev/full)
  if (fs::exists("/dev/full")) {
    fs::remove(path("full.h5"));
    fs::create_symlink("/dev/full", path("full.h5"));
    expectOneLine(run("sweep " + quote(study) + " -q -o " + quote(path("full.h5").string())),
                  path("full.h5").string() + ": cannot write the table: No space left on device");
  }
}

struct Bad {
  const char* what;
  std::string text;  // MODEL: the fourbar
  int line;          // the line the message must name (0: the file without a line)
  const char* says;
};

// ---- spatial base models (dimension: 3) ----------------------------------------------------

// a spatial double pendulum (examples/spatial/double_pendulum.yaml with a force on the lower
// body), its varied numbers as @NAME@: the base model has the defaults below, a run's model by
// hand the run's values
const char* kSpatialTemplate = R"(dimension: 3
name: sp2
gravity: [0, -9.81, @GZ@]
bodies:
  - {name: upper, mass: 1, inertia: [@IXX@, 0.083358333333333326, 0.083358333333333326, 0, 0, 0], position: [0.5, 0, 0], orientation: [1, 0, 0, 0], velocity: [0, 0.25, -0.5], angular_velocity: [0.2, 1, 0.5]}
  - {name: lower, mass: @M@, inertia: [0.021520180182949523, 0.071260133401723449, 0.082219686415327009, -0.028549465486014988, 0.016986001523591334, 0.0072147745506715624], position: [1.1341640786499874, -0.44721359549995793, 0.1788854381999832], orientation: [0.63048343343015589, -0.082361643297011108, -0.28582821605268133, -0.71694451025981065], velocity: [0.044721359549995759, 0.36136378539501302, -1.3801315561749643], angular_velocity: [1, -0.5, 0.29999999999999999]}
joints:
  - {name: J1, type: spherical, body_i: ground, body_j: upper, point_i: [0, 0, 0], point_j: [-0.5, 0, 0]}
  - {name: J2, type: spherical, body_i: upper, body_j: lower, point_i: [@PX@, 0, 0], point_j: [-0.44316333230624444, -0.20094189999995463, 0.11501571076871792]}
forces:
  - {name: push, type: force, body: lower, point: [0.1, 0, 0], force: [0, 0, @FZ@]}
simulation: {t_end: @T@, report_step: 0.01}
)";

std::string spatialModel(std::map<std::string, std::string> v) {
  const std::map<std::string, std::string> base = {{"GZ", "0"}, {"IXX", "5.0000000000000002e-05"}, {"M", "1"},
                                                   {"PX", "0.5"}, {"FZ", "0"}, {"T", "5"}};
  std::string s = kSpatialTemplate;
  for (const auto& [k, d] : base) s = replaced(s, "@" + k + "@", v.count(k) ? v.at(k) : d);
  return s;
}

const char* kSpatialGrid = R"(model: MODEL
design: grid
parameters:
  - {path: bodies.lower.mass, values: [1, 1.5]}
  - {path: "bodies.upper.inertia[0]", values: [5e-05, 1e-04]}
outputs:
  - {column: lower.qw, at: [0.25, 0.5]}
  - {column: lower.vz, at: [0.255]}
  - {column: lower.z, max: true}
  - {column: upper.alphaz, min: true}
  - final: [lower.qx, upper.wy, lower.az, upper.alphax, upper.y]
simulation: {t_end: 0.5}
)";

TEST_F(Sweep, SpatialGridEqualsSeparateRunsToTheLastBit) {
  // the run's own model run by `skymbd run`: its result table
  const auto runByHand = [this](const std::string& name, const std::string& model_text) {
    const std::string file = write(name + ".yaml", model_text);
    const fs::path out = path(name + ".csv");
    const Outcome r = run("run " + quote(file) + " -o " + quote(out.string()) + " -q");
    EXPECT_EQ(r.code, 0) << r.err;
    return readTable(out);
  };
  const std::string model = write("sp2.yaml", spatialModel({}));
  const std::string study = write("sp_grid.yaml", withModel(kSpatialGrid, model));
  const Outcome o = run("sweep " + quote(study) + " -o " + quote(path("sp_grid.csv").string()));
  ASSERT_EQ(o.code, 0) << o.err << o.out;
  const Table t = readTable(path("sp_grid.csv"));
  const std::vector<std::string> want = {"run", "bodies.lower.mass", "bodies.upper.inertia[0]", "lower.qw@0.25",
                                         "lower.qw@0.5", "lower.vz@0.255", "max(lower.z)", "t_max(lower.z)",
                                         "min(upper.alphaz)", "t_min(upper.alphaz)", "final(lower.qx)", "final(upper.wy)",
                                         "final(lower.az)", "final(upper.alphax)", "final(upper.y)", "steps", "status", "error"};
  EXPECT_EQ(t.header, want);
  ASSERT_EQ(t.rows.size(), 4u);
  std::vector<std::string> finals;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& row = t.rows[i];
    EXPECT_EQ(row.at("status"), "ok") << row.at("error");
    EXPECT_EQ(row.at("bodies.lower.mass"), i < 2 ? "1" : "1.5");
    EXPECT_EQ(row.at("bodies.upper.inertia[0]"), i % 2 == 0 ? "5e-05" : "1e-04");
    const Table res = runByHand("sp_run" + std::to_string(i),
                                spatialModel({{"M", row.at("bodies.lower.mass")}, {"IXX", row.at("bodies.upper.inertia[0]")},
                                              {"T", "0.5"}}));
    ASSERT_EQ(res.rows.size(), 51u);
    EXPECT_EQ(res.header.size(), 1u + 2u * 19u);
    const auto col = [&](std::size_t k, const std::string& c) { return std::strtod(res.rows[k].at(c).c_str(), nullptr); };
    const auto cell = [&](const std::string& c) { return std::strtod(row.at(c).c_str(), nullptr); };
    EXPECT_EQ(row.at("lower.qw@0.25"), res.rows[25].at("lower.qw"));
    EXPECT_EQ(col(25, "t"), 0.25);
    EXPECT_EQ(row.at("lower.qw@0.5"), res.rows[50].at("lower.qw"));
    // 0.255 lies between the reports 0.25 and 0.26: linear between them
    const double w = (0.255 - col(25, "t")) / (col(26, "t") - col(25, "t"));
    EXPECT_EQ(cell("lower.vz@0.255"), col(25, "lower.vz") + (col(26, "lower.vz") - col(25, "lower.vz")) * w);
    std::size_t imax = 0, imin = 0;
    for (std::size_t k = 1; k < res.rows.size(); ++k) {
      if (col(k, "lower.z") > col(imax, "lower.z")) imax = k;
      if (col(k, "upper.alphaz") < col(imin, "upper.alphaz")) imin = k;
    }
    EXPECT_EQ(row.at("max(lower.z)"), res.rows[imax].at("lower.z"));
    EXPECT_EQ(cell("t_max(lower.z)"), col(imax, "t"));
    EXPECT_EQ(row.at("min(upper.alphaz)"), res.rows[imin].at("upper.alphaz"));
    EXPECT_EQ(cell("t_min(upper.alphaz)"), col(imin, "t"));
    EXPECT_GT(imin, 0u);  // the extremum is inside the run, not at its start
    for (const char* c : {"lower.qx", "upper.wy", "lower.az", "upper.alphax", "upper.y"})
      EXPECT_EQ(row.at(std::string("final(") + c + ")"), res.rows.back().at(c)) << c;
    EXPECT_EQ(res.rows.back().at("t"), "0.5");
    finals.push_back(row.at("final(lower.qx)"));
  }
  // every parameter changes the motion
  EXPECT_NE(finals[0], finals[1]);
  EXPECT_NE(finals[0], finals[2]);
}

TEST_F(Sweep, SpatialListOverJointsForcesGravityAndSettings) {
  // the run's own model run by `skymbd run`: its result table
  const auto runByHand = [this](const std::string& name, const std::string& model_text) {
    const std::string file = write(name + ".yaml", model_text);
    const fs::path out = path(name + ".csv");
    const Outcome r = run("run " + quote(file) + " -o " + quote(out.string()) + " -q");
    EXPECT_EQ(r.code, 0) << r.err;
    return readTable(out);
  };
  const std::string model = write("sp2l.yaml", spatialModel({}));
  const std::string study = write("sp_list.yaml", withModel(R"(model: MODEL
design: list
parameters:
  - {path: "joints.J2.point_i[0]"}
  - {path: "forces.push.force[2]"}
  - {path: "gravity[2]"}
  - {path: simulation.t_end}
runs:
  - [0.5, 0, 0, 0.3]
  - [0.48, 2.5, -1, 0.2]
  - [0.5, 0, 0, 0.25]
outputs:
  - final: [lower.x, lower.qz, upper.vz]
  - {column: lower.wx, max: true}
)", model));
  const Outcome o = run("sweep " + quote(study) + " -o " + quote(path("sp_list.csv").string()) + " -q --jobs 2");
  ASSERT_EQ(o.code, 0) << o.err;
  const Table t = readTable(path("sp_list.csv"));
  ASSERT_EQ(t.rows.size(), 3u);
  const std::vector<std::map<std::string, std::string>> values = {
      {{"PX", "0.5"}, {"FZ", "0"}, {"GZ", "0"}, {"T", "0.3"}},
      {{"PX", "0.48"}, {"FZ", "2.5"}, {"GZ", "-1"}, {"T", "0.2"}},
      {{"PX", "0.5"}, {"FZ", "0"}, {"GZ", "0"}, {"T", "0.25"}}};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& row = t.rows[i];
    ASSERT_EQ(row.at("status"), "ok") << row.at("error");
    const Table res = runByHand("sp_list" + std::to_string(i), spatialModel(values[i]));
    ASSERT_FALSE(res.rows.empty());
    EXPECT_EQ(std::stod(res.rows.back().at("t")), std::stod(values[i].at("T")));
    for (const char* c : {"lower.x", "lower.qz", "upper.vz"})
      EXPECT_EQ(row.at(std::string("final(") + c + ")"), res.rows.back().at(c)) << i << " " << c;
    std::size_t imax = 0;
    for (std::size_t k = 1; k < res.rows.size(); ++k)
      if (std::stod(res.rows[k].at("lower.wx")) > std::stod(res.rows[imax].at("lower.wx"))) imax = k;
    EXPECT_EQ(row.at("max(lower.wx)"), res.rows[imax].at("lower.wx"));
  }
  // the joint point, the force and gravity change the motion; t_end the end
  EXPECT_NE(t.rows[0].at("final(lower.qz)"), t.rows[1].at("final(lower.qz)"));
  EXPECT_NE(t.rows[0].at("final(lower.qz)"), t.rows[2].at("final(lower.qz)"));
}

TEST_F(Sweep, SpatialJobsTwoGivesTheTableOfJobsOne) {
  const std::string model = write("sp2j.yaml", spatialModel({}));
  const std::string study = write("sp_jobs.yaml", withModel(kSpatialGrid, model));
  const Outcome a = run("sweep " + quote(study) + " -o " + quote(path("spj1.csv").string()) + " -q");
  const Outcome b = run("sweep " + quote(study) + " -o " + quote(path("spj2.csv").string()) + " -q --jobs 2");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const std::string one = slurp(path("spj1.csv"));
  EXPECT_EQ(linesOf(one).size(), 5u);
  EXPECT_EQ(one, slurp(path("spj2.csv")));
}

// the partitioned solver on a spatial chain (its automatic partition, from the study's
// settings) and a run the values make invalid (a quaternion not unit), recorded while the others run
TEST_F(Sweep, SpatialChainPartitionedAndAFailingRun) {
  const Outcome g = run("gen spatial-chain 4");
  ASSERT_EQ(g.code, 0) << g.err;
  const std::string model = write("spchain4.yaml", g.out);
  const std::string study = write("sp_chain.yaml", "model: " + model + R"(
design: list
parameters:
  - {path: bodies.link2.mass}
  - {path: "bodies.link4.orientation[0]"}
runs:
  - [1, 1]
  - [2, 1]
  - [1, 2]
outputs:
  - final: [link4.y, link4.qw]
simulation: {t_end: 0.2, report_step: 0.05, solver: partitioned}
)");
  const Outcome o = run("sweep " + quote(study) + " -o " + quote(path("sp_chain.csv").string()) + " -q");
  EXPECT_EQ(o.code, 3) << o.err;
  EXPECT_NE(o.err.find("1 of 3 runs failed"), std::string::npos) << o.err;
  const Table t = readTable(path("sp_chain.csv"));
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0].at("status"), "ok") << t.rows[0].at("error");
  EXPECT_EQ(t.rows[1].at("status"), "ok") << t.rows[1].at("error");
  EXPECT_EQ(t.rows[2].at("status"), "failed");
  EXPECT_NE(t.rows[2].at("error").find("orientation"), std::string::npos) << t.rows[2].at("error");
  EXPECT_EQ(t.rows[2].at("final(link4.y)"), "");
  // run 0 is the chain as generated: skymbd run --solver partitioned of it
  const Outcome r = run("run " + quote(model) + " -o " + quote(path("spc0.csv").string()) +
                        " -q --solver partitioned --t-end 0.2 --report-step 0.05");
  ASSERT_EQ(r.code, 0) << r.err;
  const Table res = readTable(path("spc0.csv"));
  ASSERT_EQ(res.rows.size(), 5u);
  EXPECT_EQ(t.rows[0].at("final(link4.y)"), res.rows.back().at("link4.y"));
  EXPECT_EQ(t.rows[0].at("final(link4.qw)"), res.rows.back().at("link4.qw"));
  EXPECT_LT(std::stod(t.rows[0].at("final(link4.y)")), 0.0);  // it falls
  EXPECT_NE(t.rows[0].at("final(link4.y)"), t.rows[1].at("final(link4.y)"));
}

TEST_F(Sweep, SpatialBadStudiesSayWhere) {
  const std::string model = write("sp2b.yaml", spatialModel({}));
  const std::string head = "model: " + model + "\ndesign: grid\nparameters:\n";
  const std::vector<Bad> cases = {
      {"planar column", head + "  - {path: bodies.lower.mass, values: [1]}\noutputs:\n  - {column: lower.phi, max: true}\n", 6,
       "(BODY.x, .y, .z, .qw, .qx, .qy, .qz, .vx, .vy, .vz, .wx, .wy, .wz, .ax, .ay, .az, .alphax, .alphay or .alphaz)"},
      {"planar angular velocity column", head + "  - {path: bodies.lower.mass, values: [1]}\noutputs:\n  - final: [upper.w]\n", 6,
       "not a result column"},
      {"planar field", head + "  - {path: bodies.lower.angle, values: [1]}\n", 4, "has no field 'angle'"},
      {"index past a quaternion", head + "  - {path: 'bodies.lower.orientation[4]', values: [1]}\n", 4,
       "no element [4] (it has 4)"},
      {"past a vector", head + "  - {path: 'joints.J2.point_i[3]', values: [1]}\n", 4, "no element [3] (it has 3)"},
      {"not a number", head + "  - {path: joints.J2.type, values: [1]}\n", 4, "not a numeric field"},
      {"unknown force", head + "  - {path: 'forces.pull.force[2]', values: [1]}\n", 4, "no element named 'pull'"},
      {"time past the end", head + "  - {path: bodies.lower.mass, values: [1]}\noutputs:\n  - {column: lower.qw, at: [7]}\n", 6,
       "outside the run"},
  };
  int k = 0;
  for (const Bad& c : cases) {
    const std::string study = write("spbad" + std::to_string(k++) + ".yaml", c.text);
    const fs::path out = path("spbad.csv");
    fs::remove(out);
    const Outcome o = run("sweep " + quote(study) + " -o " + quote(out.string()));
    EXPECT_EQ(o.code, 2) << c.what << ": " << o.err;
    EXPECT_EQ(linesOf(o.err).size(), 1u) << c.what << ": " << o.err;
    EXPECT_EQ(o.err.rfind("skymbd: " + study + ":" + std::to_string(c.line) + ":", 0), 0u) << c.what << ": " << o.err;
    EXPECT_NE(o.err.find(c.says), std::string::npos) << c.what << ": " << o.err;
    EXPECT_FALSE(fs::exists(out)) << c.what;
  }
}

TEST_F(Sweep, BadStudyFilesSayWhereAndRunNothing) {
  const std::string head = "model: MODEL\ndesign: grid\nparameters:\n";
  const std::vector<Bad> cases = {
      {"unknown field", head + "  - {path: bodies.crank.mas, values: [1]}\n", 4, "has no field 'mas'"},
      {"unknown element", head + "  - {path: bodies.nope.mass, values: [1]}\n", 4, "no element named 'nope'"},
      {"index past the end", head + "  - {path: 'gravity[2]', values: [1]}\n", 4, "no element [2]"},
      {"not numeric", head + "  - {path: bodies.crank.name, values: [1]}\n", 4, "not a numeric field"},
      {"bad path", head + "  - {path: 'bodies..mass', values: [1]}\n", 4, "empty part"},
      {"bad design", "model: MODEL\ndesign: sobol\nparameters:\n  - {path: bodies.crank.mass, values: [1]}\n", 2,
       "grid, list or random"},
      {"missing model", "model: nope.yaml\ndesign: grid\nparameters:\n  - {path: bodies.crank.mass, values: [1]}\n", 1,
       "cannot read"},
      {"no model", "design: grid\nparameters:\n  - {path: bodies.crank.mass, values: [1]}\n", 1, "missing field 'model'"},
      {"non-numeric value", head + "  - {path: bodies.crank.mass, values: [1, abc]}\n", 4, "'abc'"},
      {"quoted value", head + "  - {path: bodies.crank.mass, values: [1, \"2\"]}\n", 4, "plain number"},
      {"empty values", head + "  - {path: bodies.crank.mass, values: []}\n", 4, "non-empty list"},
      {"zero count", head + "  - {path: bodies.crank.mass, from: 1, to: 2, count: 0}\n", 4, "whole number"},
      {"huge grid", head + "  - {path: bodies.crank.mass, from: 1, to: 2, count: 1000}\n  - {path: bodies.coupler.mass, from: 1, to: 2, count: 1000}\n",
       2, "more than 100000 runs"},
      {"parameter twice", head + "  - {path: bodies.crank.mass, values: [1]}\n  - {path: bodies.crank.mass, values: [2]}\n", 5,
       "given twice"},
      {"zero samples", "model: MODEL\ndesign: random\nsamples: 0\nseed: 1\nparameters:\n  - {path: bodies.crank.mass, uniform: [1, 2]}\n",
       3, "whole number from 1"},
      {"no seed", "model: MODEL\ndesign: random\nsamples: 3\nparameters:\n  - {path: bodies.crank.mass, uniform: [1, 2]}\n", 2,
       "seed"},
      {"reversed bounds", "model: MODEL\ndesign: random\nsamples: 3\nseed: 1\nparameters:\n  - {path: bodies.crank.mass, uniform: [2, 1]}\n",
       6, "lo <= hi"},
      {"negative sd", "model: MODEL\ndesign: random\nsamples: 3\nseed: 1\nparameters:\n  - {path: bodies.crank.mass, normal: [2, -1]}\n",
       6, "sd >= 0"},
      {"list row length", "model: MODEL\ndesign: list\nparameters:\n  - {path: bodies.crank.mass}\nruns:\n  - [1, 2]\n", 6,
       "list of 1 numbers"},
      {"list without runs", "model: MODEL\ndesign: list\nparameters:\n  - {path: bodies.crank.mass}\n", 2, "runs"},
      {"samples in a grid", head + "  - {path: bodies.crank.mass, values: [1]}\nsamples: 3\n", 5, "does not apply"},
      {"unknown key", head + "  - {path: bodies.crank.mass, values: [1]}\nouputs: []\n", 5, "unknown field 'ouputs'"},
      {"bad column", head + "  - {path: bodies.crank.mass, values: [1]}\noutputs:\n  - {column: crank.omega, max: true}\n", 6,
       "not a result column"},
      {"time past the end", head + "  - {path: bodies.crank.mass, values: [1]}\noutputs:\n  - {column: crank.w, at: [9]}\n", 6,
       "outside the run"},
      {"bad setting", head + "  - {path: bodies.crank.mass, values: [1]}\nsimulation: {t_end: -1}\n", 5, "t_end"},
      {"no parameters", "model: MODEL\ndesign: grid\nparameters: []\n", 3, "non-empty list"},
      {"not yaml", "model: [MODEL\n", 2, "study file"},
  };
  int k = 0;
  for (const Bad& c : cases) {
    std::string text = c.text;
    if (const std::size_t at = text.find("MODEL"); at != std::string::npos) text.replace(at, 5, kFourbar);
    const std::string study = write("bad" + std::to_string(k++) + ".yaml", text);
    const fs::path out = path("bad.csv");
    fs::remove(out);
    const Outcome o = run("sweep " + quote(study) + " -o " + quote(out.string()));
    EXPECT_EQ(o.code, 2) << c.what << ": " << o.err;
    EXPECT_EQ(linesOf(o.err).size(), 1u) << c.what << ": " << o.err;
    const std::string where = "skymbd: " + study + ":" + std::to_string(c.line) + ":";
    EXPECT_EQ(o.err.rfind(where, 0), 0u) << c.what << ": " << o.err;
    EXPECT_NE(o.err.find(c.says), std::string::npos) << c.what << ": " << o.err;
    EXPECT_FALSE(fs::exists(out)) << c.what;
  }
  // a study file that is not there, and an output that would overwrite the study
  const Outcome none = run("sweep " + quote(path("none.yaml").string()) + " -o " + quote(path("x.csv").string()));
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("cannot read the study file"), std::string::npos) << none.err;
  const std::string ok = write("ok.yaml", withModel(head + "  - {path: bodies.crank.mass, values: [1]}\n"));
  const Outcome over = run("sweep " + quote(ok) + " -o " + quote(ok));
  EXPECT_EQ(over.code, 2);
  EXPECT_NE(over.err.find("overwrite"), std::string::npos) << over.err;
  // the model relative to the study file
  fs::create_directories(path("sub"));
  fs::copy_file(kFourbar, path("sub/fb.yaml"), fs::copy_options::overwrite_existing);
  const std::string rel = write("sub/rel.yaml", "model: fb.yaml\ndesign: grid\nparameters:\n  - {path: bodies.crank.mass, values: [1]}\nsimulation: {t_end: 0.05}\n");
  const Outcome r = run("sweep " + quote(rel) + " -o " + quote(path("rel.csv").string()) + " -q");
  EXPECT_EQ(r.code, 0) << r.err;
}

}  // namespace
