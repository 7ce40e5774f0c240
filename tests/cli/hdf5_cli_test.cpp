// `skymbd run -o FILE.h5` as a user meets it, the file read through the HDF5 C API: the same
// numbers as the CSV of the same run, bit for bit (the CSV's %.17g carries every double), with
// lambda; --bodies and --every choose exactly those columns and rows, in CSV and HDF5; an unknown
// body or a bad K is one line and exit 2 before the run; a run that fails part way (a toggle
// position) or is interrupted leaves a valid file with its rows and its status; plot and animate
// read HDF5 as they read CSV (the same page); damaged files are one line, exit 2.
#include "cli/cli_support.hpp"
#include "output/h5_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <sys/wait.h>

namespace {

namespace fs = std::filesystem;
using namespace skymbd::test;

class Hdf5Cli : public CliFixture<Hdf5Cli> {
 public:
  static constexpr const char* kName = "hdf5_cli";
};

// a CSV of skymbd run: the names and every row's numbers (an empty cell NaN)
struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  int col(const std::string& n) const {
    const auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  }
};
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t a = 0;
  for (;;) {
    const std::size_t b = line.find(',', a);
    cells.push_back(line.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) return cells;
    a = b + 1;
  }
}
Csv readCsv(const fs::path& p) {
  Csv c;
  const auto lines = linesOf(slurp(p));
  if (lines.empty()) return c;
  c.names = split(lines[0]);
  for (std::size_t k = 1; k < lines.size(); ++k) {
    std::vector<double> row;
    for (const std::string& s : split(lines[k])) row.push_back(s.empty() ? std::nan("") : std::strtod(s.c_str(), nullptr));
    c.rows.push_back(row);
  }
  return c;
}

// every value of the HDF5 file equal, bit for bit, to the CSV's column of the same name at the
// CSV's row rows[r] (all rows when rows is empty); the HDF5's columns are exactly the CSV's
void expectSameAsCsv(const std::string& h5, const Csv& csv, std::vector<int> rows = {}) {
  if (rows.empty())
    for (int r = 0; r < static_cast<int>(csv.rows.size()); ++r) rows.push_back(r);
  const hid_t f = h5Open(h5);
  ASSERT_GE(f, 0);
  const H5Set t = h5Read(f, "t");
  ASSERT_TRUE(t.ok);
  ASSERT_EQ(t.dims[0], rows.size());
  std::vector<std::string> names{"t"};
  for (std::size_t r = 0; r < rows.size(); ++r) ASSERT_TRUE(sameBits(t.at(r, 0), csv.rows[rows[r]][0])) << r;
  for (const char* set : {"q", "qd", "qdd", "extra"}) {
    const std::vector<std::string> cols = h5Strings(f, set, "columns");
    const H5Set s = h5Read(f, set);
    if (std::string(set) == "extra" && !s.ok) continue;
    ASSERT_TRUE(s.ok) << set;
    ASSERT_EQ(s.dims[1], cols.size()) << set;
    ASSERT_EQ(s.dims[0], rows.size()) << set;
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const int k = csv.col(cols[c]);
      ASSERT_GE(k, 0) << cols[c];
      names.push_back(cols[c]);
      for (std::size_t r = 0; r < rows.size(); ++r)
        ASSERT_TRUE(sameBits(s.at(r, c), csv.rows[rows[r]][k])) << set << " " << cols[c] << " row " << r << ": "
                                                                << s.at(r, c) << " vs " << csv.rows[rows[r]][k];
    }
  }
  std::sort(names.begin(), names.end());
  std::vector<std::string> want = csv.names;
  std::sort(want.begin(), want.end());
  EXPECT_EQ(names, want);
  H5Fclose(f);
}

std::string attr(const std::string& h5, const std::string& name) {
  const hid_t f = h5Open(h5);
  if (f < 0) return "";
  const auto v = h5Strings(f, "/", name);
  H5Fclose(f);
  return v.empty() ? "" : v[0];
}

const std::string kFourbar = kSource + "/examples/fourbar.yaml";

