// Colour-model silhouettes seeded by what moves (colour_segmentation.hpp).
#include "carve/morphology.hpp"
#include "carve/per_camera.hpp"

#include <kcgmm/carve/colour_segmentation.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>

namespace kcgmm {

using detail::as_mat;
using detail::disk;

namespace {

namespace fs = std::filesystem;

constexpr int kBins = 32;        // per L*a*b* channel: 8 levels a bin
constexpr int kRegionScale = 4;  // the region is drawn at a quarter of the image's size
constexpr std::size_t kMinSamples = 200;

// Where a (non-empty) seed hull stands: the median (x, y) and the top.
struct Footprint {
  double x = 0, y = 0, top = 0;
};

Footprint footprint(const PointSet& hull) {
  Footprint f;
  std::vector<float> x = hull.x, y = hull.y;
  const auto mid = x.size() / 2;
  std::nth_element(x.begin(), x.begin() + static_cast<long>(mid), x.end());
  std::nth_element(y.begin(), y.begin() + static_cast<long>(mid), y.end());
  f.x = x[mid], f.y = y[mid];
  f.top = *std::max_element(hull.z.begin(), hull.z.end());
  return f;
}

// A colour histogram over L*a*b* bins (Jones & Rehg's skin model is one: with
// every pixel of the frames to count, a histogram beats a mixture).
struct Histogram {
  std::vector<double> count = std::vector<double>(kBins * kBins * kBins, 0.0);
  std::size_t pixels = 0;

