#include "cli/animate.hpp"

#include "cli/options.hpp"
#include "cli/run_setup.hpp"
#include "io/model_io.hpp"
#include "output/animation.hpp"
#include "output/result_reader.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace skymbd::cli {

namespace {

// --trace BODY or BODY@sx,sy (a spatial model: BODY@sx,sy,sz)
void parseTrace(const Model& m, const std::optional<std::string>& given, output::AnimationOptions& o) {
  if (!given) return;
  const std::string& spec = *given;
  const bool spatial = m.dimension == 3;
  const std::size_t at = spec.rfind('@');
  double point[3] = {0.0, 0.0, 0.0};
  if (at != std::string::npos) {
    std::vector<std::string> parts;
    const std::string xy = spec.substr(at + 1);
    for (std::size_t from = 0;;) {
      const std::size_t comma = xy.find(',', from);
      parts.push_back(xy.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
      if (comma == std::string::npos) break;
      from = comma + 1;
    }
    const std::size_t want = spatial ? 3 : 2;
    bool ok = parts.size() == want;
    for (std::size_t k = 0; ok && k < want; ++k) {
      const auto v = parseDouble(parts[k]);
      ok = v && std::isfinite(*v);
      if (ok) point[k] = *v;
    }
    if (!ok)
      throw std::invalid_argument(spatial ? "--trace: '" + spec +
                                                "' is not BODY@sx,sy,sz with three numbers (a point in the body's frame [m])"
                                          : "--trace: '" + spec +
                                                "' is not BODY@sx,sy with two numbers (a point in the body's frame [m])");
  }
  const std::string body = spec.substr(0, at);
  const int b = m.findBody(body);
  if (b < 0) {
    std::string names;
    const int nb = m.numBodies();
    for (int k = 0; k < nb && k < 6; ++k) names += (k ? ", " : "") + m.bodyName(k);
    throw std::invalid_argument("--trace: no body '" + body + "' in the model (its bodies: " + names +
                                (nb > 6 ? ", ..." : "") + ")");
  }
  o.trace_body = b;
  o.trace_point = Vec2(point[0], point[1]);
  o.trace_point3 = Vec3(point[0], point[1], point[2]);
}

}  // namespace

void animateResult(const Model& model, const AnimateArgs& a, bool quiet) {
  refuseOverwritingModel(a.model, a.out);
  std::error_code ec;
  if (std::filesystem::equivalent(a.csv, a.out, ec))
    throw std::invalid_argument(a.out + ": the animation would overwrite the result file; give another -o");
  output::AnimationOptions o;
  o.plot = a.plot;
  parseTrace(model, a.trace, o);
  const output::ResultTable table = output::readResult(a.csv);
  const output::AnimationSummary s = output::writeAnimation(a.out, model, table, o);
  if (quiet) return;
  std::printf("wrote %s: %d bodies, %d frames", a.out.c_str(), model.numBodies(), s.frames);
  if (s.stride > 1) std::printf(" (every %dth of %d report times)", s.stride, s.rows);
  std::printf(", %.3g MB; open it in a web browser\n", static_cast<double>(s.bytes) / (1 << 20));
}

int cmdAnimate(const AnimateArgs& a) {
  const Model model = readModelFor(a.model);
  animateResult(model, a, false);
  return 0;
}

}  // namespace skymbd::cli
