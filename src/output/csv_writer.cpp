#include "output/csv_writer.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace skymbd::output {

namespace {
// a header field per RFC 4180: quoted, with its quotes doubled, when it holds a comma or a quote
// (names hold no control characters: Model::validate)
std::string field(const std::string& s) {
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
}  // namespace

std::string csvHeader(const Model& model, const std::vector<std::string>& extra_columns, const std::vector<int>& bodies) {
  // (appended piece by piece: "," + std::string makes GCC 12 warn falsely of -Wrestrict)
  std::string h = "t";
  ResultLayout layout;
  layout.bodies = bodies;
  for (const int b : bodiesWritten(model, layout))
    for (const char* q : bodyQuantities(model).names) {
      std::string c = model.bodyName(b);
      c += '.';
      c += q;
      h += ',';
      h += field(c);
    }
  for (const std::string& c : extra_columns) {
    h += ',';
    h += field(c);
  }
  return h;
}

CsvWriter::CsvWriter(const std::string& path, const Model& model, const std::vector<std::string>& extra_columns,
                     const std::vector<int>& bodies)
    : model_(&model), nextra_(static_cast<int>(extra_columns.size())), path_(path) {
  ResultLayout layout;
  layout.bodies = bodies;
  bodies_ = bodiesWritten(model, layout);
  values_.assign(static_cast<std::size_t>(bodyQuantities(model).size()), 0.0);
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(path + ": cannot write the result file: " + std::strerror(errno));
  std::fprintf(f_, "%s\n", csvHeader(model, extra_columns, bodies_).c_str());
  if (std::fflush(f_) != 0 || std::ferror(f_)) {
    std::fclose(f_);
    f_ = nullptr;
    throw std::runtime_error(path + ": cannot write the result file: " + std::strerror(errno));
  }
}

CsvWriter::~CsvWriter() {
  if (f_) std::fclose(f_);
}

void CsvWriter::finish(const std::string&) {
  if (!f_) return;
  const int r = std::fclose(f_);
  f_ = nullptr;
  if (r != 0) throw std::runtime_error(path_ + ": cannot close the result file: " + std::strerror(errno));
}

void CsvWriter::row(double t, const double* q, const double* qd, const double* qdd, const double* extra, const double*) {
  row(t, q, qd, qdd, extra);
}

void CsvWriter::setBlankColumns(std::vector<bool> blank) {
  if (!blank.empty() && static_cast<int>(blank.size()) != nextra_)
    throw std::invalid_argument("CsvWriter::setBlankColumns: one flag per extra column");
  blank_ = std::move(blank);
}

void CsvWriter::row(double t, const double* q, const double* qd, const double* qdd, const double* extra) {
  std::fprintf(f_, "%.17g", t);
  if (!f_) throw std::logic_error("CsvWriter::row after finish");
  for (const int b : bodies_) {
    if (model_->dimension != 3) {
      const int i = 3 * b;
      std::fprintf(f_, ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", q[i], q[i + 1], q[i + 2], qd[i],
                   qd[i + 1], qd[i + 2], qdd[i], qdd[i + 1], qdd[i + 2]);
      continue;
    }
    bodyValues(*model_, b, q, qd, qdd, values_.data());
    for (double v : values_) std::fprintf(f_, ",%.17g", v);
  }
  for (int k = 0; k < nextra_; ++k) {
    if (!blank_.empty() && blank_[k]) std::fputc(',', f_);
    else std::fprintf(f_, ",%.17g", extra[k]);
  }
  std::fputc('\n', f_);
  if (std::fflush(f_) != 0 || std::ferror(f_))
    throw std::runtime_error(path_ + ": write error after " + std::to_string(rows_) + " rows: " + std::strerror(errno));
  ++rows_;
}

}  // namespace skymbd::output
