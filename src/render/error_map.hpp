#pragma once
// Where the error lives: each patch coloured by its error against a
// reference result, in viridis (render/colour_map.hpp), with a legend strip
// (colour bar, tick labels, title) to put beside the rendering.
//
// A patch's error is its largest channel's |R - R*|: the per-patch form of
// the seed's largest absolute error (analysis/errors.hpp), whose 1/255 is
// one step of an 8-bit display.

#include <string>
#include <vector>

#include "render/image.hpp"

namespace radfmm {

// #N: max_c |result(i, c) - reference(i, c)|. Both #N by 3.
Eigen::VectorXd patchError(const RgbField& result, const RgbField& reference);

struct ErrorScale {
  double max = 1.0;      // > 0: the top of the map; larger errors show its colour
  double decades = 0.0;  // 0: linear from 0; > 0: log10 from max / 10^decades
};

// Where `error` falls on the map, in [0, 1].
double errorPosition(double error, const ErrorScale& scale);

// The tick values of the legend: linear, 0 and four steps to max; log,
// max / 10^decades, every power of ten between, and max.
std::vector<double> errorTicks(const ErrorScale& scale);

// A legend strip `height` pixels tall: title, colour bar (max at the top),
// ticks and labels; text in black or white, whichever reads on `background`.
Image errorLegend(const ErrorScale& scale, int height, const Vec3& background,
                  const std::string& title);

}  // namespace radfmm
