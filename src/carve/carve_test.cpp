// Visual-hull carving: octree = per-voxel rule, analytic shapes, the
// visibility rule, errors, the real capture sample.
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/core/error.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

// A camera at `position` looking at `target`, world Z up (OpenCV axes: x right,
// y down, z forward).
Camera look_at(const std::string& name, const Vec3& position, const Vec3& target, double f = 490, int width = 656,
               int height = 490) {
  Camera c;
  c.name = name;
  c.width = width;
  c.height = height;
  c.K << f, 0, (width - 1) / 2.0, 0, f, (height - 1) / 2.0, 0, 0, 1;
  const Vec3 forward = (target - position).normalized();
  const Vec3 right = forward.cross(Vec3::UnitZ()).normalized();
  const Vec3 down = forward.cross(right);
  c.R.row(0) = right;
  c.R.row(1) = down;
  c.R.row(2) = forward;
  c.t = -c.R * position;
  return c;
}

// n cameras on a ring of `radius` around the origin, alternately `elevation`
// degrees above and below the equator.
std::vector<Camera> ring(int n, double radius, double elevation_degrees) {
  std::vector<Camera> cameras;
  for (int i = 0; i < n; ++i) {
    const double azimuth = 2 * std::numbers::pi * i / n;
    const double elevation = (i % 2 ? -1 : 1) * elevation_degrees * std::numbers::pi / 180;
    const Vec3 p = radius * Vec3(std::cos(azimuth) * std::cos(elevation), std::sin(azimuth) * std::cos(elevation),
                                 std::sin(elevation));
    cameras.push_back(look_at("C" + std::to_string(i + 1), p, Vec3::Zero()));
  }
  return cameras;
}

// Ray-object tests from `origin` along `direction`, t > 0.
using Shape = std::function<bool(const Vec3& origin, const Vec3& direction)>;

Shape sphere(const Vec3& centre, double r) {
  return [=](const Vec3& o, const Vec3& d) {
    const Vec3 oc = o - centre;
    const double b = oc.dot(d) / d.squaredNorm(), c = (oc.squaredNorm() - r * r) / d.squaredNorm();
    const double disc = b * b - c;
    return disc >= 0 && -b + std::sqrt(disc) > 0;
  };
}

Shape box(const Vec3& lo, const Vec3& hi) {
  return [=](const Vec3& o, const Vec3& d) {
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0) {
        if (o[a] < lo[a] || o[a] > hi[a]) return false;
        continue;
      }
      double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    return t0 <= t1;
  };
}

// The silhouette: pixel centres whose viewing ray hits the shape.
Image render(const Camera& camera, const Shape& shape) {
  Image mask(camera.width, camera.height, 1);
  mask.source = "render:" + camera.name;
  const Vec3 centre = camera.center();
  for (int row = 0; row < camera.height; ++row)
    for (int col = 0; col < camera.width; ++col)
      if (shape(centre, camera.ray(Vec2(col, row)))) mask.at(col, row) = 255;
  return mask;
}

std::vector<Image> render_all(const std::vector<Camera>& cameras, const Shape& shape) {
  std::vector<Image> masks;
  for (const Camera& c : cameras) masks.push_back(render(c, shape));
  return masks;
}

std::size_t count(const VoxelGrid& grid) {
  std::size_t n = 0;
  for (auto v : grid.occupied) n += v != 0;
  return n;
}

// The analytic visual hull at the voxel centres: every camera that sees the
// centre sees the shape along the ray through it, and at least min_views see it.
std::size_t analytic_hull_count(const std::vector<Camera>& cameras, const Shape& shape, const VoxelGrid& layout,
                                int min_views, double near) {
  std::size_t n = 0;
  for (int i = 0; i < layout.dims[0]; ++i)
    for (int j = 0; j < layout.dims[1]; ++j)
      for (int k = 0; k < layout.dims[2]; ++k) {
        const Vec3 p = layout.center(i, j, k);
        int seen = 0;
        bool inside = true;
        for (const Camera& c : cameras) {
          if (!c.sees(p, near)) continue;
          ++seen;
          if (!shape(c.center(), p - c.center())) {
            inside = false;
            break;
          }
        }
        n += inside && seen >= min_views;
      }
  return n;
}

