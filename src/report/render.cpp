// The software renderer (render.hpp): orthographic, z-buffered triangles with
// flat (voxel faces) or Gouraud (ellipsoids) shading, layers composited, lines
// and disks for the skeleton, a box filter down from the supersampled buffer.
#include <kcgmm/core/error.hpp>
#include <kcgmm/report/render.hpp>
#include <kcgmm/report/report.hpp>

#include "report/report_data.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

namespace kcgmm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDegrees = M_PI / 180.0;

// The same colours as the report's viewer (web/src/viewer.js, PALETTE).
constexpr std::uint32_t kPalette[] = {
    0xe6194b, 0x3cb44b, 0x4363d8, 0xf58231, 0x911eb4, 0x42d4f4, 0xf032e6, 0xbfef45, 0xfabed4, 0x469990,
    0xdcbeff, 0x9a6324, 0xfffac8, 0x800000, 0xaaffc3, 0x808000, 0xffd8b1, 0x000075, 0xa9a9a9, 0x2f4f4f,
};

using Color = Eigen::Vector3d;  // linear 0–1

Vec3 up_axis(const std::string& up) {
  const double sign = up[0] == '-' ? -1 : 1;
  const char axis = up.back();
  return sign * (axis == 'x' ? Vec3::UnitX() : axis == 'y' ? Vec3::UnitY() : Vec3::UnitZ());
}

// The horizontal direction of the front camera for each up axis (render.hpp).
Vec3 front_direction(const std::string& up) {
  const char axis = up.back();
  return axis == 'z' ? Vec3(0, -1, 0) : Vec3(0, 0, 1);
}

struct Camera {
  Vec3 right, up, forward;  // orthonormal; forward points into the screen
  double scale = 1;         // pixels per metre (supersampled)
  double cx = 0, cy = 0;    // screen centre of the view's origin
  int width = 0, height = 0;

  // Screen x (right), y (down), depth (along forward).
  Vec3 project(const Vec3& p) const { return {cx + scale * p.dot(right), cy - scale * p.dot(up), p.dot(forward)}; }
};

Camera make_camera(const RenderOptions& options) {
  const Vec3 u = up_axis(options.up);
  const Vec3 d0 = front_direction(options.up);
  const double az = options.view.azimuth_deg * kDegrees, el = options.view.elevation_deg * kDegrees;
  const Vec3 horizontal = std::cos(az) * d0 + std::sin(az) * u.cross(d0);
  const Vec3 to_camera = std::cos(el) * horizontal + std::sin(el) * u;
  Camera c;
  c.forward = -to_camera.normalized();
  Vec3 screen_up = u;
  if (std::abs(c.forward.dot(u)) > 0.999) screen_up = el > 0 ? -horizontal : horizontal;
  c.right = c.forward.cross(screen_up).normalized();
  c.up = c.right.cross(c.forward).normalized();
  return c;
}

struct Layer {
  int width, height;
  std::vector<float> depth;
  std::vector<Color> color;
  Layer(int w, int h)
      : width(w), height(h), depth(std::size_t(w) * h, float(kInf)), color(std::size_t(w) * h, Color::Ones()) {}
  bool covered(std::size_t i) const { return depth[i] < float(kInf); }
};

struct Vertex {
  Vec3 screen;  // x, y, depth
  Color color;
};

