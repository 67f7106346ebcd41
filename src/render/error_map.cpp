#include "render/error_map.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "render/bitmap_font.hpp"
#include "render/colour_map.hpp"

namespace radfmm {

namespace {

// Legend proportions, in units of the font scale (glyphs are 7 units tall).
constexpr int kMargin = 6;
constexpr int kBarWidth = 12;
constexpr int kTickLength = 4;
constexpr int kLabelGap = 3;
// Font scale: one unit per this many pixels of legend height, at least 1:
// labels about 5% of the height, readable when the map is printed small.
constexpr int kPixelsPerFontUnit = 130;
// Text on a background brighter than this (mean of RGB) is black.
constexpr double kLightBackground = 0.5;

std::string tickLabel(double v) { return v == 0.0 ? "0" : fmt::format("{:.3g}", v); }

}  // namespace

Eigen::VectorXd patchError(const RgbField& result, const RgbField& reference) {
  if (result.rows() != reference.rows()) {
    throw std::invalid_argument("patchError: results of different sizes");
  }
  return (result - reference).cwiseAbs().rowwise().maxCoeff();
}

double errorPosition(double error, const ErrorScale& scale) {
  if (scale.decades <= 0.0) return std::clamp(error / scale.max, 0.0, 1.0);
  const double lo = std::log10(scale.max) - scale.decades;
  if (!(error > 0.0)) return 0.0;
  return std::clamp((std::log10(error) - lo) / scale.decades, 0.0, 1.0);
}

std::vector<double> errorTicks(const ErrorScale& scale) {
  std::vector<double> ticks;
  if (scale.decades <= 0.0) {
    for (int k = 0; k <= 4; ++k) ticks.push_back(scale.max * k / 4.0);
    return ticks;
  }
  const double lo = scale.max / std::pow(10.0, scale.decades);
  ticks.push_back(lo);
  if (!(lo > 0.0) || !std::isfinite(lo)) return ticks;  // no decades to step through
  for (double p = std::pow(10.0, std::floor(std::log10(lo)) + 1); p < scale.max * (1 - 1e-9);
       p *= 10.0) {
    if (p > lo * (1 + 1e-9)) ticks.push_back(p);
  }
  ticks.push_back(scale.max);
  return ticks;
}

Image errorLegend(const ErrorScale& scale, int height, const Vec3& background,
                  const std::string& title) {
  const int u = std::max(1, height / kPixelsPerFontUnit);
  const Vec3 ink = background.mean() > kLightBackground ? Vec3::Zero() : Vec3::Ones();
  const std::vector<double> ticks = errorTicks(scale);
  int labelWidth = 0;
  for (double t : ticks) labelWidth = std::max(labelWidth, textWidth(tickLabel(t), u));
  const int width = std::max(u * (2 * kMargin + kBarWidth + kTickLength + kLabelGap) + labelWidth,
                             2 * kMargin * u + textWidth(title, u));
  Image legend(width, height, background);

  // Title, then the bar from just below it to the bottom margin
  drawText(legend, kMargin * u, kMargin * u, title, u, ink);
  const int top = (2 * kMargin + kGlyphHeight) * u + kGlyphHeight * u / 2;
  const int bottom = height - kMargin * u - kGlyphHeight * u / 2;
  if (bottom - top < 2) return legend;
  const int barLeft = kMargin * u, barRight = barLeft + kBarWidth * u;
  for (int y = top; y <= bottom; ++y) {
    const Vec3 c = viridis(static_cast<double>(bottom - y) / (bottom - top));
    for (int x = barLeft; x < barRight; ++x) legend.set(x, y, c);
  }

  // Ticks and their labels, centred on the tick
  for (double t : ticks) {
    const int y = bottom - static_cast<int>(std::lround(errorPosition(t, scale) * (bottom - top)));
    for (int x = barRight; x < barRight + kTickLength * u; ++x) {
      for (int j = 0; j < u; ++j) {
        if (legend.contains(x, y + j)) legend.set(x, y + j, ink);
      }
    }
    drawText(legend, barRight + (kTickLength + kLabelGap) * u, y - kGlyphHeight * u / 2,
             tickLabel(t), u, ink);
  }
  return legend;
}

}  // namespace radfmm
