// The background-subtraction options (SilhouetteOptions, silhouette.hpp)
// shared by `silhouettes` and `pipeline`: the HSI thresholds, the shadow test
// and the mask cleanup.
#pragma once

#include <CLI/CLI.hpp>
#include <kcgmm/carve/silhouette.hpp>

#include <string>
#include <vector>

namespace kcgmm::cli {

// Returns the options, so that a command can tell whether any was given. A
// value out of range is refused naming the flag (SilhouetteOptions::validate
// still checks the open ends, e.g. a chroma threshold of 0).
inline std::vector<CLI::Option*> add_silhouette_options(CLI::App* cmd, SilhouetteOptions& o) {
  std::vector<CLI::Option*> added;
  // One option, its default shown and its range checked.
  auto add = [&](const char* name, auto& value, const char* help, const CLI::Validator& range) {
    added.push_back(cmd->add_option(name, value, help)->capture_default_str()->check(range));
  };
  add("--chroma-threshold", o.chroma_threshold, "hue/saturation change that makes a pixel subject",
      CLI::Range(0.0, 2.0));
  add("--intensity-threshold", o.intensity_threshold, "intensity change (0..1) that makes a pixel subject",
      CLI::Range(0.0, 1.0));
  add("--shadow-min-ratio", o.shadow_min_ratio, "darkest shadow, as I/I_bg", CLI::Range(0.0, 1.0));
  add("--shadow-max-ratio", o.shadow_max_ratio, "faintest shadow, as I/I_bg", CLI::Range(0.0, 1.0));
  add("--shadow-chroma", o.shadow_chroma, "largest hue/saturation change of a shadow", CLI::Range(0.0, 2.0));
  add("--dark-intensity", o.dark_intensity,
      "where the image or background intensity (0..1) is below this, hue/saturation are not compared",
      CLI::Range(0.0, 1.0));
  // 'auto' (the default: SilhouetteOptions::kOpenAuto, kCloseAuto) or a radius.
  static_assert(SilhouetteOptions::kOpenAuto == SilhouetteOptions::kCloseAuto);
  const CLI::Validator radius_or_auto(
      [](std::string& value) -> std::string {
        if (value == "auto") {
          value = std::to_string(SilhouetteOptions::kOpenAuto);
          return {};
        }
        int radius = -1;
        if (!CLI::detail::lexical_cast(value, radius) || radius < 0 || radius > 50)
          return "Value " + value + " is not 'auto' nor a radius from 0 to 50";
        return {};
      },
      "auto|0..50");
  added.push_back(cmd->add_option("--open-radius", o.open_radius,
                                  "morphological opening radius (px), 0: none; auto: 1 on an image whose pixels are "
                                  "noisy (--open-noise), else 0")
                      ->transform(radius_or_auto)
                      ->default_str("auto"));
  add("--open-noise", o.open_noise,
      "with --open-radius auto: pixel noise (grey levels; see docs/footage.md) from which an image is opened",
      CLI::Range(0, 510));
  added.push_back(cmd->add_option("--close-radius", o.close_radius,
                                  "morphological closing radius (px), 0: none; auto: about 1 % of the subject's height "
                                  "in the image, round(sqrt(subject pixels) / 35)")
                      ->transform(radius_or_auto)
                      ->default_str("auto"));
  add("--max-components", o.max_components, "keep at most this many components (0: all)", CLI::NonNegativeNumber);
  add("--min-component-fraction", o.min_component_fraction, "drop components smaller than this fraction of the largest",
      CLI::Range(0.0, 1.0));
  add("--min-component-area", o.min_component_area, "drop components smaller than this (px)", CLI::NonNegativeNumber);
  return added;
}

// The first of `options` given on the command line, or nullptr.
inline const CLI::Option* first_given(const std::vector<CLI::Option*>& options) {
  for (const CLI::Option* option : options)
    if (option->count() > 0) return option;
  return nullptr;
}

}  // namespace kcgmm::cli
