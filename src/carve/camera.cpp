// Camera projection (camera.hpp) and cameras.json.
#include <kcgmm/carve/camera.hpp>
#include <kcgmm/core/error.hpp>

#include "carve/projection.hpp"
#include "io/file_util.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace kcgmm {

using carve_detail::CameraConstants;

bool Camera::distorted() const {
  for (double d : dist)
    if (d != 0.0) return true;
  return false;
}

Vec2 Camera::distort(const Vec2& normalised) const {
  const CameraConstants c(*this, false);
  Vec2 out;
  carve_detail::distort(c, normalised.x(), normalised.y(), out.x(), out.y());
  return out;
}

Vec2 Camera::undistort(const Vec2& distorted_point) const {
  if (!distorted()) return distorted_point;
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  // Newton on distort(x) = target, from the target itself; the Jacobian is
  // the derivative of the formula in camera.hpp.
  Vec2 x = distorted_point;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Vec2 residual = distort(x) - distorted_point;
    if (residual.norm() < 1e-15) break;
    const double u = x.x(), v = x.y(), r2 = u * u + v * v;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2 * k2 + 3 * r2 * k3);  // ∂radial/∂r²
    Eigen::Matrix2d J;
    J(0, 0) = radial + u * dradial * 2 * u + 2 * p1 * v + p2 * 6 * u;
    J(0, 1) = u * dradial * 2 * v + 2 * p1 * u + p2 * 2 * v;
    J(1, 0) = v * dradial * 2 * u + p1 * 2 * u + 2 * p2 * v;
    J(1, 1) = radial + v * dradial * 2 * v + p1 * 6 * v + 2 * p2 * u;
    x -= J.partialPivLu().solve(residual);
  }
  return x;
}

Vec2 Camera::project(const Vec3& world) const {
  const CameraConstants c(*this, false);
  double xc, yc, zc, xd, yd;
  carve_detail::to_camera(c, world.x(), world.y(), world.z(), xc, yc, zc);
  carve_detail::distort(c, xc / zc, yc / zc, xd, yd);
  return {c.fx * xd + c.cx, c.fy * yd + c.cy};
}

Vec3 Camera::ray(const Vec2& pixel) const {
  const Vec2 normalised = undistort(Vec2((pixel.x() - cx()) / fx(), (pixel.y() - cy()) / fy()));
  return (R.transpose() * Vec3(normalised.x(), normalised.y(), 1.0)).normalized();
}

double Camera::max_radius2() const {
  const double k1 = dist[0], k2 = dist[1], k3 = dist[4];
  // d/dr [r (1 + k1 r² + k2 r⁴ + k3 r⁶)] = 1 + 3 k1 s + 5 k2 s² + 7 k3 s³, s = r².
  auto slope = [&](double s) { return 1 + s * (3 * k1 + s * (5 * k2 + s * 7 * k3)); };
  if (k1 == 0 && k2 == 0 && k3 == 0) return std::numeric_limits<double>::infinity();
  // First sign change on a geometric scan up to r = 1000 (89.94° off axis),
  // then bisection.
  double previous = 0;
  for (double s = 1e-6; s <= 1e6; s *= 1.05) {
    if (slope(s) <= 0) {
      double lo = previous, hi = s;
      for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        (slope(mid) > 0 ? lo : hi) = mid;
      }
      return lo;
    }
    previous = s;
  }
  return std::numeric_limits<double>::infinity();
}

bool Camera::sees(const Vec3& world, double near, int* col, int* row) const {
  const CameraConstants c(*this);
  int u = 0, v = 0;
  if (!carve_detail::pixel_of(c, world.x(), world.y(), world.z(), near, u, v)) return false;
  if (col) *col = u;
  if (row) *row = v;
  return true;
}

// ---------------------------------------------------------------------------
// Validation and cameras.json

namespace {

constexpr int kMaxImageSide = 65536;

std::string camera_label(int index, const std::string& name) {
  std::string label = "camera " + std::to_string(index);
  if (!name.empty()) label += " (\"" + name + "\")";
  return label;
}

bool finite(const Mat3& m) { return m.allFinite(); }

// Plausible camera intrinsics (pixels; distortion coefficients are unitless).
constexpr double kMinFocal = 1e-2, kMaxFocal = 1e7, kMaxDistortion = 1e3;

std::string format_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", x);
  return text;
}

}  // namespace

