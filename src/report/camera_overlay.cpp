// The model drawn over the cameras' frames, and its IoU with the silhouettes
// (overlay.hpp). Filling and line drawing are OpenCV imgproc's.
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/carve/model_mask.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/report/overlay.hpp>

#include "report/jpeg.hpp"
#include "report/report_data.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

namespace kcgmm {

namespace {

namespace fs = std::filesystem;
constexpr int kShift = 4;  // sub-pixel bits of cv::line / cv::circle

cv::Mat as_mat(Image& image) {
  return cv::Mat(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1, image.pixels.data());
}

// Fixed-point pixel position (OpenCV: integer = pixel centre, as ours), false
// when the point is not visible (model_mask.hpp: visible_pixel).
bool pixel_of(const Camera& camera, double max_r2, const Vec3& world, cv::Point& out) {
  const std::optional<Vec2> p = visible_pixel(camera, max_r2, world);
  if (!p) return false;
  out = cv::Point(static_cast<int>(std::lround(p->x() * (1 << kShift))),
                  static_cast<int>(std::lround(p->y() * (1 << kShift))));
  return true;
}

void check_pose(const Model& model, const Pose& pose) {
  if (pose.components.size() != model.segments.size())
    throw OptionError("overlay: the pose has " + std::to_string(pose.components.size()) + " components, the model " +
                      std::to_string(model.segments.size()) + " segments");
}

}  // namespace

std::string OverlayOptions::validate() const {
  if (!(sigma > 0 && sigma <= 5)) return "OverlayOptions.sigma must be in (0, 5]";
  if (!(line_width >= 0 && line_width <= 50)) return "OverlayOptions.line_width must be in [0, 50]";
  if (!(silhouette_alpha >= 0 && silhouette_alpha <= 1)) return "OverlayOptions.silhouette_alpha must be in [0, 1]";
  if (montage_height < 0 || montage_height > 4096) return "OverlayOptions.montage_height must be in [0, 4096]";
  return "";
}

Image draw_overlay(const Model& model, const Pose& pose, const std::map<std::string, Vec3>& joints,
                   const Camera& camera, const Image& frame, const Image* silhouette, const OverlayOptions& options,
                   const std::string& caption, double* iou_out) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError(why);
  check_pose(model, pose);
  if (frame.channels != 3 || frame.width != camera.width || frame.height != camera.height)
    throw InputError(frame.source, "frame is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                                       " but camera " + camera.name + " is " + std::to_string(camera.width) + "x" +
                                       std::to_string(camera.height));
  Image out = frame;
  cv::Mat canvas = as_mat(out);
  const double max_r2 = camera.max_radius2();
  const double width = options.line_width > 0 ? options.line_width : std::max(1.0, camera.height / 480.0);
  const int thickness = std::max(1, static_cast<int>(std::lround(width)));

  double iou = std::numeric_limits<double>::quiet_NaN();
  if (silhouette) {
    const Image model_mask = project_model_mask(model, pose, camera, options.sigma);
    iou = mask_iou(model_mask, *silhouette);
    const double alpha = options.silhouette_alpha;
    for (std::size_t i = 0; i < silhouette->pixels.size(); ++i)
      if (silhouette->pixels[i] >= 128) {
        std::uint8_t* p = &out.pixels[3 * i];
        p[0] = static_cast<std::uint8_t>((1 - alpha) * p[0] + alpha * 40);
        p[1] = static_cast<std::uint8_t>((1 - alpha) * p[1] + alpha * 120);
        p[2] = static_cast<std::uint8_t>((1 - alpha) * p[2] + alpha * 255);
      }
  }
  if (iou_out) *iou_out = iou;

  if (options.ellipsoids)
    for (int s = 0; s < model.num_segments(); ++s) {
      Image mask = project_segment_mask(model, pose, s, camera, options.sigma);
      cv::Mat m = as_mat(mask);
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      const auto color = segment_color(s);
      cv::polylines(canvas, contours, true, cv::Scalar(color[0], color[1], color[2]), thickness, cv::LINE_AA);
    }

