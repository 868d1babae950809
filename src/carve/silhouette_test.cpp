// Silhouette extraction on a synthetic scene with a cast shadow; PNG files;
// the directory layout of `kcgmm silhouettes`.
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/error.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <tuple>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

std::uint8_t clamp8(double v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

struct Scene {
  Image background, frame, truth, shadow;  // truth/shadow: 1-channel 0/255
};

// A textured room (a colour gradient with a faint checker), a figure in three
// colours (shirt, trousers, skin), its shadow on the floor (the background
// darkened by 0.55: same hue and saturation), camera noise (σ = 2 levels) on
// both images, and a few hundred hot pixels.
Scene make_scene(unsigned seed) {
  const int w = 320, h = 240;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 2);
  Scene s{Image(w, h, 3), Image(w, h, 3), Image(w, h, 1), Image(w, h, 1)};
  auto room = [&](int col, int row, int ch) {
    const double checker = ((col / 16 + row / 16) % 2) ? 8 : -8;
    const double base[3] = {90 + 60.0 * col / w, 120 + 40.0 * row / h, 100 + 30.0 * (w - col) / w};
    return base[ch] + checker;
  };
  auto in_ellipse = [](double x, double y, double cx, double cy, double ax, double ay) {
    return std::pow((x - cx) / ax, 2) + std::pow((y - cy) / ay, 2) <= 1;
  };
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      const bool head = in_ellipse(col, row, 160, 45, 14, 17);
      const bool torso = in_ellipse(col, row, 160, 105, 30, 45);
      const bool arm = (col >= 118 && col <= 130 && row >= 75 && row <= 150) ||
                       (col >= 190 && col <= 202 && row >= 75 && row <= 150);
      const bool legs = ((col >= 138 && col <= 156) || (col >= 164 && col <= 182)) && row >= 140 && row <= 215;
      const bool subject = head || torso || arm || legs;
      const bool shadow = !subject && in_ellipse(col, row, 215, 222, 60, 13);
      for (int ch = 0; ch < 3; ++ch) {
        const double bg = room(col, row, ch);
        s.background.at(col, row, ch) = clamp8(bg + noise(rng));
        double v = bg;
        static constexpr double skin[3] = {220, 170, 140}, shirt[3] = {200, 40, 40}, trousers[3] = {30, 40, 120};
        if (head) v = skin[ch];
        else if (torso || arm) v = shirt[ch];
        else if (legs) v = trousers[ch];
        else if (shadow) v = 0.55 * bg;
        s.frame.at(col, row, ch) = clamp8(v + noise(rng));
      }
      s.truth.at(col, row) = subject ? 255 : 0;
      s.shadow.at(col, row) = shadow ? 255 : 0;
    }
  std::uniform_int_distribution<int> x(0, w - 1), y(0, h - 1);
  for (int hot = 0; hot < 300; ++hot) {
    const int col = x(rng), row = y(rng);
    if (s.truth.at(col, row)) continue;
    for (int ch = 0; ch < 3; ++ch) s.frame.at(col, row, ch) = ch == 1 ? 255 : 0;
  }
  s.background.source = "background.png";
  s.frame.source = "frame.png";
  return s;
}

double iou(const Image& a, const Image& b) {
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    both += a.pixels[i] && b.pixels[i];
    either += a.pixels[i] || b.pixels[i];
  }
  return either ? static_cast<double>(both) / either : 1.0;
}

std::size_t overlap(const Image& a, const Image& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) n += a.pixels[i] && b.pixels[i];
  return n;
}

std::size_t area(const Image& a) {
  return static_cast<std::size_t>(std::count_if(a.pixels.begin(), a.pixels.end(), [](auto v) { return v != 0; }));
}

