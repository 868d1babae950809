// The image agreement from silhouettes (silhouette_agreement.hpp).
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/carve/model_mask.hpp>
#include <kcgmm/carve/silhouette_agreement.hpp>
#include <kcgmm/core/error.hpp>

#include <cmath>
#include <filesystem>
#include <memory>

namespace kcgmm {

namespace fs = std::filesystem;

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
  const auto file_of = [&frames](std::size_t index) {
    return fs::path(frames.name(index)).filename().replace_extension(".png").string();
  };
  for (Camera& camera : cameras) {
    const std::string path = (fs::path(dir) / camera.name / file_of(0)).string();
    const Image first = read_png(path, 1);
    if (std::string w = fit_camera_to_image(camera, first.width, first.height, path); !w.empty() && warnings)
      warnings->push_back(std::move(w));
  }
  std::vector<std::string> files(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) files[k] = file_of(k);
  auto shared = std::make_shared<const std::vector<Camera>>(cameras);
  return silhouette_agreement(model, std::move(cameras), [dir, files, shared](std::size_t index) {
    return read_silhouettes(dir, *shared, files.at(index));
  });
}

}  // namespace kcgmm