// Edge-function rasterisation with the top-left rule's effect approximated by
// sampling pixel centres; depth and colour interpolated linearly (orthographic).
void draw_triangle(Layer& layer, const Vertex& a, const Vertex& b, const Vertex& c) {
  const double area = (b.screen.x() - a.screen.x()) * (c.screen.y() - a.screen.y()) -
                      (b.screen.y() - a.screen.y()) * (c.screen.x() - a.screen.x());
  if (std::abs(area) < 1e-12) return;
  const int x0 = std::max(0, int(std::floor(std::min({a.screen.x(), b.screen.x(), c.screen.x()}))));
  const int x1 = std::min(layer.width - 1, int(std::ceil(std::max({a.screen.x(), b.screen.x(), c.screen.x()}))));
  const int y0 = std::max(0, int(std::floor(std::min({a.screen.y(), b.screen.y(), c.screen.y()}))));
  const int y1 = std::min(layer.height - 1, int(std::ceil(std::max({a.screen.y(), b.screen.y(), c.screen.y()}))));
  for (int y = y0; y <= y1; ++y) {
    const double py = y + 0.5;
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5;
      const double w0 = ((b.screen.x() - px) * (c.screen.y() - py) - (b.screen.y() - py) * (c.screen.x() - px)) / area;
      const double w1 = ((c.screen.x() - px) * (a.screen.y() - py) - (c.screen.y() - py) * (a.screen.x() - px)) / area;
      const double w2 = 1 - w0 - w1;
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      const double z = w0 * a.screen.z() + w1 * b.screen.z() + w2 * c.screen.z();
      const std::size_t i = std::size_t(y) * layer.width + x;
      if (z >= layer.depth[i]) continue;
      layer.depth[i] = float(z);
      layer.color[i] = w0 * a.color + w1 * b.color + w2 * c.color;
    }
  }
}

struct Lighting {
  Vec3 light;  // unit, toward the light
  Vec3 view;   // unit, toward the camera
  double shade(const Vec3& normal) const { return 0.38 + 0.62 * std::max(0.0, normal.dot(light)); }
  double specular(const Vec3& normal) const {
    const Vec3 h = (light + view).normalized();
    return 0.25 * std::pow(std::max(0.0, normal.dot(h)), 32);
  }
};

void draw_voxels(Layer& layer, const Camera& camera, const Lighting& lighting, const PointSet& voxels, double size) {
  static const Vec3 normals[6] = {Vec3::UnitX(),  -Vec3::UnitX(), Vec3::UnitY(),
                                  -Vec3::UnitY(), Vec3::UnitZ(),  -Vec3::UnitZ()};
  const Color base(0.74, 0.74, 0.76);
  const double h = size / 2;
  for (const Vec3& n : normals) {
    if (n.dot(camera.forward) >= 0) continue;  // faces away from the camera
    // Two axes spanning the face.
    const int axis = n.x() != 0 ? 0 : n.y() != 0 ? 1 : 2;
    Vec3 e1 = Vec3::Zero(), e2 = Vec3::Zero();
    e1[(axis + 1) % 3] = h;
    e2[(axis + 2) % 3] = h;
    const Color color = base * lighting.shade(n);
    // The face's corners relative to the voxel centre, projected once.
    const Vec3 offsets[4] = {n * h - e1 - e2, n * h + e1 - e2, n * h + e1 + e2, n * h - e1 + e2};
    Vec3 projected[4];
    for (int k = 0; k < 4; ++k) projected[k] = camera.project(offsets[k]) - Vec3(camera.cx, camera.cy, 0);
    for (std::size_t p = 0; p < voxels.size(); ++p) {
      const Vec3 centre = camera.project(Vec3(voxels.x[p], voxels.y[p], voxels.z[p]));
      Vertex v[4];
      for (int k = 0; k < 4; ++k) v[k] = {centre + projected[k], color};
      draw_triangle(layer, v[0], v[1], v[2]);
      draw_triangle(layer, v[0], v[2], v[3]);
    }
  }
}

Color palette_color(int segment) {
  const std::array<std::uint8_t, 3> c = segment_color(segment);
  return Color(c[0], c[1], c[2]) / 255.0;
}

// A unit sphere as a latitude-longitude grid.
struct SphereMesh {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;
};

