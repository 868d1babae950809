// The software renderer: views point where render.hpp says, the picture is not
// blank, and the fitted ellipsoids land on the voxels they were fitted to.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/report/render.hpp>

#include "report/report_testing.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace kcgmm {
namespace {

struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  std::size_t pixels = 0;
  void add(int x, int y) {
    x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
    ++pixels;
  }
  bool empty() const { return pixels == 0; }
  double cx() const { return 0.5 * (x0 + x1); }
  double cy() const { return 0.5 * (y0 + y1); }
  int area() const { return empty() ? 0 : (x1 - x0 + 1) * (y1 - y0 + 1); }
};

bool background(const Image& image, int x, int y) {
  return image.at(x, y, 0) > 250 && image.at(x, y, 1) > 250 && image.at(x, y, 2) > 250;
}

Box drawn(const Image& image) {
  Box box;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (!background(image, x, y)) box.add(x, y);
  return box;
}

// Pixels whose hue is that of `rgb` (shading changes brightness, not hue): the
// pixel is saturated and its colour direction is within a few degrees of rgb's.
bool has_hue(const Image& image, int x, int y, const std::array<std::uint8_t, 3>& rgb) {
  const Eigen::Vector3d p(image.at(x, y, 0), image.at(x, y, 1), image.at(x, y, 2)), c(rgb[0], rgb[1], rgb[2]);
  if (p.maxCoeff() - p.minCoeff() < 40) return false;  // grey: voxels, background, skeleton
  const Eigen::Vector3d pc = p - Eigen::Vector3d::Constant(p.mean()), cc = c - Eigen::Vector3d::Constant(c.mean());
  return pc.normalized().dot(cc.normalized()) > 0.97;
}

PointSet points_of(const VoxelGrid& grid) {
  PointSet points = grid.to_points();
  points.voxel_size = grid.voxel_size;
  return points;
}

// Two balls of different colours, one at the origin and one at `offset`.
Model two_balls() {
  Model model;
  model.name = "two balls";
  for (const char* name : {"first", "second"}) {
    Segment s;
    s.name = name;
    s.shape.type = ShapeType::ellipsoid;
    s.shape.half_extents = Vec3::Constant(0.05);
    s.lambda = s.shape.second_moments();
    model.segments.push_back(s);
  }
  model.rest_centers = {Vec3::Zero(), Vec3::Zero()};
  model.compute_tree();  // no joints: two roots
  return model;
}

// Where the second ball lands relative to the first: (right, up) in pixels.
Eigen::Vector2d screen_offset(const std::string& view, const Vec3& offset, const std::string& up = "z") {
  const Model model = two_balls();
  Pose pose = rest_pose(model);
  pose.components[1].mu = offset;
  RenderOptions options;
  options.width = options.height = 200;
  options.view = parse_view(view);
  options.up = up;
  RenderScene scene;
  scene.model = &model;
  scene.pose = &pose;
  const Image image = render_scene(scene, options);
  Eigen::Vector2d centroid[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  int count[2] = {0, 0};
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int s = 0; s < 2; ++s)
        if (has_hue(image, x, y, segment_color(s))) centroid[s] += Eigen::Vector2d(x, y), ++count[s];
  EXPECT_GT(count[0], 100) << view;
  EXPECT_GT(count[1], 100) << view;
  const Eigen::Vector2d d = centroid[1] / std::max(1, count[1]) - centroid[0] / std::max(1, count[0]);
  return {d.x(), -d.y()};
}

TEST(RenderView, FrontViewHasWorldXRightAndZUp) {
  const Eigen::Vector2d x = screen_offset("front", Vec3(0.5, 0, 0));
  EXPECT_GT(x.x(), 50);
  EXPECT_NEAR(x.y(), 0, 3);
  const Eigen::Vector2d z = screen_offset("front", Vec3(0, 0, 0.5));
  EXPECT_NEAR(z.x(), 0, 3);
  EXPECT_GT(z.y(), 50);
}

