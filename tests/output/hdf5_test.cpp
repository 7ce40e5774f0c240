// HDF5 result files (output::Hdf5Writer, output::readResult; docs/output.md), read back through
// the HDF5 C API itself: the datasets and their column names and units, the values bit for bit
// as given (and as the CSV writer's of the same rows read back), chunked along time, shuffled and
// deflated, extendible; the bodies chosen; a file never finished (its writer destroyed, or its
// process ended without closing it after a flush) still valid with its rows; damaged files read
// as one-line errors naming the file, never a crash.
#include "io/model_io.hpp"
#include "output/csv_writer.hpp"
#include "output/hdf5_writer.hpp"
#include "output/result_reader.hpp"

#include "output/h5_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace skymbd {
namespace {

namespace fs = std::filesystem;
using test::h5Layout;
using test::h5Open;
using test::h5Read;
using test::h5Strings;
using test::sameBits;

fs::path tmp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("skymbd_hdf5_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

// the state of row r: numbers of every kind (fractions that %.17g must carry, large, small, negative)
void stateOf(int r, int nq, std::vector<double>& q, std::vector<double>& qd, std::vector<double>& qdd) {
  q.resize(static_cast<std::size_t>(nq));
  qd.resize(q.size());
  qdd.resize(q.size());
  for (int i = 0; i < nq; ++i) {
    q[i] = std::sin(0.1 * r + i) / 3.0;
    qd[i] = std::exp(0.01 * (r - i)) * 1e7 / 7.0;
    qdd[i] = -1e-300 * (r + 1) / (i + 3.0);
  }
}

TEST(Hdf5Writer, DatasetsColumnsUnitsAndValuesAsWritten) {
  const Model m = io::makeFourbar();
  const int nq = 3 * static_cast<int>(m.bodies.size());
  output::ResultLayout layout;
  layout.extra_columns = {"A.fx", "A.fy", "A.tz", "energy.kinetic"};
  layout.lambda_columns = {"A.lambda1", "A.lambda2", "B.lambda1"};
  layout.lambda_blank = {false, true, false};
  layout.model_file = "fourbar.yaml";
  const std::string p = tmp("values.h5").string();
  const int n = 5000;  // more rows than a chunk of q
  {
    output::Hdf5Writer w(p, m, layout);
    w.setBlankColumns({false, true, false, false});
    std::vector<double> q, qd, qdd;
    for (int r = 0; r < n; ++r) {
      stateOf(r, nq, q, qd, qdd);
      const double extra[4] = {r + 0.1, 1.0, r / 3.0, 2.0 * r};
      const double lambda[3] = {-r / 7.0, 5.0, 1e300};
      w.row(r * 0.01, q.data(), qd.data(), qdd.data(), extra, lambda);
    }
    EXPECT_EQ(w.rows(), n);
    w.finish("complete");
  }
  const hid_t f = h5Open(p);
  ASSERT_GE(f, 0);
  EXPECT_EQ(h5Strings(f, "/", "model"), std::vector<std::string>{"fourbar"});
  EXPECT_EQ(h5Strings(f, "/", "model_file"), std::vector<std::string>{"fourbar.yaml"});
  EXPECT_EQ(h5Strings(f, "/", "format"), std::vector<std::string>{"skymbd result"});
  EXPECT_EQ(h5Strings(f, "/", "status"), std::vector<std::string>{"complete"});
  EXPECT_EQ(h5Strings(f, "/", "bodies"), (std::vector<std::string>{"crank", "coupler", "follower"}));
  EXPECT_EQ(h5Strings(f, "q", "columns"),
            (std::vector<std::string>{"crank.x", "crank.y", "crank.phi", "coupler.x", "coupler.y", "coupler.phi",
                                      "follower.x", "follower.y", "follower.phi"}));
  EXPECT_EQ(h5Strings(f, "qd", "columns")[2], "crank.w");
  EXPECT_EQ(h5Strings(f, "qdd", "columns")[8], "follower.alpha");
  EXPECT_EQ(h5Strings(f, "q", "units"), (std::vector<std::string>{"m", "m", "rad", "m", "m", "rad", "m", "m", "rad"}));
  EXPECT_EQ(h5Strings(f, "qdd", "units")[0], "m/s^2");
  EXPECT_EQ(h5Strings(f, "t", "units"), std::vector<std::string>{"s"});
  EXPECT_EQ(h5Strings(f, "extra", "columns"), layout.extra_columns);
  EXPECT_EQ(h5Strings(f, "extra", "units"), (std::vector<std::string>{"N", "N", "N m", "J"}));
  EXPECT_EQ(h5Strings(f, "lambda", "columns"), layout.lambda_columns);

  const auto t = h5Read(f, "t"), q = h5Read(f, "q"), qd = h5Read(f, "qd"), qdd = h5Read(f, "qdd"),
             extra = h5Read(f, "extra"), lambda = h5Read(f, "lambda");
  for (const auto* s : {&t, &q, &qd, &qdd, &extra, &lambda}) {
    ASSERT_TRUE(s->ok);
    EXPECT_EQ(s->dims[0], static_cast<hsize_t>(n));
    EXPECT_EQ(s->maxdims[0], H5S_UNLIMITED);  // extendible along time
  }
  EXPECT_EQ(t.rank, 1);
  EXPECT_EQ(q.dims[1], static_cast<hsize_t>(nq));
  EXPECT_EQ(extra.dims[1], 4u);
  EXPECT_EQ(lambda.dims[1], 3u);
  std::vector<double> a, b, c;
  for (int r = 0; r < n; ++r) {
    stateOf(r, nq, a, b, c);
    ASSERT_TRUE(sameBits(t.at(r, 0), r * 0.01)) << r;
    for (int i = 0; i < nq; ++i) {
      ASSERT_TRUE(sameBits(q.at(r, i), a[i])) << r << " " << i;
      ASSERT_TRUE(sameBits(qd.at(r, i), b[i])) << r << " " << i;
      ASSERT_TRUE(sameBits(qdd.at(r, i), c[i])) << r << " " << i;
    }
    ASSERT_TRUE(sameBits(extra.at(r, 0), r + 0.1));
    ASSERT_TRUE(std::isnan(extra.at(r, 1)));  // a blank column: NaN
    ASSERT_TRUE(sameBits(extra.at(r, 2), r / 3.0));
    ASSERT_TRUE(sameBits(lambda.at(r, 0), -r / 7.0));
    ASSERT_TRUE(std::isnan(lambda.at(r, 1)));  // a removed row: NaN
    ASSERT_TRUE(sameBits(lambda.at(r, 2), 1e300));
  }
  // chunked along time (whole rows), shuffled and deflated
  for (const char* name : {"t", "q", "qd", "qdd", "extra", "lambda"}) {
    SCOPED_TRACE(name);
    const auto l = h5Layout(f, name);
    EXPECT_TRUE(l.chunked);
    EXPECT_TRUE(l.deflate);
    EXPECT_TRUE(l.shuffle);
    EXPECT_EQ(l.deflate_level, output::Hdf5Writer::kDeflateLevel);
    EXPECT_GT(l.chunk_rows, 1u);
  }
  EXPECT_EQ(h5Layout(f, "q").chunk_cols, static_cast<hsize_t>(nq));
  EXPECT_EQ(h5Layout(f, "q").chunk_rows, static_cast<hsize_t>(output::Hdf5Writer::chunkRows(nq)));
  H5Fclose(f);
  // compressed: smaller than the raw doubles
  EXPECT_LT(fs::file_size(p), static_cast<std::uintmax_t>(n) * (1 + 3 * nq + 7) * 8);
}

// the same rows through the CSV writer and the HDF5 writer read back by readResult: one table,
// bit for bit (the CSV's %.17g carries every double)
TEST(Hdf5Writer, ReadsBackAsTheCsvOfTheSameRows) {
  const Model m = io::makeChain(4);
  const int nq = 3 * static_cast<int>(m.bodies.size());
  const std::vector<std::string> extra_names = {"J1.fx", "J1.fy"};
  const std::string csv = tmp("same.csv").string(), h5 = tmp("same.h5").string();
  for (const bool bodies : {false, true}) {
    SCOPED_TRACE(bodies);
    output::ResultLayout layout;
    layout.extra_columns = extra_names;
    if (bodies) layout.bodies = {1, 3};
    auto wc = output::openResultWriter(csv, m, layout);
    auto wh = output::openResultWriter(h5, m, layout);
    EXPECT_STREQ(wc->format(), "CSV");
    EXPECT_STREQ(wh->format(), "HDF5");
    std::vector<double> q, qd, qdd;
    for (int r = 0; r < 300; ++r) {
      stateOf(r, nq, q, qd, qdd);
      const double e[2] = {r * 1e-17, -r / 11.0};
      wc->row(r / 64.0, q.data(), qd.data(), qdd.data(), e, nullptr);
      wh->row(r / 64.0, q.data(), qd.data(), qdd.data(), e, nullptr);
    }
    wc->finish("complete");
    wh->finish("complete");
    const output::ResultTable a = output::readResult(csv), b = output::readResult(h5);
    EXPECT_FALSE(a.hdf5);
    EXPECT_TRUE(b.hdf5);
    ASSERT_EQ(a.names, b.names);
    EXPECT_EQ(a.names.size(), 1 + (bodies ? 2u : 4u) * 9 + 2);
    if (bodies) {
      EXPECT_EQ(a.names[1], "link2.x");
    }
    ASSERT_EQ(a.rows(), 300);
    ASSERT_EQ(b.rows(), 300);
    output::ReadOptions here;  // read in this process, not a child's: the same table
    here.hdf5_in_child = false;
    const output::ResultTable h = output::readResult(h5, here);
    ASSERT_EQ(h.names, b.names);
    ASSERT_EQ(h.rows(), 300);
    for (std::size_t c = 0; c < a.names.size(); ++c)
      for (int r = 0; r < a.rows(); ++r) {
        ASSERT_TRUE(sameBits(a.columns[c][r], b.columns[c][r])) << a.names[c] << " " << r;
        ASSERT_TRUE(sameBits(h.columns[c][r], b.columns[c][r])) << a.names[c] << " " << r;
      }
    // only the columns asked for
    output::ReadOptions o;
    o.columns = {bodies ? "link4.w" : "link1.w"};
    const output::ResultTable only = output::readResult(h5, o);
    const int k = only.find(o.columns[0]);
    ASSERT_GE(k, 0);
    EXPECT_EQ(only.columns[k].size(), 300u);
    EXPECT_TRUE(only.columns[0].empty());
    o.columns = {"link3.x"};
    if (bodies) {
      EXPECT_THROW(output::readResult(h5, o), std::invalid_argument);
    }
  }
}

// the same rows give the same bytes: HDF5 stamps objects with their creation and change times
// (to the second) unless told not to, and the writer tells it
TEST(Hdf5Writer, TheSameRowsGiveTheSameBytes) {
  const Model m = io::makeChain(3);
  const int nq = 3 * static_cast<int>(m.bodies.size());
  std::string bytes[2];
  for (int k = 0; k < 2; ++k) {
    if (k == 1) ::usleep(1'100'000);  // a second later: other times, were they written
    const std::string path = tmp("again" + std::to_string(k) + ".h5").string();
    auto w = output::openResultWriter(path, m, output::ResultLayout{});
    std::vector<double> q, qd, qdd;
    for (int r = 0; r < 50; ++r) {
      stateOf(r, nq, q, qd, qdd);
      w->row(r / 64.0, q.data(), qd.data(), qdd.data(), nullptr, nullptr);
    }
    w->finish("complete");
    w.reset();
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    bytes[k] = ss.str();
  }
  ASSERT_GT(bytes[0].size(), 1000u);
  EXPECT_TRUE(bytes[0] == bytes[1]) << "the files differ";
}

// a writer destroyed without finish (an exception through the run) leaves a valid file with
// every row given and the status "incomplete"
TEST(Hdf5Writer, AFileNeverFinishedKeepsItsRows) {
  const Model m = io::makeChain(3);
  const std::string p = tmp("unfinished.h5").string();
  std::vector<double> q, qd, qdd;
  {
    output::Hdf5Writer w(p, m, {});
    for (int r = 0; r < 37; ++r) {
      stateOf(r, 9, q, qd, qdd);
      w.row(r, q.data(), qd.data(), qdd.data(), nullptr, nullptr);
    }
  }
  const output::ResultTable t = output::readResult(p);
  EXPECT_EQ(t.rows(), 37);
  const hid_t f = h5Open(p);
  ASSERT_GE(f, 0);
  EXPECT_EQ(h5Strings(f, "/", "status")[0].rfind("incomplete", 0), 0u);
  H5Fclose(f);
}

// a process that ends without closing the file (killed), after a flush: the rows flushed are there
TEST(Hdf5Writer, AProcessEndedAfterAFlushLeavesItsRows) {
  const Model m = io::makeChain(50);
  const std::string p = tmp("killed.h5").string();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::vector<double> q, qd, qdd;
    auto* w = new output::Hdf5Writer(p, m, {});  // never destroyed
    for (int r = 0; r < 1000; ++r) {
      stateOf(r, 150, q, qd, qdd);
      w->row(r, q.data(), qd.data(), qdd.data(), nullptr, nullptr);
    }
    w->flush();
    for (int r = 1000; r < 1003; ++r) w->row(r, q.data(), qd.data(), qdd.data(), nullptr, nullptr);  // gathered only
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  const output::ResultTable t = output::readResult(p);
  EXPECT_EQ(t.rows(), 1000);
  std::vector<double> q, qd, qdd;
  stateOf(999, 150, q, qd, qdd);
  EXPECT_TRUE(sameBits(t.columns[t.find("link50.phi")][999], q[149]));
}

// column names by the thousand (chain10000: 30000 in each attribute) are taken
TEST(Hdf5Writer, ManyBodies) {
  const Model m = io::makeChain(10000);
  const std::string p = tmp("many.h5").string();
  std::vector<double> q, qd, qdd;
  {
    output::Hdf5Writer w(p, m, {});
    for (int r = 0; r < 3; ++r) {
      stateOf(r, 30000, q, qd, qdd);
      w.row(r, q.data(), qd.data(), qdd.data(), nullptr, nullptr);
    }
    w.finish("complete");
  }
  output::ReadOptions o;
  o.columns = {"link10000.alpha"};
  const output::ResultTable t = output::readResult(p, o);
  EXPECT_EQ(t.names.size(), 1 + 9 * 10000u);
  EXPECT_TRUE(sameBits(t.columns[t.find("link10000.alpha")][2], qdd[29999]));
}

TEST(Hdf5Writer, CannotWriteIsOneLineNamingTheFile) {
  const Model m = io::makeChain(2);
  for (const std::string& p : {std::string("/nonexistent/dir/r.h5"), tmp("").string()}) {
    try {
      output::Hdf5Writer w(p, m, {});
      ADD_FAILURE() << p;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(p + ": cannot write the result file: ", 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

// damaged files: truncated at many lengths, bytes changed all through, empty, a CSV named .h5,
// no result in it: each a one-line std::invalid_argument naming the file (or, where the damage
// misses what is read, the table) — never a crash (the HDF5 library itself crashes on some: a
// changed byte in the global heap of the column names; readResult reads in a child process)
TEST(ResultReader, DamagedHdf5IsAnErrorNotACrash) {
  const Model m = io::makeChain(3);
  const std::string good = tmp("good.h5").string();
  {
    output::ResultLayout layout;
    layout.extra_columns = {"energy.kinetic"};
    output::Hdf5Writer w(good, m, layout);
    std::vector<double> q, qd, qdd;
    for (int r = 0; r < 200; ++r) {
      stateOf(r, 9, q, qd, qdd);
      const double e = r;
      w.row(r, q.data(), qd.data(), qdd.data(), &e, nullptr);
    }
    w.finish("complete");
  }
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    bytes = ss.str();
  }
  const std::string bad = tmp("bad.h5").string();
  int errors = 0, tables = 0;
  const auto tryRead = [&](const std::string& content) {
    std::ofstream(bad, std::ios::binary | std::ios::trunc) << content;
    try {
      const output::ResultTable t = output::readResult(bad);
      ++tables;
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(bad + ": ", 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      ++errors;
    }
  };
  for (std::size_t cut = 0; cut < bytes.size(); cut += std::max<std::size_t>(1, bytes.size() / 150)) tryRead(bytes.substr(0, cut));
  EXPECT_GT(errors, 100);
  for (std::size_t at = 0; at < bytes.size(); at += 37) {
    std::string s = bytes;
    s[at] = static_cast<char>(s[at] ^ 0x5a);
    tryRead(s);
  }
  for (std::size_t at = 0; at + 8 < bytes.size(); at += 211) {
    std::string s = bytes;
    for (std::size_t k = 0; k < 8; ++k) s[at + k] = '\xff';
    tryRead(s);
  }
  EXPECT_GT(tables, 0);
  const auto expectError = [&](const std::string& content, const std::string& part) {
    std::ofstream(bad, std::ios::binary | std::ios::trunc) << content;
    try {
      output::readResult(bad);
      ADD_FAILURE() << part;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expectError("", "the file is empty");
  expectError("t,link1.x\n0,1\n", "not an HDF5 file");
  expectError(bytes.substr(0, bytes.size() / 2), bad + ": ");
  // an HDF5 file that holds no result
  const hid_t f = H5Fcreate(bad.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Fclose(f);
  try {
    output::readResult(bad);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no dataset 't'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skymbd
