// Calibration files of every format (camera_files.hpp): which format, the
// options applied after reading, and the summary `kcgmm cameras show` prints.
#include <kcgmm/carve/camera_files.hpp>
#include <kcgmm/core/error.hpp>

#include "carve/camera_easymocap.hpp"
#include "io/file_util.hpp"

#include <cmath>
#include <filesystem>
#include <set>

namespace kcgmm {

namespace fs = std::filesystem;

const char* to_string(CameraFileFormat format) {
  switch (format) {
    case CameraFileFormat::json:
      return "cameras.json";
    case CameraFileFormat::toml:
      return "TOML (anipose/Pose2Sim)";
    case CameraFileFormat::easymocap:
      return "EasyMocap intri.yml + extri.yml";
  }
  return "?";
}

std::string CameraFileOptions::validate() const {
  if (units_to_metres != 1.0 && units_to_metres != 0.001)
    return "camera units: 1 (m) or 0.001 (mm), got " + std::to_string(units_to_metres);
  if (up != "z" && up != "y" && up != "-y") return "--up: 'z', 'y' or '-y', got '" + up + "'";
  std::set<std::string> targets;
  for (const auto& [from, to] : camera_map) {
    if (from.empty() || to.empty()) return "--camera-map: empty name in '" + from + "=" + to + "'";
    if (!targets.insert(to).second) return "--camera-map: two cameras renamed to '" + to + "'";
  }
  if (image_size && ((*image_size)[0] <= 0 || (*image_size)[1] <= 0))
    return "--image-size: width and height must be positive";
  return {};
}

double parse_camera_units(const std::string& units) {
  if (units == "m") return 1.0;
  if (units == "mm") return 0.001;
  throw OptionError("--camera-units: 'm' or 'mm', got '" + units + "'");
}

std::map<std::string, std::string> parse_camera_map(const std::string& text) {
  std::map<std::string, std::string> out;
  std::size_t start = 0;
  while (start <= text.size() && !text.empty()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string entry = text.substr(start, comma - start);
    const std::size_t equals = entry.find('=');
    if (equals == std::string::npos)
      throw OptionError("--camera-map: '" + entry + "' is not <name in file>=<camera name>");
    const std::string from = entry.substr(0, equals), to = entry.substr(equals + 1);
    if (!out.emplace(from, to).second) throw OptionError("--camera-map: '" + from + "' mapped twice");
    start = comma + 1;
  }
  return out;
}

namespace {

// intri.yml holds K_<cam>, extri.yml T_<cam>: told apart by their keys (with
// the EasyMocap reader's checks).
bool holds_intrinsics(const std::string& path) { return detail::easymocap_holds_intrinsics(path); }

// The rotation C with X_kcgmm = C X_file.
Mat3 up_rotation(const std::string& up) {
  Mat3 C = Mat3::Identity();
  if (up == "y") C << 1, 0, 0, 0, 0, -1, 0, 1, 0;        // (x, y, z) → (x, −z, y)
  else if (up == "-y") C << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // (x, y, z) → (x, z, −y)
  return C;
}

}  // namespace

CameraFileFormat camera_file_format(const std::vector<std::string>& paths) {
  if (paths.empty()) throw OptionError("no calibration file given");
  if (paths.size() > 2) throw OptionError("at most two calibration files (EasyMocap's intri.yml and extri.yml)");
  if (paths.size() == 2) return CameraFileFormat::easymocap;
  const std::string& path = paths[0];
  std::error_code error;
  if (fs::is_directory(path, error)) {
    for (const char* file : {"intri.yml", "extri.yml"})
      if (!fs::exists(fs::path(path) / file))
        throw InputError(path, std::string("a calibration folder must hold EasyMocap's intri.yml and extri.yml; ") +
                                   file + " is missing");
    return CameraFileFormat::easymocap;
  }
  const std::string extension = io::lower_extension(path);
  if (extension == ".toml") return CameraFileFormat::toml;
  if (extension == ".yml" || extension == ".yaml")
    throw InputError(path,
                     "an EasyMocap calibration is two files: give the folder holding intri.yml and extri.yml "
                     "(or both files)");
  return CameraFileFormat::json;
}

std::vector<Camera> apply_camera_file_options(std::vector<Camera> cameras, const CameraFileOptions& options,
                                              const std::string& source) {
  throw_if_invalid(options.validate());
  const Mat3 C = up_rotation(options.up);
  std::set<std::string> used;
  for (Camera& camera : cameras) {
    camera.R = camera.R * C.transpose();
    camera.t *= options.units_to_metres;
    if (auto it = options.camera_map.find(camera.name); it != options.camera_map.end()) {
      used.insert(it->first);
      camera.name = it->second;
    }
  }
  for (const auto& [from, to] : options.camera_map)
    if (!used.count(from)) {
      std::string known;
      for (const Camera& camera : cameras) known += (known.empty() ? "" : ", ") + camera.name;
      throw InputError(
          source, "--camera-map names camera \"" + from + "\", which the file does not have (it has: " + known + ")");
    }
  std::set<std::string> names;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const Camera& camera = cameras[i];
    if (camera.name.find_first_of("/\\") != std::string::npos || camera.name == "." || camera.name == "..")
      throw InputError(source, "camera \"" + camera.name +
                                   "\": name must not contain '/' or '\\' or be '.' or '..' (it names a silhouette "
                                   "folder; rename it with --camera-map)");
    if (!names.insert(camera.name).second)
      throw InputError(source, "camera \"" + camera.name + "\": duplicate camera name");
    validate_camera(camera, source, static_cast<int>(i));
  }
  return cameras;
}

