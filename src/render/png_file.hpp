#pragma once
// 8-bit RGB PNG files (stb_image_write, Debian's libstb-dev). The file is
// encoded in memory, written beside `out` under a temporary name and renamed
// (core/atomic_file.hpp), so an error leaves no half-written file.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "render/image.hpp"

namespace radfmm {

// Display value v in [0, 1] to round(255 v).
std::uint8_t toByte(double v);

// The PNG file's bytes.
std::vector<unsigned char> encodePng(const Image& image);

void writePng(const Image& image, const std::filesystem::path& out);

}  // namespace radfmm