TEST(RenderView, SideViewLooksFromPlusXWithYRight) {
  EXPECT_GT(screen_offset("side", Vec3(0, 0.5, 0)).x(), 50);
  EXPECT_LT(screen_offset("back", Vec3(0.5, 0, 0)).x(), -50);
  EXPECT_LT(screen_offset("right", Vec3(0, 0.5, 0)).x(), -50);
}

TEST(RenderView, TopViewHasXRightAndYUp) {
  const Eigen::Vector2d x = screen_offset("top", Vec3(0.5, 0, 0));
  EXPECT_GT(x.x(), 50);
  EXPECT_NEAR(x.y(), 0, 3);
  EXPECT_GT(screen_offset("top", Vec3(0, 0.5, 0)).y(), 50);
}

TEST(RenderView, WithYUpTheFrontCameraIsOnPlusZ) {
  EXPECT_GT(screen_offset("front", Vec3(0.5, 0, 0), "y").x(), 50);
  EXPECT_GT(screen_offset("front", Vec3(0, 0.5, 0), "y").y(), 50);
}

TEST(RenderView, AzimuthTurnsTheCameraCounterClockwiseFromAbove) {
  // At azimuth 45° the camera is between −y and +x: +x and +y both move right
  // by the same amount (cos 45° each), so their offsets agree.
  const double x = screen_offset("45,0", Vec3(0.5, 0, 0)).x();
  const double y = screen_offset("45,0", Vec3(0, 0.5, 0)).x();
  EXPECT_GT(x, 30);
  EXPECT_NEAR(x, y, 3);
}

struct BodyFrame {
  Model model = resolve_model("body");
  Pose pose;
  std::map<std::string, Vec3> joints;
  PointSet voxels;
  BodyFrame() {
    pose = forward_kinematics(model, report::testing::motion(model, 30));
    joints = named_points(model, pose);
    VoxelGrid grid = report::testing::voxelize(model, pose, 0.02);
    voxels = points_of(grid);
  }
  Image render(bool voxels_on, bool ellipsoids_on, bool skeleton_on, const std::string& view = "front") const {
    RenderOptions options;
    options.width = 320;
    options.height = 400;
    options.view = parse_view(view);
    options.voxels = voxels_on;
    options.ellipsoids = ellipsoids_on;
    options.skeleton = skeleton_on;
    RenderScene scene;
    scene.model = &model;
    scene.pose = &pose;
    scene.joints = &joints;
    scene.voxels = &voxels;
    return render_scene(scene, options);
  }
};

TEST(RenderScene, EllipsoidsAreDrawnWhereTheVoxelsAre) {
  const BodyFrame body;
  ASSERT_GT(body.voxels.size(), 1000u);
  const Box voxels = drawn(body.render(true, false, false));
  // Not blank: the body fills a good part of the picture.
  ASSERT_GT(voxels.pixels, 320u * 400 / 20);
  const Box ellipsoids = drawn(body.render(false, true, false));
  ASSERT_FALSE(ellipsoids.empty());
  // 2σ ellipsoids of uniform solids are about the solids' size: the two
  // pictures cover nearly the same box.
  const int ix = std::min(voxels.x1, ellipsoids.x1) - std::max(voxels.x0, ellipsoids.x0) + 1;
  const int iy = std::min(voxels.y1, ellipsoids.y1) - std::max(voxels.y0, ellipsoids.y0) + 1;
  ASSERT_GT(ix, 0);
  ASSERT_GT(iy, 0);
  const double iou = double(ix * iy) / double(voxels.area() + ellipsoids.area() - ix * iy);
  EXPECT_GT(iou, 0.8);

  // In the full picture, the segments' colours lie on the voxels' box.
  const Image full = body.render(true, true, true);
  std::size_t coloured = 0, inside = 0, torso = 0;
  for (int y = 0; y < full.height; ++y)
    for (int x = 0; x < full.width; ++x)
      for (int s = 0; s < body.model.num_segments(); ++s)
        if (has_hue(full, x, y, segment_color(s))) {
          ++coloured;
          torso += s == body.model.segment_index("torso");
          inside += x >= voxels.x0 - 3 && x <= voxels.x1 + 3 && y >= voxels.y0 - 3 && y <= voxels.y1 + 3;
          break;
        }
  EXPECT_GT(torso, 1000u);
  EXPECT_GT(coloured, 5000u);
  EXPECT_GT(double(inside), 0.97 * double(coloured));
}

