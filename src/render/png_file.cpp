#include "render/png_file.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/atomic_file.hpp"

// The one translation unit that holds stb_image_write's implementation,
// static so that no other library's copy can clash with it. Its code is not
// ours: its warnings are silenced here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace radfmm {

namespace {

void appendBytes(void* context, void* data, int size) {
  auto* bytes = static_cast<std::vector<unsigned char>*>(context);
  const auto* begin = static_cast<const unsigned char*>(data);
  bytes->insert(bytes->end(), begin, begin + size);
}

}  // namespace

std::uint8_t toByte(double v) {
  return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(v, 0.0, 1.0)));
}

std::vector<unsigned char> encodePng(const Image& image) {
  std::vector<unsigned char> pixels;
  pixels.reserve(3 * static_cast<size_t>(image.width()) * static_cast<size_t>(image.height()));
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const Vec3 c = image.at(x, y);
      for (int k = 0; k < 3; ++k) pixels.push_back(toByte(c(k)));
    }
  }
  std::vector<unsigned char> png;
  if (stbi_write_png_to_func(appendBytes, &png, image.width(), image.height(), 3, pixels.data(),
                             3 * image.width()) == 0) {
    throw std::runtime_error("PNG encoding failed");
  }
  return png;
}

void writePng(const Image& image, const std::filesystem::path& out) {
  const std::vector<unsigned char> png = encodePng(image);
  writeFileAtomically(out, [&](std::ostream& os) {
    os.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  });
}

}  // namespace radfmm