  if (options.skeleton) {
    const std::vector<std::string> names = report::point_names(model);
    const std::vector<std::pair<int, int>> edges = report::skeleton_edges(model);
    std::vector<std::optional<cv::Point>> nodes(names.size() + model.segments.size());
    for (std::size_t p = 0; p < names.size(); ++p)
      if (const auto it = joints.find(names[p]); it != joints.end()) {
        cv::Point q;
        if (pixel_of(camera, max_r2, it->second, q)) nodes[p] = q;
      }
    for (int s = 0; s < model.num_segments(); ++s) {
      cv::Point q;
      if (pixel_of(camera, max_r2, pose.components[s].mu, q)) nodes[names.size() + s] = q;
    }
    for (const int pass : {0, 1}) {  // a white halo, then the dark lines
      const cv::Scalar color = pass == 0 ? cv::Scalar(255, 255, 255) : cv::Scalar(20, 20, 20);
      const int t = pass == 0 ? thickness + 2 : thickness;
      for (const auto& [a, b] : edges)
        if (nodes[a] && nodes[b]) cv::line(canvas, *nodes[a], *nodes[b], color, t, cv::LINE_AA, kShift);
      for (std::size_t p = 0; p < names.size(); ++p)
        if (nodes[p]) cv::circle(canvas, *nodes[p], (t + 1) << kShift, color, cv::FILLED, cv::LINE_AA, kShift);
    }
  }

  if (options.caption && !caption.empty()) {
    std::string text = caption;
    if (std::isfinite(iou)) {
      char number[32];
      std::snprintf(number, sizeof number, "  IoU %.2f", iou);
      text += number;
    }
    const double scale = std::max(0.5, camera.height / 1200.0);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
    cv::rectangle(canvas, cv::Point(0, 0), cv::Point(size.width + 16, size.height + baseline + 16), cv::Scalar(0, 0, 0),
                  cv::FILLED);
    cv::putText(canvas, text, cv::Point(8, size.height + 8), cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255),
                thickness, cv::LINE_AA);
  }
  return out;
}

namespace {

// The records of `estimate` in frame order.
std::vector<const PoseRecord*> in_frame_order(const std::vector<PoseRecord>& estimate) {
  std::vector<const PoseRecord*> order;
  for (const PoseRecord& r : estimate) order.push_back(&r);
  std::stable_sort(order.begin(), order.end(), [](auto* a, auto* b) { return a->frame < b->frame; });
  return order;
}

// What is drawn under the model and compared with it, per camera and frame:
// the footage (or the silhouettes in grey) and the silhouettes. Checks the
// records' frames against what there is and fits the cameras to the image
// sizes (warnings); shared by render_camera_overlays and camera_views.
class OverlaySources {
 public:
  OverlaySources(const std::vector<const PoseRecord*>& records, const std::string& poses_name,
                 const std::vector<Camera>& input_cameras, const std::vector<CameraFootage>& footage,
                 const std::string& silhouettes_dir)
      : cameras_(input_cameras), footage_(footage), silhouettes_dir_(silhouettes_dir) {
    if (footage.empty() && silhouettes_dir.empty()) throw OptionError("overlays need the footage or the silhouettes");
    if (!footage.empty() && footage.size() != input_cameras.size())
      throw OptionError("camera overlays: one footage per camera");
    if (!silhouettes_dir.empty()) silhouette_names_ = list_silhouette_frames(silhouettes_dir, cameras_);
    const long available = !footage.empty() ? footage.front().frames : static_cast<long>(silhouette_names_.size());
    for (const PoseRecord* r : records)
      if (r->frame < 0 || r->frame >= available)
        throw InputError(poses_name, "record of frame " + std::to_string(r->frame) + " but the footage has frames 0–" +
                                         std::to_string(available - 1));
    if (!silhouette_names_.empty() && !footage.empty() && static_cast<long>(silhouette_names_.size()) != available)
      throw InputError(silhouettes_dir, std::to_string(silhouette_names_.size()) +
                                            " silhouette frames but the footage has " + std::to_string(available));
    for (std::size_t c = 0; c < cameras_.size(); ++c) {
      int w = 0, h = 0;
      if (footage.empty()) {
        const Image first = read_png(silhouette_path(c, 0), 1);
        w = first.width;
        h = first.height;
      } else {
        w = footage[c].width;
        h = footage[c].height;
      }
      const std::string source = footage.empty() ? silhouettes_dir : footage[c].path;
      if (std::string warning = fit_camera_to_image(cameras_[c], w, h, source); !warning.empty())
        warnings_.push_back(std::move(warning));
    }
    for (const CameraFootage& f : footage) readers_.emplace_back(f);
  }