TEST(Carve, SphereHullMatchesAnalyticVisualHullAndVolume) {
  const auto cameras = ring(8, 3.0, 25);
  const double r = 0.3;
  const Shape shape = sphere(Vec3::Zero(), r);
  CarveOptions options;
  options.voxel_size = 0.01;
  Carver carver(cameras, {Vec3::Constant(-0.4), Vec3::Constant(0.4)}, options);
  CarveReport report;
  const VoxelGrid grid = carver.carve(render_all(cameras, shape), &report);
  const double carved = static_cast<double>(count(grid));
  EXPECT_EQ(report.occupied_voxels, count(grid));
  const double analytic = static_cast<double>(analytic_hull_count(cameras, shape, carver.layout(), 2, options.near));
  const double sphere_voxels = 4.0 / 3.0 * std::numbers::pi * r * r * r / std::pow(options.voxel_size, 3);
  std::printf("sphere: carved %.0f, analytic hull %.0f, sphere %.0f voxels (hull/sphere %.4f)\n", carved, analytic,
              sphere_voxels, carved / sphere_voxels);
  // Pixel quantisation of the silhouettes is the only difference from the analytic hull.
  EXPECT_NEAR(carved / analytic, 1.0, 0.01);
  // The hull contains the sphere; from 8 views it is only a little larger.
  EXPECT_GT(carved / sphere_voxels, 0.995);
  EXPECT_LT(carved / sphere_voxels, 1.10);
}

TEST(Carve, GrownSilhouettesGiveTheHullOfTheGrownSphere) {
  // A sphere's silhouette grown by g pixels is the silhouette of a sphere whose
  // angular radius is larger by g / f: from distance D, radius
  // D sin(asin(r / D) + g / f). Its carved hull holds the ungrown one.
  const auto cameras = ring(8, 3.0, 25);
  const double r = 0.3, D = 3.0, f = 490;
  const Shape shape = sphere(Vec3::Zero(), r);
  CarveOptions options;
  options.voxel_size = 0.01;
  const Bounds bounds{Vec3::Constant(-0.45), Vec3::Constant(0.45)};
  const std::vector<Image> masks = render_all(cameras, shape);
  const VoxelGrid own = Carver(cameras, bounds, options).carve(masks);
  for (int g : {1, 3}) {
    options.grow_px = g;
    Carver carver(cameras, bounds, options);
    const VoxelGrid grown = carver.carve(masks);
    std::size_t lost = 0;
    for (std::size_t v = 0; v < own.occupied.size(); ++v) lost += own.occupied[v] && !grown.occupied[v];
    EXPECT_EQ(lost, 0u) << "grow " << g;
    const double R = D * std::sin(std::asin(r / D) + g / f);
    const double analytic =
        static_cast<double>(analytic_hull_count(cameras, sphere(Vec3::Zero(), R), carver.layout(), 2, options.near));
    std::printf("grow %d px: carved %zu voxels, hull of the sphere of radius %.4f m: %.0f (ungrown %zu)\n", g,
                count(grown), R, analytic, count(own));
    EXPECT_NEAR(static_cast<double>(count(grown)) / analytic, 1.0, 0.02) << "grow " << g;
  }
  options.grow_px = 65;
  EXPECT_THROW(Carver(cameras, bounds, options), OptionError);
}