const SphereMesh& unit_sphere() {
  static const SphereMesh mesh = [] {
    SphereMesh m;
    constexpr int kLat = 24, kLon = 48;
    for (int i = 0; i <= kLat; ++i) {
      const double theta = M_PI * i / kLat;
      for (int j = 0; j < kLon; ++j) {
        const double phi = 2 * M_PI * j / kLon;
        m.points.emplace_back(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      }
    }
    for (int i = 0; i < kLat; ++i)
      for (int j = 0; j < kLon; ++j) {
        const int a = i * kLon + j, b = i * kLon + (j + 1) % kLon, c = a + kLon, d = b + kLon;
        m.triangles.push_back({a, c, b});
        m.triangles.push_back({b, c, d});
      }
    return m;
  }();
  return mesh;
}

// World-space vertices and normals of segment s's ellipsoid.
void ellipsoid(const Model& model, const Pose& pose, int s, double sigma, std::vector<Vec3>& points,
               std::vector<Vec3>& normals) {
  const SphereMesh& sphere = unit_sphere();
  const Vec3 axes = sigma * model.segments[s].lambda.cwiseSqrt();
  const ComponentState& c = pose.components[s];
  points.resize(sphere.points.size());
  normals.resize(sphere.points.size());
  for (std::size_t k = 0; k < sphere.points.size(); ++k) {
    points[k] = c.mu + c.R * axes.cwiseProduct(sphere.points[k]);
    normals[k] = (c.R * sphere.points[k].cwiseQuotient(axes)).normalized();
  }
}

void draw_ellipsoids(Layer& layer, const Camera& camera, const Lighting& lighting, const Model& model, const Pose& pose,
                     double sigma) {
  const SphereMesh& sphere = unit_sphere();
  std::vector<Vec3> points, normals;
  std::vector<Vertex> vertices;
  for (int s = 0; s < model.num_segments(); ++s) {
    ellipsoid(model, pose, s, sigma, points, normals);
    const Color base = palette_color(s);
    vertices.resize(points.size());
    for (std::size_t k = 0; k < points.size(); ++k) {
      const Color lit = base * lighting.shade(normals[k]) + Color::Constant(lighting.specular(normals[k]));
      vertices[k] = {camera.project(points[k]), lit.cwiseMin(1.0)};
    }
    for (const auto& t : sphere.triangles) draw_triangle(layer, vertices[t[0]], vertices[t[1]], vertices[t[2]]);
  }
}

struct Canvas {
  int width, height;
  std::vector<Color>& color;
  void blend(int x, int y, const Color& c, double alpha) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    Color& p = color[std::size_t(y) * width + x];
    p = (1 - alpha) * p + alpha * c;
  }
  void disk(double cx, double cy, double r, const Color& c) {
    for (int y = int(std::floor(cy - r)); y <= int(std::ceil(cy + r)); ++y)
      for (int x = int(std::floor(cx - r)); x <= int(std::ceil(cx + r)); ++x) {
        const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
        if (d <= r) blend(x, y, c, 1.0);
      }
  }
  // A line of width 2r as a capsule.
  void line(const Vec3& a, const Vec3& b, double r, const Color& c) {
    const double x0 = std::min(a.x(), b.x()) - r, x1 = std::max(a.x(), b.x()) + r;
    const double y0 = std::min(a.y(), b.y()) - r, y1 = std::max(a.y(), b.y()) + r;
    const Eigen::Vector2d p0(a.x(), a.y()), d(b.x() - a.x(), b.y() - a.y());
    const double length2 = d.squaredNorm();
    for (int y = int(std::floor(y0)); y <= int(std::ceil(y1)); ++y)
      for (int x = int(std::floor(x0)); x <= int(std::ceil(x1)); ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        const double t = length2 > 0 ? std::clamp((q - p0).dot(d) / length2, 0.0, 1.0) : 0.0;
        if ((q - (p0 + t * d)).norm() <= r) blend(x, y, c, 1.0);
      }
  }
};

// Positions of the skeleton's nodes (report_data.hpp: points, then segment
// centres); NaN where unknown. A missing centre is the mean of the points
// joined to it.
std::vector<Vec3> skeleton_nodes(const Model& model, const std::map<std::string, Vec3>& joints, const Pose* pose,
                                 const std::vector<std::pair<int, int>>& edges) {
  const std::vector<std::string> names = report::point_names(model);
  const Vec3 missing = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<Vec3> nodes(names.size() + model.segments.size(), missing);
  for (std::size_t p = 0; p < names.size(); ++p)
    if (const auto it = joints.find(names[p]); it != joints.end()) nodes[p] = it->second;
  for (int s = 0; s < model.num_segments(); ++s) {
    Vec3& node = nodes[names.size() + s];
    if (pose) {
      node = pose->components[s].mu;
      continue;
    }
    Vec3 sum = Vec3::Zero();
    int n = 0;
    for (const auto& [a, b] : edges)
      if (a == int(names.size()) + s && nodes[b].allFinite()) sum += nodes[b], ++n;
    if (n) node = sum / n;
  }
  return nodes;
}