  const std::vector<Camera>& cameras() const { return cameras_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  bool has_silhouettes() const { return !silhouette_names_.empty(); }

  std::optional<Image> silhouette(std::size_t c, long frame) {
    if (silhouette_names_.empty()) return std::nullopt;
    Image mask = read_png(silhouette_path(c, static_cast<std::size_t>(frame)), 1);
    fit_camera_to_image(cameras_[c], mask.width, mask.height, mask.source);  // same size every frame
    return mask;
  }

  // Frames must be asked for in increasing order per camera (FootageReader).
  Image picture(std::size_t c, long frame, const std::optional<Image>& silhouette) {
    if (!footage_.empty()) return readers_[c].read(frame);
    Image grey(silhouette->width, silhouette->height, 3);
    for (std::size_t i = 0; i < silhouette->pixels.size(); ++i)
      grey.pixels[3 * i] = grey.pixels[3 * i + 1] = grey.pixels[3 * i + 2] = silhouette->pixels[i] >= 128 ? 150 : 60;
    return grey;
  }

 private:
  std::string silhouette_path(std::size_t c, std::size_t k) const {
    return (fs::path(silhouettes_dir_) / cameras_[c].name / silhouette_names_[k]).string();
  }

  std::vector<Camera> cameras_;
  const std::vector<CameraFootage>& footage_;
  std::string silhouettes_dir_;
  std::vector<std::string> silhouette_names_, warnings_;
  std::vector<FootageReader> readers_;
};

cv::Mat downscaled(const Image& image, int height) {
  cv::Mat out;
  const double f = static_cast<double>(height) / image.height;
  cv::resize(as_mat(const_cast<Image&>(image)), out,
             cv::Size(std::max(1, static_cast<int>(std::lround(image.width * f))), height), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace

OverlayReport render_camera_overlays(const Model& model, const std::vector<PoseRecord>& estimate,
                                     const std::string& poses_name, const std::vector<Camera>& input_cameras,
                                     const std::vector<CameraFootage>& footage, const std::string& silhouettes_dir,
                                     const RenderSelection& selection, const OverlayOptions& options,
                                     const std::string& out_dir, const ProgressCallback& progress) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError(why);
  if (estimate.empty()) throw InputError(poses_name, "no pose records");

  const std::vector<const PoseRecord*> order = in_frame_order(estimate);
  std::vector<const PoseRecord*> chosen;
  if (selection.frame) {
    for (auto* r : order)
      if (r->frame == *selection.frame) chosen.push_back(r);
    if (chosen.empty()) throw InputError(poses_name, "no record of frame " + std::to_string(*selection.frame));
  } else {
    const std::size_t step = selection.every > 0 ? static_cast<std::size_t>(selection.every) : 1;
    for (std::size_t k = 0; k < order.size(); k += step) chosen.push_back(order[k]);
  }

  OverlayReport report;
  OverlaySources sources(chosen, poses_name, input_cameras, footage, silhouettes_dir);
  const std::vector<Camera>& cameras = sources.cameras();
  report.warnings = sources.warnings();
  for (const Camera& camera : cameras) {
    report.cameras.push_back(camera.name);
    fs::create_directories(fs::path(out_dir) / camera.name);
  }

  std::vector<double> sum(cameras.size(), 0.0), least(cameras.size(), std::numeric_limits<double>::infinity());
  std::vector<std::size_t> counted(cameras.size(), 0);
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    const PoseRecord& record = *chosen[k];
    const Pose pose = pose_from_record(model, record, poses_name);
    std::vector<cv::Mat> tiles;
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      const std::optional<Image> silhouette = sources.silhouette(c, record.frame);
      const Image picture = sources.picture(c, record.frame, silhouette);
      double iou = std::numeric_limits<double>::quiet_NaN();
      const std::string caption = cameras[c].name + "  frame " + std::to_string(record.frame);
      const Image image = draw_overlay(model, pose, record.joints, cameras[c], picture,
                                       silhouette ? &*silhouette : nullptr, options, caption, &iou);
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06ld.png", record.frame);
      const std::string path = (fs::path(out_dir) / cameras[c].name / name).string();
      write_png(path, image);
      if (options.montage_height > 0) tiles.push_back(downscaled(image, options.montage_height));
      report.frames.push_back({record.frame, cameras[c].name, path, iou});
      if (std::isfinite(iou)) {
        sum[c] += iou;
        least[c] = std::min(least[c], iou);
        ++counted[c];
      }
    }
    if (!tiles.empty()) {
      cv::Mat row;
      cv::hconcat(tiles, row);
      Image montage(row.cols, row.rows, 3);
      row.copyTo(as_mat(montage));
      fs::create_directories(fs::path(out_dir) / "montage");
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06ld.png", record.frame);
      report.montages.push_back((fs::path(out_dir) / "montage" / name).string());
      write_png(report.montages.back(), montage);
    }
    if (progress) progress(k + 1, chosen.size());
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    report.mean_iou.push_back(counted[c] ? sum[c] / static_cast<double>(counted[c]) : nan);
    report.min_iou.push_back(counted[c] ? least[c] : nan);
  }
  if (sources.has_silhouettes()) {
    report.iou_table = (fs::path(out_dir) / "iou.csv").string();
    const std::string tmp = report.iou_table + ".tmp";
    {
      std::ofstream csv(tmp);
      csv << "frame,camera,iou\n";
      char line[256];
      for (const OverlayFrame& f : report.frames) {
        std::snprintf(line, sizeof line, "%ld,%s,%.4f\n", f.frame, f.camera.c_str(), f.iou);
        csv << line;
      }
      if (!csv) throw InputError(tmp, "write failed");
    }
    fs::rename(tmp, report.iou_table);
  }
  return report;
}

std::string CameraViewOptions::validate() const {
  if (every < 1) return "CameraViewOptions.every must be ≥ 1";
  if (height < 16 || height > 2160) return "CameraViewOptions.height must be in [16, 2160] pixels";
  if (jpeg_quality < 1 || jpeg_quality > 100) return "CameraViewOptions.jpeg_quality must be in [1, 100]";
  return overlay.validate();
}

CameraViews camera_views(const Model& model, const std::vector<PoseRecord>& estimate, const std::string& poses_name,
                         const std::vector<Camera>& input_cameras, const std::vector<CameraFootage>& footage,
                         const std::string& silhouettes_dir, const CameraViewOptions& options,
                         const ProgressCallback& progress) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError(why);
  if (estimate.empty()) throw InputError(poses_name, "no pose records");
  const std::vector<const PoseRecord*> order = in_frame_order(estimate);
  OverlaySources sources(order, poses_name, input_cameras, footage, silhouettes_dir);
  const std::vector<Camera>& cameras = sources.cameras();
  CameraViews views;
  views.warnings = sources.warnings();
  for (const Camera& camera : cameras) views.cameras.push_back(camera.name);
  views.iou.assign(cameras.size(), std::vector<double>(order.size(), std::numeric_limits<double>::quiet_NaN()));
  views.pictures.assign(cameras.size(), {});
  OverlayOptions overlay = options.overlay;
  overlay.caption = false;  // the page writes the camera, the frame and the IoU beside the picture
  overlay.montage_height = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const PoseRecord& record = *order[k];
    views.frames.push_back(record.frame);
    const bool pictured = k % static_cast<std::size_t>(options.every) == 0;
    if (pictured) views.picture_records.push_back(k);
    if (!pictured && !sources.has_silhouettes()) continue;
    const Pose pose = pose_from_record(model, record, poses_name);
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      const std::optional<Image> silhouette = sources.silhouette(c, record.frame);
      if (!pictured) {  // the IoU only, as draw_overlay computes it
        views.iou[c][k] = mask_iou(project_model_mask(model, pose, cameras[c], overlay.sigma), *silhouette);
        continue;
      }
      const Image picture = sources.picture(c, record.frame, silhouette);
      const Image image = draw_overlay(model, pose, record.joints, cameras[c], picture,
                                       silhouette ? &*silhouette : nullptr, overlay, "", &views.iou[c][k]);
      const cv::Mat small = downscaled(image, std::min(options.height, image.height));
      Image tile(small.cols, small.rows, 3);
      small.copyTo(as_mat(tile));
      views.pictures[c].push_back(report::encode_jpeg(tile, options.jpeg_quality));
      views.width.resize(cameras.size());
      views.width[c] = tile.width;
      views.height = tile.height;
    }
    if (progress) progress(k + 1, order.size());
  }
  return views;
}

}  // namespace kcgmm
