#include "render/image.hpp"

#include <algorithm>
#include <stdexcept>

namespace radfmm {

Image::Image(int width, int height, const Vec3& fill) : width_(width), height_(height) {
  if (width < 1 || height < 1) throw std::invalid_argument("Image: size must be positive");
  rgb_.resize(3 * static_cast<size_t>(width) * static_cast<size_t>(height));
  for (size_t i = 0; i < rgb_.size(); i += 3) {
    for (int c = 0; c < 3; ++c) rgb_[i + static_cast<size_t>(c)] = static_cast<float>(fill(c));
  }
}

Vec3 Image::at(int x, int y) const {
  const size_t i =
      3 * (static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x));
  return {rgb_[i], rgb_[i + 1], rgb_[i + 2]};
}

void Image::set(int x, int y, const Vec3& colour) {
  const size_t i =
      3 * (static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x));
  for (int c = 0; c < 3; ++c) {
    rgb_[i + static_cast<size_t>(c)] = static_cast<float>(std::clamp(colour(c), 0.0, 1.0));
  }
}

void Image::blend(int x, int y, const Vec3& colour, double alpha) {
  set(x, y, (1.0 - alpha) * at(x, y) + alpha * colour);
}

Image downsample(const Image& image, int factor) {
  if (factor == 1) return image;
  if (factor < 1 || image.width() % factor != 0 || image.height() % factor != 0) {
    throw std::invalid_argument("downsample: size is not a multiple of the factor");
  }
  Image out(image.width() / factor, image.height() / factor, Vec3::Zero());
  const double weight = 1.0 / (factor * factor);
  for (int y = 0; y < out.height(); ++y) {
    for (int x = 0; x < out.width(); ++x) {
      Vec3 sum = Vec3::Zero();
      for (int j = 0; j < factor; ++j) {
        for (int i = 0; i < factor; ++i) sum += image.at(factor * x + i, factor * y + j);
      }
      out.set(x, y, weight * sum);
    }
  }
  return out;
}

Image besideEachOther(const Image& left, const Image& right, const Vec3& fill) {
  Image out(left.width() + right.width(), std::max(left.height(), right.height()), fill);
  for (int y = 0; y < left.height(); ++y) {
    for (int x = 0; x < left.width(); ++x) out.set(x, y, left.at(x, y));
  }
  for (int y = 0; y < right.height(); ++y) {
    for (int x = 0; x < right.width(); ++x) out.set(left.width() + x, y, right.at(x, y));
  }
  return out;
}

}  // namespace radfmm
