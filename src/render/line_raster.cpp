#include "render/line_raster.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace radfmm {

namespace {

// Steps along a projected segment, in pixels.
constexpr double kStampSpacing = 0.5;
// A line point counts as in front of the surface hit at its pixel when it is
// no farther than that hit plus this fraction of its distance, plus two
// pixels' footprint (a line on a surface seen at a grazing angle).
constexpr double kDepthTolerance = 2e-3;
// Points closer to the eye than this fraction of the segment's far end are
// clipped (the near plane).
constexpr double kNearFraction = 1e-4;

struct Layer {
  std::vector<float> alpha;
  std::vector<Vec3> colour;
};

// Clips the parameter range [s0, s1] of p(s) = a + s (b - a) to lo <= p <= hi.
bool clip1d(double a, double b, double lo, double hi, double& s0, double& s1) {
  const double d = b - a;
  if (d == 0.0) return a >= lo && a <= hi;
  double t0 = (lo - a) / d, t1 = (hi - a) / d;
  if (t0 > t1) std::swap(t0, t1);
  s0 = std::max(s0, t0);
  s1 = std::min(s1, t1);
  return s0 <= s1;
}

void stamp(Layer& layer, int width, int height, double x, double y, double radius,
           const Vec3& colour, float alpha) {
  const int x0 = std::max(0, static_cast<int>(std::floor(x - radius)));
  const int x1 = std::min(width - 1, static_cast<int>(std::floor(x + radius)));
  const int y0 = std::max(0, static_cast<int>(std::floor(y - radius)));
  const int y1 = std::min(height - 1, static_cast<int>(std::floor(y + radius)));
  const int cx = static_cast<int>(std::floor(x)), cy = static_cast<int>(std::floor(y));
  for (int j = y0; j <= y1; ++j) {
    for (int i = x0; i <= x1; ++i) {
      const double dx = i + 0.5 - x, dy = j + 0.5 - y;
      // The pixel holding the point is always covered, so thin lines never vanish.
      if (dx * dx + dy * dy > radius * radius && !(i == cx && j == cy)) continue;
      const size_t p = static_cast<size_t>(j) * static_cast<size_t>(width) + static_cast<size_t>(i);
      if (alpha > layer.alpha[p]) {
        layer.alpha[p] = alpha;
        layer.colour[p] = colour;
      }
    }
  }
}

void drawSegment(Layer& layer, const std::vector<float>& hitDistance, const ViewCamera& camera,
                 const OverlaySegment& segment, const LineStyle& style) {
  const int width = camera.width(), height = camera.height();
  // Clip to the near plane in 3D
  Vec3 a = segment.a, b = segment.b;
  const double da = (a - camera.eye()).dot(camera.forward());
  const double db = (b - camera.eye()).dot(camera.forward());
  const double nearDepth = kNearFraction * std::max(da, db);
  if (!(std::max(da, db) > 0.0)) return;
  if (da < nearDepth) a = a + (nearDepth - da) / (db - da) * (b - a);
  if (db < nearDepth) b = b + (nearDepth - db) / (da - db) * (a - b);
  const std::optional<ProjectedPoint> pa = camera.project(a, 0.5 * nearDepth);
  const std::optional<ProjectedPoint> pb = camera.project(b, 0.5 * nearDepth);
  if (!pa || !pb) return;

  // Clip the projection to the image (it is linear in the screen parameter s)
  const double radius = 0.5 * style.width;
  double s0 = 0.0, s1 = 1.0;
  if (!clip1d(pa->x, pb->x, -radius, width + radius, s0, s1)) return;
  if (!clip1d(pa->y, pb->y, -radius, height + radius, s0, s1)) return;
  const double length = std::hypot(pb->x - pa->x, pb->y - pa->y) * (s1 - s0);
  const bool farSide = segment.outward.dot(camera.eye() - 0.5 * (segment.a + segment.b)) < 0.0;
  const int steps = static_cast<int>(std::ceil(length / kStampSpacing));

  // Stamp along it, with the depth test at the pixel under each stamp
  for (int k = 0; k <= steps; ++k) {
    const double s = steps > 0 ? s0 + (s1 - s0) * k / steps : s0;
    const double x = pa->x + s * (pb->x - pa->x), y = pa->y + s * (pb->y - pa->y);
    // Perspective: 1/depth is linear in s; t is the parameter along a -> b in 3D.
    const double depth = 1.0 / ((1.0 - s) / pa->depth + s / pb->depth);
    const double t = s * depth / pb->depth;
    const double distance = (a + t * (b - a) - camera.eye()).norm();
    const int px = static_cast<int>(std::floor(x)), py = static_cast<int>(std::floor(y));
    float alpha = farSide ? static_cast<float>(style.hiddenOpacity) : 1.0f;
    if (px >= 0 && py >= 0 && px < width && py < height) {
      const double hit = hitDistance[static_cast<size_t>(py) * static_cast<size_t>(width) +
                                     static_cast<size_t>(px)];
      const double tolerance = distance * (kDepthTolerance + 2.0 * camera.pixelAngle());
      if (distance > hit + tolerance) alpha = static_cast<float>(style.hiddenOpacity);
    }
    stamp(layer, width, height, x, y, radius, segment.colour, alpha);
  }
}

}  // namespace

void drawSegments(Image& image, const std::vector<float>& hitDistance, const ViewCamera& camera,
                  const std::vector<OverlaySegment>& segments, const LineStyle& style) {
  const size_t pixels = static_cast<size_t>(image.width()) * static_cast<size_t>(image.height());
  Layer layer{std::vector<float>(pixels, 0.0f), std::vector<Vec3>(pixels, Vec3::Zero())};
  for (const OverlaySegment& s : segments) drawSegment(layer, hitDistance, camera, s, style);
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const size_t p =
          static_cast<size_t>(y) * static_cast<size_t>(image.width()) + static_cast<size_t>(x);
      if (layer.alpha[p] > 0.0f) image.blend(x, y, layer.colour[p], layer.alpha[p]);
    }
  }
}

}  // namespace radfmm
