#pragma once
// Image files: PNG (libpng) and JPEG (libjpeg-turbo) behind this one file pair.
#include "render/render.hpp"

#include <string>

namespace slosh::render {

// Writes an RGB PNG (alpha dropped) to path.tmp and renames it onto path, so that a failure or a
// kill never leaves a partial image under the final name. InputError naming the file on failure.
void write_png(const std::string& path, const Image& image);

// Reads a PNG or JPEG (told apart by their first bytes) as opaque RGBA. InputError naming the
// file and what is wrong when it is missing, not an image, truncated or damaged.
Image read_image(const std::string& path);

}  // namespace slosh::render