TEST(Silhouette, ShadowIsRejectedAndSubjectKept) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Scene scene = make_scene(seed);
    SilhouetteReport report;
    const Image mask = extract_silhouette(scene.frame, scene.background, SilhouetteOptions{}, &report);
    const double score = iou(mask, scene.truth);
    const double shadow_kept = static_cast<double>(overlap(mask, scene.shadow)) / area(scene.shadow);
    std::printf("seed %u: IoU %.4f, shadow pixels kept %.4f, shadow classified %zu of %zu, components %d/%d\n", seed,
                score, shadow_kept, report.shadow_pixels, area(scene.shadow), report.components_kept,
                report.components_found);
    EXPECT_GT(score, 0.95);
    EXPECT_LT(shadow_kept, 0.01);
    EXPECT_EQ(report.subject_pixels, area(mask));
    // Only 0 and 255.
    for (auto v : mask.pixels) ASSERT_TRUE(v == 0 || v == 255);
  }
}

TEST(Silhouette, WithoutShadowSuppressionTheShadowWouldBeSubject) {
  // The scene's shadow is strong enough to matter: with the shadow band shut
  // (only I = I_b counts as shadow) most of it becomes subject.
  const Scene scene = make_scene(1);
  SilhouetteOptions options;
  options.shadow_min_ratio = options.shadow_max_ratio = 1.0;
  const Image mask = extract_silhouette(scene.frame, scene.background, options);
  EXPECT_GT(static_cast<double>(overlap(mask, scene.shadow)) / area(scene.shadow), 0.8);
}

TEST(Silhouette, NearBlackPixelsGiveNoColourEvidence) {
  // A dark, tinted background and a frame that is black there (sensor floor)
  // except for a bright square: only the square is subject, though black and
  // the background differ in saturation by 0.33.
  Image background(120, 90, 3), frame(120, 90, 3);
  for (int row = 0; row < 90; ++row)
    for (int col = 0; col < 120; ++col) {
      const std::uint8_t tint[3] = {20, 30, 40};
      for (int ch = 0; ch < 3; ++ch) {
        background.at(col, row, ch) = tint[ch];
        frame.at(col, row, ch) = (col >= 40 && col < 80 && row >= 30 && row < 60) ? 200 : (col % 2 ? 0 : 5);
      }
    }
  SilhouetteOptions options;
  Image mask = extract_silhouette(frame, background, options);
  std::size_t outside = 0;
  for (int row = 0; row < 90; ++row)
    for (int col = 0; col < 120; ++col)
      outside += mask.at(col, row) && !(col >= 40 && col < 80 && row >= 30 && row < 60);
  EXPECT_EQ(outside, 0u);
  EXPECT_GE(area(mask), 40u * 30u - 4);  // the opening's disk rounds the 4 corners
  options.dark_intensity = 0;            // chroma of black pixels compared: all subject
  mask = extract_silhouette(frame, background, options);
  EXPECT_GT(area(mask), 120u * 90u / 2);
}

TEST(Silhouette, KeepsOnlyTheLargestComponents) {
  Scene scene = make_scene(4);
  // A second, small object (a 12×12 red square) far from the figure.
  for (int row = 10; row < 22; ++row)
    for (int col = 10; col < 22; ++col)
      for (int ch = 0; ch < 3; ++ch) scene.frame.at(col, row, ch) = ch == 0 ? 230 : 20;
  SilhouetteOptions options;
  SilhouetteReport report;
  Image mask = extract_silhouette(scene.frame, scene.background, options, &report);
  EXPECT_EQ(mask.at(15, 15), 0);  // 144 px < 10 % of the figure
  EXPECT_GT(iou(mask, scene.truth), 0.95);
  options.min_component_fraction = 0;
  mask = extract_silhouette(scene.frame, scene.background, options);
  EXPECT_EQ(mask.at(15, 15), 255);
}