TEST(RenderScene, ViewIsFittedToTheContentWithTheMargin) {
  const BodyFrame body;
  const Box box = drawn(body.render(true, false, false));
  // 6 % margin each side of the limiting dimension (here the height, the body
  // being taller than wide), to within the anti-aliasing.
  EXPECT_NEAR(box.y0, 0.06 * 400, 3);
  EXPECT_NEAR(box.y1, 0.94 * 400, 3);
  EXPECT_NEAR(box.cx(), 160, 3);
}

TEST(RenderScene, SkeletonAloneIsDrawnInDarkLines) {
  const BodyFrame body;
  const Image image = body.render(false, false, true);
  std::size_t dark = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) dark += image.at(x, y, 0) < 80 && image.at(x, y, 1) < 80;
  EXPECT_GT(dark, 400u);
  const Box box = drawn(image);
  EXPECT_GT(box.y1 - box.y0, 300);  // head to ankles
}

TEST(RenderScene, InvalidOptionsAreRejected) {
  const BodyFrame body;
  RenderOptions options;
  options.width = 4;
  RenderScene scene;
  scene.model = &body.model;
  EXPECT_THROW(render_scene(scene, options), OptionError);
  options = {};
  options.up = "w";
  EXPECT_THROW(render_scene(scene, options), OptionError);
}

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::path(KCGMM_BINARY_DIR) / "test-scratch" / "render" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

TEST(RenderPoses, WritesOnePngPerSelectedRecordThatReadsBackAsRendered) {
  const BodyFrame body;
  std::vector<PoseRecord> records;
  for (int t = 0; t < 5; ++t)
    records.push_back(
        make_record(body.model, forward_kinematics(body.model, report::testing::motion(body.model, t * 10)), 100 + t));
  const std::string dir = scratch("every");
  RenderOptions options;
  options.width = 96;
  options.height = 120;
  RenderSelection every;
  every.every = 2;
  const auto rendered = render_poses(body.model, records, "poses.jsonl", nullptr, nullptr, every, options, dir);
  ASSERT_EQ(rendered.size(), 3u);
  EXPECT_EQ(rendered[1].frame, 102);
  EXPECT_EQ(std::filesystem::path(rendered[1].path).filename(), "frame_000102.png");
  const Image read = read_png(rendered[1].path, 3);
  const Pose pose = pose_from_record(body.model, records[2]);
  RenderScene scene;
  scene.model = &body.model;
  scene.pose = &pose;
  scene.joints = &records[2].joints;
  EXPECT_EQ(read.pixels, render_scene(scene, options).pixels);

  RenderSelection missing;
  missing.frame = 7;
  try {
    render_poses(body.model, records, "poses.jsonl", nullptr, nullptr, missing, options, dir);
    FAIL() << "no error for a missing frame";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "poses.jsonl");
    EXPECT_NE(e.reason().find("100–104"), std::string::npos) << e.what();
  }
}

TEST(RenderView, NamedViewsAndAzimuthElevationParse) {
  EXPECT_EQ(parse_view("front").azimuth_deg, 0);
  EXPECT_EQ(parse_view("side").azimuth_deg, 90);
  EXPECT_EQ(parse_view("top").elevation_deg, 90);
  const View v = parse_view("30,-20.5");
  EXPECT_EQ(v.azimuth_deg, 30);
  EXPECT_EQ(v.elevation_deg, -20.5);
  EXPECT_THROW(parse_view("sideways"), OptionError);
  EXPECT_THROW(parse_view("0,100"), OptionError);
  EXPECT_THROW(parse_view("10,"), OptionError);
  EXPECT_THROW(parse_view("a,b"), OptionError);
}

}  // namespace
}  // namespace kcgmm