void draw_skeleton(Canvas& canvas, const Camera& camera, const std::vector<Vec3>& nodes,
                   const std::vector<std::pair<int, int>>& edges, std::size_t num_points, double line_radius,
                   double joint_radius, const Color& line_color, const Color& joint_color, double halo = 0) {
  if (halo > 0) {  // a white outline sets the lines apart from ellipsoids of a similar colour
    for (const auto& [a, b] : edges)
      if (nodes[a].allFinite() && nodes[b].allFinite())
        canvas.line(camera.project(nodes[a]), camera.project(nodes[b]), line_radius + halo, Color::Ones());
    for (std::size_t p = 0; p < num_points; ++p)
      if (nodes[p].allFinite()) {
        const Vec3 s = camera.project(nodes[p]);
        canvas.disk(s.x(), s.y(), joint_radius + halo, Color::Ones());
      }
  }
  for (const auto& [a, b] : edges)
    if (nodes[a].allFinite() && nodes[b].allFinite())
      canvas.line(camera.project(nodes[a]), camera.project(nodes[b]), line_radius, line_color);
  for (std::size_t p = 0; p < num_points; ++p)
    if (nodes[p].allFinite()) {
      const Vec3 s = camera.project(nodes[p]);
      canvas.disk(s.x(), s.y(), joint_radius, joint_color);
    }
}

// Extent of what is drawn in the camera's right/up coordinates.
void fit_view(Camera& camera, const RenderScene& scene, const RenderOptions& options, const std::vector<Vec3>& extra) {
  double x0 = kInf, x1 = -kInf, y0 = kInf, y1 = -kInf;
  auto add = [&](const Vec3& p) {
    if (!p.allFinite()) return;
    const double x = p.dot(camera.right), y = p.dot(camera.up);
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  if (scene.voxels && options.voxels)
    for (std::size_t p = 0; p < scene.voxels->size(); ++p)
      add(Vec3(scene.voxels->x[p], scene.voxels->y[p], scene.voxels->z[p]));
  if (scene.pose && options.ellipsoids) {
    std::vector<Vec3> points, normals;
    for (int s = 0; s < scene.model->num_segments(); ++s) {
      ellipsoid(*scene.model, *scene.pose, s, options.sigma, points, normals);
      for (const Vec3& p : points) add(p);
    }
  }
  for (const Vec3& p : extra) add(p);
  if (x0 > x1) x0 = x1 = y0 = y1 = 0;
  const double w = std::max(x1 - x0, 1e-3), h = std::max(y1 - y0, 1e-3);
  const double usable_w = camera.width * (1 - 2 * options.margin), usable_h = camera.height * (1 - 2 * options.margin);
  camera.scale = std::min(usable_w / w, usable_h / h);
  camera.cx = camera.width / 2.0 - camera.scale * (x0 + x1) / 2;
  camera.cy = camera.height / 2.0 + camera.scale * (y0 + y1) / 2;
}

}  // namespace

std::array<std::uint8_t, 3> segment_color(int segment) {
  const std::uint32_t c = kPalette[std::size_t(segment) % std::size(kPalette)];
  return {std::uint8_t(c >> 16), std::uint8_t(c >> 8), std::uint8_t(c)};
}

