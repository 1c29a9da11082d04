#pragma once
// Comparison with camera footage: binary liquid masks, their overlap, and the side-by-side and
// overlay panels (README "Rendering", "Comparing with footage").
#include "render/colormap.hpp"
#include "render/render.hpp"

#include <string>
#include <vector>

namespace slosh::render {

using Mask = std::vector<std::uint8_t>;  // width x height, row 0 at the top, 1 = liquid

// Which footage pixels are liquid:
//   dark:T         luma (0.299 R + 0.587 G + 0.114 B, in [0, 1]) below T (dyed water before a light backdrop)
//   bright:T       luma above T (lit liquid before a dark backdrop)
//   key:RRGGBB:D   RGB distance (each channel in [0, 1]) to the colour #RRGGBB below D (a colour key)
struct MaskRule {
  enum class Kind { dark, bright, key } kind = Kind::dark;
  double threshold = 0.5;
  Rgb key{0, 0, 0};
};
MaskRule parse_mask_rule(const std::string& text);  // InputError with the three forms
std::string describe(const MaskRule& rule);

Mask footage_mask(const Image& footage, const MaskRule& rule);

struct Overlap {
  std::size_t render = 0, footage = 0, intersection = 0, united = 0;  // pixel counts
  double iou = 1.0;  // intersection / union; 1 when both masks are empty
};
Overlap overlap(const Mask& render, const Mask& footage);

// The render and the footage next to each other (the footage scaled to the render's height),
// each with a label strip above it.
Image side_by_side(const Image& render, const Image& footage, const std::string& render_label, const std::string& footage_label);
// The render blended half over the footage, the render mask's outline in magenta and the
// footage mask's in green, and a label strip; all images and masks of one size.
Image overlay(const Image& render, const Image& footage, const Mask& render_mask, const Mask& footage_mask, const std::string& label);

struct FootageFrame {
  std::string file;  // resolved against the CSV's folder
  double time = 0;   // s, simulation time of the frame
};
// A CSV with the header file,time and one row per frame. InputError naming the file and line.
std::vector<FootageFrame> read_footage_csv(const std::string& path);

}  // namespace slosh::render