TEST(Silhouette, DefaultCleanupKeepsALimbTwoPixelsWide) {
  // A body seen small (the synthetic rig's 656x490 cameras: about 100 px tall)
  // has forearms and hands 2-3 px wide. A 30x40 torso with a 2 px wide arm
  // 25 px long, in camera noise: the default cleanup keeps the arm; an opening
  // of radius 1 (the default until 2026-12-24) erases it.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 2);
  Image background(120, 90, 3), frame(120, 90, 3), arm(120, 90, 1);
  for (int row = 0; row < 90; ++row)
    for (int col = 0; col < 120; ++col) {
      const bool torso = col >= 30 && col < 60 && row >= 20 && row < 60;
      const bool is_arm = col >= 60 && col < 85 && row >= 30 && row < 32;
      arm.at(col, row) = is_arm ? 255 : 0;
      for (int ch = 0; ch < 3; ++ch) {
        background.at(col, row, ch) = clamp8(128 + noise(rng));
        frame.at(col, row, ch) = clamp8((torso || is_arm ? (ch == 0 ? 200 : 40) : 128) + noise(rng));
      }
    }
  SilhouetteOptions options;
  SilhouetteReport report;
  Image mask = extract_silhouette(frame, background, options, &report);
  EXPECT_EQ(report.open_radius, 0);
  EXPECT_GE(overlap(mask, arm), area(arm) * 9 / 10);
  EXPECT_LE(area(mask), 30u * 40u + area(arm) + 20);  // and not much else
  options.open_radius = 1;
  mask = extract_silhouette(frame, background, options);
  EXPECT_LT(overlap(mask, arm), area(arm) / 10);
}

TEST(Silhouette, PixelNoiseIsTheNoiseThatDiffersFromPixelToPixel) {
  const Scene scene = make_scene(4);
  const BackgroundModel plate(scene.background);
  EXPECT_EQ(plate.pixel_noise(scene.background), 0);
  // make_scene's noise, σ = 2 on both images: a neighbouring pair's
  // difference of changes has σ = 4, median |.| 0.674·4 = 2.7.
  EXPECT_GE(plate.pixel_noise(scene.frame), 2);
  EXPECT_LE(plate.pixel_noise(scene.frame), 3);
  // Independent noise uniform in ±10 on the frame: the triangular difference of
  // two has median |.| 20(1 − 1/√2) = 5.9.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> uniform(-10, 10);
  Image noisy = scene.background;
  for (auto& v : noisy.pixels) v = clamp8(v + uniform(rng));
  EXPECT_GE(plate.pixel_noise(noisy), 5);
  EXPECT_LE(plate.pixel_noise(noisy), 7);
  // A change shared by neighbours — the exposure 30 levels up, a smooth
  // gradient — is not noise.
  Image brighter = scene.background;
  for (int row = 0; row < brighter.height; ++row)
    for (int col = 0; col < brighter.width; ++col)
      for (int ch = 0; ch < 3; ++ch)
        brighter.at(col, row, ch) = clamp8(scene.background.at(col, row, ch) + 30 + col / 40);
  EXPECT_EQ(plate.pixel_noise(brighter), 0);
}

TEST(Silhouette, ANoisyImageIsOpened) {
  // make_scene's figure in noise uniform in ±10 grey levels, with hot pixels two
  // pixels outside the arms' and legs' edges: speckle beside the body, which
  // the closing merges in, so that the component filter cannot drop it. The
  // default opens this image, the speckle is gone, and the mask is nearer the
  // truth than without the opening.
  Scene scene = make_scene(1);
  std::mt19937 rng(12);
  std::uniform_int_distribution<int> uniform(-10, 10);
  for (auto& v : scene.frame.pixels) v = clamp8(v + uniform(rng));
  Image planted(scene.truth.width, scene.truth.height, 1);
  std::size_t touching = 0;
  // Beside the straight outer edges of the arms (columns 118..130, 190..202,
  // rows 75..150) and legs (138..156, 164..182, rows 140..215), every third row.
  for (const auto& [col, first, last] :
       {std::tuple{116, 75, 150}, std::tuple{204, 75, 150}, std::tuple{136, 152, 215}, std::tuple{184, 152, 215}})
    for (int row = first; row <= last; row += 3) {
      for (int ch = 0; ch < 3; ++ch) scene.frame.at(col, row, ch) = ch == 1 ? 255 : 0;
      planted.at(col, row) = 255;
      ++touching;
    }
  SilhouetteOptions options;
  SilhouetteReport report;
  const Image automatic = extract_silhouette(scene.frame, scene.background, options, &report);
  EXPECT_GE(report.pixel_noise, 5);
  EXPECT_EQ(report.open_radius, 1);
  options.open_radius = 0;
  const Image unopened = extract_silhouette(scene.frame, scene.background, options, &report);
  EXPECT_EQ(report.open_radius, 0);
  EXPECT_GT(overlap(unopened, planted), touching * 9 / 10);
  EXPECT_LT(overlap(automatic, planted), touching / 10);
  EXPECT_GT(iou(automatic, scene.truth), iou(unopened, scene.truth))
      << iou(automatic, scene.truth) << " vs " << iou(unopened, scene.truth);
  // With the threshold above its noise: not opened.
  options.open_radius = SilhouetteOptions::kOpenAuto;
  options.open_noise = 10;
  extract_silhouette(scene.frame, scene.background, options, &report);
  EXPECT_EQ(report.open_radius, 0);
}

