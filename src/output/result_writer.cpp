#include "output/result_writer.hpp"

#include "output/csv_writer.hpp"
#include "output/hdf5_writer.hpp"

#include <cctype>
#include <filesystem>

namespace skymbd::output {

std::vector<int> bodiesWritten(const Model& model, const ResultLayout& layout) {
  if (!layout.bodies.empty()) return layout.bodies;
  std::vector<int> all(model.bodies.size());
  for (std::size_t b = 0; b < all.size(); ++b) all[b] = static_cast<int>(b);
  return all;
}

std::string columnUnit(const std::string& column) {
  if (column == "t") return "s";
  if (column.rfind("energy.", 0) == 0) return "J";
  const std::size_t dot = column.rfind('.');
  if (dot == std::string::npos) return "";
  const std::string q = column.substr(dot + 1);
  if (q == "x" || q == "y") return "m";
  if (q == "phi") return "rad";
  if (q == "vx" || q == "vy") return "m/s";
  if (q == "w") return "rad/s";
  if (q == "ax" || q == "ay") return "m/s^2";
  if (q == "alpha") return "rad/s^2";
  if (q == "fx" || q == "fy") return "N";
  if (q == "tz") return "N m";
  if (q == "effort") return "N or N m";  // a translational or a rotational driver: not in the name
  return "";
}

bool isHdf5Path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".h5" || ext == ".hdf5";
}

std::unique_ptr<ResultWriter> openResultWriter(const std::string& path, const Model& model, const ResultLayout& layout) {
  if (isHdf5Path(path)) return std::make_unique<Hdf5Writer>(path, model, layout);
  return std::make_unique<CsvWriter>(path, model, layout.extra_columns, layout.bodies);
}

}  // namespace skymbd::output
