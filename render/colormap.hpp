#pragma once
// Field colours: a value through the field's range onto a colour map, and the colour bar's layout.
#include "render/render.hpp"

#include <array>
#include <cstdint>

namespace slosh::render {

using Rgb = std::array<std::uint8_t, 3>;

// Viridis (perceptually uniform, colour-blind safe) as 9 stops of matplotlib's table, linear
// between them; s is clamped to [0, 1].
Rgb viridis(double s);

constexpr Rgb kBackgroundColor = {236, 239, 243};
constexpr Rgb kInteriorColor = {52, 101, 164};   // free_surface = 0
constexpr Rgb kSurfaceColor = {245, 166, 35};    // free_surface = 1
constexpr Rgb kPlainFluidColor = {66, 135, 215};  // field none

// The colour of one particle's value: (value - lo) / (hi - lo) on viridis; free_surface picks one
// of two colours; none is one colour.
Rgb field_color(Field field, double value, const std::array<double, 2>& range);

// Where the colour bar sits in a width x height image: rows [y0, y1) and columns [x0, x1); the top
// row is the range's maximum, the bottom row its minimum.
struct ColorbarLayout {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  int row_of(double s) const;       // the row showing fraction s of the range
  double fraction_at(int y) const;  // the fraction of the range shown in row y
};
ColorbarLayout colorbar_layout(int width, int height);

}  // namespace slosh::render
