#include "output/csv_writer.hpp"

#include <cerrno>
#include <charconv>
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

void CsvWriter::put(double v) {
  // 25 characters hold any %.17g ("-2.2250738585072014e-308" is 24), and a comma
  if (len_ + 32 > buf_.size()) drain();
  buf_[len_++] = ',';
  len_ = static_cast<std::size_t>(
      std::to_chars(buf_.data() + len_, buf_.data() + buf_.size(), v, std::chars_format::general, 17).ptr -
      buf_.data());
}

void CsvWriter::drain() {
  if (len_ > 0) std::fwrite(buf_.data(), 1, len_, f_);
  len_ = 0;
}

void CsvWriter::row(double t, const double* q, const double* qd, const double* qdd, const double* extra) {
  if (!f_) throw std::logic_error("CsvWriter::row after finish");
  if (buf_.empty()) buf_.resize(kChunk);
  // the first field without a comma
  len_ = static_cast<std::size_t>(
      std::to_chars(buf_.data(), buf_.data() + buf_.size(), t, std::chars_format::general, 17).ptr - buf_.data());
  for (const int b : bodies_) {
    if (model_->dimension != 3) {
      const int i = 3 * b;
      for (const double* v : {q + i, qd + i, qdd + i}) put(v[0]), put(v[1]), put(v[2]);
      continue;
    }
    bodyValues(*model_, b, q, qd, qdd, values_.data());
    for (double v : values_) put(v);
  }
  for (int k = 0; k < nextra_; ++k) {
    if (!blank_.empty() && blank_[k]) {
      if (len_ + 32 > buf_.size()) drain();
      buf_[len_++] = ',';
    } else {
      put(extra[k]);
    }
  }
  buf_[len_++] = '\n';
  drain();
  if (std::fflush(f_) != 0 || std::ferror(f_))
    throw std::runtime_error(path_ + ": write error after " + std::to_string(rows_) + " rows: " + std::strerror(errno));
  ++rows_;
}

}  // namespace skymbd::output
