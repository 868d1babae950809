// Background subtraction in HSI with shadow suppression (silhouette.hpp).
#include "carve/morphology.hpp"
#include "io/file_util.hpp"

#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/error.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <numeric>

namespace kcgmm {

namespace fs = std::filesystem;
using detail::disk;

std::string SilhouetteOptions::validate() const {
  if (!(chroma_threshold > 0 && chroma_threshold <= 2)) return "SilhouetteOptions: chroma_threshold must be in (0, 2]";
  if (!(intensity_threshold > 0 && intensity_threshold <= 1))
    return "SilhouetteOptions: intensity_threshold must be in (0, 1]";
  if (!(shadow_min_ratio >= 0 && shadow_min_ratio <= shadow_max_ratio && shadow_max_ratio <= 1))
    return "SilhouetteOptions: need 0 <= shadow_min_ratio <= shadow_max_ratio <= 1";
  if (!(shadow_chroma >= 0 && shadow_chroma <= 2)) return "SilhouetteOptions: shadow_chroma must be in [0, 2]";
  if (!(dark_intensity >= 0 && dark_intensity < 1)) return "SilhouetteOptions: dark_intensity must be in [0, 1)";
  if (!(open_radius == kOpenAuto || (open_radius >= 0 && open_radius <= 50)))
    return "SilhouetteOptions: open_radius must be kOpenAuto or in [0, 50]";
  if (!(open_noise >= 0 && open_noise <= 510)) return "SilhouetteOptions: open_noise must be in [0, 510]";
  if (!(close_radius == kCloseAuto || (close_radius >= 0 && close_radius <= 50)))
    return "SilhouetteOptions: close_radius must be kCloseAuto or in [0, 50]";
  if (!(max_components >= 0)) return "SilhouetteOptions: max_components must be >= 0";
  if (!(min_component_fraction >= 0 && min_component_fraction <= 1))
    return "SilhouetteOptions: min_component_fraction must be in [0, 1]";
  if (!(min_component_area >= 0)) return "SilhouetteOptions: min_component_area must be >= 0";
  return {};
}

namespace {

// HSI of one RGB pixel: intensity in [0, 1] and the chroma vector
// S·(cos H, sin H), H = atan2(β, α). Branch-free, so that extract()'s loop over
// the pixels vectorises with it inlined: sum and α² + β² are whole numbers, so
// max(., 1) changes only a 0 (a black or grey pixel: α = β = 0, chroma 0 either
// way).
inline void hsi(float r, float g, float b, float& intensity, float& chroma_x, float& chroma_y) {
  const float sum = r + g + b;
  intensity = sum / (3.0f * 255.0f);
  const float saturation = 1.0f - 3.0f * std::min(r, std::min(g, b)) / std::max(sum, 1.0f);
  const float alpha = 2 * r - g - b, beta = std::sqrt(3.0f) * (g - b);
  const float norm = std::max(std::sqrt(alpha * alpha + beta * beta), 1.0f);
  chroma_x = saturation * alpha / norm;
  chroma_y = saturation * beta / norm;
}

void check_rgb(const Image& image, const char* what) {
  if (image.channels != 3 || image.width <= 0 || image.height <= 0 || image.pixels.size() != image.size() * 3)
    throw InputError(image.source, std::string(what) + " must be a non-empty RGB image");
}

// A box [x0, x1) × [y0, y1) of pixels (empty: x0 >= x1 or y0 >= y1).
struct Box {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  bool empty() const { return x0 >= x1 || y0 >= y1; }
};

// Grows `box` by the non-zero pixels of row `row` (of `width` bytes).
void include_row(Box& box, const std::uint8_t* p, int width, int row) {
  int first = 0;
  while (first < width && p[first] == 0) ++first;
  if (first == width) return;
  int last = width - 1;
  while (p[last] == 0) --last;
  box.x0 = std::min(box.x0, first);
  box.x1 = std::max(box.x1, last + 1);
  box.y0 = std::min(box.y0, row);
  box.y1 = std::max(box.y1, row + 1);
}

}  // namespace

BackgroundModel::BackgroundModel(const Image& background)
    : width_(background.width), height_(background.height), source_(background.source) {
  check_rgb(background, "background");
  plate_ = background.pixels;
  const std::size_t n = background.size();
  intensity_.resize(n);
  chroma_x_.resize(n);
  chroma_y_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* rgb = &background.pixels[3 * i];
    hsi(rgb[0], rgb[1], rgb[2], intensity_[i], chroma_x_[i], chroma_y_[i]);
  }
}

