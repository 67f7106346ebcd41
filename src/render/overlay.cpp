#include "render/overlay.hpp"

#include <stdexcept>

namespace radfmm {

void Overlay::add(const Overlay& other) {
  segments.insert(segments.end(), other.segments.begin(), other.segments.end());
  triangles.insert(triangles.end(), other.triangles.begin(), other.triangles.end());
  patchColours.insert(patchColours.end(), other.patchColours.begin(), other.patchColours.end());
  onlyPatches.insert(onlyPatches.end(), other.onlyPatches.begin(), other.onlyPatches.end());
  if (other.patchBrightness.size() > 0) {
    if (patchBrightness.size() == 0) {
      patchBrightness = other.patchBrightness;
    } else if (patchBrightness.size() == other.patchBrightness.size()) {
      patchBrightness = patchBrightness.cwiseProduct(other.patchBrightness);
    } else {
      throw std::invalid_argument("Overlay::add: brightness for different patch counts");
    }
  }
}

std::vector<OverlaySegment> boxEdges(const Vec3& lo, const Vec3& hi, const Vec3& colour) {
  std::vector<OverlaySegment> edges;
  // Corner c has coordinate d from hi when bit d of c is set.
  const auto corner = [&](int c) {
    return Vec3((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
  };
  for (int c = 0; c < 8; ++c) {
    for (int d = 0; d < 3; ++d) {
      if (!(c & (1 << d))) edges.push_back({corner(c), corner(c | (1 << d)), colour});
    }
  }
  return edges;
}

}  // namespace radfmm
