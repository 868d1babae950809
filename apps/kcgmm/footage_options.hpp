// --camera-map, --frame-offset and --count: the footage options shared by
// `silhouettes`, `pipeline` and `render` (footage.hpp).
#pragma once

#include "vocabulary.hpp"

#include <CLI/CLI.hpp>
#include <kcgmm/carve/camera_files.hpp>
#include <kcgmm/carve/footage.hpp>

#include <memory>
#include <string>
#include <vector>

namespace kcgmm::cli {

struct FootageArgs {
  std::string camera_map, frame_offsets;
  long frames = 0;
  FootageOptions parse() const {
    FootageOptions options;
    options.camera_map = parse_camera_map(camera_map);
    options.frame_offsets = parse_frame_offsets(frame_offsets);
    options.frames = frames;
    return options;
  }
};

// The footage in `dir` of every camera of the calibration (find_footage).
inline std::vector<CameraFootage> footage_of(const std::string& dir, const std::vector<Camera>& cameras,
                                             const FootageOptions& options) {
  std::vector<std::string> names;
  for (const Camera& c : cameras) names.push_back(c.name);
  return find_footage(dir, names, options);
}

// with_count: also --count N (not in `render`).
// with_camera_map: also --camera-map (not where the camera options of
// camera_options.hpp bring their own, which renames the calibration's cameras).
inline void add_footage_options(CLI::App* cmd, FootageArgs& args, bool with_count = true, bool with_camera_map = true) {
  if (with_camera_map)
    cmd->add_option("--camera-map", args.camera_map,
                    "calibration camera name = footage file name, e.g. int_cam01_img=cam01,int_cam02_img=cam02 "
                    "(default: the same name)");
  cmd->add_option("--frame-offset", args.frame_offsets,
                  "frames to skip at the start of a camera's footage, to synchronise: cam01=3,cam03=1 (default 0)");
  if (with_count)
    deprecated_alias(cmd, "--frames",
                     cmd->add_option("--count", args.frames,
                                     "use the first N frames of every camera (default: all; they must agree)")
                         ->check(CLI::NonNegativeNumber));
}

}  // namespace kcgmm::cli
