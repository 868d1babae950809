// Rasterisation against analytic projections, depth order, the rig and the room.
#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/body.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace kcgmm {
namespace {

Camera test_camera(std::array<double, 5> dist = {}) {
  Camera c;
  c.name = "T";
  c.width = 160;
  c.height = 120;
  c.K << 150, 0, 79.3, 0, 152, 61.7, 0, 0, 1;
  c.dist = dist;
  // Looking along +y from (0, -3, 1), image x = world x, image y = -world z.
  c.R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  c.t = -c.R * Vec3(0.05, -3, 1.02);
  return c;
}

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Pixel centre inside the triangle of projected points (pixel plane, straight edges).
bool inside_projected(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  const double s = cross2(b - a, c - a);
  const double e0 = cross2(b - a, p - a) * s, e1 = cross2(c - b, p - b) * s, e2 = cross2(a - c, p - c) * s;
  return e0 >= 0 && e1 >= 0 && e2 >= 0;
}

TEST(BodyRender, TriangleCoverageIsThePixelCentresInsideItsProjection) {
  const Camera cam = test_camera();
  const CameraRenderer r(cam);
  const std::vector<Vec3> v = {{-0.6, 0.2, 0.5}, {0.7, -0.4, 0.8}, {0.1, 0.9, 1.9}};
  const std::vector<Triangle> t = {{0, 1, 2}};
  const Image mask = r.silhouette(v, t);
  const Vec2 a = cam.project(v[0]), b = cam.project(v[1]), c = cam.project(v[2]);
  int covered = 0, mismatched = 0;
  for (int row = 0; row < cam.height; ++row)
    for (int col = 0; col < cam.width; ++col) {
      const bool expect = inside_projected(Vec2(col, row), a, b, c);
      covered += expect;
      mismatched += expect != (mask.at(col, row) == 255);
    }
  EXPECT_GT(covered, 500);
  EXPECT_EQ(mismatched, 0);
  // The winding does not matter.
  const Image flipped = r.silhouette(v, {{0, 2, 1}});
  EXPECT_EQ(flipped.pixels, mask.pixels);
}

TEST(BodyRender, BoxSilhouetteIsTheConvexHullOfItsProjectedCorners) {
  const Camera cam = test_camera();
  const CameraRenderer r(cam);
  const Mat3 R = so3::exp(Vec3(0.4, 0.3, -0.6));
  const Vec3 centre(0.1, 0.3, 1.0), half(0.35, 0.25, 0.5);
  std::vector<Vec3> v;
  for (int k = 0; k < 8; ++k)
    v.push_back(centre +
                R * Vec3(k & 1 ? half.x() : -half.x(), k & 2 ? half.y() : -half.y(), k & 4 ? half.z() : -half.z()));
  std::vector<Triangle> t;
  const int faces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (const auto& f : faces) {
    t.push_back({f[0], f[1], f[2]});
    t.push_back({f[0], f[2], f[3]});
  }
  const Image mask = r.silhouette(v, t);
  // Convex hull of the projected corners (gift wrapping), counter-clockwise.
  std::vector<Vec2> p;
  for (const Vec3& x : v) p.push_back(cam.project(x));
  std::vector<Vec2> hull;
  int start = 0;
  for (int i = 1; i < 8; ++i)
    if (p[i].x() < p[start].x()) start = i;
  int current = start;
  do {
    hull.push_back(p[current]);
    int next = (current + 1) % 8;
    for (int i = 0; i < 8; ++i)
      if (cross2(p[next] - p[current], p[i] - p[current]) < 0) next = i;
    current = next;
  } while (current != start && hull.size() <= 8);
  int covered = 0, mismatched = 0;
  for (int row = 0; row < cam.height; ++row)
    for (int col = 0; col < cam.width; ++col) {
      bool in = true;
      for (std::size_t k = 0; k < hull.size(); ++k)
        in = in && cross2(hull[(k + 1) % hull.size()] - hull[k], Vec2(col, row) - hull[k]) >= 0;
      covered += in;
      mismatched += in != (mask.at(col, row) == 255);
    }
  EXPECT_GT(covered, 800);
  EXPECT_EQ(mismatched, 0);
}

// Möller–Trumbore: does the ray from o along d hit the triangle?
bool ray_hits(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-15) return false;
  const Vec3 s = o - a;
  const double u = s.dot(p) / det;
  const Vec3 q = s.cross(e1);
  const double w = d.dot(q) / det;
  return u >= 0 && w >= 0 && u + w <= 1 && e2.dot(q) / det > 0;
}

