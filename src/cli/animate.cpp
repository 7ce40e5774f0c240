#include "cli/animate.hpp"

#include "cli/options.hpp"
#include "cli/run_setup.hpp"
#include "io/model_io.hpp"
#include "output/animation.hpp"
#include "output/result_reader.hpp"

#include <cstdio>
#include <stdexcept>

namespace skymbd::cli {

namespace {

// --trace BODY or BODY@sx,sy
void parseTrace(const Model& m, const std::optional<std::string>& given, output::AnimationOptions& o) {
  if (!given) return;
  const std::string& spec = *given;
  const std::size_t at = spec.rfind('@');
  Vec2 point = Vec2::Zero();
  if (at != std::string::npos) {
    const std::string xy = spec.substr(at + 1);
    const std::size_t comma = xy.find(',');
    const auto sx = comma == std::string::npos ? std::nullopt : parseDouble(xy.substr(0, comma));
    const auto sy = comma == std::string::npos ? std::nullopt : parseDouble(xy.substr(comma + 1));
    if (!sx || !sy || !std::isfinite(*sx) || !std::isfinite(*sy))
      throw std::invalid_argument("--trace: '" + spec + "' is not BODY@sx,sy with two numbers (a point in the body's frame [m])");
    point = Vec2(*sx, *sy);
  }
  const std::string body = spec.substr(0, at);
  const int b = m.findBody(body);
  if (b < 0) {
    std::string names;
    for (std::size_t k = 0; k < m.bodies.size() && k < 6; ++k) names += (k ? ", " : "") + m.bodies[k].name;
    throw std::invalid_argument("--trace: no body '" + body + "' in the model (its bodies: " + names +
                                (m.bodies.size() > 6 ? ", ..." : "") + ")");
  }
  o.trace_body = b;
  o.trace_point = point;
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
  std::printf("wrote %s: %d bodies, %d frames", a.out.c_str(), static_cast<int>(model.bodies.size()), s.frames);
  if (s.stride > 1) std::printf(" (every %dth of %d report times)", s.stride, s.rows);
  std::printf(", %.3g MB; open it in a web browser\n", static_cast<double>(s.bytes) / (1 << 20));
}

int cmdAnimate(const AnimateArgs& a) {
  const Model model = readModelFor(a.model, "animated");
  animateResult(model, a, false);
  return 0;
}

}  // namespace skymbd::cli