std::string fit_camera_to_image(Camera& camera, int width, int height, const std::string& source) {
  if (width == camera.width && height == camera.height) return "";
  const std::string sizes = std::to_string(width) + "x" + std::to_string(height) + " but camera " + camera.name +
                            " is calibrated for " + std::to_string(camera.width) + "x" + std::to_string(camera.height);
  if (std::abs(width - camera.width) > kMaxImageSizeSlack || std::abs(height - camera.height) > kMaxImageSizeSlack)
    throw InputError(source, "image is " + sizes + " (more than " + std::to_string(kMaxImageSizeSlack) +
                                 " pixels off: another camera or a resized video?)");
  const bool inside =
      camera.cx() >= -0.5 && camera.cx() < width - 0.5 && camera.cy() >= -0.5 && camera.cy() < height - 0.5;
  if (!inside)
    throw InputError(source, "image is " + sizes + " and the principal point (" + std::to_string(camera.cx()) + ", " +
                                 std::to_string(camera.cy()) + ") lies outside it");
  camera.width = width;
  camera.height = height;
  return source + ": image is " + sizes +
         "; the principal point lies inside, so the calibration is used as is with the image's size";
}

void validate_camera(const Camera& camera, const std::string& source, int index) {
  const std::string label = camera_label(index, camera.name);
  auto fail = [&](const std::string& what) { throw InputError(source, label + ": " + what); };
  if (camera.name.empty()) fail("empty name");
  if (camera.width <= 0 || camera.height <= 0)
    fail("image size " + std::to_string(camera.width) + "x" + std::to_string(camera.height) + " is not positive");
  if (camera.width > kMaxImageSide || camera.height > kMaxImageSide)
    fail("image size " + std::to_string(camera.width) + "x" + std::to_string(camera.height) + " exceeds " +
         std::to_string(kMaxImageSide));
  const Mat3& K = camera.K;
  if (!finite(K)) fail("K has a non-finite entry");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0)) fail("K: fx and fy must be positive");
  if (K(0, 1) != 0 || K(1, 0) != 0) fail("K: must be [[fx,0,cx],[0,fy,cy],[0,0,1]] (skew and K[1][0] must be 0)");
  if (K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1) fail("K: last row must be [0, 0, 1]");
  // Sane as well as finite: a focal length of 1e300 or 1e-300 pixels, or a
  // distortion of 1e300, projects everything to one pixel or to nowhere.
  if (K(0, 0) < kMinFocal || K(1, 1) < kMinFocal || K(0, 0) > kMaxFocal || K(1, 1) > kMaxFocal)
    fail("K: fx and fy must be between " + format_number(kMinFocal) + " and " + format_number(kMaxFocal) +
         " pixels (got " + format_number(K(0, 0)) + ", " + format_number(K(1, 1)) + ")");
  if (std::abs(K(0, 2)) > kMaxImageSide * 16.0 || std::abs(K(1, 2)) > kMaxImageSide * 16.0)
    fail("K: the principal point (" + format_number(K(0, 2)) + ", " + format_number(K(1, 2)) +
         ") is far outside the image");
  for (double d : camera.dist) {
    if (!std::isfinite(d)) fail("dist has a non-finite entry");
    if (std::abs(d) > kMaxDistortion)
      fail("dist: coefficient " + format_number(d) + " is out of range (|k| <= " + format_number(kMaxDistortion) + ")");
  }
  if (!finite(camera.R)) fail("R has a non-finite entry");
  if (!so3::is_rotation(camera.R, 1e-6)) {
    const double orthogonality = (camera.R.transpose() * camera.R - Mat3::Identity()).cwiseAbs().maxCoeff();
    char text[160];
    std::snprintf(text, sizeof text, "R is not a rotation (max |RᵀR − I| = %.3g, det R = %.6g; tolerance 1e-6)",
                  orthogonality, camera.R.determinant());
    fail(text);
  }
  if (!camera.t.allFinite()) fail("t has a non-finite entry");
}

namespace {

using nlohmann::json;

int line_of_byte(const std::string& text, std::size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
}

struct FieldReader {
  const std::string& source;
  std::string label;

  [[noreturn]] void fail(const std::string& what) const { throw InputError(source, label + ": " + what); }

