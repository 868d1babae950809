// 8-bit images and PNG files: the frames, masks and pictures of carve/,
// report/ and the footage readers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace kcgmm {

// Row-major 8-bit image; `channels` is 1 (grey / mask) or 3 (RGB).
struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<std::uint8_t> pixels;  // width·height·channels
  std::string source;                // the file it came from, for messages

  Image() = default;
  Image(int w, int h, int c, std::uint8_t fill = 0)
      : width(w), height(h), channels(c), pixels(static_cast<std::size_t>(w) * h * c, fill) {}
  std::size_t size() const { return static_cast<std::size_t>(width) * height; }
  std::uint8_t& at(int col, int row, int channel = 0) {
    return pixels[(static_cast<std::size_t>(row) * width + col) * channels + channel];
  }
  std::uint8_t at(int col, int row, int channel = 0) const {
    return pixels[(static_cast<std::size_t>(row) * width + col) * channels + channel];
  }
};

// Checked from the PNG header, before anything is decoded.
struct ImageLimits {
  std::size_t max_pixels = std::size_t(1) << 28;
  // Decoded bytes (width·height·channels) at most.
  std::size_t max_bytes = std::size_t(1) << 28;
  // When positive, the size the image must have (a camera's), so a wrong-size
  // image is refused before it is decoded.
  int width = 0, height = 0;
  std::string size_from = "expected";  // for the message: "camera C2"
};

// Any PNG (grey, palette, RGB, with alpha, 16-bit), converted to `channels`
// (1: grey, 3: RGB; alpha is composited on black). A grey image (channels 1)
// whose alpha is 0 everywhere is an error: fully transparent is almost always a
// mask kept in the alpha channel of a blank image, not an empty silhouette.
// Throws InputError(path, ...).
Image read_png(const std::string& path, int channels, const ImageLimits& limits = {});
// Writes an 8-bit grey or RGB PNG to `path`.tmp, then renames it over `path`.
// fast: libpng's PNG_IMAGE_FLAG_FAST (little filtering, fast deflate) for
// intermediate frames — with sensor noise the default deflate took 60% of a
// synthetic 4-camera frame.
void write_png(const std::string& path, const Image& image, bool fast = false);

}  // namespace kcgmm