TEST(BodyRender, DistortedCoverageIsThePixelsWhoseRayHitsTheTriangle) {
  const Camera cam = test_camera({-0.25, 0.08, 0.002, -0.001, 0.0});
  ASSERT_TRUE(cam.distorted());
  const CameraRenderer r(cam);
  const std::vector<Vec3> v = {{-0.9, 0.0, 0.2}, {0.8, 0.3, 0.4}, {0.2, -0.2, 1.9}};
  const Image mask = r.silhouette(v, {{0, 1, 2}});
  int covered = 0, mismatched = 0;
  for (int row = 0; row < cam.height; ++row)
    for (int col = 0; col < cam.width; ++col) {
      const bool expect = ray_hits(cam.center(), cam.ray(Vec2(col, row)), v[0], v[1], v[2]);
      covered += expect;
      mismatched += expect != (mask.at(col, row) == 255);
    }
  EXPECT_GT(covered, 1500);
  EXPECT_LE(mismatched, 2);  // pixel centres within rounding of an edge
  // Distortion moved the silhouette: it differs from the undistorted one.
  const Image plain = CameraRenderer(test_camera()).silhouette(v, {{0, 1, 2}});
  EXPECT_NE(plain.pixels, mask.pixels);
}

TEST(BodyRender, TrianglesBehindTheCameraAreSkipped) {
  const CameraRenderer r(test_camera());
  const Image mask = r.silhouette({{-1, -4, 0}, {1, -4, 0}, {0, -4, 2}}, {{0, 1, 2}});
  for (auto p : mask.pixels) ASSERT_EQ(p, 0);
}

