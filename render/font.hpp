#pragma once
// A 5 x 7 bitmap font of our own (digits, both cases, the punctuation labels need) drawn into
// images at an integer scale; a character it lacks is drawn as '?'.
#include "render/colormap.hpp"
#include "render/render.hpp"

#include <string_view>

namespace slosh::render {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;  // px at scale 1

int text_width(std::string_view text, int scale);
int text_height(int scale);
// Draws text with its top-left corner at (x, y); pixels outside the image are skipped.
void draw_text(Image& image, int x, int y, std::string_view text, int scale, Rgb color);
// Blends a filled rectangle [x0, x1) x [y0, y1) over the image with opacity alpha in [0, 1].
void fill_rect(Image& image, int x0, int y0, int x1, int y1, Rgb color, double alpha = 1.0);

}  // namespace slosh::render
