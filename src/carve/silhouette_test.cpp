// Silhouette extraction on a synthetic scene with a cast shadow; PNG files;
// the directory layout of `kcgmm silhouettes`.
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/error.hpp>

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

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
  SilhouetteOptions bad;
  bad.shadow_min_ratio = 0.9;
  bad.shadow_max_ratio = 0.5;
  EXPECT_FALSE(bad.validate().empty());
  bad = {};
  bad.chroma_threshold = 0;
  EXPECT_FALSE(bad.validate().empty());
  bad = {};
  bad.open_radius = -1;
  EXPECT_FALSE(bad.validate().empty());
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
