#pragma once
// Lines over a rendered image: each 3D segment is projected, clipped to the
// image, and stamped as a disc of the line width every half pixel along its
// projection. Depth test: a stamp is drawn opaque where the segment's point
// is no farther than the scene hit at that pixel (within a tolerance, so
// that lines lying on a surface, e.g. box edges on a wall, are not lost to
// rounding and grazing angles), and faint where the scene is in front.
// Stamps go into a layer that keeps, per pixel, the most opaque stamp, so
// that overlapping stamps do not darken each other; the layer is then
// blended over the image once.

#include <vector>

#include "render/image.hpp"
#include "render/overlay.hpp"
#include "render/view_camera.hpp"

namespace radfmm {

struct LineStyle {
  double width = 1.5;           // pixels of the image drawn into
  double hiddenOpacity = 0.25;  // of line parts behind the scene
};

// `hitDistance` is #width*#height, row-major: the distance from the eye to
// the surface each pixel's centre ray hits (infinity for background).
void drawSegments(Image& image, const std::vector<float>& hitDistance, const ViewCamera& camera,
                  const std::vector<OverlaySegment>& segments, const LineStyle& style);

}  // namespace radfmm
