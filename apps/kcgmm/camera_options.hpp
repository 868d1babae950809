// --cameras and the options that say how to read it (units, up axis, renaming),
// shared by every command that reads a calibration: one definition of their
// flags and help. Formats: include/kcgmm/carve/camera_files.hpp, docs/input-formats.md.
#pragma once

#include <kcgmm/carve/camera_files.hpp>
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/core/error.hpp>

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace kcgmm::cli {

struct CameraArgs {
  std::vector<std::string> files;
  std::string units = "m", up = "z", map;
  std::vector<int> image_size;

  CameraFileOptions options() const {
    CameraFileOptions o;
    o.units_to_metres = parse_camera_units(units);
    o.up = up;
    o.camera_map = parse_camera_map(map);
    if (!image_size.empty()) o.image_size = std::array<int, 2>{image_size[0], image_size[1]};
    throw_if_invalid(o.validate());
    return o;
  }
  std::vector<Camera> read() const { return read_camera_files(files, options()); }
};

inline constexpr const char* kCamerasHelp =
    "calibration: cameras.json (x_cam = R x_world + t, metres), an anipose/Pose2Sim/FreeMoCap .toml, or a folder "
    "holding EasyMocap's intri.yml + extri.yml";

// The reading options only; `--cameras` itself is added by the command (its
// help and arity differ between commands).
inline void add_camera_file_options(CLI::App* cmd, CameraArgs& args) {
  cmd->add_option("--camera-units", args.units, "unit of the calibration's translations: m or mm (anipose often mm)")
      ->check(CLI::IsMember({"m", "mm"}))
      ->capture_default_str();
  cmd->add_option(
         "--up", args.up,
         "the calibration's world up axis: z (kcgmm), y (mapped (x,y,z) -> (x,-z,y)) or -y ((x,y,z) -> (x,z,-y))")
      ->check(CLI::IsMember({"z", "y", "-y"}))
      ->capture_default_str();
  cmd->add_option("--camera-map", args.map, "rename cameras: <name in file>=<name>,... (e.g. int_cam01_img=cam01)");
  cmd->add_option("--image-size", args.image_size, "EasyMocap files without H_/W_: image width and height (pixels)")
      ->expected(2);
}

inline void add_camera_options(CLI::App* cmd, CameraArgs& args) {
  cmd->add_option("--cameras", args.files, kCamerasHelp)->required()->expected(1);
  add_camera_file_options(cmd, args);
}

// --grow of carve and pipeline: the masks' margin for calibration or
// segmentation error (CarveOptions::grow_px).
inline void add_grow_option(CLI::App* cmd, CarveOptions& carve) {
  cmd->add_option("--grow", carve.grow_px,
                  "grow each silhouette by this many pixels (a disk) before carving: a hull that tolerates that "
                  "much calibration or segmentation error, and is that much fatter (0: as given)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
}

}  // namespace kcgmm::cli
