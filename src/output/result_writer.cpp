#include "output/result_writer.hpp"

#include "output/csv_writer.hpp"
#include "output/hdf5_writer.hpp"

#include "elements/spatial/frame.hpp"

#include <cctype>
#include <filesystem>

namespace skymbd::output {

std::vector<int> bodiesWritten(const Model& model, const ResultLayout& layout) {
  if (!layout.bodies.empty()) return layout.bodies;
  std::vector<int> all(static_cast<std::size_t>(model.numBodies()));
  for (std::size_t b = 0; b < all.size(); ++b) all[b] = static_cast<int>(b);
  return all;
}

const BodyQuantities& bodyQuantities(const Model& model) {
  static const BodyQuantities planar{{"x", "y", "phi", "vx", "vy", "w", "ax", "ay", "alpha"}, 3, 3};
  static const BodyQuantities spatial{{"x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz", "ax",
                                       "ay", "az", "alphax", "alphay", "alphaz"},
                                      7,
                                      6};
  return model.dimension == 3 ? spatial : planar;
}

void bodyValues(const Model& model, int b, const double* q, const double* qd, const double* qdd, double* out) {
  const auto i = static_cast<std::size_t>(b);
  if (model.dimension != 3) {
    for (std::size_t k = 0; k < 3; ++k) {
      out[k] = q[3 * i + k];
      out[3 + k] = qd[3 * i + k];
      out[6 + k] = qdd[3 * i + k];
    }
    return;
  }
  namespace sp = elements::spatial;
  const double* x = q + sp::kPosCoords * i;
  const double* v = qd + sp::kVelCoords * i;
  const double* a = qdd + sp::kVelCoords * i;
  const Mat3 A = sp::rotationMatrix(Quat(x[3], x[4], x[5], x[6]));
  const Vec3 w = A * Vec3(v[3], v[4], v[5]), alpha = A * Vec3(a[3], a[4], a[5]);
  for (int k = 0; k < 7; ++k) out[k] = x[k];
  for (int k = 0; k < 3; ++k) {
    out[7 + k] = v[k];
    out[10 + k] = w[k];
    out[13 + k] = a[k];
    out[16 + k] = alpha[k];
  }
}

std::string columnUnit(const std::string& column) {
  if (column == "t") return "s";
  if (column.rfind("energy.", 0) == 0) return "J";
  const std::size_t dot = column.rfind('.');
  if (dot == std::string::npos) return "";
  const std::string q = column.substr(dot + 1);
  if (q == "x" || q == "y" || q == "z") return "m";
  if (q == "phi") return "rad";
  if (q == "qw" || q == "qx" || q == "qy" || q == "qz") return "1";
  if (q == "vx" || q == "vy" || q == "vz") return "m/s";
  if (q == "w" || q == "wx" || q == "wy" || q == "wz") return "rad/s";
  if (q == "ax" || q == "ay" || q == "az") return "m/s^2";
  if (q == "alpha" || q == "alphax" || q == "alphay" || q == "alphaz") return "rad/s^2";
  if (q == "fx" || q == "fy" || q == "fz") return "N";
  if (q == "tx" || q == "ty" || q == "tz") return "N m";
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
