// The HumanEva-II-like camera ring around the subject's region.
#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/body.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace kcgmm {

std::string RigOptions::validate() const {
  if (cameras < 1 || cameras > 64) return "rig cameras must be in [1, 64], got " + std::to_string(cameras);
  if (width < 16 || height < 16 || width > 65536 || height > 65536)
    return "rig image size must be in [16, 65536] pixels, got " + std::to_string(width) + "x" + std::to_string(height);
  if (!std::isfinite(aim_height) || !(height_above_aim >= 0) || !std::isfinite(height_above_aim))
    return "rig aim_height must be finite and height_above_aim finite and >= 0";
  if (!(margin >= 0) || !std::isfinite(margin)) return "rig margin must be finite and >= 0";
  if (!(min_side > 0) || !std::isfinite(min_side)) return "rig min_side must be positive";
  if (!(image_margin >= 0 && image_margin < 0.9)) return "rig image_margin must be in [0, 0.9)";
  for (double d : distortion)
    if (!std::isfinite(d) || std::abs(d) > 10)
      return "rig distortion coefficients must be finite and at most 10 in size";
  return {};
}

std::vector<Camera> make_rig(const Bounds& subject, const RigOptions& options) {
  throw_if_invalid(options.validate());
  if (!subject.min.allFinite() || !subject.max.allFinite() || (subject.max - subject.min).minCoeff() < 0)
    throw OptionError("make_rig: the subject's box is empty or not finite");
  const Vec3 mid = 0.5 * (subject.min + subject.max);
  const Vec3 extent = subject.max - subject.min;
  const double side = std::max(options.min_side, std::max(extent.x(), extent.y()) + 2 * options.margin);
  const double radius = side / std::sqrt(2.0);
  const Vec3 aim(mid.x(), mid.y(), options.aim_height);
  std::vector<Camera> cameras(options.cameras);
  for (int k = 0; k < options.cameras; ++k) {
    Camera& c = cameras[k];
    c.name = "C" + std::to_string(k + 1);
    c.width = options.width;
    c.height = options.height;
    c.dist = options.distortion;
    const double angle = std::numbers::pi / 4 + 2 * std::numbers::pi * k / options.cameras;
    const Vec3 centre = aim + Vec3(radius * std::cos(angle), radius * std::sin(angle), options.height_above_aim);
    const Vec3 forward = (aim - centre).normalized();
    const Vec3 right = forward.cross(Vec3::UnitZ()).normalized();
    const Vec3 down = forward.cross(right);
    c.R.row(0) = right;
    c.R.row(1) = down;
    c.R.row(2) = forward;
    c.t = -c.R * centre;
  }
  // One focal length: the largest that keeps the box (from the floor up) in view.
  const double zmin = std::min(0.0, subject.min.z());
  double focal = std::numeric_limits<double>::infinity();
  const double cx = options.width / 2.0, cy = options.height / 2.0;
  for (const Camera& c : cameras)
    for (int k = 0; k < 8; ++k) {
      const Vec3 corner(k & 1 ? subject.max.x() : subject.min.x(), k & 2 ? subject.max.y() : subject.min.y(),
                        k & 4 ? subject.max.z() : zmin);
      const Vec3 p = c.to_camera(corner);
      if (!(p.z() > 0.1))
        throw OptionError("make_rig: camera " + c.name + " is inside or beside the subject's box; increase the margin");
      const double x = std::abs(p.x() / p.z()), y = std::abs(p.y() / p.z());
      if (x > 0) focal = std::min(focal, (1 - options.image_margin) * cx / x);
      if (y > 0) focal = std::min(focal, (1 - options.image_margin) * cy / y);
    }
  if (!std::isfinite(focal)) focal = options.width;
  for (Camera& c : cameras) {
    c.K << focal, 0, cx, 0, focal, cy, 0, 0, 1;
    validate_camera(c, "make_rig");
  }
  return cameras;
}

}  // namespace kcgmm
