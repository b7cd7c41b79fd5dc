#include "sim/png_writer.hpp"

#include <csetjmp>
#include <cstdio>

#include <png.h>

namespace gpsplace::sim {

bool write_png(const Image& image, const std::string& path, std::string* error) {
  auto fail = [&](const std::string& what) {
    if (error) *error = path + ": " + what;
    return false;
  };
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != 3u * static_cast<size_t>(image.width) * static_cast<size_t>(image.height)) {
    return fail("image has an inconsistent size");
  }
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) return fail("cannot open for writing");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    return fail("libpng initialisation failed");
  }
  // libpng reports errors by longjmp; no C++ objects with destructors live in this scope.
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    return fail("libpng failed while writing");
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y) {
    png_write_row(png, const_cast<png_bytep>(&image.rgb[3u * static_cast<size_t>(y) * static_cast<size_t>(image.width)]));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(file) != 0) return fail("write failed");
  return true;
}

}  // namespace gpsplace::sim
