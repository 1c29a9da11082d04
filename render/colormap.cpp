#include "render/colormap.hpp"

#include <algorithm>
#include <cmath>

namespace slosh::render {

Rgb viridis(double s) {
  static constexpr double stops[9][3] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},  {44, 113, 142}, {33, 145, 140},
                                         {39, 173, 129}, {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
  s = std::isfinite(s) ? std::clamp(s, 0.0, 1.0) : 0.0;
  const double x = s * 8.0;
  const int i = std::min(static_cast<int>(x), 7);
  const double f = x - i;
  Rgb out;
  for (int c = 0; c < 3; ++c) out[c] = static_cast<std::uint8_t>(std::lround(stops[i][c] + f * (stops[i + 1][c] - stops[i][c])));
  return out;
}

Rgb field_color(Field field, double value, const std::array<double, 2>& range) {
  switch (field) {
    case Field::free_surface: return value >= 0.5 ? kSurfaceColor : kInteriorColor;
    case Field::none: return kPlainFluidColor;
    default: {
      const double span = range[1] - range[0];
      return viridis(span > 0.0 ? (value - range[0]) / span : 0.5);
    }
  }
}

int ColorbarLayout::row_of(double s) const {
  s = std::clamp(s, 0.0, 1.0);
  return y1 - 1 - static_cast<int>(std::lround(s * (y1 - y0 - 1)));
}

double ColorbarLayout::fraction_at(int y) const { return y1 - y0 > 1 ? double(y1 - 1 - y) / double(y1 - y0 - 1) : 0.0; }

ColorbarLayout colorbar_layout(int width, int height) {
  ColorbarLayout b;
  const int bar = std::max(8, width / 64);
  b.x1 = width - std::max(12, width / 50);
  b.x0 = b.x1 - bar;
  b.y0 = height / 4;
  b.y1 = b.y0 + height / 2;
  return b;
}

}  // namespace slosh::render
