#include "render/compare.hpp"

#include "core/error.hpp"
#include "render/font.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace slosh::render {
namespace {

double parse_number(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) throw InputError(what);
  return v;
}

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

int label_scale(int height) { return std::max(1, height / 360); }

// A strip of the image's width with a label, above the image.
Image labelled(const Image& image, const std::string& label) {
  const int s = label_scale(image.height), strip = text_height(s) + 6 * s;
  Image out(image.width, image.height + strip, {255, 255, 255, 255});
  draw_text(out, 3 * s, 3 * s, label, s, {20, 20, 20});
  std::copy(image.rgba.begin(), image.rgba.end(), out.rgba.begin() + static_cast<std::ptrdiff_t>(4 * static_cast<std::size_t>(strip) * image.width));
  return out;
}

// Nearest-neighbour scaling to a height (footage to the render's height).
Image scaled_to_height(const Image& in, int height) {
  if (in.height == height) return in;
  const int width = std::max(1, static_cast<int>(std::lround(double(in.width) * height / in.height)));
  Image out(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const int sx = std::min(in.width - 1, x * in.width / width), sy = std::min(in.height - 1, y * in.height / height);
      std::copy_n(in.pixel(sx, sy), 4, out.pixel(x, y));
    }
  return out;
}

}  // namespace

MaskRule parse_mask_rule(const std::string& text) {
  const std::string help = fmt::format("mask rule '{}' is not understood: write dark:T or bright:T (T the luma threshold in 0..1), "
                                       "or key:RRGGBB:D (a hex colour and an RGB distance in 0..1.73)", text);
  MaskRule rule;
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw InputError(help);
  const std::string kind = text.substr(0, colon), rest = text.substr(colon + 1);
  if (kind == "dark" || kind == "bright") {
    rule.kind = kind == "dark" ? MaskRule::Kind::dark : MaskRule::Kind::bright;
    rule.threshold = parse_number(rest, help);
    if (rule.threshold < 0.0 || rule.threshold > 1.0) throw InputError(help);
    return rule;
  }
  if (kind != "key") throw InputError(help);
  const auto second = rest.find(':');
  std::string hex = rest.substr(0, second);
  if (!hex.empty() && hex[0] == '#') hex.erase(0, 1);
  if (second == std::string::npos || hex.size() != 6 || hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
    throw InputError(help);
  rule.kind = MaskRule::Kind::key;
  for (int c = 0; c < 3; ++c) rule.key[c] = static_cast<std::uint8_t>(std::stoi(hex.substr(2 * c, 2), nullptr, 16));
  rule.threshold = parse_number(rest.substr(second + 1), help);
  // The distance is between colours with channels in 0..1: sqrt(3) is the largest there is, and
  // a threshold above it takes every pixel for liquid (60 did).
  if (rule.threshold <= 0.0 || rule.threshold > std::sqrt(3.0)) throw InputError(help);
  return rule;
}

std::string describe(const MaskRule& rule) {
  switch (rule.kind) {
    case MaskRule::Kind::dark: return fmt::format("dark:{}", rule.threshold);
    case MaskRule::Kind::bright: return fmt::format("bright:{}", rule.threshold);
    default: return fmt::format("key:{:02x}{:02x}{:02x}:{}", rule.key[0], rule.key[1], rule.key[2], rule.threshold);
  }
}

Mask footage_mask(const Image& footage, const MaskRule& rule) {
  Mask mask(static_cast<std::size_t>(footage.width) * footage.height);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    const std::uint8_t* p = &footage.rgba[4 * i];
    const double r = p[0] / 255.0, g = p[1] / 255.0, b = p[2] / 255.0;
    switch (rule.kind) {
      case MaskRule::Kind::dark: mask[i] = 0.299 * r + 0.587 * g + 0.114 * b < rule.threshold; break;
      case MaskRule::Kind::bright: mask[i] = 0.299 * r + 0.587 * g + 0.114 * b > rule.threshold; break;
      case MaskRule::Kind::key: {
        const double dr = r - rule.key[0] / 255.0, dg = g - rule.key[1] / 255.0, db = b - rule.key[2] / 255.0;
        mask[i] = std::sqrt(dr * dr + dg * dg + db * db) < rule.threshold;
        break;
      }
    }
  }
  return mask;
}

