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
  added.push_back(
      cmd->add_option("--chroma-threshold", o.chroma_threshold, "hue/saturation change that makes a pixel subject")
          ->capture_default_str()
          ->check(CLI::Range(0.0, 2.0)));
  added.push_back(cmd->add_option("--intensity-threshold", o.intensity_threshold,
                                  "intensity change (0..1) that makes a pixel subject")
                      ->capture_default_str()
                      ->check(CLI::Range(0.0, 1.0)));
  added.push_back(cmd->add_option("--shadow-min-ratio", o.shadow_min_ratio, "darkest shadow, as I/I_bg")
                      ->capture_default_str()
                      ->check(CLI::Range(0.0, 1.0)));
  added.push_back(cmd->add_option("--shadow-max-ratio", o.shadow_max_ratio, "faintest shadow, as I/I_bg")
                      ->capture_default_str()
                      ->check(CLI::Range(0.0, 1.0)));
  added.push_back(cmd->add_option("--shadow-chroma", o.shadow_chroma, "largest hue/saturation change of a shadow")
                      ->capture_default_str()
                      ->check(CLI::Range(0.0, 2.0)));
  added.push_back(
      cmd->add_option("--dark-intensity", o.dark_intensity,
                      "where the image or background intensity (0..1) is below this, hue/saturation are not compared")
          ->capture_default_str()
          ->check(CLI::Range(0.0, 1.0)));
  added.push_back(cmd->add_option("--open-radius", o.open_radius, "morphological opening radius (px), 0: none")
                      ->capture_default_str()
                      ->check(CLI::Range(0, 50)));
  added.push_back(cmd->add_option("--close-radius", o.close_radius, "morphological closing radius (px), 0: none")
                      ->capture_default_str()
                      ->check(CLI::Range(0, 50)));
  added.push_back(cmd->add_option("--max-components", o.max_components, "keep at most this many components (0: all)")
                      ->capture_default_str()
                      ->check(CLI::NonNegativeNumber));
  added.push_back(cmd->add_option("--min-component-fraction", o.min_component_fraction,
                                  "drop components smaller than this fraction of the largest")
                      ->capture_default_str()
                      ->check(CLI::Range(0.0, 1.0)));
  added.push_back(
      cmd->add_option("--min-component-area", o.min_component_area, "drop components smaller than this (px)")
          ->capture_default_str()
          ->check(CLI::NonNegativeNumber));
  return added;
}

// The first of `options` given on the command line, or nullptr.
inline const CLI::Option* first_given(const std::vector<CLI::Option*>& options) {
  for (const CLI::Option* option : options)
    if (option->count() > 0) return option;
  return nullptr;
}

}  // namespace kcgmm::cli
