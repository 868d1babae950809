#include <kcgmm/carve/model_mask.hpp>

#include <kcgmm/core/error.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace kcgmm {

namespace {

constexpr double kNear = 0.01;
constexpr int kShift = 4;  // sub-pixel bits of cv::fillConvexPoly
constexpr int kRings = 12, kSectors = 24;

cv::Mat as_mat(Image& image) { return cv::Mat(image.height, image.width, CV_8UC1, image.pixels.data()); }

// Fixed-point pixel position (OpenCV: integer = pixel centre, as ours).
bool fixed_pixel(const Camera& camera, double max_r2, const Vec3& world, cv::Point& out) {
  const std::optional<Vec2> p = visible_pixel(camera, max_r2, world);
  if (!p) return false;
  out = cv::Point(static_cast<int>(std::lround(p->x() * (1 << kShift))),
                  static_cast<int>(std::lround(p->y() * (1 << kShift))));
  return true;
}

// The segment's ellipsoid filled into `mask` (255), facet by facet.
void fill_segment(const Model& model, const Pose& pose, int s, const Camera& camera, double max_r2, double sigma,
                  cv::Mat& mask) {
  const Vec3 axes = sigma * model.segments[s].lambda.cwiseSqrt();
  const ComponentState& state = pose.components[s];
  std::vector<cv::Point> points((kRings + 1) * kSectors);
  std::vector<char> ok(points.size());
  for (int r = 0; r <= kRings; ++r) {
    const double theta = M_PI * r / kRings;
    for (int k = 0; k < kSectors; ++k) {
      const double phi = 2 * M_PI * k / kSectors;
      const Vec3 unit(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      const Vec3 world = state.mu + state.R * axes.cwiseProduct(unit);
      ok[r * kSectors + k] = fixed_pixel(camera, max_r2, world, points[r * kSectors + k]);
    }
  }
  for (int r = 0; r < kRings; ++r)
    for (int k = 0; k < kSectors; ++k) {
      const int a = r * kSectors + k, b = r * kSectors + (k + 1) % kSectors;
      const int c = a + kSectors, d = b + kSectors;
      if (!(ok[a] && ok[b] && ok[c] && ok[d])) continue;
      const cv::Point quad[4] = {points[a], points[b], points[d], points[c]};
      // A facet's projection is convex unless it is seen edge-on; two triangles are always safe.
      const cv::Point t1[3] = {quad[0], quad[1], quad[2]}, t2[3] = {quad[0], quad[2], quad[3]};
      cv::fillConvexPoly(mask, t1, 3, cv::Scalar(255), cv::LINE_8, kShift);
      cv::fillConvexPoly(mask, t2, 3, cv::Scalar(255), cv::LINE_8, kShift);
    }
}

void check_pose(const Model& model, const Pose& pose) {
  if (pose.components.size() != model.segments.size())
    throw OptionError("model mask: the pose has " + std::to_string(pose.components.size()) + " components, the model " +
                      std::to_string(model.segments.size()) + " segments");
}

}  // namespace

std::optional<Vec2> visible_pixel(const Camera& camera, double max_r2, const Vec3& world) {
  const Vec3 c = camera.to_camera(world);
  if (c.z() <= kNear) return std::nullopt;
  const double x = c.x() / c.z(), y = c.y() / c.z();
  if (x * x + y * y >= max_r2) return std::nullopt;
  const Vec2 p = camera.project(world);
  const double limit = 1e6;
  if (!(std::abs(p.x()) < limit && std::abs(p.y()) < limit)) return std::nullopt;
  return p;
}

Image project_segment_mask(const Model& model, const Pose& pose, int segment, const Camera& camera, double sigma) {
  check_pose(model, pose);
  if (segment < 0 || segment >= model.num_segments())
    throw OptionError("model mask: segment " + std::to_string(segment) + " of a model of " +
                      std::to_string(model.num_segments()) + " segments");
  Image mask(camera.width, camera.height, 1);
  cv::Mat m = as_mat(mask);
  fill_segment(model, pose, segment, camera, camera.max_radius2(), sigma, m);
  return mask;
}

Image project_model_mask(const Model& model, const Pose& pose, const Camera& camera, double sigma) {
  check_pose(model, pose);
  Image mask(camera.width, camera.height, 1);
  cv::Mat m = as_mat(mask);
  const double max_r2 = camera.max_radius2();
  for (int s = 0; s < model.num_segments(); ++s) fill_segment(model, pose, s, camera, max_r2, sigma, m);
  return mask;
}

double mask_iou(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.channels != 1 || b.channels != 1)
    throw InputError(b.source, "mask is " + std::to_string(b.width) + "x" + std::to_string(b.height) + ", the other " +
                                   std::to_string(a.width) + "x" + std::to_string(a.height) + " (both grey)");
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const bool x = a.pixels[i] >= 128, y = b.pixels[i] >= 128;
    both += x && y;
    either += x || y;
  }
  return either ? static_cast<double>(both) / static_cast<double>(either) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace kcgmm