TEST_F(Hdf5Cli, TheSameNumbersAsTheCsvBitForBit) {
  for (const std::string& model : {kFourbar, kSource + "/examples/crank_rocker_driven.yaml"}) {
    SCOPED_TRACE(model);
    const std::string csv = path("same.csv").string(), h5 = path("same.h5").string();
    const std::string args = "run " + quote(model) + " -q --t-end 1 --reactions --energy -o ";
    ASSERT_EQ(run(args + quote(csv)).code, 0) << slurp(path("stderr.txt"));
    const Outcome o = run(args + quote(h5));
    ASSERT_EQ(o.code, 0) << o.err;
    EXPECT_EQ(o.err, "");
    const Csv c = readCsv(csv);
    ASSERT_GT(c.rows.size(), 10u);
    expectSameAsCsv(h5, c);
    // the multipliers: one column per constraint row, <element>.lambda<k>, finite
    const hid_t f = h5Open(h5);
    ASSERT_GE(f, 0);
    const H5Set lambda = h5Read(f, "lambda");
    ASSERT_TRUE(lambda.ok);
    EXPECT_EQ(lambda.dims[0], c.rows.size());
    const auto cols = h5Strings(f, "lambda", "columns");
    ASSERT_EQ(cols.size(), lambda.dims[1]);
    const std::string first = model == kFourbar ? "A" : "O2";  // the first joint, a revolute: two rows
    EXPECT_EQ(cols[0], first + ".lambda1");
    EXPECT_EQ(cols[1], first + ".lambda2");
    for (double v : lambda.values) EXPECT_TRUE(std::isfinite(v));
    EXPECT_EQ(h5Strings(f, "/", "model_file"), std::vector<std::string>{model});
    H5Fclose(f);
    EXPECT_EQ(attr(h5, "status"), "complete");
  }
  // the reactions a redundant pin leaves undetermined: empty cells in the CSV, NaN in HDF5
  std::string text = slurp(kFourbar);
  text.insert(text.find("simulation:"),
              "  - {name: A2, type: revolute, body_i: ground, body_j: crank, point_i: [0, 0], point_j: [-0.5, 0]}\n");
  const std::string twice = write("pin_twice.yaml", text);
  const std::string args = "run " + quote(twice) + " -q --reactions --t-end 0.2 -o ";
  ASSERT_EQ(run(args + quote(path("twice.csv").string())).code, 0);
  ASSERT_EQ(run(args + quote(path("twice.h5").string())).code, 0);
  const Csv c = readCsv(path("twice.csv"));
  ASSERT_TRUE(std::isnan(c.rows[1][c.col("A2.fx")]));
  expectSameAsCsv(path("twice.h5").string(), c);
}

TEST_F(Hdf5Cli, BodiesAndEveryChooseExactlyThoseColumnsAndRows) {
  const std::string full = path("full.csv").string();
  ASSERT_EQ(run("run " + quote(kFourbar) + " -q --t-end 1 --energy -o " + quote(full)).code, 0);
  const Csv all = readCsv(full);
  ASSERT_EQ(all.rows.size(), 51u);  // t = 0, 0.02, ..., 1
  for (const int every : {1, 3, 7, 100}) {
    SCOPED_TRACE(every);
    const std::string opts = " -q --t-end 1 --energy --bodies follower,crank,follower --every " + std::to_string(every);
    const std::string csv = path("sel.csv").string(), h5 = path("sel.h5").string();
    const Outcome a = run("run " + quote(kFourbar) + opts + " -o " + quote(csv));
    ASSERT_EQ(a.code, 0) << a.err;
    const Outcome b = run("run " + quote(kFourbar) + opts + " -o " + quote(h5));
    ASSERT_EQ(b.code, 0) << b.err;
    const Csv sel = readCsv(csv);
    // the bodies in model order, each once; the extra columns whole
    EXPECT_EQ(linesOf(slurp(csv))[0],
              "t,crank.x,crank.y,crank.phi,crank.vx,crank.vy,crank.w,crank.ax,crank.ay,crank.alpha,follower.x,follower.y,"
              "follower.phi,follower.vx,follower.vy,follower.w,follower.ax,follower.ay,follower.alpha,energy.kinetic,"
              "energy.potential,energy.dissipated,energy.input");
    std::vector<int> rows;
    for (int r = 0; r < 51; r += every) rows.push_back(r);
    ASSERT_EQ(sel.rows.size(), rows.size());
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (std::size_t c = 0; c < sel.names.size(); ++c)
        ASSERT_TRUE(sameBits(sel.rows[r][c], all.rows[rows[r]][all.col(sel.names[c])])) << sel.names[c] << " " << r;
    expectSameAsCsv(h5, sel);  // (sel: the rows and columns chosen, checked against all just above)
    const hid_t f = h5Open(h5);
    ASSERT_GE(f, 0);
    EXPECT_EQ(h5Strings(f, "q", "columns"),
              (std::vector<std::string>{"crank.x", "crank.y", "crank.phi", "follower.x", "follower.y", "follower.phi"}));
    EXPECT_EQ(h5Strings(f, "/", "bodies"), (std::vector<std::string>{"crank", "follower"}));
    H5Fclose(f);
  }
}