// The definition in silhouette.hpp computed the obvious way: per pixel with
// branches, the opening, closing and components on the whole image. extract()
// vectorises the test and cleans up only the changed pixels' padded box; the
// masks and the report must be the same to the bit.
Image reference_extract(const Image& image, const Image& background, const SilhouetteOptions& o, SilhouetteReport& r) {
  r = {};
  auto hsi = [](const std::uint8_t* rgb, float& i, float& cx, float& cy) {
    const float red = rgb[0], green = rgb[1], blue = rgb[2], sum = red + green + blue;
    i = sum / (3.0f * 255.0f);
    cx = cy = 0;
    if (sum <= 0) return;
    const float saturation = 1.0f - 3.0f * std::min(red, std::min(green, blue)) / sum;
    const float alpha = 2 * red - green - blue, beta = std::sqrt(3.0f) * (green - blue);
    const float norm = std::sqrt(alpha * alpha + beta * beta);
    if (norm <= 0) return;
    cx = saturation * alpha / norm;
    cy = saturation * beta / norm;
  };
  const int w = image.width, h = image.height;
  cv::Mat mask(h, w, CV_8UC1, cv::Scalar(0));
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      const std::size_t n = static_cast<std::size_t>(row) * w + col;
      float i, cx, cy, ib, bx, by;
      hsi(&image.pixels[3 * n], i, cx, cy);
      hsi(&background.pixels[3 * n], ib, bx, by);
      const float dc2 =
          std::min(i, ib) < float(o.dark_intensity) ? 0.0f : (cx - bx) * (cx - bx) + (cy - by) * (cy - by);
      if (ib > 0 && i >= float(o.shadow_min_ratio) * ib && i <= float(o.shadow_max_ratio) * ib &&
          dc2 <= float(o.shadow_chroma * o.shadow_chroma)) {
        ++r.shadow_pixels;
      } else if (dc2 > float(o.chroma_threshold * o.chroma_threshold) ||
                 std::abs(i - ib) > float(o.intensity_threshold)) {
        mask.at<std::uint8_t>(row, col) = 255;
        ++r.changed_pixels;
      }
    }
  auto disk = [](int radius) {
    return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
  };
  const cv::Mat raw = mask.clone();
  cv::Mat labels, stats, centroids;
  std::vector<int> order;
  auto area = [&](int label) { return stats.at<int>(label, cv::CC_STAT_AREA); };
  int count = 0;
  auto clean = [&](int open) {
    mask = raw.clone();
    if (open > 0) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, disk(open));
    // The automatic closing: round(sqrt(subject pixels before it) / scale).
    int close = o.close_radius;
    if (close == SilhouetteOptions::kCloseAuto)
      close =
          static_cast<int>(std::lround(std::sqrt(double(cv::countNonZero(mask))) / SilhouetteOptions::kCloseAutoScale));
    r.close_radius = close;
    if (close > 0) cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, disk(close));
    count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    r.components_found = count - 1;
    order.clear();
    for (int label = 1; label < count; ++label) order.push_back(label);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return area(a) != area(b) ? area(a) > area(b) : a < b; });
    r.open_radius = open;
  };
  if (o.open_radius != SilhouetteOptions::kOpenAuto) {
    clean(o.open_radius);
  } else {
    // The pixel noise as silhouette.hpp states it: every sample, sorted.
    std::vector<int> samples;
    for (int row = 0; row < h; row += 8)
      for (int col = 0; col + 1 < w; col += 4)
        for (int ch = 0; ch < 3; ++ch) {
          const int d0 = int(image.at(col, row, ch)) - int(background.at(col, row, ch));
          const int d1 = int(image.at(col + 1, row, ch)) - int(background.at(col + 1, row, ch));
          samples.push_back(std::abs(d0 - d1));
        }
    std::sort(samples.begin(), samples.end());
    r.pixel_noise = samples[(samples.size() - 1) / 2];
    clean(r.pixel_noise >= o.open_noise ? 1 : 0);
  }
  std::vector<bool> keep(static_cast<std::size_t>(count), false);
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (o.max_components > 0 && static_cast<int>(k) >= o.max_components) break;
    if (area(order[k]) < o.min_component_area || area(order[k]) < o.min_component_fraction * area(order.front())) break;
    keep[order[k]] = true;
    ++r.components_kept;
  }
  Image result(w, h, 1);
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col)
      if (keep[labels.at<int>(row, col)]) {
        result.at(col, row) = 255;
        ++r.subject_pixels;
      }
  return result;
}