TEST(Carve, BoxHullMatchesAnalyticVisualHullAndVolume) {
  auto cameras = ring(8, 3.0, 25);
  // Plus one straight overhead: it cuts the corners the ring leaves.
  cameras.push_back(look_at("top", Vec3(0.01, 0.02, 3.0), Vec3::Zero()));
  const Vec3 lo(-0.2, -0.15, -0.3), hi(0.2, 0.15, 0.3);
  const Shape shape = box(lo, hi);
  CarveOptions options;
  options.voxel_size = 0.01;
  Carver carver(cameras, {Vec3::Constant(-0.45), Vec3::Constant(0.45)}, options);
  const VoxelGrid grid = carver.carve(render_all(cameras, shape));
  const double carved = static_cast<double>(count(grid));
  const double analytic = static_cast<double>(analytic_hull_count(cameras, shape, carver.layout(), 2, options.near));
  const double box_voxels = (hi - lo).prod() / std::pow(options.voxel_size, 3);
  std::printf("box: carved %.0f, analytic hull %.0f, box %.0f voxels (hull/box %.4f)\n", carved, analytic, box_voxels,
              carved / box_voxels);
  EXPECT_NEAR(carved / analytic, 1.0, 0.01);
  // The ring's views leave wedges along the box's edges (the analytic hull
  // has them too): the hull is 13-14 % larger than the box here.
  EXPECT_GT(carved / box_voxels, 0.995);
  EXPECT_LT(carved / box_voxels, 1.15);
  // Every voxel centre inside the box is kept (the hull contains the object).
  std::size_t missed = 0;
  for (int i = 0; i < grid.dims[0]; ++i)
    for (int j = 0; j < grid.dims[1]; ++j)
      for (int k = 0; k < grid.dims[2]; ++k) {
        const Vec3 p = grid.center(i, j, k);
        const bool in_box = (p.array() > lo.array() + 0.006).all() && (p.array() < hi.array() - 0.006).all();
        missed += in_box && !grid.occupied[grid.index(i, j, k)];
      }
  EXPECT_EQ(missed, 0u);
}

// Random blobs and speckle, so that the octree meets every kind of cell.
Image random_mask(const Camera& camera, std::mt19937& rng, const Shape& shape) {
  Image mask = render(camera, shape);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int blob = 0; blob < 6; ++blob) {
    const double cx = unit(rng) * camera.width, cy = unit(rng) * camera.height;
    const double ax = 20 + 150 * unit(rng), ay = 20 + 150 * unit(rng);
    for (int row = 0; row < camera.height; ++row)
      for (int col = 0; col < camera.width; ++col)
        if (std::pow((col - cx) / ax, 2) + std::pow((row - cy) / ay, 2) < 1) mask.at(col, row) = 255;
  }
  for (int speckle = 0; speckle < 400; ++speckle)
    mask.at(static_cast<int>(unit(rng) * camera.width), static_cast<int>(unit(rng) * camera.height)) ^= 255;
  for (int hole = 0; hole < 300; ++hole) {  // mid-grey values: < 128 background, ≥ 128 subject
    const int col = static_cast<int>(unit(rng) * camera.width), row = static_cast<int>(unit(rng) * camera.height);
    mask.at(col, row) = hole % 2 ? 127 : 128;
  }
  return mask;
}

