// Calibrations on disk: kcgmm's cameras.json (camera.hpp) and the files of the
// markerless-capture tools, read into the same Camera (pinhole, OpenCV's
// radial-tangential distortion, x_cam = R·X + t).
//
// TOML (anipose, aniposelib, Pose2Sim, FreeMoCap, caliscope): a table per camera
//     [cam_1]
//     name = "cam_1"                       (optional: the table's key otherwise)
//     size = [width, height]               (pixels; integers or integral floats)
//     matrix = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]
//     distortions = [k1, k2, p1, p2]       (or 5 values with k3)
//     rotation = [rx, ry, rz]              (Rodrigues vector, world → camera)
//     translation = [tx, ty, tz]           (world → camera, in the file's units)
//     fisheye = false                      (optional; true is refused: kcgmm has
//                                           no Kannala-Brandt model)
// plus a [metadata] table, which is skipped. Every camera key above but name and
// fisheye is required.
//
// EasyMocap: a folder holding intri.yml and extri.yml, OpenCV FileStorage files
// (read with yaml-cpp, the opencv-matrix maps decoded by kcgmm). intri.yml: `names` (the camera list), `K_<cam>`
// (3×3), `dist_<cam>` (4 or 5 values; more only when the extra rational/prism
// terms are 0), `H_<cam>` and `W_<cam>` (image size, written by EasyMocap when it
// knows it; otherwise CameraFileOptions::image_size). extri.yml: `names` (when
// present, the same set as intri.yml's), `R_<cam>` (Rodrigues 3-vector) or
// `Rot_<cam>` (3×3; when both are present they must agree), `T_<cam>` (3×1).
//
// Then, whatever the format (cameras.json included, so one pipeline can use any):
//  - units: t is divided by 1000 when the file is in millimetres;
//  - up: a calibration whose world is Y-up (`y`: +Y up, `-y`: −Y up, as an
//    OpenCV board whose y axis points down) is mapped to kcgmm's Z-up world by a
//    rotation C (X_kcgmm = C X_file): y: (x, y, z) → (x, −z, y), the same C =
//    Rx(+90°) the BVH reader uses; −y: (x, y, z) → (x, z, −y). A camera's R
//    becomes R Cᵀ (t unchanged), so it projects C X exactly as before X;
//  - camera_map renames cameras (old=new), e.g. a TOML's int_cam01_img to cam01,
//    the name its silhouette folder and video carry; a name in the map that no
//    camera has is an error.
// Every camera is then checked by validate_camera (camera.hpp). Errors are
// InputError(file, "camera \"<name>\": <what>") with the TOML line when known.
#pragma once

#include <kcgmm/carve/camera.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

enum class CameraFileFormat { json, toml, easymocap };
const char* to_string(CameraFileFormat format);

struct CameraFileOptions {
  double units_to_metres = 1.0;                   // 1 (m) or 0.001 (mm): the file's translation unit
  std::string up = "z";                           // the file's world up axis: "z", "y" or "-y"
  std::map<std::string, std::string> camera_map;  // file name → kcgmm name
  // EasyMocap files without H_/W_: the image size of every camera (pixels).
  std::optional<std::array<int, 2>> image_size;

  // Why the options are invalid (units other than m/mm, another up axis, an
  // empty or duplicate target name in camera_map); empty when valid.
  [[nodiscard]] std::string validate() const;
};

// "m" → 1, "mm" → 0.001; OptionError otherwise.
double parse_camera_units(const std::string& units);
// "a=b,c=d" → {a: b, c: d}; OptionError for an entry without '='.
std::map<std::string, std::string> parse_camera_map(const std::string& text);

// The format of `paths`: one folder (EasyMocap: intri.yml + extri.yml in it), one
// .toml, one .json (or anything else: cameras.json), or two files intri.yml and
// extri.yml (by the keys they hold). Throws InputError naming the path otherwise.
CameraFileFormat camera_file_format(const std::vector<std::string>& paths);

// Reads a calibration in any of the formats above and applies `options`.
std::vector<Camera> read_camera_files(const std::vector<std::string>& paths, const CameraFileOptions& options = {});
std::vector<Camera> read_camera_files(const std::string& path, const CameraFileOptions& options = {});

// The readers themselves, without the options (metres assumed, names as found).
std::vector<Camera> read_toml_cameras(const std::string& path);
std::vector<Camera> parse_toml_cameras(const std::string& text, const std::string& source);
std::vector<Camera> read_easymocap_cameras(const std::string& intri_path, const std::string& extri_path,
                                           const std::optional<std::array<int, 2>>& image_size = std::nullopt);

// Applies units, up axis and renaming to cameras read from `source`.
std::vector<Camera> apply_camera_file_options(std::vector<Camera> cameras, const CameraFileOptions& options,
                                              const std::string& source);

// What `kcgmm cameras show` prints per camera.
struct CameraSummary {
  std::string name;
  int width = 0, height = 0;
  Vec3 center = Vec3::Zero();     // optical centre, world (m)
  Vec3 direction = Vec3::Zero();  // unit optical axis, world
  // Angles between the rays through the middles of opposite image borders
  // (distortion included), degrees.
  double horizontal_fov_deg = 0, vertical_fov_deg = 0;
};
CameraSummary summarize_camera(const Camera& camera);

}  // namespace kcgmm
