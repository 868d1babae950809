// PNG reading and writing through libpng's simplified API (png_image), which
// converts any PNG colour type and bit depth to the 8-bit layout asked for.
// libpng rather than OpenCV's imgcodecs: libpng-dev is already a dependency
// here, while libopencv-imgcodecs-dev pulls in ~140 MB (GDAL, codecs).
#include "io/file_util.hpp"

#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/error.hpp>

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
    const std::string why =
        exists ? std::string("not a readable PNG: ") + png.message : "no such file (or cannot open it)";
    png_image_free(&png);
    throw InputError(path, why);
  }
  const std::size_t pixels = static_cast<std::size_t>(png.width) * png.height;
  auto refuse = [&](const std::string& why) {
    png_image_free(&png);
    throw InputError(path, why);
  };
  const std::string size = std::to_string(png.width) + "x" + std::to_string(png.height);
  if (png.width == 0 || png.height == 0 || png.width > 65536 || png.height > 65536 || pixels > limits.max_pixels)
    refuse("image size " + size + " is out of bounds");
  if (limits.width > 0 && limits.height > 0 &&
      (png.width != png_uint_32(limits.width) || png.height != png_uint_32(limits.height)))
    refuse("silhouette is " + size + " but " + limits.size_from + " is " + std::to_string(limits.width) + "x" +
           std::to_string(limits.height));
  if (pixels * std::size_t(channels) > limits.max_bytes)
    refuse("image " + size + " needs " + std::to_string((pixels * channels) >> 20) +
           " MiB decoded, over the limit of " + std::to_string(limits.max_bytes >> 20) + " MiB");
  // A grey image with alpha: decoded as grey+alpha and composited here, so that
  // an image transparent everywhere is named rather than read as empty.
  const bool grey_alpha = channels == 1 && (png.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  png.format = grey_alpha ? PNG_FORMAT_GA : channels == 1 ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height), grey_alpha ? 2 : channels);
  image.source = path;
  png_color black{0, 0, 0};
  if (!png_image_finish_read(&png, &black, image.pixels.data(), 0, nullptr))
    refuse(std::string("corrupt PNG: ") + png.message);
  png_image_free(&png);
  if (!grey_alpha) return image;
  Image grey(image.width, image.height, 1);
  grey.source = path;
  bool any_opaque = false;
  for (std::size_t n = 0; n < grey.pixels.size(); ++n) {
    const unsigned g = image.pixels[2 * n], a = image.pixels[2 * n + 1];
    any_opaque = any_opaque || a != 0;
    grey.pixels[n] = std::uint8_t((g * a + 127) / 255);
  }
  if (!any_opaque)
    throw InputError(path,
                     "every pixel is fully transparent (alpha 0): the image would be an empty mask; "
                     "write the silhouette in the grey value (non-zero = subject), opaque");
  return grey;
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
  // Encoded in memory, then written by the one file writer (atomic for a
  // regular file, in place for a device or pipe).
  png_alloc_size_t bytes = 0;
  if (!png_image_write_to_memory(&png, nullptr, &bytes, 0, image.pixels.data(), 0, nullptr)) {
    const std::string why = std::string("cannot encode PNG: ") + png.message;
    png_image_free(&png);
    throw InputError(path, why);
  }
  std::string encoded(bytes, '\0');
  if (!png_image_write_to_memory(&png, encoded.data(), &bytes, 0, image.pixels.data(), 0, nullptr)) {
    const std::string why = std::string("cannot encode PNG: ") + png.message;
    png_image_free(&png);
    throw InputError(path, why);
  }
  png_image_free(&png);
  encoded.resize(bytes);
  io::write_atomically(path, encoded);
}

}  // namespace kcgmm
