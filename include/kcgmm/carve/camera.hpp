// Calibrated cameras: pinhole intrinsics, OpenCV's radial-tangential distortion,
// rigid extrinsics, image size.
//
// A world point X (metres) goes to the camera frame by the OpenCV convention
//     x_c = R·X + t,
// to normalised coordinates x = x_c/z_c, y = y_c/z_c, is distorted with the
// five coefficients (k1, k2, p1, p2, k3)
//     r² = x² + y²,  radial = 1 + k1 r² + k2 r⁴ + k3 r⁶
//     x_d = x·radial + 2 p1 x y + p2 (r² + 2x²)
//     y_d = y·radial + p1 (r² + 2y²) + 2 p2 x y
// and lands at the pixel position u = fx x_d + cx, v = fy y_d + cy. This is
// cv::projectPoints with a 5-element distortion vector (checked in camera_test).
//
// Pixel convention (OpenCV's): integer positions are pixel centres, so pixel
// (col, row) covers [col − ½, col + ½) × [row − ½, row + ½) and a position (u, v)
// falls in pixel (⌊u + ½⌋, ⌊v + ½⌋).
//
// What a camera "sees": a point X is seen when z_c > near, when (for a distorted
// camera) r² is inside the range where the radial distortion is monotonic
// (r² < max_radius2(); beyond it the polynomial folds back and far-off points
// would land inside the image), and when its pixel lies in the image.
//
// cameras.json (metres), every field required, nothing else read:
//   {"cameras": [{"name": "C1", "width": 656, "height": 490,
//                 "K": [[fx, 0, cx], [0, fy, cy], [0, 0, 1]],
//                 "dist": [k1, k2, p1, p2, k3],
//                 "R": [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]],
//                 "t": [tx, ty, tz]}, ...]}
// Rejected with an InputError naming the file, the camera and the field: a
// missing field, K not of that form (fx, fy > 0, zero skew, last row 0 0 1), R
// not a rotation within 1e-6, a non-positive or absurd (> 65536) image size, a
// non-finite number, an empty or duplicate name, an empty camera list.
#pragma once

#include <kcgmm/core/rotation.hpp>

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace kcgmm {

using Vec2 = Eigen::Vector2d;

struct Camera {
  std::string name;
  int width = 0, height = 0;     // image size (pixels)
  Mat3 K = Mat3::Identity();     // [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]
  std::array<double, 5> dist{};  // k1, k2, p1, p2, k3
  Mat3 R = Mat3::Identity();     // world → camera rotation
  Vec3 t = Vec3::Zero();         // world → camera translation (m)

  double fx() const { return K(0, 0); }
  double fy() const { return K(1, 1); }
  double cx() const { return K(0, 2); }
  double cy() const { return K(1, 2); }
  bool distorted() const;

  // The optical centre in world coordinates, −Rᵀt.
  Vec3 center() const { return -R.transpose() * t; }
  Vec3 to_camera(const Vec3& world) const { return R * world + t; }

  // Normalised → distorted normalised coordinates (the formula above).
  Vec2 distort(const Vec2& normalised) const;
  // Inverse of distort by fixed-point iteration (as cv::undistortPoints);
  // exact to ~1e-12 inside max_radius2().
  Vec2 undistort(const Vec2& distorted) const;
  // Pixel position of a world point, exactly the formula above (no visibility
  // check: a point behind the camera still gets a number, as in OpenCV).
  Vec2 project(const Vec3& world) const;
  // The unit viewing ray (world frame) through pixel position (u, v).
  Vec3 ray(const Vec2& pixel) const;

  // The r² up to which the radial factor r·(1 + k1 r² + k2 r⁴ + k3 r⁶) increases
  // with r (infinity for an undistorted camera or one that never folds).
  double max_radius2() const;
  // True when the camera sees `world` (see above); `pixel` gets its pixel.
  bool sees(const Vec3& world, double near, int* col = nullptr, int* row = nullptr) const;
};

// Throws InputError(source, "camera <i> (<name>): <what>") when a camera is
// malformed (see above). read_cameras calls it for every camera.
void validate_camera(const Camera& camera, const std::string& source, int index = 0);

// Footage whose frames are a few pixels off the calibration's image size (a
// phone video of 1080 columns calibrated as 1088): when each side differs by
// at most kMaxImageSizeSlack pixels and the principal point (cx, cy) lies
// inside the frame, `camera` takes the frame's size (K, distortion and pose are
// kept: pixel positions do not move, only the image border does) and the
// warning is returned; "" when the sizes agree. Otherwise InputError(source,
// "camera <name>: ..." with both sizes).
constexpr int kMaxImageSizeSlack = 16;
std::string fit_camera_to_image(Camera& camera, int width, int height, const std::string& source);

// cameras.json; throws InputError(path, ...) for a missing file, bad JSON
// (with its line) or a malformed camera.
std::vector<Camera> read_cameras(const std::string& path);
std::vector<Camera> parse_cameras(const std::string& json_text, const std::string& source);
// Writes `path`.tmp and renames it over `path`. Numbers are written as the
// shortest text that reads back as the same double, so a round trip is exact.
void write_cameras(const std::string& path, const std::vector<Camera>& cameras);
std::string format_cameras(const std::vector<Camera>& cameras);

}  // namespace kcgmm
