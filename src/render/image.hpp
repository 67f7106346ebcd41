#pragma once
// An RGB image in display values (what a monitor shows, after tone mapping),
// each channel in [0, 1], rows from the top. Written as 8-bit PNG by
// render/png_file.hpp.

#include <vector>

#include "core/types.hpp"

namespace radfmm {

class Image {
 public:
  Image() = default;
  Image(int width, int height, const Vec3& fill);

  int width() const { return width_; }
  int height() const { return height_; }
  // x in [0, width), y in [0, height), y = 0 the top row.
  Vec3 at(int x, int y) const;
  void set(int x, int y, const Vec3& colour);
  // colour over the pixel with opacity alpha in [0, 1].
  void blend(int x, int y, const Vec3& colour, double alpha);
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }

 private:
  int width_ = 0, height_ = 0;
  std::vector<float> rgb_;  // 3 * width * height, row-major
};

// Each factor x factor block averaged into one pixel (the box filter of
// supersampling); width and height must be multiples of factor.
Image downsample(const Image& image, int factor);

// `right` placed to the right of `left`, top-aligned; the rest filled with
// `fill`.
Image besideEachOther(const Image& left, const Image& right, const Vec3& fill);

}  // namespace radfmm