TEST(Carve, OctreeEqualsPerVoxelRuleExactly) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::vector<Camera> cameras;
  for (int i = 0; i < 5; ++i) {
    const double azimuth = 2 * std::numbers::pi * i / 5 + 0.3 * unit(rng);
    const Vec3 p(2.5 * std::cos(azimuth), 2.5 * std::sin(azimuth), 0.8 * unit(rng));
    Camera c = look_at("D" + std::to_string(i), p, Vec3(0.3 * unit(rng), 0.3 * unit(rng), 0.2 * unit(rng)),
                       800 + 150 * unit(rng));
    c.dist = {0.15 * unit(rng), 0.05 * unit(rng), 0.003 * unit(rng), 0.003 * unit(rng), 0.01 * unit(rng)};
    cameras.push_back(c);
  }
  // Strong barrel distortion, whose fold-back radius lies inside the grid's footprint.
  Camera barrel = look_at("barrel", Vec3(0.3, -1.4, 0.5), Vec3::Zero(), 250);
  barrel.dist = {-0.4, 0.02, 0, 0, 0};
  cameras.push_back(barrel);
  // A camera inside the grid's bounds: part of the grid is behind it.
  cameras.push_back(look_at("inside", Vec3(0.9, 0.9, 0.2), Vec3(0.0, 0.1, 0.0), 300));
  const Shape shape = sphere(Vec3(0.05, -0.02, 0.03), 0.35);
  std::vector<Image> masks;
  for (const Camera& c : cameras) masks.push_back(random_mask(c, rng, shape));

  std::vector<std::size_t> kept;
  for (int min_views : {1, 2, 3}) {
    CarveOptions options;
    options.voxel_size = 0.03;
    options.min_views = min_views;
    // Bounds not a power of two, reaching outside several cameras' views.
    Carver carver(cameras, {Vec3(-1.1, -1.0, -0.8), Vec3(1.15, 1.1, 0.85)}, options);
    CarveReport report;
    const VoxelGrid fast = carver.carve(masks, &report);
    const VoxelGrid slow = carver.carve_per_voxel(masks);
    ASSERT_EQ(fast.dims, slow.dims);
    std::size_t differ = 0;
    for (std::size_t v = 0; v < fast.occupied.size(); ++v) differ += fast.occupied[v] != slow.occupied[v];
    EXPECT_EQ(differ, 0u) << "min_views " << min_views;
    EXPECT_EQ(report.occupied_voxels, count(slow));
    // The reported occupied box is the tight one.
    const VoxelGrid tight = cropped_to_occupied(slow),
                    boxed = cropped_to_box(fast, report.occupied_min, report.occupied_max);
    EXPECT_EQ(boxed.dims, tight.dims);
    EXPECT_EQ(boxed.origin, tight.origin);
    EXPECT_EQ(boxed.occupied, tight.occupied);
    // Not trivial: kept voxels, and fewer projections than brute force.
    EXPECT_GT(count(slow), 2000u);
    EXPECT_LT(report.voxel_tests, fast.occupied.size() * cameras.size() / 4);
    std::printf("min_views %d: %zu voxels kept of %zu, %zu cells, %zu point tests\n", min_views, count(slow),
                fast.occupied.size(), report.cells_visited, report.voxel_tests);
    kept.push_back(count(slow));
  }
  // The grid reaches where only one or two cameras see: min_views matters.
  EXPECT_GT(kept[0], kept[1]);
  EXPECT_GT(kept[1], kept[2]);
}

TEST(Carve, ResultDoesNotDependOnThreadCount) {
  const auto cameras = ring(4, 3.0, 20);
  const auto masks = render_all(cameras, sphere(Vec3::Zero(), 0.3));
  CarveOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const Bounds bounds{Vec3::Constant(-0.5), Vec3::Constant(0.5)};
  EXPECT_EQ(Carver(cameras, bounds, one).carve(masks).occupied, Carver(cameras, bounds, two).carve(masks).occupied);
}

TEST(Carve, CroppedCarvesOfASequenceEqualTheFullGridsCropped) {
  // One Carver over frames whose hulls move, shrink, vanish and come back,
  // on one thread and on two (the octree's tasks' boxes merged).
  const auto cameras = ring(4, 3.0, 20);
  const Bounds bounds{Vec3::Constant(-0.8), Vec3::Constant(0.8)};
  CarveOptions two;
  two.threads = 2;
  Carver kept(cameras, bounds), fresh(cameras, bounds), threaded(cameras, bounds, two);
  const std::vector<Shape> frames = {sphere(Vec3(-0.3, 0.2, 0.1), 0.35), sphere(Vec3(0.4, -0.3, 0.0), 0.2),
                                     sphere(Vec3(0.4, -0.3, 0.0), 0.05), sphere(Vec3(5, 5, 5), 0.1),
                                     sphere(Vec3(0.0, 0.0, -0.2), 0.45)};
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto masks = render_all(cameras, frames[f]);
    CarveReport a, b;
    const VoxelGrid cropped = kept.carve_cropped(masks, &a);
    const VoxelGrid full = fresh.carve(masks, &b);
    const VoxelGrid expected = cropped_to_box(full, b.occupied_min, b.occupied_max);
    EXPECT_EQ(cropped.dims, expected.dims) << "frame " << f;
    EXPECT_EQ(cropped.origin, expected.origin) << "frame " << f;
    EXPECT_EQ(cropped.occupied, expected.occupied) << "frame " << f;
    EXPECT_EQ(a.occupied_voxels, b.occupied_voxels) << "frame " << f;
    EXPECT_EQ(a.occupied_min, b.occupied_min);
    EXPECT_EQ(a.occupied_max, b.occupied_max);
    EXPECT_EQ(count(cropped), b.occupied_voxels);
    EXPECT_EQ(threaded.carve_cropped(masks).occupied, expected.occupied) << "frame " << f;
    if (f == 3) EXPECT_EQ(b.occupied_voxels, 0u);  // outside every view
    else EXPECT_GT(b.occupied_voxels, 0u);
  }
}