TEST(Silhouette, IsTheStraightforwardComputationToTheBit) {
  int compared = 0, auto_opened = 0, auto_unopened = 0;
  std::set<int> auto_closes;  // the radii kCloseAuto chose
  for (unsigned seed : {1u, 2u, 3u}) {
    Scene scene = make_scene(seed);
    if (seed == 2) {
      // No hot pixels and the figure cut by the image's left and top edges:
      // a small box that touches the border.
      Scene shifted = make_scene(seed);
      for (int row = 0; row < 240; ++row)
        for (int col = 0; col < 320; ++col)
          for (int ch = 0; ch < 3; ++ch) {
            const int c = col + 140, rw = row + 30;
            const bool inside = c < 320 && rw < 240 && scene.truth.at(c, rw);
            shifted.frame.at(col, row, ch) = inside ? scene.frame.at(c, rw, ch) : scene.background.at(col, row, ch);
          }
      scene = shifted;
    }
    if (seed == 3)  // a black band: chroma is not compared there
      for (int row = 100; row < 140; ++row)
        for (int col = 0; col < 320; ++col)
          for (int ch = 0; ch < 3; ++ch) scene.background.at(col, row, ch) = static_cast<std::uint8_t>(col % 7);
    // The automatic opening at the default (this scene's noise, 3 grey
    // levels, is below it) and at a threshold that opens it; fixed radii.
    for (const auto& [open, noise] :
         {std::pair{SilhouetteOptions::kOpenAuto, 4}, std::pair{SilhouetteOptions::kOpenAuto, 2}, std::pair{0, 4},
          std::pair{1, 4}, std::pair{3, 4}})
      for (int close : {0, 2, 4, SilhouetteOptions::kCloseAuto})
        for (int components : {0, 1, 3}) {
          SilhouetteOptions options;
          options.open_radius = open;
          options.open_noise = noise;
          options.close_radius = close;
          options.max_components = components;
          SilhouetteReport fast, slow;
          const Image a = extract_silhouette(scene.frame, scene.background, options, &fast);
          const Image b = reference_extract(scene.frame, scene.background, options, slow);
          ASSERT_EQ(a.pixels, b.pixels) << "seed " << seed << " open " << open << " close " << close;
          EXPECT_EQ(fast.subject_pixels, slow.subject_pixels);
          EXPECT_EQ(fast.shadow_pixels, slow.shadow_pixels);
          EXPECT_EQ(fast.changed_pixels, slow.changed_pixels);
          EXPECT_EQ(fast.components_found, slow.components_found);
          EXPECT_EQ(fast.components_kept, slow.components_kept);
          EXPECT_EQ(fast.pixel_noise, slow.pixel_noise);
          EXPECT_EQ(fast.open_radius, slow.open_radius);
          EXPECT_EQ(fast.close_radius, slow.close_radius);
          if (close == SilhouetteOptions::kCloseAuto) auto_closes.insert(fast.close_radius);
          if (open == SilhouetteOptions::kOpenAuto) {
            EXPECT_EQ(fast.open_radius, fast.pixel_noise >= noise ? 1 : 0);
            ++(fast.open_radius ? auto_opened : auto_unopened);
          }
          EXPECT_GT(slow.subject_pixels, 1000u);
          ++compared;
        }
  }
  EXPECT_EQ(compared, 180);
  EXPECT_EQ(auto_opened, 24);  // seeds 1 and 3 at threshold 2 (seed 2's frame is the plate about the figure)
  EXPECT_EQ(auto_unopened, 48);
  EXPECT_FALSE(auto_closes.empty());
  EXPECT_EQ(auto_closes.count(0), 0u);  // a figure of thousands of pixels is closed
  // Nothing changed: an empty mask, no components.
  const Scene scene = make_scene(5);
  SilhouetteReport report;
  const Image empty = extract_silhouette(scene.background, scene.background, SilhouetteOptions{}, &report);
  EXPECT_EQ(std::count(empty.pixels.begin(), empty.pixels.end(), 0), static_cast<long>(empty.pixels.size()));
  EXPECT_EQ(report.components_found, 0);
}

