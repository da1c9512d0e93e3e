#pragma once
// `ropetrack eval --plot FILE.png`: node and curve error over time, the truth's occluded share
// beneath, drawn by gnuplot (Debian's gnuplot-nox).
#include <string>

#include "ropetrack/offline/evaluation.hpp"

namespace ropetrack::offline {

/// Writes `png` (two panels: node and curve error in mm, flipped frames marked; occluded %), titled
/// `title`. Throws std::runtime_error naming the file, or saying that gnuplot is missing and how
/// to install it, when the plot cannot be made.
void plot_evaluation(const Evaluation& ev, const std::string& png, const std::string& title);

}  // namespace ropetrack::offline