// Bounds wider than the dense grid's limit (a room-wide common view at 1 cm)
// are carved cropped, allocating the occupied box only; the dense carve and a
// hull whose box is over the limit are refused before allocating.
TEST(Carve, BoundsBeyondTheDenseLimitAreCarvedCropped) {
  const auto cameras = ring(4, 3.0, 20);
  const Bounds bounds{Vec3::Constant(-0.8), Vec3::Constant(0.8)};  // 80^3 = 512 000 voxels at 2 cm
  CarveOptions small;
  small.max_voxels = 30000;  // under the grid, over a 0.2 m sphere's box (about 21^3)
  Carver limited(cameras, bounds, small), reference(cameras, bounds);
  const auto masks = render_all(cameras, sphere(Vec3(0.3, -0.2, 0.1), 0.2));
  CarveReport a, b;
  const VoxelGrid cropped = limited.carve_cropped(masks, &a);
  const VoxelGrid full = reference.carve(masks, &b);
  const VoxelGrid expected = cropped_to_box(full, b.occupied_min, b.occupied_max);
  EXPECT_EQ(cropped.dims, expected.dims);
  EXPECT_EQ(cropped.origin, expected.origin);
  EXPECT_EQ(cropped.occupied, expected.occupied);
  EXPECT_GT(a.occupied_voxels, 1000u);
  // The dense grid is over the limit.
  try {
    limited.carve(masks);
    ADD_FAILURE() << "a dense carve over max_voxels was not refused";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds max_voxels = 30000"), std::string::npos) << e.what();
  }
  // A hull filling the bounds (every mask all subject) has a box over the limit.
  std::vector<Image> full_masks = masks;
  for (Image& m : full_masks) std::fill(m.pixels.begin(), m.pixels.end(), std::uint8_t(255));
  try {
    limited.carve_cropped(full_masks);
    ADD_FAILURE() << "a cropped hull over max_voxels was not refused";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("the hull's box of 80x80x80 voxels exceeds max_voxels"), std::string::npos)
        << e.what();
  }
  // The bounds themselves are limited by max_layout_voxels.
  CarveOptions tight = small;
  tight.max_layout_voxels = 100000;
  EXPECT_THROW(Carver(cameras, bounds, tight), OptionError);
}

TEST(Carve, EmptySilhouetteEmptiesEveryVoxelThatCameraSees) {
  const auto cameras = ring(4, 3.0, 20);
  auto masks = render_all(cameras, sphere(Vec3::Zero(), 0.3));
  const Bounds bounds{Vec3::Constant(-0.4), Vec3::Constant(0.4)};
  CarveOptions options;
  Carver carver(cameras, bounds, options);
  ASSERT_GT(count(carver.carve(masks)), 1000u);
  std::fill(masks[2].pixels.begin(), masks[2].pixels.end(), std::uint8_t(0));
  // Every voxel of this grid is in camera 3's view, so nothing is left.
  EXPECT_EQ(count(carver.carve(masks)), 0u);
}

