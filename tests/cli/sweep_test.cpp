// `skymbd sweep` as a user meets it (docs/sweep.md): a grid sweep of the fourbar whose table
// equals, to the last bit, separate `skymbd run`s of the same modified models; list and random
// designs (the same seed the same table, values within bounds); a run the values make invalid
// and a run that fails are recorded with their errors while the others complete (exit 3); bad
// study files: one line "file:line:col: message", exit 2, nothing run; --jobs 2 gives the table
// of --jobs 1, byte for byte.
#include "cli/cli_support.hpp"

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

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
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

TEST_F(Sweep, FailingRunsAreRecordedAndTheOthersComplete) {
  // run 1: a mass the reader rejects; run 2: a ground pivot the linkage cannot reach (the
  // assembly fails, skymbd run's exit 3); run 3: an output past the run's own end (t_end a parameter)
  const std::string study = write("fail.yaml", withModel(R"(model: MODEL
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
  - [2, 3, 0.2]
outputs:
  - {column: crank.phi, at: [0.1]}
  - final: [crank.phi]
simulation: {report_step: 0.01}
)"));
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

struct Bad {
  const char* what;
  std::string text;  // MODEL: the fourbar
  int line;          // the line the message must name (0: the file without a line)
  const char* says;
};

// a spatial base model (dimension: 3) is read, then refused at the study's model line: this
// build cannot run spatial models yet
TEST_F(Sweep, SpatialModelRefusedAtTheModelLine) {
  const Outcome g = run("gen spatial-chain 2");
  ASSERT_EQ(g.code, 0) << g.err;
  const std::string model = write("spatial2.yaml", g.out);
  const std::string study =
      write("spatial_study.yaml", "design: grid\nmodel: " + model + "\nparameters:\n  - {path: bodies.link1.mass, values: [1, 2]}\n");
  const fs::path out = path("spatial.csv");
  const Outcome o = run("sweep " + quote(study) + " -o " + quote(out.string()));
  EXPECT_EQ(o.code, 2) << o.err;
  ASSERT_EQ(linesOf(o.err).size(), 1u) << o.err;
  EXPECT_EQ(o.err.rfind("skymbd: " + study + ":2:", 0), 0u) << o.err;
  EXPECT_NE(o.err.find("spatial model (dimension: 3)"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(out));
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
