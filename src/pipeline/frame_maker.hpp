// Private to src/pipeline: one frame's work, stage by stage (pipeline.hpp):
// read its images, segment them, carve the hull, hand out the points a binvox
// round trip would. Everything that can be checked before the first frame is
// checked in the constructor.
#pragma once

#include <kcgmm/pipeline/pipeline.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace kcgmm::detail {

class FrameMaker {
 public:
  FrameMaker(const std::vector<Camera>& cameras, MaskInput input, const std::optional<Bounds>& bounds,
             const CarveOptions& carve, const SilhouetteOptions& silhouette, const LiveFramesOptions& options);

  std::size_t size() const { return names_.size(); }
  // FRAMES_DIR/<frame stem>.binvox of frame `index` (tracking order).
  const std::string& name(std::size_t index) const { return names_.at(index); }

  // The images of frame `index`: colour (or, from ready masks, the masks).
  // Not thread-safe; frames in increasing order (a video decodes only so).
  std::vector<Image> read(std::size_t index);
  // Masks (segmented unless read as masks), hull, points; with keep_frames
  // the mask and binvox files written; the masks moved to `masks` when given.
  // Thread-safe with one Carver per thread.
  PointSet make(std::size_t index, std::vector<Image> images, Carver& carver, FrameTiming& timing,
                std::vector<Image>* masks = nullptr) const;
  const std::vector<Camera>& cameras() const { return cameras_; }
  // A carver for one thread (single-threaded itself).
  Carver carver() const { return Carver(cameras_, bounds_, carve_); }

  const std::vector<std::string>& warnings() const { return warnings_; }
  const Bounds& bounds() const { return bounds_; }
  bool default_bounds() const { return default_bounds_; }
  const VoxelGrid& layout() const { return layout_; }

 private:
  std::vector<Camera> cameras_;  // fitted to the images
  MaskInput input_;
  CarveOptions carve_;
  SilhouetteOptions silhouette_;
  LiveFramesOptions options_;
  Bounds bounds_;
  bool default_bounds_ = false;
  VoxelGrid layout_;
  std::vector<BackgroundModel> backgrounds_;
  std::vector<FootageReader> readers_;
  std::vector<std::string> mask_frames_;  // ready masks: file names, in list_silhouette_frames order
  std::vector<std::size_t> source_;       // tracking index → footage frame or mask_frames_ entry
  std::vector<std::string> names_;        // tracking order
  std::vector<std::string> warnings_;
};

}  // namespace kcgmm::detail