TEST(Carve, CameraThatDoesNotSeeAVoxelIsNoEvidenceAboutIt) {
  auto cameras = ring(4, 3.0, 20);
  const auto masks = render_all(cameras, sphere(Vec3::Zero(), 0.3));
  const Bounds bounds{Vec3::Constant(-0.4), Vec3::Constant(0.4)};
  const VoxelGrid four = Carver(cameras, bounds).carve(masks);
  // A fifth camera looking away from the grid, with an empty silhouette: with
  // min_views 4 it changes nothing; by default (all five must see a voxel)
  // nothing is kept, since it sees none.
  auto five_cameras = cameras;
  five_cameras.push_back(look_at("away", Vec3(0, 0, 3), Vec3(0, 1, 6)));
  auto five_masks = masks;
  five_masks.emplace_back(656, 490, 1, 0);
  CarveOptions four_views;
  four_views.min_views = 4;
  EXPECT_EQ(Carver(five_cameras, bounds, four_views).carve(five_masks).occupied, four.occupied);
  EXPECT_EQ(count(Carver(five_cameras, bounds).carve(five_masks)), 0u);

  // min_views: a voxel seen by one camera only is dropped at 2, kept at 1 (the
  // default for a single camera); more views than cameras is an error.
  const std::vector<Camera> single{cameras[0]};
  const std::vector<Image> single_mask{masks[0]};
  CarveOptions two_views;
  two_views.min_views = 2;
  EXPECT_THROW(Carver(single, bounds, two_views), OptionError);
  EXPECT_GT(count(Carver(single, bounds).carve(single_mask)), count(four));
  two_views.min_views = 2;
  const auto two_cameras = std::vector<Camera>{cameras[0], five_cameras[4]};
  EXPECT_EQ(count(Carver(two_cameras, bounds, two_views).carve({masks[0], five_masks[4]})), 0u);
}

TEST(Carve, DefaultMinViewsDropsGhostsSeenByTwoCamerasOnly) {
  // Four cameras in a ring; a sphere off to the side, inside the view of only
  // cameras 0 and 1 (the others look away from it: their masks are empty
  // there but they do not see it). min_views 2 keeps the two-view cone
  // intersection; the default (all four) keeps nothing of it.
  auto cameras = ring(4, 3.0, 20);
  const auto masks = render_all(cameras, sphere(Vec3::Zero(), 0.3));
  const Bounds bounds{Vec3::Constant(-0.4), Vec3::Constant(0.4)};
  CarveOptions two;
  two.min_views = 2;
  const VoxelGrid all = Carver(cameras, bounds).carve(masks);
  EXPECT_EQ(Carver(cameras, bounds, two).carve(masks).occupied, all.occupied);  // all see every voxel here
  // Now cameras 2 and 3 are turned away: only 0 and 1 see the grid.
  cameras[2] = look_at(cameras[2].name, cameras[2].center(), 2 * cameras[2].center());
  cameras[3] = look_at(cameras[3].name, cameras[3].center(), 2 * cameras[3].center());
  const std::size_t ghosts = count(Carver(cameras, bounds, two).carve(masks));
  EXPECT_GT(ghosts, count(all));  // two cones meet in more than the hull
  EXPECT_EQ(count(Carver(cameras, bounds).carve(masks)), 0u);
}

TEST(Carve, GridCentresAreExactWorldCoordinates) {
  CarveOptions options;  // 2 cm
  const VoxelGrid grid = grid_layout({Vec3(-1.5, 3.6, 0.0), Vec3(1.5, 6.6, 2.2)}, options);
  EXPECT_EQ(grid.dims, (std::array<int, 3>{150, 150, 110}));
  EXPECT_EQ(grid.origin, Vec3(-1.5, 3.6, 0.0));
  EXPECT_NEAR((grid.center(0, 0, 0) - Vec3(-1.49, 3.61, 0.01)).norm(), 0, 1e-12);
  EXPECT_NEAR((grid.center(149, 149, 109) - Vec3(1.49, 6.59, 2.19)).norm(), 0, 1e-12);
  const Bounds snapped = snap_outward({Vec3(-0.013, 0.031, 1.0), Vec3(0.5, 0.61, 1.019)}, 0.02);
  EXPECT_NEAR((snapped.min - Vec3(-0.02, 0.02, 1.0)).norm(), 0, 1e-12);
  EXPECT_NEAR((snapped.max - Vec3(0.5, 0.62, 1.02)).norm(), 0, 1e-12);
  options.max_voxels = 1000;
  EXPECT_THROW(grid_layout({Vec3::Zero(), Vec3::Constant(1)}, options), OptionError);
  EXPECT_THROW(grid_layout({Vec3::Zero(), Vec3(1, 0, 1)}, CarveOptions{}), OptionError);
}

