// Triangle rasterisation against pixel centres in normalised coordinates
// (exact with lens distortion), depth-buffered shading, and the procedural room.
#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/body.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace kcgmm {

namespace {

struct Projected {
  bool valid = false;
  Vec2 n = Vec2::Zero();   // normalised coordinates x/z, y/z
  Vec2 px = Vec2::Zero();  // pixel position (distorted)
  double inv_z = 0;
};

std::vector<Projected> project_all(const Camera& camera, const std::vector<Vec3>& vertices, double near) {
  std::vector<Projected> out(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Vec3 c = camera.to_camera(vertices[i]);
    if (!(c.z() > near)) continue;
    Projected& p = out[i];
    p.valid = true;
    p.n = Vec2(c.x() / c.z(), c.y() / c.z());
    const Vec2 d = camera.distorted() ? camera.distort(p.n) : p.n;
    p.px = Vec2(camera.fx() * d.x() + camera.cx(), camera.fy() * d.y() + camera.cy());
    p.inv_z = 1.0 / c.z();
  }
  return out;
}

// Calls visit(col, row, l0, l1, l2) for every pixel centre inside the triangle,
// with its barycentric coordinates in the normalised plane.
template <class Visit>
void rasterize(const Camera& camera, const std::vector<double>& nx, const std::vector<double>& ny, const Projected& a,
               const Projected& b, const Projected& c, Visit&& visit) {
  const double area = (b.n - a.n).x() * (c.n - a.n).y() - (b.n - a.n).y() * (c.n - a.n).x();
  if (!(std::abs(area) > 1e-18)) return;
  double umin = std::min({a.px.x(), b.px.x(), c.px.x()}), umax = std::max({a.px.x(), b.px.x(), c.px.x()});
  double vmin = std::min({a.px.y(), b.px.y(), c.px.y()}), vmax = std::max({a.px.y(), b.px.y(), c.px.y()});
  if (camera.distorted()) {
    // The edges bow under distortion: bound them by samples along each edge
    // (straight in the normalised plane) plus a pixel.
    const Projected* v[3] = {&a, &b, &c};
    for (int e = 0; e < 3; ++e) {
      const Projected& p = *v[e];
      const Projected& q = *v[(e + 1) % 3];
      const int samples = std::clamp(static_cast<int>((q.px - p.px).norm() / 8.0), 0, 256);
      for (int k = 1; k <= samples; ++k) {
        const Vec2 n = p.n + (q.n - p.n) * (double(k) / (samples + 1));
        const Vec2 d = camera.distort(n);
        const double u = camera.fx() * d.x() + camera.cx(), w = camera.fy() * d.y() + camera.cy();
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, w);
        vmax = std::max(vmax, w);
      }
    }
    umin -= 1;
    vmin -= 1;
    umax += 1;
    vmax += 1;
  }
  if (!(umax >= 0 && vmax >= 0 && umin <= camera.width - 1 && vmin <= camera.height - 1)) return;
  const int c0 = std::max(0, static_cast<int>(std::ceil(umin))),
            c1 = std::min(camera.width - 1, static_cast<int>(std::floor(umax)));
  const int r0 = std::max(0, static_cast<int>(std::ceil(vmin))),
            r1 = std::min(camera.height - 1, static_cast<int>(std::floor(vmax)));
  const double inv_area = 1.0 / area;
  for (int row = r0; row <= r1; ++row) {
    for (int col = c0; col <= c1; ++col) {
      const std::size_t i = static_cast<std::size_t>(row) * camera.width + col;
      const double x = nx[i], y = ny[i];
      // Edge functions, signed by the triangle's orientation.
      const double w0 = ((b.n.x() - x) * (c.n.y() - y) - (b.n.y() - y) * (c.n.x() - x)) * inv_area;
      const double w1 = ((c.n.x() - x) * (a.n.y() - y) - (c.n.y() - y) * (a.n.x() - x)) * inv_area;
      const double w2 = 1.0 - w0 - w1;
      if (w0 >= 0 && w1 >= 0 && w2 >= 0) visit(col, row, w0, w1, w2);
    }
  }
}