TEST(Silhouette, MismatchedSizesAndBadOptionsAreRejected) {
  const Scene scene = make_scene(1);
  Image small(100, 100, 3);
  small.source = "small.png";
  try {
    extract_silhouette(small, scene.background, SilhouetteOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "small.png");
    EXPECT_NE(std::string(e.what()).find("100x100"), std::string::npos) << e.what();
  }
  try {
    BackgroundModel(scene.background).pixel_noise(small);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "small.png");
  }
  SilhouetteOptions bad;
  bad.shadow_min_ratio = 0.9;
  bad.shadow_max_ratio = 0.5;
  EXPECT_FALSE(bad.validate().empty());
  bad = {};
  bad.chroma_threshold = 0;
  EXPECT_FALSE(bad.validate().empty());
  bad = {};
  bad.open_radius = -2;
  EXPECT_FALSE(bad.validate().empty());
  bad = {};
  bad.open_noise = -1;
  EXPECT_FALSE(bad.validate().empty());
  bad = {};
  bad.close_radius = -2;
  EXPECT_FALSE(bad.validate().empty());
  bad.close_radius = SilhouetteOptions::kCloseAuto;
  EXPECT_TRUE(bad.validate().empty());
}

// The automatic closing is about 1 % of the subject's height: the same
// figure, 80 px tall and 8 times larger, gets radius 1 and radius 10.
TEST(Silhouette, TheAutomaticClosingScalesWithTheSubject) {
  const auto figure = [](int scale, Image& frame, Image& background) {
    const int w = 60 * scale, h = 120 * scale;
    background = Image(w, h, 3);
    frame = Image(w, h, 3);
    for (int row = 0; row < h; ++row)
      for (int col = 0; col < w; ++col) {
        for (int ch = 0; ch < 3; ++ch) background.at(col, row, ch) = 40;
        // A torso 20 x 80 (scaled) with an arm 3 x 45 beside it, 1 px (scaled) away.
        const int c = col / scale, r = row / scale;
        const bool torso = c >= 20 && c < 40 && r >= 20 && r < 100;
        const bool arm = c >= 41 && c < 44 && r >= 25 && r < 70;
        for (int ch = 0; ch < 3; ++ch) frame.at(col, row, ch) = torso || arm ? 200 : 40;
      }
  };
  Image small_frame, small_bg, large_frame, large_bg;
  figure(1, small_frame, small_bg);
  figure(8, large_frame, large_bg);
  SilhouetteOptions options;  // the defaults: kCloseAuto
  ASSERT_EQ(options.close_radius, SilhouetteOptions::kCloseAuto);
  SilhouetteReport small, large;
  extract_silhouette(small_frame, small_bg, options, &small);
  extract_silhouette(large_frame, large_bg, options, &large);
  // sqrt(1735) / 35 = 1.19 -> 1; sqrt(64 * 1735) / 35 = 9.5 -> 10 (lround: halves up).
  EXPECT_EQ(small.close_radius, 1);
  EXPECT_EQ(large.close_radius, 10);
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("kcgmm_silhouette_test_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

TEST(Png, GreyAndRgbRoundTripExactly) {
  TempDir dir;
  const Scene scene = make_scene(7);
  write_png((dir.path / "rgb.png").string(), scene.frame);
  write_png((dir.path / "grey.png").string(), scene.truth);
  const Image rgb = read_png((dir.path / "rgb.png").string(), 3);
  const Image grey = read_png((dir.path / "grey.png").string(), 1);
  EXPECT_EQ(rgb.pixels, scene.frame.pixels);
  EXPECT_EQ(grey.pixels, scene.truth.pixels);
  EXPECT_EQ(grey.source, (dir.path / "grey.png").string());
  // A grey mask read as RGB repeats the value; 0 and 255 survive RGB → grey.
  const Image grey_as_rgb = read_png((dir.path / "grey.png").string(), 3);
  EXPECT_EQ(grey_as_rgb.at(160, 100, 0), 255);
  EXPECT_EQ(grey_as_rgb.at(160, 100, 2), 255);
  write_png((dir.path / "mask_rgb.png").string(), grey_as_rgb);
  EXPECT_EQ(read_png((dir.path / "mask_rgb.png").string(), 1).pixels, scene.truth.pixels);
}

TEST(Png, MissingAndCorruptFilesAreNamed) {
  TempDir dir;
  const std::string missing = (dir.path / "missing.png").string();
  try {
    read_png(missing, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), missing);
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
  }
  const std::string garbage = (dir.path / "garbage.png").string();
  std::ofstream(garbage) << "this is not a PNG file at all";
  try {
    read_png(garbage, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), garbage);
    EXPECT_NE(std::string(e.what()).find("not a readable PNG"), std::string::npos) << e.what();
  }
  // A truncated PNG: the header reads, the pixels do not.
  const Scene scene = make_scene(8);
  const std::string full = (dir.path / "full.png").string();
  write_png(full, scene.frame);
  std::string bytes;
  {
    std::ifstream in(full, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string cut = (dir.path / "cut.png").string();
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_THROW(read_png(cut, 3), InputError);
  // One byte of the image data changed: named as corrupt, not read.
  const std::string flipped = (dir.path / "flipped.png").string();
  std::string changed = bytes;
  changed[changed.size() / 2] = static_cast<char>(changed[changed.size() / 2] ^ 0x40);
  std::ofstream(flipped, std::ios::binary) << changed;
  try {
    read_png(flipped, 3);
    FAIL() << "a changed byte was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), flipped);
    EXPECT_NE(std::string(e.what()).find("corrupt PNG"), std::string::npos) << e.what();
  }
  // The file as written reads back exactly, as RGB and (converted) as grey.
  EXPECT_EQ(read_png(full, 3).pixels, scene.frame.pixels);
  EXPECT_EQ(read_png(full, 1).channels, 1);
}

TEST(SilhouetteSequence, WritesOneMaskPerImageInTheCameraLayout) {
  TempDir dir;
  const fs::path images = dir.path / "images", backgrounds = dir.path / "bg", out = dir.path / "out";
  fs::create_directories(backgrounds);
  std::vector<Scene> scenes;
  for (const std::string camera : {"C1", "C2"}) {
    fs::create_directories(images / camera);
    for (int frame = 0; frame < 2; ++frame) {
      scenes.push_back(make_scene(static_cast<unsigned>(10 + scenes.size())));
      char name[16];
      std::snprintf(name, sizeof name, "%06d.png", frame);
      write_png((images / camera / name).string(), scenes.back().frame);
    }
    // Every scene shares the room; only the camera noise differs.
    write_png((backgrounds / (camera + ".png")).string(), scenes.back().background);
  }
  const auto report = extract_silhouettes(images.string(), backgrounds.string(), out.string(), SilhouetteOptions{});
  EXPECT_EQ(report.cameras, (std::vector<std::string>{"C1", "C2"}));
  EXPECT_EQ(report.frames, 4u);
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const std::string camera = s < 2 ? "C1" : "C2";
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", static_cast<int>(s % 2));
    const Image mask = read_png((out / camera / name).string(), 1);
    EXPECT_GT(iou(mask, scenes[s].truth), 0.95) << camera << "/" << name;
  }
  fs::remove(backgrounds / "C2.png");
  try {
    extract_silhouettes(images.string(), backgrounds.string(), out.string(), SilhouetteOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (backgrounds / "C2.png").string());
  }
}

}  // namespace
}  // namespace kcgmm