TEST_F(Hdf5Cli, UnknownBodiesAndBadEveryAreOneLineBeforeTheRun) {
  const std::string out = path("never.h5").string();
  const auto expectBad = [&](const std::string& opts, const std::string& part) {
    SCOPED_TRACE(opts);
    fs::remove(out);
    const Outcome o = run("run " + quote(kFourbar) + " -o " + quote(out) + " " + opts);
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_EQ(o.err.rfind("skymbd: ", 0), 0u) << o.err;
    EXPECT_NE(o.err.find(part), std::string::npos) << o.err;
    EXPECT_EQ(o.out, "");           // nothing run
    EXPECT_FALSE(fs::exists(out));  // nothing written
  };
  expectBad("--bodies crank,cuopler", "--bodies: no body 'cuopler' in the model (did you mean 'coupler'?)");
  expectBad("--bodies ground", "no body 'ground'");
  expectBad("--bodies zzzzzzzzzz", "(its bodies: crank, coupler, follower)");
  expectBad("--bodies crank,", "an empty body name");
  expectBad("--bodies ''", "");
  for (const char* k : {"0", "-1", "1.5", "abc", "''", "1e3", "99999999999"}) expectBad(std::string("--every ") + k, "--every");
  expectBad("--bodies crank --animate " + quote(path("a.html").string()), "--animate draws every body");
}

TEST_F(Hdf5Cli, AFailedRunKeepsItsRowsInAValidFile) {
  // a driven non-Grashof four-bar locks at t = 0.13918 s: exit 3, the rows t = 0 ... 0.13 kept
  const std::string toggle = kSource + "/tests/models/toggle_lock.yaml";
  const std::string csv = path("tog.csv").string(), h5 = path("tog.h5").string();
  EXPECT_EQ(run("run " + quote(toggle) + " -q --reactions -o " + quote(csv)).code, 3);
  const Outcome o = run("run " + quote(toggle) + " -q --reactions -o " + quote(h5));
  EXPECT_EQ(o.code, 3) << o.err;
  EXPECT_NE(o.err.find("singular configuration at t = 0.1392"), std::string::npos) << o.err;
  const Csv c = readCsv(csv);
  ASSERT_EQ(c.rows.size(), 14u);
  expectSameAsCsv(h5, c);
  EXPECT_EQ(attr(h5, "status").rfind("failed after t = 0.13 s: ", 0), 0u) << attr(h5, "status");
  EXPECT_NE(attr(h5, "status").find("singular configuration"), std::string::npos);
}

// SIGINT stops a run at its next report: exit 130, the file valid with its rows, status interrupted
TEST_F(Hdf5Cli, AnInterruptedRunKeepsItsRows) {
  const std::string model = path("c64.yaml").string();
  ASSERT_EQ(run("gen chain 64").code, 0);
  fs::copy_file(path("stdout.txt"), model, fs::copy_options::overwrite_existing);
  const fs::path h5 = path("sig.h5");
  // the signal once the file has been flushed with rows (it is, at least once a second)
  const std::string script =
      write("sig.sh", quote(kCli) + " run " + quote(model) + " -q --t-end 1000 --report-step 0.001 -o " +
                          quote(h5.string()) + " 2>" + quote(path("sig_err.txt").string()) +
                          " &\np=$!\nsleep 2.5\nkill -INT $p\nwait $p\n");
  const int status = std::system(("sh " + quote(script)).c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(path("sig_err.txt"));
  EXPECT_NE(slurp(path("sig_err.txt")).find("interrupted"), std::string::npos);
  const hid_t f = h5Open(h5.string());
  ASSERT_GE(f, 0);
  const H5Set t = h5Read(f, "t"), q = h5Read(f, "q"), qdd = h5Read(f, "qdd");
  ASSERT_TRUE(t.ok && q.ok && qdd.ok);
  EXPECT_GT(t.dims[0], 1u);
  EXPECT_EQ(q.dims[0], t.dims[0]);
  EXPECT_EQ(qdd.dims[0], t.dims[0]);
  for (hsize_t r = 1; r < t.dims[0]; ++r) ASSERT_GT(t.at(r, 0), t.at(r - 1, 0));
  for (double v : q.values) ASSERT_TRUE(std::isfinite(v));
  EXPECT_EQ(h5Strings(f, "/", "status")[0].rfind("interrupted by signal 2", 0), 0u);
  H5Fclose(f);
}

TEST_F(Hdf5Cli, PlotAndAnimateReadHdf5AsCsv) {
  const std::string csv = path("fb.csv").string(), h5 = path("fb.h5").string();
  ASSERT_EQ(run("run " + quote(kFourbar) + " -q --t-end 1 -o " + quote(csv)).code, 0);
  ASSERT_EQ(run("run " + quote(kFourbar) + " -q --t-end 1 -o " + quote(h5)).code, 0);
  // the same animation page from either file (but for the file's name in it)
  const std::string a = path("a.html").string(), b = path("b.html").string();
  const Outcome oa = run("animate " + quote(kFourbar) + " " + quote(csv) + " -o " + quote(a) + " --plot crank.w");
  ASSERT_EQ(oa.code, 0) << oa.err;
  const Outcome ob = run("animate " + quote(kFourbar) + " " + quote(h5) + " -o " + quote(b) + " --plot crank.w");
  ASSERT_EQ(ob.code, 0) << ob.err;
  std::string pa = slurp(a), pb = slurp(b);
  for (std::string* p : {&pa, &pb})
    for (const std::string& name : {csv, h5})
      for (std::size_t at; (at = p->find(name)) != std::string::npos;) p->replace(at, name.size(), "RESULT");
  EXPECT_EQ(pa, pb);
  // run --animate with an HDF5 result
  const Outcome r = run("run " + quote(kFourbar) + " -q --t-end 0.5 -o " + quote(path("r.h5").string()) + " --animate " +
                        quote(path("r.html").string()));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::file_size(path("r.html")) > 1000);
  // a result of some bodies only: a clear error, exit 2
  ASSERT_EQ(run("run " + quote(kFourbar) + " -q --t-end 0.5 --bodies crank -o " + quote(path("some.h5").string())).code, 0);
  const Outcome s = run("animate " + quote(kFourbar) + " " + quote(path("some.h5").string()) + " -o " + quote(a));
  EXPECT_EQ(s.code, 2) << s.err;
  EXPECT_EQ(std::count(s.err.begin(), s.err.end(), '\n'), 1) << s.err;
  EXPECT_NE(s.err.find("no columns of body 'coupler' (1 of the model's 3 bodies are in the result: written with --bodies?)"),
            std::string::npos)
      << s.err;
  // a column the file does not have: named, as for a CSV
  const Outcome m = run("plot " + quote(h5) + " --y crank.ww -o " + quote(path("p.png").string()));
  EXPECT_EQ(m.code, 2) << m.err;
  EXPECT_NE(m.err.find(h5 + ": no column 'crank.ww' (columns like it: crank.w"), std::string::npos) << m.err;
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  const Outcome pc = run("plot " + quote(csv) + " --y crank.phi,crank.w -o " + quote(path("pc.svg").string()));
  ASSERT_EQ(pc.code, 0) << pc.err;
  const Outcome ph = run("plot " + quote(h5) + " --y crank.phi,crank.w -o " + quote(path("ph.svg").string()) +
                         " --title fb.csv");
  ASSERT_EQ(ph.code, 0) << ph.err;
  EXPECT_NE(ph.out.find("(2 curves, 51 points)"), std::string::npos) << ph.out;
  EXPECT_EQ(slurp(path("pc.svg")), slurp(path("ph.svg")));  // the same picture
  const Outcome pl = run("plot " + quote(h5) + " --y A.lambda1 -o " + quote(path("pl.png").string()));
  EXPECT_EQ(pl.code, 0) << pl.err;
}

