// kcgmm silhouettes: background subtraction (HSI, shadow suppression) for image sequences.
#include "commands.hpp"
#include "progress.hpp"

#include <kcgmm/silhouette.hpp>

#include <cstdio>
#include <memory>

namespace {

struct SilhouettesArgs {
  std::string images, background, out;
  kcgmm::SilhouetteOptions options;
  bool quiet = false;
};

void run_silhouettes(const SilhouettesArgs& args) {
  args.options.validate();
  kcgmm::cli::Progress progress("silhouettes", args.quiet);
  const auto report = kcgmm::extract_silhouettes(args.images, args.background, args.out, args.options,
                                                 [&](std::size_t done, std::size_t total) { progress.update(done, total); });
  std::printf("%zu cameras, %zu masks -> %s, subject covers %.2f %% of a frame on average, %.1f ms per image\n",
              report.cameras.size(), report.frames, args.out.c_str(), 100 * report.mean_subject_fraction,
              report.frames ? 1e3 * report.seconds / static_cast<double>(report.frames) : 0.0);
}

void add_silhouettes(CLI::App& app) {
  auto args = std::make_shared<SilhouettesArgs>();
  kcgmm::SilhouetteOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "silhouettes",
      "Silhouettes by background subtraction in HSI colour space. Reads IMAGES/<camera>/<frame>.png and "
      "BACKGROUND/<camera>.png, writes OUT/<camera>/<frame>.png (8-bit, 255 = subject). With chroma "
      "c = S (cos H, sin H): a pixel with shadow-min-ratio <= I/I_bg <= shadow-max-ratio and |c - c_bg| <= "
      "shadow-chroma is shadow; otherwise |c - c_bg| > chroma-threshold or |I - I_bg| > intensity-threshold "
      "(I in [0,1]) is subject. Then opening, closing, and the largest connected components.");
  cmd->add_option("--images", args->images, "image folder: <camera>/<frame>.png (RGB or grey)")->required();
  cmd->add_option("--background", args->background, "background folder: <camera>.png")->required();
  cmd->add_option("--out", args->out, "output folder for <camera>/<frame>.png masks")->required();
  cmd->add_option("--chroma-threshold", o.chroma_threshold, "hue/saturation change that makes a pixel subject")
      ->capture_default_str();
  cmd->add_option("--intensity-threshold", o.intensity_threshold, "intensity change (0..1) that makes a pixel subject")
      ->capture_default_str();
  cmd->add_option("--shadow-min-ratio", o.shadow_min_ratio, "darkest shadow, as I/I_bg")->capture_default_str();
  cmd->add_option("--shadow-max-ratio", o.shadow_max_ratio, "faintest shadow, as I/I_bg")->capture_default_str();
  cmd->add_option("--shadow-chroma", o.shadow_chroma, "largest hue/saturation change of a shadow")
      ->capture_default_str();
  cmd->add_option("--dark-intensity", o.dark_intensity,
                  "where the image or background intensity (0..1) is below this, hue/saturation are not compared")
      ->capture_default_str();
  cmd->add_option("--open-radius", o.open_radius, "morphological opening radius (px), 0: none")->capture_default_str();
  cmd->add_option("--close-radius", o.close_radius, "morphological closing radius (px), 0: none")
      ->capture_default_str();
  cmd->add_option("--max-components", o.max_components, "keep at most this many components (0: all)")
      ->capture_default_str();
  cmd->add_option("--min-component-fraction", o.min_component_fraction,
                  "drop components smaller than this fraction of the largest")
      ->capture_default_str();
  cmd->add_option("--min-component-area", o.min_component_area, "drop components smaller than this (px)")
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", args->quiet, "no progress output");
  cmd->callback([args] { run_silhouettes(*args); });
}

}  // namespace

KCGMM_COMMAND(silhouettes, add_silhouettes);