void BackgroundModel::check_frame(const Image& image) const {
  check_rgb(image, "image");
  if (image.width != width_ || image.height != height_)
    throw InputError(image.source, "image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                       " but its background " + source_ + " is " + std::to_string(width_) + "x" +
                                       std::to_string(height_));
}

int BackgroundModel::pixel_noise(const Image& image) const {
  check_frame(image);
  return noise_of(image);
}

int BackgroundModel::noise_of(const Image& image) const {
  // The change d = image − background per channel; the median of
  // |d(col) − d(col + 1)| over the pixel pairs (col, col + 1), col = 0, 4, 8,
  // …, of every 8th row. A neighbouring pair's difference cancels what the two
  // share — the subject's colour, a shadow, a change of exposure, noise
  // smoothed by a video codec — and keeps the noise that differs from pixel to
  // pixel, which is what breaks a mask up.
  std::array<std::size_t, 511> histogram{};
  std::size_t samples = 0;
  for (int row = 0; row < height_; row += 8) {
    const std::size_t offset = static_cast<std::size_t>(row) * static_cast<std::size_t>(width_);
    const std::uint8_t* now = image.pixels.data() + 3 * offset;
    const std::uint8_t* plate = plate_.data() + 3 * offset;
    for (int col = 0; col + 1 < width_; col += 4)
      for (int ch = 0; ch < 3; ++ch) {
        const int k = 3 * col + ch;
        const int change = (int(now[k]) - int(plate[k])) - (int(now[k + 3]) - int(plate[k + 3]));
        ++histogram[static_cast<std::size_t>(std::abs(change))];
        ++samples;
      }
  }
  std::size_t below = 0;
  for (std::size_t level = 0; level < histogram.size(); ++level) {
    below += histogram[level];
    if (2 * below >= samples) return static_cast<int>(level);
  }
  return 0;
}

