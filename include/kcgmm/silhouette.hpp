// Images, PNG files and silhouette extraction by background subtraction.
//
// Silhouettes are 8-bit masks, 255 = subject, 0 = not; a reader of a mask
// counts every value ≥ 128 as subject.
//
// Extraction works in HSI colour space (Gonzalez & Woods):
//     I = (R + G + B)/3,  S = 1 − min(R, G, B)/I,  H = atan2(√3 (G − B), 2R − G − B)
// (that atan2 is exactly the textbook arccos form). Hue and saturation are
// compared as one chroma vector c = S·(cos H, sin H), so that the hue of an
// almost grey pixel, which is noise, weighs nothing:
//     Δc = |c − c_b|,  ΔI = I − I_b   (I in [0, 1]; b: the background pixel),
// and Δc is taken as 0 where I or I_b is below dark_intensity (the hue and
// saturation of a near-black pixel are noise).
// A pixel is
//   - shadow, when it is darker than the background by a bounded factor but has
//     the background's hue and saturation:
//         shadow_min_ratio ≤ I/I_b ≤ shadow_max_ratio  and  Δc ≤ shadow_chroma;
//   - subject, when it is not shadow and differs from the background:
//         Δc > chroma_threshold  or  |ΔI| > intensity_threshold;
//   - background otherwise.
// Then the mask is cleaned: a morphological opening (radius open_radius) drops
// speckle, a closing (close_radius) fills pinholes and cracks, and only the
// largest 8-connected components are kept (at most max_components, each at
// least min_component_fraction of the largest and min_component_area pixels).
// Limitation: subject parts with the background's colour that are darker by a
// shadow's factor are taken for shadow; the thresholds are the trade-off.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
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

struct SilhouetteOptions {
  double chroma_threshold = 0.12;     // Δc above this: subject (colour changed)
  double intensity_threshold = 0.12;  // |ΔI| above this: subject (brightness changed)
  double shadow_min_ratio = 0.35;     // I/I_b of the darkest shadow
  double shadow_max_ratio = 0.97;     // I/I_b of the faintest shadow
  double shadow_chroma = 0.08;        // Δc of a shadow at most this
  double dark_intensity = 0.08;       // below this I (either image), Δc is not used
  int open_radius = 1;                // pixels, 0: no opening
  int close_radius = 2;               // pixels, 0: no closing
  int max_components = 3;             // keep at most this many components (0: all)
  double min_component_fraction = 0.1;  // of the largest component's area
  int min_component_area = 50;        // pixels
  // Throws OptionError naming the field.
  void validate() const;
};

struct SilhouetteReport {
  std::size_t subject_pixels = 0;      // in the final mask
  std::size_t shadow_pixels = 0;       // classified shadow
  std::size_t changed_pixels = 0;      // subject before the cleanup
  int components_found = 0, components_kept = 0;
};

// 8-bit mask (channels 1, 255 = subject) of `image` against `background`
// (both RGB, same size, else InputError naming image.source).
Image extract_silhouette(const Image& image, const Image& background, const SilhouetteOptions& options,
                         SilhouetteReport* report = nullptr);

// Background-model HSI per pixel, computed once per camera and reused by every
// frame (extract_silhouette computes it each call).
class BackgroundModel {
 public:
  explicit BackgroundModel(const Image& background);
  Image extract(const Image& image, const SilhouetteOptions& options, SilhouetteReport* report = nullptr) const;
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_ = 0, height_ = 0;
  std::string source_;
  std::vector<float> intensity_, chroma_x_, chroma_y_;
};

// A directory tree: images_dir/<camera>/<frame>.png, background_dir/<camera>.png
// → out_dir/<camera>/<frame>.png. Cameras are the sub-folders of images_dir.
// Images are processed in parallel (OpenMP); `progress` is called under a lock.
struct SilhouetteSequenceReport {
  std::vector<std::string> cameras;
  std::size_t frames = 0;          // images written
  double mean_subject_fraction = 0;
  double seconds = 0;
};
SilhouetteSequenceReport extract_silhouettes(const std::string& images_dir, const std::string& background_dir,
                                             const std::string& out_dir, const SilhouetteOptions& options,
                                             const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace kcgmm
