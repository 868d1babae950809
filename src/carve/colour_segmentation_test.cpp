// Colour silhouettes seeded by what moves: from seeds that hold only the top of
// the subject (what moved) and a ghost on the floor beside him, the whole
// subject is found, the ghost's colour is not learnt, and a bystander of the
// subject's colour outside the region stays background.
#include <kcgmm/carve/colour_segmentation.hpp>
#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/report/overlay.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

// One camera 4 m in front of the scene's origin, 1 m up, looking along +y.
Camera front_camera() {
  Camera c;
  c.name = "C1";
  c.width = 320, c.height = 480;
  c.K << 400, 0, 160, 0, 400, 240, 0, 0, 1;
  c.R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  c.t = Vec3(0, 1, 4);
  return c;
}

// The subject: a 0.4 m wide, 1.7 m tall figure standing at the origin, seen
// flat at 4 m. The rows of height z.
int row_of(const Camera& c, double z) { return static_cast<int>(std::lround(c.project(Vec3(0, 0, z)).y())); }

struct Scene {
  fs::path dir;
  Camera camera = front_camera();
  Image truth{320, 480, 1};
  long frames = 3;

  explicit Scene(const std::string& name) : dir(fs::path(testing::TempDir()) / name) {
    fs::remove_all(dir);
    fs::create_directories(dir / "images" / "C1");
    fs::create_directories(dir / "seeds" / "C1");
    fs::create_directories(dir / "hulls");
    const int left = static_cast<int>(std::lround(camera.project(Vec3(-0.2, 0, 1)).x()));
    const int right = static_cast<int>(std::lround(camera.project(Vec3(0.2, 0, 1)).x()));
    const int top = row_of(camera, 1.7), bottom = row_of(camera, 0.0), moved = row_of(camera, 1.2);
    std::mt19937 random(11);
    std::uniform_int_distribution<int> noise(-10, 10);
    for (long k = 0; k < frames; ++k) {
      Image frame(320, 480, 3), seed(320, 480, 1);
      for (int row = 0; row < 480; ++row)
        for (int col = 0; col < 320; ++col) {
          const bool subject = col >= left && col <= right && row >= top && row <= bottom;
          const bool bystander = col >= 290 && row >= 150 && row <= 400;  // the subject's colour, far right
          // Grey-blue stripes for the room; the subject skin-coloured.
          std::uint8_t rgb[3] = {static_cast<std::uint8_t>(60 + 40 * ((col / 10) % 2)), 90, 130};
          if (subject || bystander) rgb[0] = 210, rgb[1] = 150, rgb[2] = 120;
          for (int ch = 0; ch < 3; ++ch)
            frame.at(col, row, ch) = static_cast<std::uint8_t>(std::clamp(rgb[ch] + noise(random), 0, 255));
          truth.at(col, row) = subject ? 255 : 0;
          // What moved: the top of the subject; and a ghost of the median on the
          // floor to his left (room pixels, outside the hull's view).
          const bool ghost = col >= left - 40 && col < left - 5 && row >= moved && row <= bottom;
          seed.at(col, row) = (subject && row <= moved) || ghost ? 255 : 0;
        }
      char name[32];
      std::snprintf(name, sizeof name, "%06ld.png", k);
      write_png((dir / "images" / "C1" / name).string(), frame);
      write_png((dir / "seeds" / "C1" / name).string(), seed);
      // The hull of what moved: the top 0.5 m of the figure, 2 cm apart.
      std::snprintf(name, sizeof name, "%06ld.xyz", k);
      std::ofstream hull(dir / "hulls" / name);
      for (double z = 1.21; z < 1.7; z += 0.02)
        for (double x = -0.19; x < 0.2; x += 0.02)
          for (double y = -0.09; y < 0.1; y += 0.02) hull << x << ' ' << y << ' ' << z << '\n';
    }
  }
  std::vector<CameraFootage> footage() const { return find_footage((dir / "images").string(), {"C1"}); }
  Image mask(const std::string& out, long k) const {
    char name[32];
    std::snprintf(name, sizeof name, "%06ld.png", k);
    return read_png((dir / out / "C1" / name).string(), 1);
  }
};