Image BackgroundModel::extract(const Image& image, const SilhouetteOptions& options, SilhouetteReport* report) const {
  throw_if_invalid(options.validate());
  check_frame(image);
  SilhouetteReport local;
  SilhouetteReport& r = report ? *report : local;
  r = {};

  // The per-pixel test, written without branches so that the compiler
  // vectorises it.
  cv::Mat mask(height_, width_, CV_8UC1);
  const float chroma2 = static_cast<float>(options.chroma_threshold * options.chroma_threshold);
  const float shadow_chroma2 = static_cast<float>(options.shadow_chroma * options.shadow_chroma);
  const float intensity_threshold = static_cast<float>(options.intensity_threshold);
  const float dark = static_cast<float>(options.dark_intensity);
  const float min_ratio = static_cast<float>(options.shadow_min_ratio),
              max_ratio = static_cast<float>(options.shadow_max_ratio);
  const int width = width_;       // a local: the uint8_t stores below may alias any member
  Box box{width, 0, height_, 0};  // of the changed pixels
  for (int row = 0; row < height_; ++row) {
    std::uint8_t* __restrict out = mask.ptr<std::uint8_t>(row);
    const std::size_t offset = static_cast<std::size_t>(row) * width;
    const std::uint8_t* __restrict rgb = image.pixels.data() + 3 * offset;
    const float* __restrict bg_intensity = intensity_.data() + offset;
    const float* __restrict bg_x = chroma_x_.data() + offset;
    const float* __restrict bg_y = chroma_y_.data() + offset;
    unsigned shadows = 0, changed = 0;
    for (int col = 0; col < width; ++col) {
      float intensity, cx, cy;
      hsi(rgb[3 * col], rgb[3 * col + 1], rgb[3 * col + 2], intensity, cx, cy);
      const float ib = bg_intensity[col];
      const float dx = cx - bg_x[col], dy = cy - bg_y[col];
      // Hue and saturation of a near-black pixel are noise: no colour evidence.
      const float change2 = dx * dx + dy * dy;
      const float dc2 = std::min(intensity, ib) < dark ? 0.0f : change2;
      const bool shadow =
          (ib > 0) & (intensity >= min_ratio * ib) & (intensity <= max_ratio * ib) & (dc2 <= shadow_chroma2);
      const bool differs = (dc2 > chroma2) | (std::abs(intensity - ib) > intensity_threshold);
      const bool subject = differs & !shadow;
      shadows += shadow;
      changed += subject;
      out[col] = static_cast<std::uint8_t>(-static_cast<int>(subject));  // 255 or 0
    }
    r.shadow_pixels += shadows;
    r.changed_pixels += changed;
    if (changed) include_row(box, out, width, row);
  }

  // The cleanup works on the changed pixels' box, padded so that every
  // neighbourhood an operation reads around a pixel that can be subject lies
  // inside it: the result is the full image's (silhouette_test checks it),
  // for a fraction of the work (a body covers a few % of a frame).
  Image result(width_, height_, 1);
  result.source = image.source;
  if (box.empty()) return result;
  int open_radius = options.open_radius;
  if (open_radius == SilhouetteOptions::kOpenAuto) {
    r.pixel_noise = noise_of(image);
    open_radius = r.pixel_noise >= options.open_noise ? 1 : 0;
  }
  r.open_radius = open_radius;
  const auto padded = [&](int pad) {
    return Box{std::max(0, box.x0 - pad), std::min(width_, box.x1 + pad), std::max(0, box.y0 - pad),
               std::min(height_, box.y1 + pad)};
  };
  // The opening reads open_radius beyond the changed pixels and leaves
  // nothing outside them, so it runs once, on their box padded by that.
  const Box inner = padded(open_radius + 1);
  cv::Mat opened = mask(cv::Range(inner.y0, inner.y1), cv::Range(inner.x0, inner.x1)).clone();
  if (open_radius > 0) cv::morphologyEx(opened, opened, cv::MORPH_OPEN, disk(open_radius));
  int close_radius = options.close_radius;
  if (close_radius == SilhouetteOptions::kCloseAuto) {
    // The subject's pixels before the closing: what the opening left of the changed ones.
    const double subject = open_radius > 0 ? cv::countNonZero(opened) : static_cast<double>(r.changed_pixels);
    close_radius =
        static_cast<int>(std::min(50L, std::lround(std::sqrt(subject) / SilhouetteOptions::kCloseAutoScale)));
  }
  r.close_radius = close_radius;
  // The closing reads and writes farther out: the opened box within a larger one.
  box = padded(open_radius + 2 * close_radius + 2);
  cv::Mat roi = cv::Mat::zeros(box.y1 - box.y0, box.x1 - box.x0, CV_8UC1);
  opened.copyTo(roi(cv::Rect(inner.x0 - box.x0, inner.y0 - box.y0, inner.x1 - inner.x0, inner.y1 - inner.y0)));
  if (close_radius > 0) cv::morphologyEx(roi, roi, cv::MORPH_CLOSE, disk(close_radius));

  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(roi, labels, stats, centroids, 8, CV_32S);
  r.components_found = count - 1;
  std::vector<int> order(static_cast<std::size_t>(std::max(0, count - 1)));
  std::iota(order.begin(), order.end(), 1);
  auto area = [&](int label) { return stats.at<int>(label, cv::CC_STAT_AREA); };
  // Largest first; equal areas by label so the result never depends on the sort.
  std::sort(order.begin(), order.end(), [&](int a, int b) { return area(a) != area(b) ? area(a) > area(b) : a < b; });
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(count), 0);
  if (!order.empty()) {
    const double largest = area(order.front());
    for (std::size_t k = 0; k < order.size(); ++k) {
      if (options.max_components > 0 && static_cast<int>(k) >= options.max_components) break;
      const int a = area(order[k]);
      if (a < options.min_component_area || a < options.min_component_fraction * largest) break;
      keep[order[k]] = 1;
      ++r.components_kept;
    }
  }

  for (int row = box.y0; row < box.y1; ++row) {
    const int* label = labels.ptr<int>(row - box.y0);
    std::uint8_t* out = result.pixels.data() + static_cast<std::size_t>(row) * width_ + box.x0;
    for (int col = 0; col < box.x1 - box.x0; ++col) {
      if (keep[label[col]]) {
        out[col] = 255;
        ++r.subject_pixels;
      }
    }
  }
  return result;
}

Image extract_silhouette(const Image& image, const Image& background, const SilhouetteOptions& options,
                         SilhouetteReport* report) {
  return BackgroundModel(background).extract(image, options, report);
}

std::vector<Image> read_backgrounds(const std::string& background_dir, const std::vector<CameraFootage>& footage) {
  std::error_code error;
  if (!fs::is_directory(background_dir, error))
    throw InputError(background_dir, "not a directory (expected <camera>.png)");
  std::vector<Image> backgrounds;
  for (const CameraFootage& f : footage) {
    // <camera>.png, or the footage's own file name (<file>.png beside <file>.mp4).
    fs::path path = fs::path(background_dir) / (f.camera + ".png");
    const fs::path by_file = fs::path(background_dir) / (fs::path(f.path).stem().string() + ".png");
    if (!fs::is_regular_file(path, error) && fs::is_regular_file(by_file, error)) path = by_file;
    if (!fs::is_regular_file(path, error))
      throw InputError(path.string(), "missing background image for camera " + f.camera);
    backgrounds.push_back(read_png(path.string(), 3));
    if (backgrounds.back().width != f.width || backgrounds.back().height != f.height)
      throw InputError(path.string(), "background is " + std::to_string(backgrounds.back().width) + "x" +
                                          std::to_string(backgrounds.back().height) + " but camera " + f.camera +
                                          "'s frames (" + f.path + ") are " + std::to_string(f.width) + "x" +
                                          std::to_string(f.height));
  }
  return backgrounds;
}