std::vector<Camera> read_camera_files(const std::vector<std::string>& paths, const CameraFileOptions& options) {
  throw_if_invalid(options.validate());
  const CameraFileFormat format = camera_file_format(paths);
  std::vector<Camera> cameras;
  std::string source = paths[0];
  switch (format) {
    case CameraFileFormat::json:
      cameras = read_cameras(paths[0]);
      break;
    case CameraFileFormat::toml:
      cameras = read_toml_cameras(paths[0]);
      break;
    case CameraFileFormat::easymocap: {
      std::string intri, extri;
      if (paths.size() == 1) {
        intri = (fs::path(paths[0]) / "intri.yml").string();
        extri = (fs::path(paths[0]) / "extri.yml").string();
      } else {
        const bool first = holds_intrinsics(paths[0]), second = holds_intrinsics(paths[1]);
        if (first == second)
          throw InputError(paths[0] + ", " + paths[1],
                           first ? "both files hold intrinsics (K_<cam>); expected one intri.yml and one extri.yml"
                                 : "neither file holds intrinsics (K_<cam>); expected one intri.yml and one extri.yml");
        intri = first ? paths[0] : paths[1];
        extri = first ? paths[1] : paths[0];
      }
      cameras = read_easymocap_cameras(intri, extri, options.image_size);
      source = intri + " + " + extri;
      break;
    }
  }
  return apply_camera_file_options(std::move(cameras), options, source);
}

std::vector<Camera> read_camera_files(const std::string& path, const CameraFileOptions& options) {
  return read_camera_files(std::vector<std::string>{path}, options);
}

CameraSummary summarize_camera(const Camera& camera) {
  CameraSummary s;
  s.name = camera.name;
  s.width = camera.width;
  s.height = camera.height;
  s.center = camera.center();
  s.direction = camera.R.transpose() * Vec3(0, 0, 1);
  // The rays through the middles of the image borders (pixel edges at −½ and
  // w − ½, OpenCV's convention), through undistortion.
  auto angle = [&](const Vec2& a, const Vec2& b) {
    const double c = std::clamp(camera.ray(a).dot(camera.ray(b)), -1.0, 1.0);
    return std::acos(c) * 180.0 / M_PI;
  };
  const double w = camera.width, h = camera.height;
  s.horizontal_fov_deg = angle(Vec2(-0.5, camera.cy()), Vec2(w - 0.5, camera.cy()));
  s.vertical_fov_deg = angle(Vec2(camera.cx(), -0.5), Vec2(camera.cx(), h - 0.5));
  return s;
}

}  // namespace kcgmm
