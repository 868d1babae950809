// The image agreement from silhouettes (silhouette_agreement.hpp).
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/carve/model_mask.hpp>
#include <kcgmm/carve/silhouette_agreement.hpp>
#include <kcgmm/core/error.hpp>

#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>

namespace kcgmm {

namespace fs = std::filesystem;

FrameMasks last_frame_cached(FrameMasks masks) {
  if (!masks) throw OptionError("last_frame_cached: no masks");
  struct Cache {
    FrameMasks masks;
    std::mutex mutex;  // one tracker asks at a time; guarded all the same
    std::optional<std::size_t> index;
    std::vector<Image> frame;
  };
  auto cache = std::make_shared<Cache>();
  cache->masks = std::move(masks);
  return [cache](std::size_t index) {
    std::lock_guard lock(cache->mutex);
    if (cache->index != index) {
      cache->index.reset();
      cache->frame = cache->masks(index);
      cache->index = index;
    }
    return cache->frame;
  };
}

ImageAgreement silhouette_agreement(const Model& model, std::vector<Camera> cameras, FrameMasks masks) {
  if (!masks) throw OptionError("silhouette_agreement: no masks");
  auto shared = std::make_shared<const std::vector<Camera>>(std::move(cameras));
  return [model, shared, masks = std::move(masks)](std::size_t index, const Pose& pose) {
    const std::vector<Image> frame = masks(index);
    const std::vector<Camera>& cams = *shared;
    if (frame.size() != cams.size())
      throw Error("silhouette_agreement: frame " + std::to_string(index) + " has " + std::to_string(frame.size()) +
                  " masks for " + std::to_string(cams.size()) + " cameras");
    double sum = 0;
    int counted = 0;
    for (std::size_t c = 0; c < cams.size(); ++c) {
      const double iou = mask_iou(project_model_mask(model, pose, cams[c]), frame[c]);
      if (std::isfinite(iou)) {  // NaN: nothing in either (a camera that sees neither)
        sum += iou;
        ++counted;
      }
    }
    return counted > 0 ? sum / counted : 0.0;
  };
}

ImageAgreement silhouette_agreement_from_folder(const Model& model, std::vector<Camera> cameras, const std::string& dir,
                                                const FrameSource& frames, std::vector<std::string>* warnings) {
  if (frames.size() == 0) throw OptionError("silhouette agreement: no frames");
  // Frame k's masks: the stem of its voxel file, as `kcgmm carve` names them.
  std::vector<std::string> files(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k)
    files[k] = fs::path(frames.name(k)).filename().replace_extension(".png").string();
  for (std::string& w : fit_cameras_to_masks(cameras, dir, files.front()))
    if (warnings) warnings->push_back(std::move(w));
  return silhouette_agreement(model, cameras,
                              last_frame_cached([dir, files = std::move(files), cameras](std::size_t index) {
                                return read_silhouettes(dir, cameras, files.at(index));
                              }));
}

}  // namespace kcgmm