  void add(const cv::Mat& lab, const cv::Mat& where) {
    for (int row = 0; row < lab.rows; ++row) {
      const auto* w = where.ptr<std::uint8_t>(row);
      const auto* p = lab.ptr<cv::Vec3b>(row);
      for (int col = 0; col < lab.cols; ++col)
        if (w[col]) count[bin(p[col])] += 1, ++pixels;
    }
  }
  static std::size_t bin(const cv::Vec3b& p) {
    return (static_cast<std::size_t>(p[0] >> 3) * kBins + (p[1] >> 3)) * kBins + (p[2] >> 3);
  }
  // Each count spread over its neighbours by [1 2 1]/4 along every axis, so
  // that a colour seen a little lighter or darker counts too.
  void smooth() {
    std::vector<double> out(count.size());
    const std::size_t stride[3] = {kBins * kBins, kBins, 1};
    for (int axis = 0; axis < 3; ++axis) {
      for (std::size_t i = 0; i < count.size(); ++i) {
        const int at = static_cast<int>(i / stride[axis]) % kBins;
        double v = 2 * count[i], w = 2;
        if (at > 0) v += count[i - stride[axis]], w += 1;
        if (at + 1 < kBins) v += count[i + stride[axis]], w += 1;
        out[i] = v / w;
      }
      count.swap(out);
    }
  }
  // The density mixed with 1 % of a uniform one: a colour neither class has
  // shown gets the ratio 0, whatever the classes' sizes.
  double log_density(std::size_t i) const {
    constexpr double kUniform = 0.01;
    const double bins = static_cast<double>(count.size());
    return std::log((1 - kUniform) * count[i] / std::max<double>(1.0, static_cast<double>(pixels)) + kUniform / bins);
  }
};

// The table of "subject" over L*a*b* bins from the two histograms.
std::vector<std::uint8_t> ratio_table(Histogram subject, Histogram room, double min_log_ratio) {
  subject.smooth();
  room.smooth();
  std::vector<std::uint8_t> table(subject.count.size());
  for (std::size_t i = 0; i < table.size(); ++i)
    table[i] = subject.log_density(i) - room.log_density(i) >= min_log_ratio ? 255 : 0;
  return table;
}

cv::Mat lab_of(const Image& frame) {
  cv::Mat lab;
  cv::cvtColor(as_mat(frame), lab, cv::COLOR_RGB2Lab);
  return lab;
}

}  // namespace

std::string ColourSegmentationOptions::validate() const {
  if (!(radius > 0 && radius <= 2)) return "radius must be in (0, 2] m";
  if (!(depth > 0 && depth <= 4)) return "depth must be in (0, 4] m";
  if (!(headroom >= 0 && headroom <= 1)) return "headroom must be in [0, 1] m";
  if (!(hull_margin >= 0 && hull_margin <= 1)) return "hull_margin must be in [0, 1] m";
  if (sample_frames < 1 || sample_frames > 1000) return "sample_frames must be in [1, 1000]";
  if (erode_px < 0 || erode_px > 100) return "erode_px must be in [0, 100]";
  if (!(background_margin >= 0 && background_margin <= 0.5)) return "background_margin must be in [0, 0.5]";
  if (!std::isfinite(min_log_ratio)) return "min_log_ratio must be finite";
  return "";
}

namespace {

constexpr double kNear = 0.05;  // m in front of the camera

// The hull's voxels seen from the camera at the region's scale, each grown to a
// disc of `margin` metres (at the voxels' median depth).
cv::Mat draw_voxels(const Camera& camera, const PointSet& hull, double margin, int w, int h) {
  cv::Mat voxels(h, w, CV_8UC1, cv::Scalar(0));
  std::vector<double> radii;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec3 p(hull.x[i], hull.y[i], hull.z[i]);
    const double depth = camera.to_camera(p).z();
    if (depth < kNear) continue;
    const Vec2 uv = camera.project(p) / kRegionScale;
    const int col = static_cast<int>(std::lround(uv.x())), row = static_cast<int>(std::lround(uv.y()));
    if (col < 0 || row < 0 || col >= w || row >= h) continue;
    voxels.at<std::uint8_t>(row, col) = 255;
    if (i % 16 == 0) radii.push_back(camera.fx() * margin / depth / kRegionScale);
  }
  if (!radii.empty() && margin > 0) {
    std::nth_element(radii.begin(), radii.begin() + static_cast<long>(radii.size() / 2), radii.end());
    const int r = std::clamp(static_cast<int>(std::lround(radii[radii.size() / 2])), 0, std::max(w, h));
    if (r > 0) cv::dilate(voxels, voxels, disk(r));
  }
  return voxels;
}

Image full_size(const Camera& camera, const cv::Mat& small) {
  Image image(camera.width, camera.height, 1);
  cv::Mat full;
  cv::resize(small, full, cv::Size(camera.width, camera.height), 0, 0, cv::INTER_NEAREST);
  full.copyTo(as_mat(image));
  return image;
}

// Where the hull's voxels themselves are seen: the pixels the carve found
// consistent in every view (the seed masks' pixels outside it are one view's
// mistakes, such as the ghost of a median that holds the subject).
Image hull_silhouette(const Camera& camera, const PointSet& hull) {
  const int w = std::max(1, camera.width / kRegionScale), h = std::max(1, camera.height / kRegionScale);
  const double voxel = hull.voxel_size > 0 ? hull.voxel_size : 0.02;
  return full_size(camera, draw_voxels(camera, hull, 0.75 * voxel, w, h));
}

}  // namespace