  const json& field(const json& object, const char* key) const {
    auto it = object.find(key);
    if (it == object.end()) fail(std::string("missing field \"") + key + "\"");
    return *it;
  }
  double number(const json& value, const std::string& what) const {
    if (!value.is_number()) fail(what + " must be a number");
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail(what + " is not finite");
    return x;
  }
  int integer(const json& object, const char* key) const {
    const json& value = field(object, key);
    if (!value.is_number_integer()) fail(std::string("\"") + key + "\" must be an integer");
    const auto v = value.get<std::int64_t>();
    if (v <= 0) fail(std::string("\"") + key + "\" = " + std::to_string(v) + " is not positive");
    if (v > kMaxImageSide)
      fail(std::string("\"") + key + "\" = " + std::to_string(v) + " exceeds " + std::to_string(kMaxImageSide));
    return static_cast<int>(v);
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(const json& value, const std::string& what) const {
    if (!value.is_array() || value.size() != N) fail(what + " must be an array of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) out[i] = number(value[i], what + "[" + std::to_string(i) + "]");
    return out;
  }
  Mat3 matrix(const json& object, const char* key) const {
    const json& value = field(object, key);
    const std::string what = std::string("\"") + key + "\"";
    if (!value.is_array() || value.size() != 3) fail(what + " must be a 3x3 array of numbers (3 rows)");
    Mat3 m;
    for (int i = 0; i < 3; ++i) {
      if (!value[i].is_array() || value[i].size() != 3)
        fail(what + " row " + std::to_string(i) + " must be an array of 3 numbers");
      for (int j = 0; j < 3; ++j)
        m(i, j) = number(value[i][j], what + "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
    }
    return m;
  }
};

}  // namespace

std::vector<Camera> parse_cameras(const std::string& text, const std::string& source) {
  json document;
  try {
    document = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(source, std::string("not valid JSON: ") + e.what(),
                     line_of_byte(text, e.byte == 0 ? 0 : e.byte - 1));
  } catch (const json::exception& e) {
    // e.g. out_of_range.406 "number overflow parsing '1e999'".
    throw InputError(source, std::string("not valid JSON: ") + e.what());
  }
  if (!document.is_object()) throw InputError(source, "expected a JSON object {\"cameras\": [...]}");
  auto list = document.find("cameras");
  if (list == document.end()) throw InputError(source, "missing field \"cameras\"");
  if (!list->is_array()) throw InputError(source, "\"cameras\" must be an array");
  if (list->empty()) throw InputError(source, "\"cameras\" is empty");

  std::vector<Camera> cameras;
  std::set<std::string> names;
  int index = 0;
  for (const json& entry : *list) {
    FieldReader read{source, camera_label(index, "")};
    if (!entry.is_object()) read.fail("must be a JSON object");
    Camera camera;
    const json& name = read.field(entry, "name");
    if (!name.is_string()) read.fail("\"name\" must be a string");
    camera.name = name.get<std::string>();
    read.label = camera_label(index, camera.name);
    if (camera.name.empty()) read.fail("empty name");
    if (camera.name.find_first_of("/\\") != std::string::npos || camera.name == "." || camera.name == "..")
      read.fail("name must not contain '/' or '\\' or be '.' or '..' (it names a silhouette folder)");
    if (!names.insert(camera.name).second) read.fail("duplicate camera name");
    camera.width = read.integer(entry, "width");
    camera.height = read.integer(entry, "height");
    camera.K = read.matrix(entry, "K");
    const json& dist = read.field(entry, "dist");
    const Eigen::Matrix<double, 5, 1> d = read.vector<5>(dist, "\"dist\" [k1, k2, p1, p2, k3]");
    for (int i = 0; i < 5; ++i) camera.dist[i] = d[i];
    camera.R = read.matrix(entry, "R");
    camera.t = read.vector<3>(read.field(entry, "t"), "\"t\"");
    validate_camera(camera, source, index);
    cameras.push_back(std::move(camera));
    ++index;
  }
  return cameras;
}

std::vector<Camera> read_cameras(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open cameras file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return parse_cameras(text.str(), path);
}

std::string format_cameras(const std::vector<Camera>& cameras) {
  json list = json::array();
  for (const Camera& c : cameras) {
    auto matrix = [](const Mat3& m) {
      json rows = json::array();
      for (int i = 0; i < 3; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2)});
      return rows;
    };
    json entry;
    entry["name"] = c.name;
    entry["width"] = c.width;
    entry["height"] = c.height;
    entry["K"] = matrix(c.K);
    entry["dist"] = {c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]};
    entry["R"] = matrix(c.R);
    entry["t"] = {c.t.x(), c.t.y(), c.t.z()};
    list.push_back(std::move(entry));
  }
  json document;
  document["cameras"] = std::move(list);
  return document.dump(1) + "\n";
}

void write_cameras(const std::string& path, const std::vector<Camera>& cameras) {
  for (std::size_t i = 0; i < cameras.size(); ++i) validate_camera(cameras[i], path, static_cast<int>(i));
  io::write_atomically(path, format_cameras(cameras));
}

}  // namespace kcgmm