View parse_view(const std::string& text) {
  static const std::map<std::string, View> named = {{"front", {0, 0}},   {"back", {180, 0}},  {"side", {90, 0}},
                                                    {"left", {90, 0}},   {"right", {-90, 0}}, {"top", {0, 90}},
                                                    {"bottom", {0, -90}}};
  if (const auto it = named.find(text); it != named.end()) return it->second;
  const std::size_t comma = text.find(',');
  if (comma != std::string::npos) {
    try {
      std::size_t used_a = 0, used_e = 0;
      const std::string a = text.substr(0, comma), e = text.substr(comma + 1);
      View v{std::stod(a, &used_a), std::stod(e, &used_e)};
      if (used_a == a.size() && used_e == e.size() && std::isfinite(v.azimuth_deg) && std::isfinite(v.elevation_deg)) {
        if (v.elevation_deg < -90 || v.elevation_deg > 90)
          throw OptionError("view \"" + text + "\": elevation must be in [-90, 90] degrees");
        return v;
      }
    } catch (const std::logic_error&) {
    }
  }
  throw OptionError("view \"" + text +
                    "\" is not front, back, side, left, right, top, bottom or AZIMUTH,ELEVATION (degrees)");
}

std::string RenderOptions::validate() const {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    return "RenderOptions.width and height must be in [16, 8192] pixels";
  if (supersample < 1 || supersample > 4) return "RenderOptions.supersample must be 1 to 4";
  static const std::set<std::string> axes = {"x", "y", "z", "-x", "-y", "-z", "+x", "+y", "+z"};
  if (!axes.count(up)) return "RenderOptions.up must be one of x, y, z, -x, -y, -z (got \"" + up + "\")";
  if (!(sigma > 0 && sigma <= 5)) return "RenderOptions.sigma must be in (0, 5]";
  if (!(margin >= 0 && margin < 0.45)) return "RenderOptions.margin must be in [0, 0.45)";
  if (!std::isfinite(view.azimuth_deg) || !(view.elevation_deg >= -90 && view.elevation_deg <= 90))
    return "RenderOptions.view: elevation must be in [-90, 90] degrees";
  return "";
}

Image render_scene(const RenderScene& scene, const RenderOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError(why);
  if (!scene.model) throw OptionError("RenderScene.model is not set");
  const Model& model = *scene.model;
  if (scene.pose && scene.pose->components.size() != model.segments.size())
    throw OptionError("RenderScene.pose has " + std::to_string(scene.pose->components.size()) +
                      " components, the model " + std::to_string(model.segments.size()));
  const int S = options.supersample;
  Camera camera = make_camera(options);
  camera.width = options.width * S;
  camera.height = options.height * S;

  const std::vector<std::pair<int, int>> edges = report::skeleton_edges(model);
  const std::size_t num_points = report::point_names(model).size();
  std::vector<Vec3> estimate_nodes, truth_nodes;
  if (scene.joints && options.skeleton) estimate_nodes = skeleton_nodes(model, *scene.joints, scene.pose, edges);
  if (scene.truth_joints && options.truth) truth_nodes = skeleton_nodes(model, *scene.truth_joints, nullptr, edges);
  std::vector<Vec3> extra = estimate_nodes;
  extra.insert(extra.end(), truth_nodes.begin(), truth_nodes.end());
  fit_view(camera, scene, options, extra);

  Lighting lighting;
  lighting.view = -camera.forward;
  lighting.light = (-camera.forward * 0.8 + camera.up * 0.55 - camera.right * 0.3).normalized();

  Layer voxels(camera.width, camera.height), ellipsoids(camera.width, camera.height);
  if (scene.voxels && options.voxels && !scene.voxels->empty()) {
    double size = scene.voxels->voxel_size;
    if (!(size > 0)) size = 2.0 / camera.scale;  // a point cloud: two pixels
    draw_voxels(voxels, camera, lighting, *scene.voxels, size);
  }
  if (scene.pose && options.ellipsoids)
    draw_ellipsoids(ellipsoids, camera, lighting, model, *scene.pose, options.sigma);

  // Composite: the ellipsoid layer over the voxel layer. A 2σ ellipsoid's
  // surface lies about on its voxels' surface, so "in front" has a tolerance of
  // three voxels in depth: without it the two surfaces interleave.
  const double tolerance = scene.voxels ? 3.0 * std::max(scene.voxels->voxel_size, 2.0 / camera.scale) : 0.0;
  std::vector<Color> out(voxels.color.size(), Color::Ones());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Color below = voxels.covered(i) ? voxels.color[i] : Color::Ones();
    if (!ellipsoids.covered(i)) {
      out[i] = below;
      continue;
    }
    const bool in_front = !voxels.covered(i) || ellipsoids.depth[i] <= voxels.depth[i] + tolerance;
    const double alpha = in_front ? 0.82 : 0.4;
    out[i] = alpha * ellipsoids.color[i] + (1 - alpha) * below;
  }

  Canvas canvas{camera.width, camera.height, out};
  const double unit = S * std::max(1.0, std::min(options.width, options.height) / 400.0);
  if (!truth_nodes.empty())
    draw_skeleton(canvas, camera, truth_nodes, edges, num_points, 1.0 * unit, 2.6 * unit, Color(0.0, 0.62, 0.30),
                  Color(0.0, 0.62, 0.30), 0.8 * unit);
  if (!estimate_nodes.empty())
    draw_skeleton(canvas, camera, estimate_nodes, edges, num_points, 1.0 * unit, 2.2 * unit, Color(0.1, 0.1, 0.1),
                  Color(0.05, 0.05, 0.05));

  Image image(options.width, options.height, 3);
  for (int y = 0; y < options.height; ++y)
    for (int x = 0; x < options.width; ++x) {
      Color sum = Color::Zero();
      for (int dy = 0; dy < S; ++dy)
        for (int dx = 0; dx < S; ++dx) sum += out[std::size_t(y * S + dy) * camera.width + (x * S + dx)];
      sum /= double(S * S);
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = std::uint8_t(std::lround(255 * std::clamp(sum[c], 0.0, 1.0)));
    }
  return image;
}

