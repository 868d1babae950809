// Overlays: the projected model's mask against an independent ray cast, the
// IoU against a hand count, and a drawing that changes the frame only near the
// model.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/report/overlay.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace kcgmm {
namespace {

// A camera 3 m in front of the body (on −y, looking along +y, image x = world
// x, image y = −world z), mildly distorted.
Camera front_camera() {
  Camera c;
  c.name = "front";
  c.width = 480;
  c.height = 600;
  c.K << 450, 0, 239.5, 0, 450, 299.5, 0, 0, 1;
  c.dist = {-0.05, 0.01, 0, 0, 0};
  c.R << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // x_c = x, y_c = −z, z_c = y
  c.t = c.R * -Vec3(0, -3.0, 0);
  return c;
}

// Does the ray from the camera through pixel (col, row) meet the ellipsoid of
// some segment (|Λ^{-½} Rᵀ (x − μ)| ≤ sigma)? Solved in closed form.
bool ray_hits_model(const Model& model, const Pose& pose, const Camera& camera, int col, int row, double sigma) {
  const Vec3 origin = camera.center(), direction = camera.ray(Vec2(col, row));
  for (int s = 0; s < model.num_segments(); ++s) {
    const Vec3 inv_axes = (sigma * model.segments[s].lambda.cwiseSqrt()).cwiseInverse();
    const Mat3& R = pose.components[s].R;
    const Vec3 o = (R.transpose() * (origin - pose.components[s].mu)).cwiseProduct(inv_axes);
    const Vec3 d = (R.transpose() * direction).cwiseProduct(inv_axes);
    const double a = d.squaredNorm(), b = 2 * o.dot(d), c = o.squaredNorm() - 1;
    if (b * b - 4 * a * c >= 0 && (-b + std::sqrt(b * b - 4 * a * c)) > 0) return true;
  }
  return false;
}

TEST(CameraOverlay, ProjectedMaskMatchesARayCastOfTheEllipsoids) {
  const Model model = resolve_model("body");
  const Pose pose = rest_pose(model, Mat3::Identity(), Vec3(0, 0, 1.0));
  const Camera camera = front_camera();
  const Image mask = project_model_mask(model, pose, camera, 2.0);
  std::vector<char> cast(static_cast<std::size_t>(camera.width) * camera.height);
  std::size_t inside = 0;
  for (int row = 0; row < camera.height; ++row)
    for (int col = 0; col < camera.width; ++col)
      inside += cast[std::size_t(row) * camera.width + col] = ray_hits_model(model, pose, camera, col, row, 2.0);
  ASSERT_GT(inside, 3000u);  // the body, 1.8 m tall at 3 m, is about 270 pixels tall here
  // Away from the rim (a pixel whose 8 neighbours the cast puts on its side)
  // the facets and the cast must agree; on the rim a pixel may go either way.
  std::size_t disagree = 0, rim = 0;
  for (int row = 1; row + 1 < camera.height; ++row)
    for (int col = 1; col + 1 < camera.width; ++col) {
      const char here = cast[std::size_t(row) * camera.width + col];
      bool on_rim = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) on_rim |= cast[std::size_t(row + dy) * camera.width + col + dx] != here;
      const bool differs = here != (mask.at(col, row) >= 128);
      if (on_rim) rim += differs;
      else disagree += differs;
    }
  EXPECT_EQ(disagree, 0u) << "pixels off the rim that differ (" << rim << " on the rim, of " << inside << " inside)";
}

TEST(CameraOverlay, IouCountsPixels) {
  Image a(10, 10, 1), b(10, 10, 1);
  for (int col = 0; col < 6; ++col) a.at(col, 0) = 255;  // 6 pixels
  for (int col = 3; col < 9; ++col) b.at(col, 0) = 200;  // 6 pixels, 3 shared
  EXPECT_DOUBLE_EQ(mask_iou(a, b), 3.0 / 9.0);
  EXPECT_DOUBLE_EQ(mask_iou(a, a), 1.0);
  EXPECT_TRUE(std::isnan(mask_iou(Image(4, 4, 1), Image(4, 4, 1))));
  Image c(9, 10, 1);
  c.source = "other.png";
  EXPECT_THROW(mask_iou(a, c), InputError);
}

TEST(CameraOverlay, DrawsNearTheModelOnlyAndReportsTheIou) {
  const Model model = resolve_model("body");
  const Pose pose = rest_pose(model, Mat3::Identity(), Vec3(0, 0, 1.0));
  const Camera camera = front_camera();
  const Image silhouette = project_model_mask(model, pose, camera, 2.0);
  Image frame(camera.width, camera.height, 3, 128);
  OverlayOptions options;
  options.caption = false;
  double iou = 0;
  const Image drawn =
      draw_overlay(model, pose, named_points(model, pose), camera, frame, &silhouette, options, "", &iou);
  EXPECT_DOUBLE_EQ(iou, 1.0);  // the model against its own mask
  // Every changed pixel lies within a few pixels of the model's mask.
  std::size_t changed = 0;
  for (int row = 0; row < camera.height; ++row)
    for (int col = 0; col < camera.width; ++col) {
      bool differs = false;
      for (int k = 0; k < 3; ++k) differs |= drawn.at(col, row, k) != 128;
      if (!differs) continue;
      ++changed;
      bool near = false;
      for (int dy = -4; dy <= 4 && !near; ++dy)
        for (int dx = -4; dx <= 4 && !near; ++dx) {
          const int x = col + dx, y = row + dy;
          near = x >= 0 && y >= 0 && x < camera.width && y < camera.height && silhouette.at(x, y) >= 128;
        }
      EXPECT_TRUE(near) << col << "," << row;
    }
  EXPECT_GT(changed, 300u);
  // A frame of the wrong size is refused.
  EXPECT_THROW(draw_overlay(model, pose, {}, camera, Image(10, 10, 3), nullptr, options), InputError);
}

}  // namespace
}  // namespace kcgmm
