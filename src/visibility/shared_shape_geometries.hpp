#pragma once
// The geometries of a solve's shapes (visibility/shape_geometry.hpp), made
// by the first get() and then shared by its readers: the zero pairs of
// mlfmm and of the near field (visibility/shape_facing.hpp) and the
// occlusion audit (visibility/occlusion_audit.hpp), which made them once
// each (about 0.07 s each at N = 1e5 on scene A).

#include <memory>
#include <mutex>

#include "scene/patches.hpp"

namespace radfmm {

struct ShapeGeometries;  // visibility/shape_geometry.hpp

class SharedShapeGeometries {
 public:
  // Shapes: 1 + the largest patches.shape. Not valid (nothing made, nothing
  // proved) when some patch has no shape (patches.shape shorter than the
  // patches, or negative). `patches` must outlive this.
  explicit SharedShapeGeometries(const Patches& patches);
  ~SharedShapeGeometries();
  SharedShapeGeometries(const SharedShapeGeometries&) = delete;
  SharedShapeGeometries& operator=(const SharedShapeGeometries&) = delete;

  bool valid() const { return valid_; }
  // The patches they are made of: a reader given other patches refuses them
  // (requireFor)
  const Patches& patches() const { return *patches_; }
  void requireFor(const Patches& patches) const;
  int shapes() const { return shapes_; }
  // shapeGeometries(patches, shapes()), made once (thread-safe); no shapes when not valid
  const ShapeGeometries& get() const;
  // The time get() took to make them (0 before; read after get() returned)
  double seconds() const { return seconds_; }

 private:
  const Patches* patches_;
  bool valid_ = false;
  int shapes_ = 0;
  mutable std::once_flag once_;
  mutable std::unique_ptr<ShapeGeometries> made_;
  mutable double seconds_ = 0.0;
};

}  // namespace radfmm
