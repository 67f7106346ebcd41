#include "visibility/shared_shape_geometries.hpp"

#include <algorithm>
#include <stdexcept>

#include "core/timer.hpp"
#include "visibility/shape_geometry.hpp"

namespace radfmm {

SharedShapeGeometries::SharedShapeGeometries(const Patches& patches) : patches_(&patches) {
  valid_ = static_cast<Index>(patches.shape.size()) == patches.size() &&
           std::none_of(patches.shape.begin(), patches.shape.end(), [](int s) { return s < 0; });
  if (!valid_) return;
  for (int s : patches.shape) shapes_ = std::max(shapes_, s + 1);
}

SharedShapeGeometries::~SharedShapeGeometries() = default;

void SharedShapeGeometries::requireFor(const Patches& patches) const {
  // Another scene's (or another copy's) geometries would prove the wrong shapes
  if (&patches != patches_) throw std::logic_error("shape geometries made of other patches than the operator's");
}

const ShapeGeometries& SharedShapeGeometries::get() const {
  std::call_once(once_, [this] {
    Timer timer;
    made_ = std::make_unique<ShapeGeometries>();
    if (valid_) made_->shapes = shapeGeometries(*patches_, shapes_);
    seconds_ = timer.seconds();
  });
  return *made_;
}

}  // namespace radfmm
