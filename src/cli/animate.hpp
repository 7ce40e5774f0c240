// `skymbd animate MODEL RESULT.csv -o anim.html`: one self-contained HTML file that plays the
// mechanism (bodies drawn from the model, play/pause, time slider, speed, a traced point) with
// plots of chosen columns below it and a cursor at the current time. `skymbd run --animate`
// writes the same file with the run.
#pragma once

#include "model/model.hpp"

#include <optional>
#include <string>
#include <vector>

namespace skymbd::cli {

struct AnimateArgs {
  std::string model;
  std::string csv;
  std::string out;
  std::vector<std::string> plot;  ///< columns plotted below the mechanism (empty: the traced body's x and y)
  std::optional<std::string> trace;  ///< BODY or BODY@sx,sy (spatial: BODY@sx,sy,sz; a point in the body's frame); none: the last body's tip
};

/// Returns the exit code; throws ModelError, std::invalid_argument (bad CSV, column, output).
int cmdAnimate(const AnimateArgs& a);

/// Writes the animation of model's result a.csv to a.out (a.model is only named in messages) and
/// prints one line saying so unless quiet. Throws std::invalid_argument as cmdAnimate.
void animateResult(const Model& model, const AnimateArgs& a, bool quiet);

}  // namespace skymbd::cli