// Deterministic hash noise.
std::uint32_t hash(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

double lattice(int i, int j, std::uint32_t seed) {
  return hash(static_cast<std::uint32_t>(i) * 73856093U ^ static_cast<std::uint32_t>(j) * 19349663U ^ seed) /
         4294967295.0;
}

// Smooth value noise in [0, 1] at scale `cell` (m).
double value_noise(double u, double v, double cell, std::uint32_t seed) {
  const double x = u / cell, y = v / cell;
  const int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
  double fx = x - i, fy = y - j;
  fx = fx * fx * (3 - 2 * fx);
  fy = fy * fy * (3 - 2 * fy);
  const double a = lattice(i, j, seed), b = lattice(i + 1, j, seed), c = lattice(i, j + 1, seed),
               d = lattice(i + 1, j + 1, seed);
  return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
}

std::uint8_t to_byte(double v) { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

}  // namespace

CameraRenderer::CameraRenderer(Camera camera, double near) : camera_(std::move(camera)), near_(near) {
  validate_camera(camera_, "renderer");
  const std::size_t n = static_cast<std::size_t>(camera_.width) * camera_.height;
  nx_.resize(n);
  ny_.resize(n);
  for (int row = 0; row < camera_.height; ++row)
    for (int col = 0; col < camera_.width; ++col) {
      const Vec2 d((col - camera_.cx()) / camera_.fx(), (row - camera_.cy()) / camera_.fy());
      const Vec2 u = camera_.distorted() ? camera_.undistort(d) : d;
      const std::size_t i = static_cast<std::size_t>(row) * camera_.width + col;
      nx_[i] = u.x();
      ny_[i] = u.y();
    }
}

Vec2 CameraRenderer::normalised(int col, int row) const {
  const std::size_t i = static_cast<std::size_t>(row) * camera_.width + col;
  return Vec2(nx_.at(i), ny_.at(i));
}

void CameraRenderer::cover(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles, Image& mask,
                           std::uint8_t value) const {
  if (mask.width != camera_.width || mask.height != camera_.height || mask.channels != 1)
    throw OptionError("CameraRenderer::cover: mask is not " + std::to_string(camera_.width) + "x" +
                      std::to_string(camera_.height) + "x1");
  const std::vector<Projected> p = project_all(camera_, vertices, near_);
  for (const Triangle& t : triangles) {
    const Projected &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
    if (!a.valid || !b.valid || !c.valid) continue;
    rasterize(camera_, nx_, ny_, a, b, c, [&](int col, int row, double, double, double) { mask.at(col, row) = value; });
  }
}

Image CameraRenderer::silhouette(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles) const {
  Image mask(camera_.width, camera_.height, 1, 0);
  cover(vertices, triangles, mask, 255);
  return mask;
}

void CameraRenderer::shade(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles,
                           const std::vector<Vec3>& vertex_colors, Image& image, Image& mask) const {
  if (image.width != camera_.width || image.height != camera_.height || image.channels != 3)
    throw OptionError("CameraRenderer::shade: image is not the camera's size or not RGB");
  if (mask.width != camera_.width || mask.height != camera_.height || mask.channels != 1)
    throw OptionError("CameraRenderer::shade: mask is not the camera's size");
  if (vertex_colors.size() != vertices.size()) throw OptionError("CameraRenderer::shade: one colour per vertex");
  const std::vector<Projected> p = project_all(camera_, vertices, near_);
  // Scratch depth buffer reused across calls (per thread): a fresh 2.5 MB buffer
  // per camera and frame cost more in page faults than the drawing.
  static thread_local std::vector<double> inv_depth;
  inv_depth.assign(static_cast<std::size_t>(camera_.width) * camera_.height, 0.0);
  for (const Triangle& t : triangles) {
    const Projected &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
    if (!a.valid || !b.valid || !c.valid) continue;
    rasterize(camera_, nx_, ny_, a, b, c, [&](int col, int row, double l0, double l1, double l2) {
      // 1/z is linear in the normalised plane; attributes are perspective-correct.
      const double iz = l0 * a.inv_z + l1 * b.inv_z + l2 * c.inv_z;
      double& stored = inv_depth[static_cast<std::size_t>(row) * camera_.width + col];
      if (iz <= stored) return;
      stored = iz;
      const Vec3 color = (l0 * a.inv_z * vertex_colors[t[0]] + l1 * b.inv_z * vertex_colors[t[1]] +
                          l2 * c.inv_z * vertex_colors[t[2]]) /
                         iz;
      for (int ch = 0; ch < 3; ++ch) image.at(col, row, ch) = to_byte(255.0 * color[ch]);
      mask.at(col, row) = 255;
    });
  }
}

std::string SceneOptions::validate() const {
  if (!light.allFinite() || !(light.z() > 0)) return "scene light must point upward (z > 0) and be finite";
  if (!(ambient >= 0 && ambient <= 1)) return "scene ambient must be in [0, 1]";
  if (!(shadow_factor > 0 && shadow_factor <= 1)) return "scene shadow_factor must be in (0, 1]";
  if (!(image_noise >= 0 && image_noise <= 64)) return "scene image_noise must be in [0, 64] grey levels";
  if (!(tile > 0) || !std::isfinite(tile)) return "scene tile must be positive";
  return {};
}

Image render_background(const CameraRenderer& renderer, const SceneOptions& scene, Image* floor) {
  throw_if_invalid(scene.validate());
  const Camera& camera = renderer.camera();
  const Vec3 origin = camera.center();
  const Bounds& room = scene.room;
  for (int k = 0; k < 3; ++k)
    if (!(origin[k] > room.min[k] && origin[k] < room.max[k]))
      throw OptionError("render_background: camera " + camera.name + " is outside the room");
  Image image(camera.width, camera.height, 3, 0);
  if (floor) *floor = Image(camera.width, camera.height, 1, 0);
  const Mat3 Rt = camera.R.transpose();
  for (int row = 0; row < camera.height; ++row)
    for (int col = 0; col < camera.width; ++col) {
      const Vec2 n = renderer.normalised(col, row);
      const Vec3 d = Rt * Vec3(n.x(), n.y(), 1.0);
      // The nearest wall the ray leaves the room by.
      double t = std::numeric_limits<double>::infinity();
      int axis = 2;
      bool high = false;
      for (int k = 0; k < 3; ++k) {
        if (d[k] == 0) continue;
        const double tk = ((d[k] > 0 ? room.max[k] : room.min[k]) - origin[k]) / d[k];
        if (tk < t) {
          t = tk;
          axis = k;
          high = d[k] > 0;
        }
      }
      const Vec3 hit = origin + t * d;
      Vec3 rgb;
      if (axis == 2 && !high) {
        // Floor: tiles of two warm greys, grout lines, a mottled tint.
        const int i = static_cast<int>(std::floor(hit.x() / scene.tile)),
                  j = static_cast<int>(std::floor(hit.y() / scene.tile));
        const bool dark = ((i + j) & 1) != 0;
        rgb = dark ? Vec3(118, 110, 97) : Vec3(152, 143, 126);
        const double fx = hit.x() / scene.tile - i, fy = hit.y() / scene.tile - j;
        const double grout = 0.012 / scene.tile;
        if (fx < grout || fy < grout || fx > 1 - grout || fy > 1 - grout) rgb *= 0.82;
        rgb *= 0.9 + 0.2 * value_noise(hit.x(), hit.y(), 0.23, 17u);
        if (floor) floor->at(col, row) = 255;
      } else if (axis == 2) {
        rgb = Vec3(205, 205, 200);  // ceiling
      } else {
        // Walls: pale grey-green with darker vertical stripes and a skirting board.
        const double along = axis == 0 ? hit.y() : hit.x();
        const double s = along / 0.8 - std::floor(along / 0.8);
        rgb = s < 0.08 ? Vec3(138, 146, 134) : Vec3(168, 176, 162);
        if (hit.z() < 0.15) rgb = Vec3(104, 88, 74);
        rgb *= 0.92 + 0.16 * value_noise(along, hit.z(), 0.31, 29u + axis + (high ? 2u : 0u));
      }
      for (int ch = 0; ch < 3; ++ch) image.at(col, row, ch) = to_byte(rgb[ch]);
    }
  return image;
}

}  // namespace kcgmm