Image colour_region(const Camera& camera, const PointSet& hull, const ColourSegmentationOptions& options) {
  const int w = std::max(1, camera.width / kRegionScale), h = std::max(1, camera.height / kRegionScale);
  cv::Mat small(h, w, CV_8UC1, cv::Scalar(0));
  if (hull.empty()) return full_size(camera, small);
  const Footprint f = footprint(hull);
  std::vector<cv::Point> polygon;
  constexpr int kAround = 24, kUp = 12;
  for (int i = 0; i < kAround; ++i) {
    const double angle = 2 * M_PI * i / kAround;
    for (int j = 0; j < kUp; ++j) {
      const double z = f.top + options.headroom - (options.depth + options.headroom) * j / (kUp - 1);
      const Vec3 p(f.x + options.radius * std::cos(angle), f.y + options.radius * std::sin(angle), z);
      if (camera.to_camera(p).z() < kNear) continue;
      const Vec2 uv = camera.project(p) / kRegionScale;
      if (!uv.allFinite() || std::abs(uv.x()) > 1e6 || std::abs(uv.y()) > 1e6) continue;
      polygon.emplace_back(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
    }
  }
  if (polygon.size() >= 3) {
    std::vector<cv::Point> hull2d;
    cv::convexHull(polygon, hull2d);
    cv::fillConvexPoly(small, hull2d, cv::Scalar(255));
  }
  small |= draw_voxels(camera, hull, options.hull_margin, w, h);
  return full_size(camera, small);
}

ColourSegmentationReport colour_silhouettes(const std::vector<Camera>& input_cameras,
                                            const std::vector<CameraFootage>& footage, const std::string& seed_masks,
                                            const std::string& seed_hulls, const std::string& out_dir,
                                            const ColourSegmentationOptions& options,
                                            const ProgressCallback& progress) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("ColourSegmentationOptions: " + why);
  if (footage.size() != input_cameras.size() || footage.empty())
    throw OptionError("colour_silhouettes: one footage per camera");
  const long frames = footage.front().frames;
  const std::unique_ptr<FrameSource> hulls = open_frames(seed_hulls);
  if (static_cast<long>(hulls->size()) != frames)
    throw InputError(seed_hulls, "holds " + std::to_string(hulls->size()) + " frames but the footage has " +
                                     std::to_string(frames) + ": the hulls must be carved from the seed masks");
  // Each frame's hull, or the nearest frame's that holds one (an empty hull
  // gives no region to look in).
  std::vector<long> holding;
  for (long k = 0; k < frames; ++k)
    if (!hulls->load(static_cast<std::size_t>(k)).empty()) holding.push_back(k);
  if (holding.empty())
    throw InputError(seed_hulls,
                     "no frame's hull holds a voxel: nothing of the subject moved against the median "
                     "(or the seed masks are empty in some view)");
  std::vector<long> hull_of(static_cast<std::size_t>(frames));
  for (long k = 0; k < frames; ++k) {
    const auto next = std::lower_bound(holding.begin(), holding.end(), k);
    if (next == holding.end()) hull_of[static_cast<std::size_t>(k)] = holding.back();
    else if (next == holding.begin() || *next - k < k - *std::prev(next)) hull_of[static_cast<std::size_t>(k)] = *next;
    else hull_of[static_cast<std::size_t>(k)] = *std::prev(next);
  }

  const std::vector<Camera> cameras = detail::cameras_for_footage(input_cameras, footage, out_dir);
  ColourSegmentationReport report;
  report.frames = static_cast<std::size_t>(frames);
  report.subject_samples.assign(cameras.size(), 0);
  report.room_samples.assign(cameras.size(), 0);
  report.subject_fraction.assign(cameras.size(), 0.0);
  for (const auto& c : cameras) report.cameras.push_back(c.name);

  std::vector<long> sampled;
  const int m = static_cast<int>(std::min<long>(options.sample_frames, frames));
  for (int i = 0; i < m; ++i) {
    const long k = m == 1 ? 0 : std::lround(static_cast<double>(i) * static_cast<double>(frames - 1) / (m - 1));
    if (sampled.empty() || sampled.back() != k) sampled.push_back(k);
  }
  auto seed_mask = [&](std::size_t c, long k, const Image& frame) {
    Image mask = read_png((fs::path(seed_masks) / cameras[c].name / footage[c].frame_name(k)).string(), 1);
    if (mask.width != frame.width || mask.height != frame.height)
      throw InputError(mask.source, "seed mask differs in size from the frame of camera " + cameras[c].name);
    return mask;
  };
  // Each camera's thread reads the hulls through its own source.
  auto hull_at = [&](const FrameSource& source, long k) {
    return source.load(static_cast<std::size_t>(hull_of[static_cast<std::size_t>(k)]));
  };

  std::atomic<std::size_t> done{0};
  const std::size_t total = cameras.size() * static_cast<std::size_t>(frames);
  detail::for_each_camera(cameras.size(), [&](std::size_t c, const std::atomic<bool>& failed) {
    const std::unique_ptr<FrameSource> own_hulls = open_frames(seed_hulls);
    // 1. The two histograms from the sampled frames.
    Histogram subject, room;
    {
      FootageReader reader(footage[c]);
      for (long k : sampled) {
        if (failed.load()) break;
        const Image frame = reader.read(k);
        const Image mask = seed_mask(c, k, frame);
        const PointSet hull = hull_at(*own_hulls, k);
        const cv::Mat region = as_mat(colour_region(cameras[c], hull, options)) > 0;
        const cv::Mat seen = as_mat(hull_silhouette(cameras[c], hull)) > 0;
        const cv::Mat lab = lab_of(frame);
        cv::Mat inner;
        cv::erode(as_mat(mask) >= 128, inner, disk(options.erode_px));
        subject.add(lab, inner & seen);
        cv::Mat grown;
        const int margin = static_cast<int>(std::lround(options.background_margin * frame.height));
        cv::dilate(region, grown, disk(margin));
        room.add(lab, grown == 0);
      }
    }
    if (failed.load()) return;
    report.subject_samples[c] = subject.pixels;
    report.room_samples[c] = room.pixels;
    if (subject.pixels < kMinSamples)
      throw InputError(seed_masks, "camera " + cameras[c].name + ": only " + std::to_string(subject.pixels) +
                                       " pixels of the seed masks lie in the subject's region: too few to learn "
                                       "the subject's colours (nothing of the subject moved in this view)");
    if (room.pixels < kMinSamples)
      throw InputError(footage[c].path, "camera " + cameras[c].name + ": only " + std::to_string(room.pixels) +
                                            " pixels lie outside the subject's region: too few to learn the "
                                            "room's colours (the subject fills the view)");
    const std::vector<std::uint8_t> table = ratio_table(subject, room, options.min_log_ratio);
    // 2. Every frame classified. The frames, masks and hulls are read again:
    // the table needs every sampled frame first, and keeping them would make
    // memory grow with the footage.
    FootageReader reader(footage[c]);
    double fraction = 0;
    for (long k = 0; k < frames && !failed.load(); ++k) {
      const Image frame = reader.read(k);
      const Image seed = seed_mask(c, k, frame);
      const PointSet hull = hull_at(*own_hulls, k);
      const Image region_image = colour_region(cameras[c], hull, options);
      const cv::Mat region = as_mat(region_image);
      const Image seen_image = hull_silhouette(cameras[c], hull);
      const cv::Mat lab = lab_of(frame);
      Image out(frame.width, frame.height, 1);
      out.source = frame.source;
      cv::Mat mask = as_mat(out);
      for (int row = 0; row < lab.rows; ++row) {
        const auto* p = lab.ptr<cv::Vec3b>(row);
        const auto* r = region.ptr<std::uint8_t>(row);
        const auto* s = as_mat(seed).ptr<std::uint8_t>(row);
        const auto* v = as_mat(seen_image).ptr<std::uint8_t>(row);
        auto* o = mask.ptr<std::uint8_t>(row);
        for (int col = 0; col < lab.cols; ++col) {
          if (!r[col]) continue;
          o[col] = (table[Histogram::bin(p[col])] || (s[col] >= 128 && v[col])) ? 255 : 0;
        }
      }
      cv::morphologyEx(mask, mask, cv::MORPH_OPEN, disk(1));
      const int inside = cv::countNonZero(region);
      if (inside > 0) fraction += static_cast<double>(cv::countNonZero(mask)) / inside;
      write_png((fs::path(out_dir) / cameras[c].name / footage[c].frame_name(k)).string(), out, true);
      const std::size_t now = ++done;
#pragma omp critical(kcgmm_colour_progress)
      if (progress) progress(now, total);
    }
    report.subject_fraction[c] = fraction / static_cast<double>(frames);  // frames > 0: a hull holds a voxel
  });
  return report;
}

}  // namespace kcgmm