Overlap overlap(const Mask& render, const Mask& footage) {
  SLOSH_CHECK_OP(render.size(), ==, footage.size());
  Overlap o;
  for (std::size_t i = 0; i < render.size(); ++i) {
    const bool a = render[i] != 0, b = footage[i] != 0;
    o.render += a;
    o.footage += b;
    o.intersection += a && b;
    o.united += a || b;
  }
  o.iou = o.united == 0 ? 1.0 : double(o.intersection) / double(o.united);
  return o;
}

Image side_by_side(const Image& render, const Image& footage, const std::string& render_label, const std::string& footage_label) {
  const Image left = labelled(render, render_label);
  const Image right = labelled(scaled_to_height(footage, render.height), footage_label);
  const int gap = std::max(2, render.width / 200);
  Image out(left.width + gap + right.width, left.height, {255, 255, 255, 255});
  for (int y = 0; y < out.height; ++y) {
    std::copy_n(left.pixel(0, y), 4 * left.width, out.pixel(0, y));
    std::copy_n(right.pixel(0, y), 4 * right.width, out.pixel(left.width + gap, y));
  }
  return out;
}

Image overlay(const Image& render, const Image& footage, const Mask& render_mask, const Mask& footage_mask, const std::string& label) {
  SLOSH_CHECK_OP(render.rgba.size(), ==, footage.rgba.size());
  Image out(render.width, render.height);
  for (std::size_t i = 0; i < out.rgba.size(); i += 4)
    for (int c = 0; c < 3; ++c) out.rgba[i + c] = static_cast<std::uint8_t>((render.rgba[i + c] + footage.rgba[i + c] + 1) / 2);
  auto outline = [&](const Mask& m, Rgb colour) {
    const int w = out.width, h = out.height;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (!m[static_cast<std::size_t>(y) * w + x]) continue;
        const bool edge = x == 0 || y == 0 || x == w - 1 || y == h - 1 || !m[static_cast<std::size_t>(y) * w + x - 1] ||
                          !m[static_cast<std::size_t>(y) * w + x + 1] || !m[static_cast<std::size_t>(y - 1) * w + x] ||
                          !m[static_cast<std::size_t>(y + 1) * w + x];
        if (edge) {
          std::uint8_t* p = out.pixel(x, y);
          p[0] = colour[0], p[1] = colour[1], p[2] = colour[2];
        }
      }
  };
  outline(footage_mask, {0, 200, 0});
  outline(render_mask, {230, 0, 200});
  return labelled(out, label);
}

std::vector<FootageFrame> read_footage_csv(const std::string& path) {
  namespace fs = std::filesystem;
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot be opened (give a CSV with the header file,time)", path));
  const fs::path folder = fs::path(path).parent_path();
  std::vector<FootageFrame> frames;
  std::string line;
  int number = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++number;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "file,time") throw InputError(fmt::format("{}:{}: the header must be file,time (found '{}')", path, number, line));
      header = true;
      continue;
    }
    const auto comma = line.rfind(',');
    if (comma == std::string::npos) throw InputError(fmt::format("{}:{}: expected FILE,TIME", path, number));
    FootageFrame f;
    const std::string file = trim(line.substr(0, comma));
    f.file = fs::path(file).is_absolute() ? file : (folder / file).string();
    f.time = parse_number(trim(line.substr(comma + 1)), fmt::format("{}:{}: time '{}' is not a number (seconds)", path, number, trim(line.substr(comma + 1))));
    frames.push_back(f);
  }
  if (frames.empty()) throw InputError(fmt::format("{}: lists no footage frame (header file,time, then one FILE,TIME per line)", path));
  return frames;
}

}  // namespace slosh::render