TEST(Carve, CommonViewBoundsEncloseTheRegionEveryCameraSees) {
  const auto cameras = ring(4, 3.0, 20);
  const Bounds b = common_view_bounds(cameras);
  // Points sampled in b grown by 30 % per side: those seen by every camera lie
  // inside b, and they fill most of it (b is tight).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-0.3, 1.3);
  Vec3 lo = Vec3::Constant(1e9), hi = -lo;
  int all_seen = 0;
  for (int i = 0; i < 200000; ++i) {
    const Vec3 f(unit(rng), unit(rng), unit(rng));
    const Vec3 p = b.min + f.cwiseProduct(b.max - b.min);
    bool all = true;
    for (const Camera& c : cameras) all = all && c.sees(p, 0.01);
    if (!all) continue;
    ++all_seen;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  ASSERT_GT(all_seen, 1000);
  EXPECT_TRUE((lo.array() >= b.min.array()).all() && (hi.array() <= b.max.array()).all());
  EXPECT_GT((hi - lo).cwiseQuotient(b.max - b.min).minCoeff(), 0.85);
  // Two cameras back to back see nothing in common.
  const std::vector<Camera> apart{look_at("A", Vec3(0, 0, 0), Vec3(1, 0, 0)),
                                  look_at("B", Vec3(0, 0, 0), Vec3(-1, 0, 0))};
  EXPECT_THROW(common_view_bounds(apart), InputError);
}

TEST(Carve, SilhouetteOfTheWrongSizeIsRejected) {
  const auto cameras = ring(3, 3.0, 20);
  auto masks = render_all(cameras, sphere(Vec3::Zero(), 0.3));
  masks[1] = Image(640, 480, 1);
  masks[1].source = "sil/C2/000000.png";
  Carver carver(cameras, {Vec3::Constant(-0.4), Vec3::Constant(0.4)});
  try {
    carver.carve(masks);
    FAIL() << "accepted a 640x480 silhouette for a 656x490 camera";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "sil/C2/000000.png");
    EXPECT_NE(std::string(e.what()).find("silhouette is 640x480 but camera C2 is 656x490"), std::string::npos)
        << e.what();
  }
  masks.pop_back();
  EXPECT_THROW(carver.carve(masks), InputError);  // 2 silhouettes for 3 cameras
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("kcgmm_carve_test_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

TEST(CarveSequence, MissingOrMismatchedSilhouetteFilesAreNamed) {
  TempDir dir;
  const auto cameras = ring(2, 3.0, 20);
  const auto masks = render_all(cameras, sphere(Vec3::Zero(), 0.3));
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    fs::create_directories(dir.path / cameras[c].name);
    write_png((dir.path / cameras[c].name / "000000.png").string(), masks[c]);
  }
  write_png((dir.path / "C1" / "000001.png").string(), masks[0]);
  try {
    list_silhouette_frames(dir.path.string(), cameras);
    FAIL() << "accepted a frame missing for camera C2";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir.path / "C2" / "000001.png").string());
    EXPECT_NE(std::string(e.what()).find("missing silhouette"), std::string::npos) << e.what();
  }
  write_png((dir.path / "C2" / "000001.png").string(), Image(320, 240, 1));
  EXPECT_EQ(list_silhouette_frames(dir.path.string(), cameras), (std::vector<std::string>{"000000.png", "000001.png"}));
  try {
    read_silhouettes(dir.path.string(), cameras, "000001.png");
    FAIL() << "accepted a 320x240 silhouette";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir.path / "C2" / "000001.png").string());
    EXPECT_NE(std::string(e.what()).find("320x240 but camera C2 (in the cameras file) is 656x490"), std::string::npos)
        << e.what();
  }
  auto three = cameras;
  three.push_back(look_at("C9", Vec3(0, 3, 0), Vec3::Zero()));
  try {
    list_silhouette_frames(dir.path.string(), three);
    FAIL() << "accepted a missing camera folder";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir.path / "C9").string());
  }
}