TEST_F(Hdf5Cli, DamagedOrUnwritableFilesAreOneLine) {
  const std::string h5 = path("ok.h5").string();
  ASSERT_EQ(run("run " + quote(kFourbar) + " -q --t-end 1 -o " + quote(h5)).code, 0);
  const std::string bytes = slurp(h5);
  const std::string bad = path("bad.h5").string();
  const auto expectOneLine = [](const Outcome& o, const std::string& part) {
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_FALSE(o.signaled);
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_EQ(o.err.rfind("skymbd: ", 0), 0u) << o.err;
    EXPECT_NE(o.err.find(part), std::string::npos) << o.err;
  };
  for (const std::size_t cut : {std::size_t(0), std::size_t(4), std::size_t(100), bytes.size() / 3, bytes.size() - 1}) {
    SCOPED_TRACE(cut);
    std::ofstream(bad, std::ios::binary | std::ios::trunc) << bytes.substr(0, cut);
    expectOneLine(run("plot " + quote(bad) + " --y crank.x -o " + quote(path("p.png").string())), bad + ": ");
    expectOneLine(run("animate " + quote(kFourbar) + " " + quote(bad) + " -o " + quote(path("a.html").string())), bad + ": ");
  }
  expectOneLine(run("run " + quote(kFourbar) + " -o /nonexistent/dir/r.h5"),
                "/nonexistent/dir/r.h5: cannot write the result file: No such file or directory");
  fs::create_directories(path("dir.h5"));
  expectOneLine(run("run " + quote(kFourbar) + " -o " + quote(path("dir.h5").string())), "cannot write the result file");
  // statics to HDF5: one row
  const Outcome st = run("statics " + quote(kSource + "/examples/suspension.yaml") + " -q -o " + quote(path("eq.h5").string()));
  ASSERT_EQ(st.code, 0) << st.err;
  const hid_t f = h5Open(path("eq.h5").string());
  ASSERT_GE(f, 0);
  EXPECT_EQ(h5Read(f, "t").dims[0], 1u);
  EXPECT_TRUE(h5Read(f, "extra").ok);
  H5Fclose(f);
}

}  // namespace