TEST(ColourSegmentation, FindsTheWholeSubjectFromWhatMoved) {
  const Scene scene("colour_segmentation_whole");
  const ColourSegmentationReport report =
      colour_silhouettes({scene.camera}, scene.footage(), (scene.dir / "seeds").string(),
                         (scene.dir / "hulls").string(), (scene.dir / "out").string(), {});
  ASSERT_EQ(report.frames, 3u);
  EXPECT_GT(report.subject_samples[0], 1000u);
  for (long k = 0; k < scene.frames; ++k) {
    const Image seed = read_png((scene.dir / "seeds" / "C1" / "000000.png").string(), 1);
    const Image mask = scene.mask("out", k);
    EXPECT_LT(mask_iou(scene.truth, seed), 0.4);
    EXPECT_GT(mask_iou(scene.truth, mask), 0.9) << "frame " << k;
    int bystander = 0, ghost = 0;
    const int left = static_cast<int>(std::lround(scene.camera.project(Vec3(-0.2, 0, 1)).x()));
    for (int row = 0; row < 480; ++row) {
      for (int col = 290; col < 320; ++col) bystander += mask.at(col, row) >= 128;
      for (int col = left - 40; col < left - 5; ++col) ghost += mask.at(col, row) >= 128;
    }
    EXPECT_EQ(bystander, 0) << "outside the region";
    EXPECT_EQ(ghost, 0) << "the ghost's room colours were learnt as the subject's";
  }
}

TEST(ColourSegmentation, TheRegionIsTheCylinderAboutTheHullAndItsVoxels) {
  const Camera camera = front_camera();
  PointSet hull;
  for (double z = 1.21; z < 1.7; z += 0.02) hull.push_back(0, 0, static_cast<float>(z));
  hull.push_back(0.9f, 0, 1.4f);  // a hand held out beyond the cylinder
  ColourSegmentationOptions options;
  const Image region = colour_region(camera, hull, options);
  auto inside = [&](double x, double z) {
    const Vec2 uv = camera.project(Vec3(x, 0, z));
    return region.at(static_cast<int>(uv.x()), static_cast<int>(uv.y())) > 0;
  };
  EXPECT_TRUE(inside(0, 1.0));
  EXPECT_TRUE(inside(0.35, 0.2));  // within the radius, down to the feet
  EXPECT_FALSE(inside(0.5, 1.0));  // beyond the radius
  EXPECT_TRUE(inside(0.9, 1.4));   // the voxel held out
  EXPECT_FALSE(inside(0.9, 1.0));  // below it, beyond its margin
  EXPECT_FALSE(inside(0, -0.7));   // below the reach of `depth` from the top
  const Image none = colour_region(camera, PointSet{}, options);
  EXPECT_EQ(std::count(none.pixels.begin(), none.pixels.end(), 0), static_cast<long>(none.pixels.size()));
}

TEST(ColourSegmentation, BadSeedsAndHullsAreInputErrorsNamingTheFolder) {
  const Scene scene("colour_segmentation_bad");
  const auto footage = scene.footage();
  const std::string seeds = (scene.dir / "seeds").string(), out = (scene.dir / "out").string();
  // Fewer hull frames than footage frames.
  fs::remove(scene.dir / "hulls" / "000002.xyz");
  try {
    colour_silhouettes({scene.camera}, footage, seeds, (scene.dir / "hulls").string(), out, {});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hulls"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2 frames but the footage has 3"), std::string::npos) << e.what();
  }
  // Seeds with nothing of the subject in them.
  fs::create_directories(scene.dir / "empty" / "C1");
  for (const char* name : {"000000.png", "000001.png", "000002.png"})
    write_png((scene.dir / "empty" / "C1" / name).string(), Image(320, 480, 1));
  { std::ofstream(scene.dir / "hulls" / "000002.xyz") << "0 0 1.5\n"; }
  try {
    colour_silhouettes({scene.camera}, footage, (scene.dir / "empty").string(), (scene.dir / "hulls").string(), out,
                       {});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too few"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("C1"), std::string::npos) << e.what();
  }
  ColourSegmentationOptions bad;
  bad.radius = 0;
  EXPECT_THROW(colour_silhouettes({scene.camera}, footage, seeds, (scene.dir / "hulls").string(), out, bad),
               OptionError);
}

}  // namespace
}  // namespace kcgmm