TEST(CarveSequence, WritesBinvoxFramesWhoseVoxelCentresAreTheCarvedOnes) {
  TempDir dir;
  const auto cameras = ring(4, 3.0, 20);
  const auto masks = render_all(cameras, sphere(Vec3(0.05, 0, 0), 0.25));
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    fs::create_directories(dir.path / "sil" / cameras[c].name);
    write_png((dir.path / "sil" / cameras[c].name / "000007.png").string(), masks[c]);
  }
  const Bounds bounds{Vec3(-0.33, -0.3, -0.31), Vec3(0.37, 0.3, 0.3)};
  CarveOptions options;
  const auto report =
      carve_sequence(cameras, (dir.path / "sil").string(), (dir.path / "out").string(), bounds, options);
  ASSERT_EQ(report.frames.size(), 1u);
  EXPECT_EQ(report.frames[0].output, (dir.path / "out" / "000007.binvox").string());
  const PointSet written = read_binvox_points(report.frames[0].output);
  const PointSet expected = Carver(cameras, bounds, options).carve(masks).to_points();
  ASSERT_EQ(written.size(), expected.size());
  ASSERT_GT(written.size(), 1000u);
  // Same centres (binvox order differs: compare as sorted triples).
  auto sorted = [](const PointSet& p) {
    std::vector<std::array<float, 3>> v;
    for (std::size_t i = 0; i < p.size(); ++i) v.push_back({p.x[i], p.y[i], p.z[i]});
    std::sort(v.begin(), v.end());
    return v;
  };
  const auto a = sorted(written), b = sorted(expected);
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int d = 0; d < 3; ++d) worst = std::max(worst, static_cast<double>(std::abs(a[i][d] - b[i][d])));
  EXPECT_LT(worst, 1e-5);
}

TEST(CarveSample, CaptureSampleFrameHullIsBodySizedAndHoldsTheTrueJoints) {
  const std::string root = "data/capture-sample/";
  const auto cameras = read_cameras(root + "cameras.json");
  const Bounds bounds{Vec3(-1.5, 3.6, 0.0), Vec3(1.5, 6.6, 2.2)};
  Carver carver(cameras, bounds);
  std::ifstream truth(root + "truth.jsonl");
  std::vector<std::string> lines;
  for (std::string line; std::getline(truth, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 40u);
  for (const std::size_t frame : {0, 13, 26, 39}) {
    const auto joints = nlohmann::json::parse(lines[frame]);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", joints["frame"].get<int>());
    const VoxelGrid grid = carver.carve(read_silhouettes(root + "silhouettes", cameras, name));
    const double volume = static_cast<double>(count(grid)) * std::pow(grid.voxel_size, 3);
    std::printf("%s: %zu voxels, %.4f m^3\n", name, count(grid), volume);
    EXPECT_GT(volume, 0.04) << name;  // a ~60 kg body is ~0.06 m³; the hull is larger
    EXPECT_LT(volume, 0.25) << name;
    for (const auto& [joint, p] : joints["joints"].items()) {
      const Vec3 x(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      const Eigen::Vector3i idx = ((x - grid.origin) / grid.voxel_size).array().floor().cast<int>();
      EXPECT_TRUE(grid.occupied[grid.index(idx[0], idx[1], idx[2])]) << name << " " << joint;
    }
  }
}

}  // namespace
}  // namespace kcgmm
