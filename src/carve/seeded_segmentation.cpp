// Model-seeded GrabCut silhouettes (seeded_segmentation.hpp).
#include "carve/morphology.hpp"
#include "carve/per_camera.hpp"

#include <kcgmm/carve/model_mask.hpp>
#include <kcgmm/carve/seeded_segmentation.hpp>
#include <kcgmm/core/error.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <map>

namespace kcgmm {

using detail::as_mat;
using detail::disk;

namespace {

namespace fs = std::filesystem;

}  // namespace

std::string SeededSegmentationOptions::validate() const {
  if (!(sigma > 0 && sigma <= 5)) return "sigma must be in (0, 5]";
  if (!(erode_fraction >= 0 && erode_fraction < 0.5)) return "erode_fraction must be in [0, 0.5)";
  if (!(dilate_fraction >= 0 && dilate_fraction < 0.5)) return "dilate_fraction must be in [0, 0.5)";
  if (!(box_padding >= 0 && box_padding <= 2)) return "box_padding must be in [0, 2]";
  if (iterations < 1 || iterations > 20) return "iterations must be in [1, 20]";
  if (max_side < 32 || max_side > 8192) return "max_side must be in [32, 8192]";
  return "";
}

Image seeded_silhouette(const Image& frame, const Image& model_mask, const Image* prior,
                        const SeededSegmentationOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("SeededSegmentationOptions: " + why);
  if (frame.channels != 3 || model_mask.channels != 1 || frame.width != model_mask.width ||
      frame.height != model_mask.height)
    throw InputError(frame.source, "frame and model mask differ in size");
  if (prior && (prior->width != frame.width || prior->height != frame.height || prior->channels != 1))
    throw InputError(prior->source, "prior mask differs in size from the frame " + frame.source);
  Image result(frame.width, frame.height, 1);
  result.source = frame.source;
  const cv::Mat model = as_mat(model_mask) >= 128;
  const cv::Rect bound = cv::boundingRect(model);
  if (bound.area() == 0) return result;

  // The padded box, clipped to the image.
  const int pad_x = static_cast<int>(std::lround(options.box_padding * bound.width));
  const int pad_y = static_cast<int>(std::lround(options.box_padding * bound.height));
  const cv::Rect box = cv::Rect(bound.x - pad_x, bound.y - pad_y, bound.width + 2 * pad_x, bound.height + 2 * pad_y) &
                       cv::Rect(0, 0, frame.width, frame.height);
  const double scale = std::min(1.0, static_cast<double>(options.max_side) / std::max(box.width, box.height));
  const cv::Size size(std::max(1, static_cast<int>(std::lround(box.width * scale))),
                      std::max(1, static_cast<int>(std::lround(box.height * scale))));

  cv::Mat image, model_small;
  cv::resize(as_mat(frame)(box), image, size, 0, 0, cv::INTER_AREA);
  cv::resize(model(box), model_small, size, 0, 0, cv::INTER_NEAREST);
  const double height = bound.height * scale;
  cv::Mat sure, probable;
  const int erode = static_cast<int>(std::lround(options.erode_fraction * height));
  const int dilate = static_cast<int>(std::lround(options.dilate_fraction * height));
  cv::erode(model_small, sure, disk(std::max(0, erode)));
  cv::dilate(model_small, probable, disk(std::max(0, dilate)));

  cv::Mat labels(size, CV_8UC1, cv::Scalar(cv::GC_PR_BGD));
  if (prior) {
    cv::Mat prior_small;
    cv::resize(as_mat(*prior)(box) >= 128, prior_small, size, 0, 0, cv::INTER_NEAREST);
    labels.setTo(cv::GC_PR_FGD, prior_small);
  }
  labels.setTo(cv::GC_PR_FGD, probable);
  labels.setTo(cv::GC_FGD, sure);
  // A frame of sure background around the box (clipped by the image, the box
  // edge is where the padding ends).
  cv::rectangle(labels, cv::Rect(0, 0, size.width, size.height), cv::Scalar(cv::GC_BGD), 1);
  if (cv::countNonZero(labels == cv::GC_FGD) == 0) labels.setTo(cv::GC_FGD, model_small);

  cv::Mat background_model, foreground_model;
  cv::grabCut(image, labels, cv::Rect(), background_model, foreground_model, options.iterations, cv::GC_INIT_WITH_MASK);
  cv::Mat subject = (labels == cv::GC_FGD) | (labels == cv::GC_PR_FGD);

  // Keep the components that touch the model's mask.
  cv::Mat component;
  const int count = cv::connectedComponents(subject, component, 8, CV_32S);
  std::vector<char> keep(static_cast<std::size_t>(count), 0);
  for (int row = 0; row < size.height; ++row)
    for (int col = 0; col < size.width; ++col)
      if (model_small.at<std::uint8_t>(row, col)) keep[static_cast<std::size_t>(component.at<int>(row, col))] = 1;
  keep[0] = 0;
  cv::Mat kept(size, CV_8UC1, cv::Scalar(0));
  for (int row = 0; row < size.height; ++row)
    for (int col = 0; col < size.width; ++col)
      if (keep[static_cast<std::size_t>(component.at<int>(row, col))]) kept.at<std::uint8_t>(row, col) = 255;

  cv::Mat full;
  cv::resize(kept, full, box.size(), 0, 0, cv::INTER_LINEAR);
  cv::Mat out = as_mat(result);
  cv::Mat(full >= 128).copyTo(out(box));
  return result;
}

std::vector<double> refine_silhouettes(const Model& model, const std::vector<PoseRecord>& poses,
                                       const std::string& poses_name, const std::vector<Camera>& input_cameras,
                                       const std::vector<CameraFootage>& footage, const std::string& prior_dir,
                                       const std::string& out_dir, const SeededSegmentationOptions& options,
                                       const ProgressCallback& progress) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("SeededSegmentationOptions: " + why);
  if (footage.size() != input_cameras.size()) throw OptionError("refine_silhouettes: one footage per camera");
  if (poses.empty()) throw InputError(poses_name, "no pose records to seed the segmentation");
  std::map<long, const PoseRecord*> by_frame;
  for (const PoseRecord& r : poses) by_frame[r.frame] = &r;
  const std::vector<Camera> cameras = detail::cameras_for_footage(input_cameras, footage, out_dir);
  const long frames = footage.front().frames;
  std::vector<double> iou_sum(cameras.size(), 0.0);
  std::atomic<std::size_t> done{0};
  const std::size_t total = cameras.size() * static_cast<std::size_t>(frames);
  detail::for_each_camera(cameras.size(), [&](std::size_t c, const std::atomic<bool>& failed) {
    FootageReader reader(footage[c]);
    for (long k = 0; k < frames && !failed.load(); ++k) {
      auto it = by_frame.upper_bound(k);
      if (it == by_frame.begin()) throw InputError(poses_name, "no record at or before frame " + std::to_string(k));
      const PoseRecord& record = *std::prev(it)->second;
      const Pose pose = pose_from_record(model, record, poses_name);
      const Image frame = reader.read(k);
      const Image model_mask = project_model_mask(model, pose, cameras[c], options.sigma);
      Image prior;
      if (!prior_dir.empty())
        prior = read_png((fs::path(prior_dir) / cameras[c].name / footage[c].frame_name(k)).string(), 1);
      const Image mask = seeded_silhouette(frame, model_mask, prior_dir.empty() ? nullptr : &prior, options);
      const double iou = mask_iou(model_mask, mask);
      if (std::isfinite(iou)) iou_sum[c] += iou;
      write_png((fs::path(out_dir) / cameras[c].name / footage[c].frame_name(k)).string(), mask, true);
      const std::size_t now = ++done;
#pragma omp critical(kcgmm_refine_progress)
      if (progress) progress(now, total);
    }
  });
  std::vector<double> mean;
  for (double s : iou_sum) mean.push_back(s / static_cast<double>(frames));
  return mean;
}

}  // namespace kcgmm
