// Silhouette extraction by background subtraction (images and PNG files: image.hpp).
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
// least min_component_fraction of the largest and min_component_area pixels) —
// which drops detached speckle.
// The opening erases whatever is at most 2·open_radius pixels wide: a body about
// 100 px tall (the synthetic rig's 656x490 cameras) has forearms and hands 2-3 px
// wide, and with radius 1 they vanished from the masks, the hull lost them and
// the arms folded into the torso (docs/footage.md, "The mask cleanup"). Without
// it, on uncompressed frames from a noisy camera the speckle beside the body is
// merged in by the closing, and the component filter cannot drop it (an
// opening removes specks and lines up to 2 px wide, not a bump on an edge). So
// by default (open_radius kOpenAuto) each image decides: radius 1 when its
// pixel noise (BackgroundModel::pixel_noise) is at least open_noise grey
// levels, none otherwise. Measured (docs/footage.md): clean PNG frames 0, H.264
// video 0–3 (crf 23, with or without noise in the frames before encoding), the
// shared real footage (phone videos against their temporal median) 0, PNG
// frames with uniform noise of ±10 grey levels 6. On such noisy PNG frames the
// opening kept three clips of four on track (run, kick, CMU 131_02); the walk
// was better without it.
// The closing works in pixels too, so its right size depends on how large the
// subject is in the image: radius 2 joined a 100 px body's 2-3 px forearms to
// its torso (the mask IoU with the rendered masks 0.94 against 0.99 without a
// closing), while a subject ten times larger needs more to fill its cracks. By
// default (close_radius kCloseAuto) each image gets round(√A / kCloseAutoScale)
// pixels, A the subject's pixels before the closing (after any opening): about
// 1 % of the subject's height (a standing body covers ≈ 0.12 h²), radius 1 for
// the synthetic rig's 100 px body, 0 below 50 px, 6-13 for the shared real
// footage's 1080×1920 phone videos (docs/footage.md, "The closing scaled to the
// subject").
// Limitation: subject parts with the background's colour that are darker by a
// shadow's factor are taken for shadow; the thresholds are the trade-off.
#pragma once

#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/image.hpp>
#include <kcgmm/core/progress.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace kcgmm {

struct SilhouetteOptions {
  double chroma_threshold = 0.12;                // Δc above this: subject (colour changed)
  double intensity_threshold = 0.12;             // |ΔI| above this: subject (brightness changed)
  double shadow_min_ratio = 0.35;                // I/I_b of the darkest shadow
  double shadow_max_ratio = 0.97;                // I/I_b of the faintest shadow
  double shadow_chroma = 0.08;                   // Δc of a shadow at most this
  double dark_intensity = 0.08;                  // below this I (either image), Δc is not used
  static constexpr int kOpenAuto = -1;           // open_radius: decided per image (see above)
  int open_radius = kOpenAuto;                   // pixels, 0: no opening, kOpenAuto: 0 or 1 (see above)
  int open_noise = 4;                            // kOpenAuto: pixel noise (grey levels) from which to open
  static constexpr int kCloseAuto = -1;          // close_radius: scaled to the subject (see above)
  static constexpr double kCloseAutoScale = 35;  // kCloseAuto: px of √(subject pixels) per px of radius
  int close_radius = kCloseAuto;                 // pixels, 0: no closing, kCloseAuto: see above
  int max_components = 3;                        // keep at most this many components (0: all)
  double min_component_fraction = 0.1;           // of the largest component's area
  int min_component_area = 50;                   // pixels
  // The reason the options are invalid, naming the field; empty when valid.
  [[nodiscard]] std::string validate() const;
};

struct SilhouetteReport {
  std::size_t subject_pixels = 0;  // in the final mask
  std::size_t shadow_pixels = 0;   // classified shadow
  std::size_t changed_pixels = 0;  // subject before the cleanup
  int components_found = 0, components_kept = 0;
  int pixel_noise = -1;  // BackgroundModel::pixel_noise (with kOpenAuto and a change; else -1)
  int open_radius = 0;   // the opening applied (kOpenAuto: its decision)
  int close_radius = 0;  // the closing applied (kCloseAuto: its decision)
  // Whether kOpenAuto opened this image for its noise.
  bool opened_as_noisy() const { return pixel_noise >= 0 && open_radius > 0; }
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
  // The image's noise in grey levels: the median over channels and over pairs
  // of horizontally neighbouring pixels (every 4th pair of every 8th row) of the difference
  // between their changes from the background. 0 for a clean or smoothed image;
  // for independent noise uniform in ±a per pixel and channel about 0.6 a.
  // Throws InputError (image.source) as extract() for an image of another size.
  int pixel_noise(const Image& image) const;
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_ = 0, height_ = 0;
  std::string source_;
  std::vector<float> intensity_, chroma_x_, chroma_y_;
  std::vector<std::uint8_t> plate_;            // the background's RGB
  void check_frame(const Image& image) const;  // RGB, the background's size
  int noise_of(const Image& image) const;      // pixel_noise() of a checked image
};

// A directory tree: images_dir/<camera>/<frame>.png or images_dir/<camera>.mp4
// (footage.hpp: find_footage with `footage_options`, of `cameras` or, when
// empty, of everything in images_dir), background_dir/<camera>.png →
// out_dir/<camera>/<frame>.png. Frames are processed in parallel (OpenMP;
// a video's frames in order by one thread); `progress` is called under a lock.
struct SilhouetteSequenceReport {
  std::vector<std::string> cameras;
  std::size_t frames = 0;  // images written
  double mean_subject_fraction = 0;
  std::size_t opened = 0;            // images opened by the kOpenAuto rule
  int close_min = 0, close_max = 0;  // the closing radii applied (kCloseAuto: they differ by image)
  double seconds = 0;
};
SilhouetteSequenceReport extract_silhouettes(const std::string& images_dir, const std::string& background_dir,
                                             const std::string& out_dir, const SilhouetteOptions& options,
                                             const ProgressCallback& progress = {},
                                             const FootageOptions& footage_options = {},
                                             const std::vector<std::string>& cameras = {});
// The same on footage already found, with one background image per camera.
SilhouetteSequenceReport extract_silhouettes(const std::vector<CameraFootage>& footage,
                                             const std::vector<Image>& backgrounds, const std::string& out_dir,
                                             const SilhouetteOptions& options, const ProgressCallback& progress = {});
// A background plate made from the footage: per pixel and channel, the median
// of `samples` frames spread evenly over the sequence (all when fewer). Right
// where the subject moves on (each pixel uncovered in more than half the
// frames); where the subject stays, it becomes part of the "background" and
// falls out of the silhouettes (the model-seeded refinement, grabcut.hpp, is
// for that case).
Image median_background(const CameraFootage& footage, int samples = 25);

// background_dir/<camera>.png (or <file>.png, the footage's file name) for
// every camera, each checked against its footage's frame size.
std::vector<Image> read_backgrounds(const std::string& background_dir, const std::vector<CameraFootage>& footage);

}  // namespace kcgmm
