// libpng and libjpeg stay behind this file (STYLE.md, point 10).
#include "render/image_io.hpp"

#include "core/error.hpp"

#include <png.h>
// jpeglib.h needs FILE and size_t declared first.
#include <cstdio>
#include <jpeglib.h>

#include <csetjmp>
#include <cstring>
#include <filesystem>
#include <memory>

namespace slosh::render {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// libpng reports errors through longjmp; the message is kept for ours.
struct PngError {
  std::jmp_buf jump;
  char message[256] = {};
};
void png_on_error(png_structp png, png_const_charp message) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", message);
  std::longjmp(e->jump, 1);
}
void png_on_warning(png_structp, png_const_charp) {}

// Encodes rows into an open file; false (and the message) on a libpng error. Nothing with a
// destructor lives between setjmp and longjmp.
bool encode_png(std::FILE* file, const Image& image, const std::vector<png_bytep>& rows, PngError& error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, png_on_error, png_on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(error.message, sizeof error.message, "out of memory");
    return false;
  }
  if (setjmp(error.jump)) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  // Level 3 is within a few per cent of the default's size at a third of its time on frames.
  png_set_compression_level(png, 3);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_set_filler(png, 0, PNG_FILLER_AFTER);  // rows are RGBA; the alpha byte is skipped
  png_write_image(png, const_cast<png_bytepp>(rows.data()));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

bool decode_png(std::FILE* file, Image& out, PngError& error) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, png_on_error, png_on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(error.message, sizeof error.message, "out of memory");
    return false;
  }
  if (setjmp(error.jump)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, file);
  png_read_info(png, info);
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_gray_to_rgb(png);
  png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.rgba.assign(static_cast<std::size_t>(w) * h * 4, 0);
  for (png_uint_32 y = 0; y < h; ++y) png_read_row(png, out.rgba.data() + static_cast<std::size_t>(y) * w * 4, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

struct JpegError {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {};
};
void jpeg_on_error(j_common_ptr info) {
  auto* e = reinterpret_cast<JpegError*>(info->err);
  (*info->err->format_message)(info, e->message);
  std::longjmp(e->jump, 1);
}
// libjpeg only warns about a truncated or corrupt stream and fills the rest with grey; footage
// measured against a render must be whole, so a warning (level -1) fails the read too.
void jpeg_on_message(j_common_ptr info, int level) {
  if (level < 0) jpeg_on_error(info);
}

bool decode_jpeg(std::FILE* file, Image& out, JpegError& error) {
  jpeg_decompress_struct info;
  info.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = jpeg_on_error;
  error.manager.emit_message = jpeg_on_message;
  if (setjmp(error.jump)) {
    jpeg_destroy_decompress(&info);
    return false;
  }
  jpeg_create_decompress(&info);
  jpeg_stdio_src(&info, file);
  jpeg_read_header(&info, TRUE);
  info.out_color_space = JCS_EXT_RGBA;
  jpeg_start_decompress(&info);
  out.width = static_cast<int>(info.output_width);
  out.height = static_cast<int>(info.output_height);
  out.rgba.assign(static_cast<std::size_t>(out.width) * out.height * 4, 255);
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = out.rgba.data() + static_cast<std::size_t>(info.output_scanline) * out.width * 4;
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  return true;
}

}  // namespace

void write_png(const std::string& path, const Image& image) {
  const std::string tmp = path + ".tmp";
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) rows[y] = const_cast<png_bytep>(image.pixel(0, y));
  PngError error;
  bool ok = false;
  {
    File file(std::fopen(tmp.c_str(), "wb"));
    if (!file) throw InputError(fmt::format("{}: cannot be created: {} (is the folder writable?)", tmp, std::strerror(errno)));
    ok = encode_png(file.get(), image, rows, error);
    ok = (std::fflush(file.get()) == 0) && ok;
  }
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw InputError(fmt::format("{}: cannot be written ({}); is the disk full?", path, error.message[0] ? error.message : "write failed"));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(fmt::format("{}: cannot be written: {}", path, ec.message()));
  }
}

Image read_image(const std::string& path) {
  File file(std::fopen(path.c_str(), "rb"));
  if (!file) throw InputError(fmt::format("{}: cannot be opened: {} (check the footage path)", path, std::strerror(errno)));
  unsigned char magic[8] = {};
  const std::size_t got = std::fread(magic, 1, sizeof magic, file.get());
  std::rewind(file.get());
  Image image;
  if (got == 8 && png_sig_cmp(magic, 0, 8) == 0) {
    PngError error;
    if (!decode_png(file.get(), image, error))
      throw InputError(fmt::format("{}: is not a readable PNG ({}); re-export the frame", path, error.message));
  } else if (got >= 3 && magic[0] == 0xff && magic[1] == 0xd8 && magic[2] == 0xff) {
    JpegError error;
    if (!decode_jpeg(file.get(), image, error))
      throw InputError(fmt::format("{}: is not a readable JPEG ({}); re-export the frame", path, error.message));
  } else {
    throw InputError(fmt::format("{}: is neither PNG nor JPEG (by its first bytes); convert the footage frames to PNG or JPEG", path));
  }
  if (image.width < 1 || image.height < 1) throw InputError(fmt::format("{}: has no pixels", path));
  return image;
}

}  // namespace slosh::render
