#pragma once
// Text in images with no font library: a 5 x 7 pixel font (digits, lower-case
// letters and the punctuation of number labels), each glyph pixel drawn as a
// scale x scale block. For the legends of error maps.

#include <string>

#include "render/image.hpp"

namespace radfmm {

inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7;

// Width in pixels of `text` at `scale` (glyphs are one column apart).
int textWidth(const std::string& text, int scale);

// Draws `text` with its top-left corner at (x, y); characters outside the
// font are drawn as '?'; pixels outside the image are skipped.
void drawText(Image& image, int x, int y, const std::string& text, int scale, const Vec3& colour);

}  // namespace radfmm