SilhouetteSequenceReport extract_silhouettes(const std::vector<CameraFootage>& footage,
                                             const std::vector<Image>& backgrounds, const std::string& out_dir,
                                             const SilhouetteOptions& options, const ProgressCallback& progress) {
  throw_if_invalid(options.validate());
  const auto start = std::chrono::steady_clock::now();
  if (footage.size() != backgrounds.size()) throw OptionError("extract_silhouettes: one background per camera");
  SilhouetteSequenceReport report;
  std::vector<BackgroundModel> models;
  // Jobs: a video is decoded in order by one thread; PNG frames are independent.
  struct Job {
    std::size_t camera;
    long first, last;
  };
  std::vector<Job> jobs;
  std::size_t total = 0;
  std::error_code error;
  for (std::size_t c = 0; c < footage.size(); ++c) {
    report.cameras.push_back(footage[c].camera);
    models.emplace_back(backgrounds[c]);
    const fs::path out_folder = fs::path(out_dir) / footage[c].camera;
    fs::create_directories(out_folder, error);
    if (error) throw InputError(out_folder.string(), "cannot create output folder: " + error.message());
    if (footage[c].video) jobs.push_back({c, 0, footage[c].frames});
    else
      for (long k = 0; k < footage[c].frames; ++k) jobs.push_back({c, k, k + 1});
    total += static_cast<std::size_t>(footage[c].frames);
  }

  // In parallel over jobs (OpenMP), errors rethrown in order after the loop,
  // progress under a lock.
  std::vector<double> fractions(jobs.size(), 0.0);
  std::vector<std::size_t> opened(jobs.size(), 0);
  std::vector<int> close_min(jobs.size(), std::numeric_limits<int>::max()), close_max(jobs.size(), 0);
  std::vector<std::exception_ptr> errors(jobs.size());
  std::atomic<bool> failed{false};
  std::size_t done = 0;
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    if (failed.load()) continue;
    try {
      const Job& job = jobs[j];
      const CameraFootage& f = footage[job.camera];
      FootageReader reader(f);
      for (long k = job.first; k < job.last && !failed.load(); ++k) {
        const Image image = reader.read(k);
        SilhouetteReport frame_report;
        const Image mask = models[job.camera].extract(image, options, &frame_report);
        write_png((fs::path(out_dir) / f.camera / f.frame_name(k)).string(), mask);
        fractions[j] += static_cast<double>(frame_report.subject_pixels) / static_cast<double>(mask.size());
        opened[j] += frame_report.opened_as_noisy();
        close_min[j] = std::min(close_min[j], frame_report.close_radius);
        close_max[j] = std::max(close_max[j], frame_report.close_radius);
#pragma omp critical(kcgmm_silhouette_progress)
        {
          ++done;
          if (progress) progress(done, total);
        }
      }
    } catch (...) {
      errors[j] = std::current_exception();
      failed.store(true);
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  report.frames = total;
  double subject_fraction = 0;
  for (double fraction : fractions) subject_fraction += fraction;
  report.mean_subject_fraction = report.frames ? subject_fraction / static_cast<double>(report.frames) : 0.0;
  for (std::size_t n : opened) report.opened += n;
  if (report.frames) {
    report.close_min = *std::min_element(close_min.begin(), close_min.end());
    report.close_max = *std::max_element(close_max.begin(), close_max.end());
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

SilhouetteSequenceReport extract_silhouettes(const std::string& images_dir, const std::string& background_dir,
                                             const std::string& out_dir, const SilhouetteOptions& options,
                                             const ProgressCallback& progress, const FootageOptions& footage_options,
                                             const std::vector<std::string>& cameras) {
  throw_if_invalid(options.validate());
  const std::vector<CameraFootage> footage = find_footage(images_dir, cameras, footage_options);
  return extract_silhouettes(footage, read_backgrounds(background_dir, footage), out_dir, options, progress);
}

}  // namespace kcgmm
