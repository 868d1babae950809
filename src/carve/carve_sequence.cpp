// Silhouette sequences on disk and carving them to binvox frames (carve.hpp).
#include "io/file_util.hpp"

#include <kcgmm/carve/carve.hpp>
#include <kcgmm/core/error.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <filesystem>
#include <map>
#include <set>

#include <omp.h>

namespace kcgmm {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

std::vector<std::string> list_silhouette_frames(const std::string& dir, const std::vector<Camera>& cameras) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) throw InputError(dir, "not a directory (expected <camera>/<frame>.png)");
  if (cameras.empty()) throw InputError(dir, "no cameras");
  // frame → the cameras that have it
  std::map<std::string, std::set<std::size_t>> frames;
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    const fs::path folder = fs::path(dir) / cameras[c].name;
    if (!fs::is_directory(folder, error))
      throw InputError(folder.string(), "missing silhouette folder for camera " + cameras[c].name);
    bool any = false;
    for (const auto& entry : fs::directory_iterator(folder)) {
      if (!entry.is_regular_file() || io::lower_extension(entry.path().string()) != ".png") continue;
      frames[entry.path().filename().string()].insert(c);
      any = true;
    }
    if (!any) throw InputError(folder.string(), "no .png silhouettes for camera " + cameras[c].name);
  }
  std::vector<std::string> names;
  for (const auto& [frame, have] : frames) {
    if (have.size() != cameras.size()) {
      for (std::size_t c = 0; c < cameras.size(); ++c)
        if (!have.count(c))
          throw InputError((fs::path(dir) / cameras[c].name / frame).string(),
                           "missing silhouette: camera " + cameras[*have.begin()].name + " has frame " + frame +
                               " but camera " + cameras[c].name + " does not");
    }
    names.push_back(frame);
  }
  return names;
}

std::vector<std::string> fit_cameras_to_masks(std::vector<Camera>& cameras, const std::string& dir,
                                              const std::string& frame) {
  std::vector<std::string> warnings;
  for (Camera& camera : cameras) {
    const std::string path = (fs::path(dir) / camera.name / frame).string();
    const Image first = read_png(path, 1);
    if (std::string warning = fit_camera_to_image(camera, first.width, first.height, path); !warning.empty())
      warnings.push_back(std::move(warning));
  }
  return warnings;
}

std::vector<Image> read_silhouettes(const std::string& dir, const std::vector<Camera>& cameras,
                                    const std::string& frame) {
  std::vector<Image> images;
  images.reserve(cameras.size());
  for (const Camera& camera : cameras) {
    const std::string path = (fs::path(dir) / camera.name / frame).string();
    ImageLimits limits;  // the camera's size, checked before decoding
    limits.width = camera.width;
    limits.height = camera.height;
    limits.size_from = "camera " + camera.name + " (in the cameras file)";
    Image image = read_png(path, 1, limits);
    if (image.width != camera.width || image.height != camera.height)
      throw InputError(path, "silhouette is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                 " but camera " + camera.name + " is " + std::to_string(camera.width) + "x" +
                                 std::to_string(camera.height) + " in the cameras file");
    images.push_back(std::move(image));
  }
  return images;
}

CarveSequenceReport carve_sequence(
    const std::vector<Camera>& input_cameras, const std::string& silhouettes_dir, const std::string& out_dir,
    const std::optional<Bounds>& bounds, const CarveOptions& options,
    const std::function<void(const CarveFrameReport&, std::size_t, std::size_t)>& on_frame) {
  const auto start = std::chrono::steady_clock::now();
  throw_if_invalid(options.validate());
  CarveSequenceReport report;
  report.default_bounds = !bounds.has_value();
  report.bounds =
      bounds ? *bounds : snap_outward(common_view_bounds(input_cameras, options.near, "cameras"), options.voxel_size);
  const std::vector<std::string> frames = list_silhouette_frames(silhouettes_dir, input_cameras);
  // Masks a few pixels off the calibrated size (fit_camera_to_image): the
  // cameras take the first frame's sizes, with a warning.
  std::vector<Camera> cameras = input_cameras;
  report.warnings = fit_cameras_to_masks(cameras, silhouettes_dir, frames.front());
  report.cameras = cameras;
  Carver carver(cameras, report.bounds, options);
  report.dims = carver.layout().dims;

  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error) throw InputError(out_dir, "cannot create output folder: " + error.message());

  // Frames in parallel, one Carver (single-threaded) and one grid per
  // thread: reading PNGs and writing binvox cost more than carving. Reports
  // keep frame order; the first failing frame's error is rethrown.
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  report.threads = threads;
  CarveOptions frame_options = options;
  frame_options.threads = 1;
  report.frames.resize(frames.size());
  std::vector<std::exception_ptr> errors(frames.size());
  std::atomic<bool> failed{false};  // stop taking new frames after an error
  std::size_t done = 0;
#pragma omp parallel num_threads(threads)
  {
    std::optional<Carver> local;
#pragma omp for schedule(dynamic, 1)
    for (std::size_t f = 0; f < frames.size(); ++f) {
      if (failed.load()) continue;
      try {
        if (!local) local.emplace(carver.cameras(), report.bounds, frame_options);
        CarveFrameReport& frame = report.frames[f];
        frame.frame = frames[f];
        auto t0 = std::chrono::steady_clock::now();
        const std::vector<Image> silhouettes = read_silhouettes(silhouettes_dir, cameras, frames[f]);
        frame.read_seconds = seconds_since(t0);
        const VoxelGrid hull = local->carve_cropped(silhouettes, &frame.carve);
        frame.output = (fs::path(out_dir) / fs::path(frames[f]).replace_extension(".binvox")).string();
        t0 = std::chrono::steady_clock::now();
        write_binvox(frame.output, hull);
        frame.write_seconds = seconds_since(t0);
#pragma omp critical(kcgmm_carve_progress)
        {
          ++done;
          if (on_frame) on_frame(frame, done, frames.size());
        }
      } catch (...) {
        errors[f] = std::current_exception();
        failed.store(true);
      }
    }
  }
  for (const auto& error : errors)
    if (error) std::rethrow_exception(error);
  report.seconds = seconds_since(start);
  return report;
}

}  // namespace kcgmm
