// PNG frames written for speed (libpng's PNG_IMAGE_FLAG_FAST: little filtering,
// fast deflate). The frames of a synthetic capture are intermediate files read
// back by `kcgmm silhouettes`; with sensor noise, write_png's default deflate
// took most of the run (measured: 60% of a 4-camera frame in zlib).
#include "body_internal.hpp"

#include <kcgmm/error.hpp>

#include <png.h>

#include <cstdio>
#include <cstring>

namespace kcgmm::body_detail {

void write_png_fast(const std::string& path, const Image& image) {
  if ((image.channels != 1 && image.channels != 3) || image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != image.size() * image.channels)
    throw InputError(path, "write_png_fast: image must be a non-empty 8-bit grey or RGB image");
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = image.channels == 1 ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
  png.flags = PNG_IMAGE_FLAG_FAST;
  const std::string tmp = path + ".tmp";
  if (!png_image_write_to_file(&png, tmp.c_str(), 0, image.pixels.data(), 0, nullptr)) {
    const std::string why = std::string("cannot write PNG: ") + png.message;
    png_image_free(&png);
    std::remove(tmp.c_str());
    throw InputError(path, why);
  }
  png_image_free(&png);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path, "cannot rename " + tmp + " over it");
  }
}

}  // namespace kcgmm::body_detail
