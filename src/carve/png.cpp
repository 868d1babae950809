// PNG reading and writing through libpng's simplified API (png_image), which
// converts any PNG colour type and bit depth to the 8-bit layout asked for.
// libpng rather than OpenCV's imgcodecs: libpng-dev is already a dependency
// here, while libopencv-imgcodecs-dev pulls in ~140 MB (GDAL, codecs).
#include <kcgmm/error.hpp>
#include <kcgmm/silhouette.hpp>

#include <png.h>

#include <cstdio>
#include <cstring>

namespace kcgmm {

Image read_png(const std::string& path, int channels, const ImageLimits& limits) {
  if (channels != 1 && channels != 3) throw InputError(path, "read_png: channels must be 1 or 3");
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    std::FILE* probe = std::fopen(path.c_str(), "rb");
    const bool exists = probe != nullptr;
    if (probe) std::fclose(probe);
    const std::string why = exists ? std::string("not a readable PNG: ") + png.message : "no such file (or cannot open it)";
    png_image_free(&png);
    throw InputError(path, why);
  }
  const std::size_t pixels = static_cast<std::size_t>(png.width) * png.height;
  if (png.width == 0 || png.height == 0 || png.width > 65536 || png.height > 65536 || pixels > limits.max_pixels) {
    const std::string why = "image size " + std::to_string(png.width) + "x" + std::to_string(png.height) + " is out of bounds";
    png_image_free(&png);
    throw InputError(path, why);
  }
  png.format = channels == 1 ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height), channels);
  image.source = path;
  png_color black{0, 0, 0};
  if (!png_image_finish_read(&png, &black, image.pixels.data(), 0, nullptr)) {
    const std::string why = std::string("corrupt PNG: ") + png.message;
    png_image_free(&png);
    throw InputError(path, why);
  }
  png_image_free(&png);
  return image;
}

void write_png(const std::string& path, const Image& image, bool fast) {
  if ((image.channels != 1 && image.channels != 3) || image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != image.size() * image.channels)
    throw InputError(path, "write_png: image must be a non-empty 8-bit grey or RGB image");
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = image.channels == 1 ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
  if (fast) png.flags = PNG_IMAGE_FLAG_FAST;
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

}  // namespace kcgmm
