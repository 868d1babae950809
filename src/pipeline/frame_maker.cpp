// One frame's work in the in-memory pipeline (frame_maker.hpp).
#include "pipeline/frame_maker.hpp"

#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <numeric>

namespace kcgmm::detail {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

FrameMaker::FrameMaker(const std::vector<Camera>& cameras, MaskInput input, const std::optional<Bounds>& bounds,
                       const CarveOptions& carve, const SilhouetteOptions& silhouette, const LiveFramesOptions& options)
    : cameras_(cameras), input_(std::move(input)), carve_(carve), silhouette_(silhouette), options_(options) {
  throw_if_invalid(options_.validate());
  throw_if_invalid(carve_.validate());
  carve_.threads = 1;  // one frame per thread, as carve_sequence
  if (cameras_.empty()) throw InputError("<cameras>", "no cameras");
  const bool from_footage = input_.silhouettes_dir.empty();
  // The bounds as carve_sequence takes them: of the calibrated cameras.
  default_bounds_ = !bounds.has_value();
  bounds_ = bounds ? *bounds : snap_outward(common_view_bounds(cameras_, carve_.near, "cameras"), carve_.voxel_size);
  std::vector<std::string> frames;  // each frame's file name, in source order
  if (from_footage) {
    throw_if_invalid(silhouette_.validate());
    if (input_.footage.size() != cameras_.size() || input_.backgrounds.size() != cameras_.size())
      throw OptionError("LiveFrames: one footage and one background per camera");
    for (std::size_t c = 0; c < cameras_.size(); ++c) {
      const CameraFootage& f = input_.footage[c];
      if (f.camera != cameras_[c].name)
        throw OptionError("LiveFrames: footage of camera " + f.camera + " where camera " + cameras_[c].name +
                          " was expected");
      if (f.frames != input_.footage.front().frames)
        throw InputError(f.path, "camera " + f.camera + " has " + std::to_string(f.frames) + " frames, camera " +
                                     input_.footage.front().camera + " " +
                                     std::to_string(input_.footage.front().frames));
      if (input_.backgrounds[c].width != f.width || input_.backgrounds[c].height != f.height)
        throw InputError(input_.backgrounds[c].source,
                         "background differs in size from camera " + f.camera + "'s frames");
      if (std::string w = fit_camera_to_image(cameras_[c], f.width, f.height, f.path); !w.empty())
        warnings_.push_back(std::move(w));
      backgrounds_.emplace_back(input_.backgrounds[c]);
      readers_.emplace_back(f);
    }
    input_.backgrounds.clear();  // the models hold what is needed
    for (long k = 0; k < input_.footage.front().frames; ++k) frames.push_back(input_.footage.front().frame_name(k));
  } else {
    // As carve_sequence: every camera has every frame, the cameras take the
    // first frame's mask sizes.
    mask_frames_ = list_silhouette_frames(input_.silhouettes_dir, cameras_);
    for (std::string& w : fit_cameras_to_masks(cameras_, input_.silhouettes_dir, mask_frames_.front()))
      warnings_.push_back(std::move(w));
    frames = mask_frames_;
  }
  layout_ = Carver(cameras_, bounds_, carve_).layout();
  // Tracking order: the binvox names' natural order (open_frames' sort_by_name).
  std::vector<std::string> binvox(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k)
    binvox[k] = (fs::path(options_.frames_dir) / fs::path(frames[k]).replace_extension(".binvox")).string();
  source_.resize(frames.size());
  std::iota(source_.begin(), source_.end(), std::size_t(0));
  std::stable_sort(source_.begin(), source_.end(), [&](std::size_t a, std::size_t b) {
    const std::string na = fs::path(binvox[a]).filename().string(), nb = fs::path(binvox[b]).filename().string();
    if (na != nb) return io::natural_less(na, nb);
    return binvox[a] < binvox[b];
  });
  for (std::size_t i : source_) names_.push_back(binvox[i]);
  if (options_.keep_frames) {
    io::make_directory(options_.frames_dir);
    if (from_footage)
      for (const Camera& camera : cameras_)
        io::make_directory((fs::path(options_.silhouettes_out) / camera.name).string());
  }
}

std::vector<Image> FrameMaker::read(std::size_t index) {
  const std::size_t k = source_.at(index);
  if (!input_.silhouettes_dir.empty()) return read_silhouettes(input_.silhouettes_dir, cameras_, mask_frames_[k]);
  std::vector<Image> images;
  images.reserve(readers_.size());
  for (FootageReader& reader : readers_) images.push_back(reader.read(static_cast<long>(k)));
  return images;
}

PointSet FrameMaker::make(std::size_t index, std::vector<Image> images, Carver& carver, FrameTiming& timing,
                          std::vector<Image>* masks) const {
  const std::size_t k = source_.at(index);
  auto t0 = std::chrono::steady_clock::now();
  if (input_.silhouettes_dir.empty()) {
    for (std::size_t c = 0; c < images.size(); ++c) {
      SilhouetteReport report;
      images[c] = backgrounds_[c].extract(images[c], silhouette_, &report);
      timing.opened += report.opened_as_noisy();
    }
    timing.segment = seconds_since(t0);
    if (options_.keep_frames) {
      t0 = std::chrono::steady_clock::now();
      for (std::size_t c = 0; c < images.size(); ++c) {
        const CameraFootage& f = input_.footage[c];
        write_png((fs::path(options_.silhouettes_out) / f.camera / f.frame_name(static_cast<long>(k))).string(),
                  images[c]);
      }
      timing.write = seconds_since(t0);
    }
    t0 = std::chrono::steady_clock::now();
  }
  const VoxelGrid cropped = carver.carve_cropped(images);
  timing.carve = seconds_since(t0);
  if (options_.keep_frames) {
    t0 = std::chrono::steady_clock::now();
    write_binvox(names_[index], cropped);
    timing.write += seconds_since(t0);
  }
  if (masks) *masks = std::move(images);
  return binvox_points(cropped, names_[index]);
}

}  // namespace kcgmm::detail
