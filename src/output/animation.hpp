// The animation of a result: one self-contained HTML page (src/output/animation.html, embedded in
// the program at build time) holding the model's geometry and the bodies' x, y, phi at every
// report time as base64 float32, drawn on a canvas by the page's own script (no network, no
// library). Written by `skymbd animate` and `skymbd run --animate`.
#pragma once

#include "model/model.hpp"
#include "output/csv_reader.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace skymbd::output {

struct AnimationOptions {
  std::vector<std::string> plot;  ///< columns plotted below the mechanism (empty: the traced body's x and y)
  int trace_body = -2;            ///< body whose point is traced; -2: the default (the last body's farthest point)
  Vec2 trace_point = Vec2::Zero();  ///< in the body's frame
  /// The frames' data is kept under this many bytes (float32 x, y, phi per body and frame): a
  /// result with more report times is thinned to every k-th (the last always kept).
  std::size_t max_frame_bytes = 12u << 20;
};

struct AnimationSummary {
  int rows = 0;      ///< report times in the result
  int frames = 0;    ///< frames in the page (rows, or fewer when thinned)
  int stride = 1;    ///< every stride-th row kept
  std::size_t bytes = 0;  ///< size of the page
  int trace_body = -1;
  Vec2 trace_point = Vec2::Zero();
};

/// The body point traced by default: the body's joint or force-element point farthest from its
/// centre of mass; for a body with one such point (a pendulum's last link), that point mirrored
/// through the centre (its free end, as the page draws it); its centre when it has none.
Vec2 defaultTracePoint(const Model& model, int body);

/// Writes the page for model and its result table to path (written whole, then renamed into
/// place). Throws std::invalid_argument when the result does not belong to the model (a body's
/// x, y or phi column missing), has no rows, its times do not increase, a column to plot is
/// missing, or the file cannot be written.
AnimationSummary writeAnimation(const std::string& path, const Model& model, const ResultTable& result,
                                const AnimationOptions& options);

/// The HTML page with its placeholders ({{TITLE}}, {{MODEL_JSON}}, {{FRAMES_B64}}, {{SERIES_B64}}).
extern const char* const kAnimationPage;

}  // namespace skymbd::output