TEST(BodyRender, NearerTriangleWinsWhateverTheOrder) {
  const Camera cam = test_camera();
  const CameraRenderer r(cam);
  const std::vector<Vec3> v = {{-0.5, 0.0, 0.5}, {0.5, 0.0, 0.5}, {0.0, 0.0, 1.5},   // near (y = 0)
                               {-0.6, 1.0, 0.4}, {0.6, 1.0, 0.4}, {0.0, 1.0, 1.7}};  // far (y = 1)
  std::vector<Vec3> colors = {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  for (const std::vector<Triangle>& order :
       {std::vector<Triangle>{{0, 1, 2}, {3, 4, 5}}, std::vector<Triangle>{{3, 4, 5}, {0, 1, 2}}}) {
    Image image(cam.width, cam.height, 3, 0), drawn(cam.width, cam.height, 1, 0);
    r.shade(v, order, colors, image, drawn);
    const Vec2 c = cam.project(Vec3(0, 0, 0.9));
    const int col = static_cast<int>(std::lround(c.x())), row = static_cast<int>(std::lround(c.y()));
    EXPECT_EQ(image.at(col, row, 0), 255);
    EXPECT_EQ(image.at(col, row, 2), 0);
    EXPECT_EQ(drawn.at(col, row), 255);
  }
}

TEST(BodyRig, FourCamerasAtTheCornersOfTheSquareLookAtTheAimPoint) {
  Bounds subject{Vec3(-0.3, -5.0, 0.0), Vec3(0.3, 5.0, 1.7)};
  RigOptions o;
  const std::vector<Camera> cams = make_rig(subject, o);
  ASSERT_EQ(cams.size(), 4u);
  const double half = (10.0 + 2 * o.margin) / 2;  // the square's half side
  for (const Camera& c : cams) {
    EXPECT_EQ(c.width, 656);
    EXPECT_EQ(c.height, 490);
    const Vec3 centre = c.center();
    EXPECT_NEAR(std::abs(centre.x()), half, 1e-9) << c.name;
    EXPECT_NEAR(std::abs(centre.y()), half, 1e-9) << c.name;
    EXPECT_NEAR(centre.z(), o.aim_height + o.height_above_aim, 1e-9);
    const Vec2 aim = c.project(Vec3(0, 0, o.aim_height));
    EXPECT_NEAR(aim.x(), c.cx(), 1e-9);
    EXPECT_NEAR(aim.y(), c.cy(), 1e-9);
    // Up is up in the image: a point above the aim lands higher (smaller row).
    EXPECT_LT(c.project(Vec3(0, 0, o.aim_height + 0.5)).y(), aim.y());
    for (int k = 0; k < 8; ++k) {
      const Vec3 corner(k & 1 ? 0.3 : -0.3, k & 2 ? 5.0 : -5.0, k & 4 ? 1.7 : 0.0);
      int col, row;
      EXPECT_TRUE(c.sees(corner, 0.01, &col, &row)) << c.name << " corner " << k;
    }
  }
  // Distinct quadrants.
  EXPECT_GT(cams[0].center().x(), 0);
  EXPECT_GT(cams[0].center().y(), 0);
  EXPECT_LT(cams[2].center().x(), 0);
  EXPECT_LT(cams[2].center().y(), 0);
  // Some corner of the box is near an image edge: the focal length is the largest
  // that keeps image_margin of the half-image free.
  double margin = 1e9;
  for (const Camera& c : cams)
    for (int k = 0; k < 8; ++k) {
      const Vec2 p = c.project(Vec3(k & 1 ? 0.3 : -0.3, k & 2 ? 5.0 : -5.0, k & 4 ? 1.7 : 0.0));
      margin = std::min({margin, 1 - std::abs(p.x() - c.cx()) / c.cx(), 1 - std::abs(p.y() - c.cy()) / c.cy()});
    }
  EXPECT_NEAR(margin, o.image_margin, 1e-9);
}

TEST(BodyRig, SixCamerasEvenlyAround) {
  RigOptions o;
  o.cameras = 6;
  const std::vector<Camera> cams = make_rig(Bounds{Vec3(-0.5, -0.5, 0), Vec3(0.5, 0.5, 1.8)}, o);
  ASSERT_EQ(cams.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    const Vec3 a = cams[k].center(), b = cams[(k + 1) % 6].center();
    EXPECT_NEAR(std::atan2(a.x() * b.y() - a.y() * b.x(), a.x() * b.x() + a.y() * b.y()), std::numbers::pi / 3, 1e-9);
  }
  EXPECT_THROW(make_rig(Bounds{Vec3(1, 0, 0), Vec3(0, 1, 1)}, o), OptionError);
}

TEST(BodyRoom, FloorFlagMatchesTheRayHittingTheFloor) {
  Bounds subject{Vec3(-0.5, -0.5, 0), Vec3(0.5, 0.5, 1.8)};
  const std::vector<Camera> cams = make_rig(subject);
  SceneOptions scene;
  scene.room = Bounds{Vec3(-6, -6, 0), Vec3(6, 6, 4)};
  const CameraRenderer r(cams[0]);
  Image floor;
  const Image bg = render_background(r, scene, &floor);
  ASSERT_EQ(bg.channels, 3);
  int floor_pixels = 0, wrong = 0;
  for (int row = 0; row < bg.height; row += 7)
    for (int col = 0; col < bg.width; col += 7) {
      const Vec3 o = cams[0].center(), d = cams[0].ray(Vec2(col, row));
      // Floor when the ray reaches z = 0 inside the room's walls.
      bool expect = false;
      if (d.z() < 0) {
        const Vec3 hit = o - (o.z() / d.z()) * d;
        expect = std::abs(hit.x()) < 6 && std::abs(hit.y()) < 6;
      }
      floor_pixels += expect;
      wrong += expect != (floor.at(col, row) == 255);
    }
  EXPECT_GT(floor_pixels, 1000);
  EXPECT_LE(wrong, 2);
  // The centre of the image looks down through the aim point at the floor.
  EXPECT_EQ(floor.at(bg.width / 2, bg.height / 2), 255);
}

}  // namespace
}  // namespace kcgmm