std::vector<RenderedFrame> render_poses(const Model& model, const std::vector<PoseRecord>& estimate,
                                        const std::string& poses_name, const std::vector<PoseRecord>* truth,
                                        const FrameSource* frames, const RenderSelection& selection,
                                        const RenderOptions& options, const std::string& out_dir,
                                        const ProgressCallback& progress) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError(why);
  if (selection.every < 0) throw OptionError("RenderSelection.every must be ≥ 0");
  if (estimate.empty()) throw InputError(poses_name, "no pose records");
  std::vector<std::size_t> order(estimate.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return estimate[a].frame < estimate[b].frame; });

  std::vector<std::size_t> chosen;
  if (selection.frame) {
    for (const std::size_t i : order)
      if (estimate[i].frame == *selection.frame) chosen.push_back(i);
    if (chosen.empty())
      throw InputError(poses_name, "no record of frame " + std::to_string(*selection.frame) +
                                       " (the poses hold frames " + std::to_string(estimate[order.front()].frame) +
                                       "–" + std::to_string(estimate[order.back()].frame) + ")");
  } else {
    const std::size_t step = selection.every > 0 ? std::size_t(selection.every) : 1;
    for (std::size_t k = 0; k < order.size(); k += step) chosen.push_back(order[k]);
  }
  std::vector<long> files;
  if (frames) files = match_frame_files(estimate, *frames);
  std::map<long, const PoseRecord*> truth_by_frame;
  if (truth)
    for (const PoseRecord& t : *truth) truth_by_frame[t.frame] = &t;

  std::filesystem::create_directories(out_dir);
  std::vector<RenderedFrame> out;
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    const PoseRecord& record = estimate[chosen[k]];
    const Pose pose = pose_from_record(model, record, poses_name);
    PointSet voxels;
    if (frames && files[chosen[k]] >= 0) voxels = frames->load(std::size_t(files[chosen[k]]));
    RenderScene scene;
    scene.model = &model;
    scene.pose = &pose;
    scene.joints = &record.joints;
    scene.voxels = frames ? &voxels : nullptr;
    if (const auto it = truth_by_frame.find(record.frame); it != truth_by_frame.end())
      scene.truth_joints = &it->second->joints;
    const Image image = render_scene(scene, options);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06ld.png", record.frame);
    const std::string path = (std::filesystem::path(out_dir) / name).string();
    write_png(path, image);
    out.push_back({record.frame, path, voxels.size()});
    if (progress) progress(k + 1, chosen.size());
  }
  return out;
}

}  // namespace kcgmm
