// Visual-hull carving, coarse to fine (carve.hpp).
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/core/error.hpp>

#include "carve/morphology.hpp"
#include "carve/projection.hpp"

#include <opencv2/imgproc.hpp>

#include <omp.h>
#include <Eigen/LU>

#include <algorithm>
#include <bit>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>

namespace kcgmm {

using carve_detail::CameraConstants;
using carve_detail::Interval;

namespace {

constexpr int kMaxCameras = 64;  // undecided cameras travel down the octree as a 64-bit mask
constexpr int kLeafLevel = 1;    // cells of 2³ voxels test their centres one by one
constexpr int kTaskLevel = 4;    // cells of 16³ voxels are the units of parallel work

}  // namespace

std::string CarveOptions::validate() const {
  if (!(std::isfinite(voxel_size) && voxel_size >= 1e-5 && voxel_size <= 10))
    return "CarveOptions: voxel_size must be between 1e-5 and 10 metres";
  if (!(min_views >= 0)) return "CarveOptions: min_views must be >= 0 (0: every camera)";
  if (!(std::isfinite(near) && near >= 1e-3)) return "CarveOptions: near must be >= 0.001 m";
  if (!(max_voxels > 0)) return "CarveOptions: max_voxels must be positive";
  if (!(threads >= 0)) return "CarveOptions: threads must be >= 0";
  if (!(grow_px >= 0 && grow_px <= 64)) return "CarveOptions: grow_px must be between 0 and 64 pixels";
  return {};
}

Bounds snap_outward(const Bounds& bounds, double voxel_size) {
  Bounds out;
  for (int a = 0; a < 3; ++a) {
    out.min[a] = std::floor(bounds.min[a] / voxel_size) * voxel_size;
    out.max[a] = std::ceil(bounds.max[a] / voxel_size) * voxel_size;
  }
  return out;
}

VoxelGrid grid_layout(const Bounds& bounds, const CarveOptions& options, std::size_t limit) {
  if (limit == 0) limit = options.max_voxels;
  throw_if_invalid(options.validate());
  VoxelGrid grid;
  double total = 1;
  for (int a = 0; a < 3; ++a) {
    const double lo = bounds.min[a], hi = bounds.max[a];
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo))
      throw OptionError("bounds: axis " + std::string(1, "xyz"[a]) + " needs finite min < max");
    const double n = std::max(1.0, std::ceil((hi - lo) / options.voxel_size - 1e-6));
    if (n > 1e7) throw OptionError("bounds: axis " + std::string(1, "xyz"[a]) + " has too many voxels");
    grid.dims[a] = static_cast<int>(n);
    total *= n;
  }
  if (std::max({grid.dims[0], grid.dims[1], grid.dims[2]}) < 4)
    throw OptionError("voxel_size " + std::to_string(options.voxel_size) + " m leaves the bounds " +
                      std::to_string(grid.dims[0]) + "x" + std::to_string(grid.dims[1]) + "x" +
                      std::to_string(grid.dims[2]) + " voxels: a hull of a few voxels (finer voxels or larger bounds)");
  if (total > static_cast<double>(limit))
    throw OptionError("grid of " + std::to_string(grid.dims[0]) + "x" + std::to_string(grid.dims[1]) + "x" +
                      std::to_string(grid.dims[2]) + " voxels exceeds " +
                      (limit == options.max_voxels ? "max_voxels" : "max_layout_voxels") + " = " +
                      std::to_string(limit) + " (coarser voxels or smaller bounds)");
  grid.origin = bounds.min;
  grid.voxel_size = options.voxel_size;
  return grid;
}

// ---------------------------------------------------------------------------
// Common view: the intersection of the cameras' view frusta as half-spaces
// n·X + d >= 0, its vertices enumerated (three planes at a time, a few
// thousand 3×3 solves), a large box around everything standing in for infinity.

Bounds common_view_bounds(const std::vector<Camera>& cameras, double near, const std::string& source) {
  if (cameras.empty()) throw InputError(source, "no cameras");
  struct Plane {
    Vec3 n;
    double d;
  };
  std::vector<Plane> planes;
  double scale = 1;
  for (const Camera& camera : cameras) {
    // The image's extent in normalised coordinates: exact for an undistorted
    // camera, the box around the undistorted border otherwise.
    double x0 = (-0.5 - camera.cx()) / camera.fx(), x1 = (camera.width - 0.5 - camera.cx()) / camera.fx();
    double y0 = (-0.5 - camera.cy()) / camera.fy(), y1 = (camera.height - 0.5 - camera.cy()) / camera.fy();
    if (camera.distorted()) {
      double bx0 = 1e300, bx1 = -1e300, by0 = 1e300, by1 = -1e300;
      for (int s = 0; s <= 200; ++s) {
        const double f = s / 200.0;
        for (const Vec2& d : {Vec2(x0 + f * (x1 - x0), y0), Vec2(x0 + f * (x1 - x0), y1), Vec2(x0, y0 + f * (y1 - y0)),
                              Vec2(x1, y0 + f * (y1 - y0))}) {
          const Vec2 p = camera.undistort(d);
          bx0 = std::min(bx0, p.x());
          bx1 = std::max(bx1, p.x());
          by0 = std::min(by0, p.y());
          by1 = std::max(by1, p.y());
        }
      }
      x0 = bx0;
      x1 = bx1;
      y0 = by0;
      y1 = by1;
    }
    const Vec3 in_camera[5] = {{0, 0, 1}, {1, 0, -x0}, {-1, 0, x1}, {0, 1, -y0}, {0, -1, y1}};
    const double offset[5] = {-near, 0, 0, 0, 0};
    for (int p = 0; p < 5; ++p) {
      // n_c·(R X + t) + d = (Rᵀ n_c)·X + (n_c·t + d)
      const Vec3 n = camera.R.transpose() * in_camera[p];
      const double norm = n.norm();
      planes.push_back({n / norm, (in_camera[p].dot(camera.t) + offset[p]) / norm});
    }
    scale = std::max(scale, camera.center().cwiseAbs().maxCoeff());
  }
  const double far = 1000 * scale;
  for (int a = 0; a < 3; ++a) {
    planes.push_back({Vec3::Unit(a), far});
    planes.push_back({-Vec3::Unit(a), far});
  }
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  bool any = false;
  const std::size_t n = planes.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b)
      for (std::size_t c = b + 1; c < n; ++c) {
        Mat3 M;
        M.row(0) = planes[a].n;
        M.row(1) = planes[b].n;
        M.row(2) = planes[c].n;
        if (std::abs(M.determinant()) < 1e-9) continue;
        const Vec3 X = M.partialPivLu().solve(Vec3(-planes[a].d, -planes[b].d, -planes[c].d));
        bool inside = true;
        for (const Plane& p : planes)
          if (p.n.dot(X) + p.d < -1e-9 * far) {
            inside = false;
            break;
          }
        if (!inside) continue;
        any = true;
        lo = lo.cwiseMin(X);
        hi = hi.cwiseMax(X);
      }
  if (!any || (hi - lo).minCoeff() <= 0)
    throw InputError(source, "the cameras have no common view (pass explicit bounds)");
  if (lo.minCoeff() < -0.5 * far || hi.maxCoeff() > 0.5 * far)
    throw InputError(source, "the cameras' common view is unbounded (pass explicit bounds)");
  return {lo, hi};
}

// ---------------------------------------------------------------------------
// The carver

struct Carver::CameraData {
  CameraConstants k;
  const std::uint8_t* pixels = nullptr;  // this frame's silhouette (≥ 128: subject)
  // Bounding box of the subject pixels (inclusive; empty when x1 < x0) and the
  // summed-area table over it only, (x1 − x0 + 2)·(y1 − y0 + 2): everything
  // outside the box is background, and the box is a small part of the image.
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  std::vector<std::uint32_t> sat;
  std::vector<std::uint8_t> column_has_subject;
  std::vector<std::uint8_t> grown;  // the silhouette grown by CarveOptions::grow_px

  bool subject(int col, int row) const { return pixels[static_cast<std::size_t>(row) * k.width + col] >= 128; }

  // Subject pixels in the inclusive rectangle [c0, c1] × [r0, r1].
  std::uint32_t count(int c0, int c1, int r0, int r1) const {
    c0 = std::max(c0, x0);
    c1 = std::min(c1, x1);
    r0 = std::max(r0, y0);
    r1 = std::min(r1, y1);
    if (c0 > c1 || r0 > r1) return 0;
    const std::size_t stride = static_cast<std::size_t>(x1 - x0) + 2;
    c0 -= x0;
    c1 -= x0;
    r0 -= y0;
    r1 -= y0;
    return sat[(r1 + 1) * stride + (c1 + 1)] - sat[r0 * stride + (c1 + 1)] - sat[(r1 + 1) * stride + c0] +
           sat[r0 * stride + c0];
  }
};

Carver::~Carver() = default;
Carver::Carver(Carver&&) noexcept = default;
Carver& Carver::operator=(Carver&&) noexcept = default;

Carver::Carver(std::vector<Camera> cameras, const Bounds& bounds, const CarveOptions& options)
    : cameras_(std::move(cameras)), options_(options) {
  throw_if_invalid(options_.validate());
  if (cameras_.empty()) throw OptionError("Carver: no cameras");
  if (cameras_.size() > static_cast<std::size_t>(kMaxCameras))
    throw OptionError("Carver: at most " + std::to_string(kMaxCameras) + " cameras");
  for (std::size_t c = 0; c < cameras_.size(); ++c) {
    validate_camera(cameras_[c], "cameras", static_cast<int>(c));
    // The masks and summed-area tables (5 bytes a pixel) must fit, and the
    // tables' 32-bit counts must not overflow.
    if (static_cast<std::size_t>(cameras_[c].width) * cameras_[c].height > ImageLimits{}.max_pixels)
      throw OptionError("Carver: camera " + cameras_[c].name + " has more than " +
                        std::to_string(ImageLimits{}.max_pixels) + " pixels");
  }
  if (options_.min_views == 0) options_.min_views = static_cast<int>(cameras_.size());
  if (static_cast<std::size_t>(options_.min_views) > cameras_.size())
    throw OptionError("Carver: min_views " + std::to_string(options_.min_views) + " is more than the " +
                      std::to_string(cameras_.size()) + " cameras");
  layout_ = grid_layout(bounds, options_, std::max(options_.max_layout_voxels, options_.max_voxels));
  data_.resize(cameras_.size());
  for (std::size_t c = 0; c < cameras_.size(); ++c) {
    data_[c].k = CameraConstants(cameras_[c]);
    data_[c].column_has_subject.assign(static_cast<std::size_t>(cameras_[c].width), 0);
  }
}

void Carver::load(const std::vector<Image>& silhouettes) {
  if (silhouettes.size() != cameras_.size())
    throw InputError("", "carve: " + std::to_string(silhouettes.size()) + " silhouettes for " +
                             std::to_string(cameras_.size()) + " cameras");
  for (std::size_t c = 0; c < cameras_.size(); ++c) {
    const Image& image = silhouettes[c];
    const Camera& camera = cameras_[c];
    const std::string source = image.source.empty() ? "silhouette of camera " + camera.name : image.source;
    if (image.channels != 1 || image.pixels.size() != image.size())
      throw InputError(source, "silhouette must be a 1-channel 8-bit image");
    if (image.width != camera.width || image.height != camera.height)
      throw InputError(source, "silhouette is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                   " but camera " + camera.name + " is " + std::to_string(camera.width) + "x" +
                                   std::to_string(camera.height));
    CameraData& d = data_[c];
    const int w = camera.width, h = camera.height;
    d.pixels = image.pixels.data();
    if (options_.grow_px > 0) {  // a max filter over a disk: the subject (>= 128) grows
      d.grown.resize(image.pixels.size());
      cv::Mat out(h, w, CV_8UC1, d.grown.data());
      cv::dilate(detail::as_mat(image), out, detail::disk(options_.grow_px));
      d.pixels = d.grown.data();
    }
    // The subject's bounding box: one pass of byte ORs (vectorised).
    std::fill(d.column_has_subject.begin(), d.column_has_subject.end(), std::uint8_t(0));
    d.y0 = h;
    d.y1 = -1;
    for (int row = 0; row < h; ++row) {
      const std::uint8_t* in = &d.pixels[static_cast<std::size_t>(row) * w];
      std::uint8_t* columns = d.column_has_subject.data();
      std::uint8_t any = 0;
      for (int col = 0; col < w; ++col) {
        const std::uint8_t subject = in[col] >> 7;
        columns[col] |= subject;
        any |= subject;
      }
      if (any) {
        d.y0 = std::min(d.y0, row);
        d.y1 = row;
      }
    }
    d.x0 = 0;
    d.x1 = -1;
    if (d.y1 >= 0) {
      d.x0 = static_cast<int>(std::find(d.column_has_subject.begin(), d.column_has_subject.end(), 1) -
                              d.column_has_subject.begin());
      d.x1 = static_cast<int>(d.column_has_subject.rend() -
                              std::find(d.column_has_subject.rbegin(), d.column_has_subject.rend(), 1)) -
             1;
    }
    if (d.x1 < d.x0) {
      d.sat.clear();
      continue;
    }
    const int bw = d.x1 - d.x0 + 1, bh = d.y1 - d.y0 + 1;
    const std::size_t stride = static_cast<std::size_t>(bw) + 1;
    d.sat.assign(stride * (bh + 1), 0);
    for (int r = 0; r < bh; ++r) {
      const std::uint8_t* in = &d.pixels[static_cast<std::size_t>(d.y0 + r) * w + d.x0];
      const std::uint32_t* above = &d.sat[r * stride];
      std::uint32_t* sat = &d.sat[(r + 1) * stride];
      std::uint32_t run = 0;
      for (int col = 0; col < bw; ++col) {
        run += in[col] >> 7;
        sat[col + 1] = above[col + 1] + run;
      }
    }
  }
}

namespace {

enum View : std::uint8_t { kNone, kBackground, kForeground, kMixed };

// What camera `c` says about every voxel centre in the box [lo, hi]: none seen,
// all seen on background, all seen on the subject, or undecided. Conservative
// for the computed values of pixel_of (see projection.hpp).
template <class CameraData>
View classify_cell(const CameraData& c, const double lo[3], const double hi[3], double near) {
  const CameraConstants& k = c.k;
  const Interval X{lo[0], hi[0]}, Y{lo[1], hi[1]}, Z{lo[2], hi[2]};
  const Interval z = k.r[6] * X + k.r[7] * Y + k.r[8] * Z + k.t[2];
  if (!(z.hi > near)) return kNone;
  if (!(z.lo > near)) return kMixed;
  // x_c/z_c and y_c/z_c are extreme at the box's corners (linear-fractional
  // over a polytope with z_c > 0); the margin covers the rounding of the
  // centres' own evaluation.
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (int corner = 0; corner < 8; ++corner) {
    const double Xc = corner & 1 ? hi[0] : lo[0], Yc = corner & 2 ? hi[1] : lo[1], Zc = corner & 4 ? hi[2] : lo[2];
    double xc, yc, zc;
    carve_detail::to_camera(k, Xc, Yc, Zc, xc, yc, zc);
    const double x = xc / zc, y = yc / zc;
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
  const double mx = 1e-9 * (1 + std::max(std::abs(xmin), std::abs(xmax)));
  const double my = 1e-9 * (1 + std::max(std::abs(ymin), std::abs(ymax)));
  const Interval x{xmin - mx, xmax + mx}, y{ymin - my, ymax + my};
  bool partial = false;
  if (k.distorted) {
    const Interval x2 = carve_detail::square(x), y2 = carve_detail::square(y);
    if (!(x2.lo + y2.lo < k.max_radius2)) return kNone;
    partial = !(x2.hi + y2.hi < k.max_radius2);
  }
  Interval xd, yd;
  carve_detail::distort(k, x, y, xd, yd);
  const Interval u = k.fx * xd + k.cx + 0.5, v = k.fy * yd + k.cy + 0.5;
  const double c0 = std::floor(u.lo), c1 = std::floor(u.hi), r0 = std::floor(v.lo), r1 = std::floor(v.hi);
  if (c1 < 0 || c0 >= k.width || r1 < 0 || r0 >= k.height) return kNone;
  if (partial || !(c0 >= 0 && c1 < k.width && r0 >= 0 && r1 < k.height)) return kMixed;
  const int ic0 = static_cast<int>(c0), ic1 = static_cast<int>(c1), ir0 = static_cast<int>(r0),
            ir1 = static_cast<int>(r1);
  const std::uint32_t inside = c.count(ic0, ic1, ir0, ir1);
  if (inside == 0) return kBackground;
  if (inside == static_cast<std::uint64_t>(ic1 - ic0 + 1) * static_cast<std::uint64_t>(ir1 - ir0 + 1))
    return kForeground;
  return kMixed;
}

struct Counters {
  std::size_t cells = 0, tests = 0, occupied = 0;
  std::array<int, 3> lo{INT_MAX, INT_MAX, INT_MAX}, hi{-1, -1, -1};  // occupied voxels' index box, inclusive
  // Without a dense grid (Carver::carve_cropped): the occupied boxes, half-open
  // {i0, i1, j0, j1, k0, k1}, in the order found.
  std::vector<std::array<int, 6>> boxes;
  void grow(int i0, int i1, int j0, int j1, int k0, int k1) {  // half-open ranges
    lo = {std::min(lo[0], i0), std::min(lo[1], j0), std::min(lo[2], k0)};
    hi = {std::max(hi[0], i1 - 1), std::max(hi[1], j1 - 1), std::max(hi[2], k1 - 1)};
  }
  void merge(const Counters& o) {
    cells += o.cells;
    tests += o.tests;
    occupied += o.occupied;
    if (o.hi[0] >= 0) grow(o.lo[0], o.hi[0] + 1, o.lo[1], o.hi[1] + 1, o.lo[2], o.hi[2] + 1);
    boxes.insert(boxes.end(), o.boxes.begin(), o.boxes.end());
  }
};

struct Task {
  int i, j, k;
  std::uint64_t undecided;
  int seen;
};

template <class CameraData>
struct Octree {
  const std::vector<CameraData>& cameras;
  const std::vector<double>& X;  // voxel centre coordinates per axis
  const std::vector<double>& Y;
  const std::vector<double>& Z;
  int nx, ny, nz;
  double near;
  int min_views;
  std::uint8_t* occupied;  // the dense grid, or null: the boxes go to Counters::boxes

  void fill(int i0, int i1, int j0, int j1, int k0, int k1, Counters& n) const {
    if (!occupied) n.boxes.push_back({i0, i1, j0, j1, k0, k1});
    else
      for (int i = i0; i < i1; ++i)
        for (int j = j0; j < j1; ++j)
          std::memset(occupied + (static_cast<std::size_t>(i) * ny + j) * nz + k0, 1,
                      static_cast<std::size_t>(k1 - k0));
    n.occupied += static_cast<std::size_t>(i1 - i0) * (j1 - j0) * (k1 - k0);
    n.grow(i0, i1, j0, j1, k0, k1);
  }

  // The per-voxel rule for the cameras in `undecided`, `seen` others already
  // known to see it on the subject.
  bool keep_voxel(int i, int j, int k, std::uint64_t undecided, int seen, Counters& n) const {
    for (std::uint64_t bits = undecided; bits; bits &= bits - 1) {
      const CameraData& c = cameras[std::countr_zero(bits)];
      ++n.tests;
      int col, row;
      if (!carve_detail::pixel_of(c.k, X[i], Y[j], Z[k], near, col, row)) continue;
      if (!c.subject(col, row)) return false;
      ++seen;
    }
    return seen >= min_views;
  }

  // Cell of side 2^level at (i0, j0, k0), clipped to the grid. `undecided`:
  // cameras that may still disagree inside; `seen`: cameras that see all of it
  // on the subject. Cells at `task_level` are handed to `tasks` when given.
  void visit(int i0, int j0, int k0, int level, std::uint64_t undecided, int seen, Counters& n,
             std::vector<Task>* tasks) const {
    if (i0 >= nx || j0 >= ny || k0 >= nz) return;
    if (tasks && level == kTaskLevel) {
      tasks->push_back({i0, j0, k0, undecided, seen});
      return;
    }
    const int side = 1 << level;
    const int i1 = std::min(i0 + side, nx), j1 = std::min(j0 + side, ny), k1 = std::min(k0 + side, nz);
    ++n.cells;
    const double lo[3] = {X[i0], Y[j0], Z[k0]}, hi[3] = {X[i1 - 1], Y[j1 - 1], Z[k1 - 1]};
    for (std::uint64_t bits = undecided; bits; bits &= bits - 1) {
      const int c = std::countr_zero(bits);
      switch (classify_cell(cameras[c], lo, hi, near)) {
        case kBackground:
          return;
        case kNone:
          undecided &= ~(std::uint64_t(1) << c);
          break;
        case kForeground:
          undecided &= ~(std::uint64_t(1) << c);
          ++seen;
          break;
        case kMixed:
          break;
      }
    }
    if (seen + std::popcount(undecided) < min_views) return;
    if (!undecided) {
      fill(i0, i1, j0, j1, k0, k1, n);
      return;
    }
    if (level <= kLeafLevel) {
      for (int i = i0; i < i1; ++i)
        for (int j = j0; j < j1; ++j)
          for (int k = k0; k < k1; ++k)
            if (keep_voxel(i, j, k, undecided, seen, n)) {
              if (occupied) occupied[(static_cast<std::size_t>(i) * ny + j) * nz + k] = 1;
              else n.boxes.push_back({i, i + 1, j, j + 1, k, k + 1});
              ++n.occupied;
              n.grow(i, i + 1, j, j + 1, k, k + 1);
            }
      return;
    }
    const int half = side / 2;
    for (int child = 0; child < 8; ++child)
      visit(i0 + (child & 1 ? half : 0), j0 + (child & 2 ? half : 0), k0 + (child & 4 ? half : 0), level - 1, undecided,
            seen, n, tasks);
  }
};

std::vector<double> centres(double origin, double voxel_size, int n) {
  std::vector<double> c(static_cast<std::size_t>(n));
  // The same expression as VoxelGrid::center, so voxels match to the bit.
  for (int i = 0; i < n; ++i) c[i] = origin + voxel_size * (i + 0.5);
  return c;
}

}  // namespace

namespace {

// The voxels of `layout`'s whole grid, which a dense carve allocates: at most
// options.max_voxels, else OptionError before allocating.
std::size_t dense_size(const VoxelGrid& layout, const CarveOptions& options) {
  const std::size_t total = static_cast<std::size_t>(layout.dims[0]) * layout.dims[1] * layout.dims[2];
  if (total > options.max_voxels)
    throw OptionError("grid of " + std::to_string(layout.dims[0]) + "x" + std::to_string(layout.dims[1]) + "x" +
                      std::to_string(layout.dims[2]) + " voxels exceeds max_voxels = " +
                      std::to_string(options.max_voxels) + " (coarser voxels or smaller bounds)");
  return total;
}

}  // namespace

CarveReport Carver::carve(const std::vector<Image>& silhouettes, VoxelGrid& out) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t total = dense_size(layout_, options_);
  out.dims = layout_.dims;
  out.origin = layout_.origin;
  out.voxel_size = layout_.voxel_size;
  if (out.occupied.size() == total) std::fill(out.occupied.begin(), out.occupied.end(), std::uint8_t(0));
  else out.occupied.assign(total, 0);
  return carve_into(silhouettes, out.occupied.data(), nullptr, start);
}

VoxelGrid Carver::carve_cropped(const std::vector<Image>& silhouettes, CarveReport* report) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::array<int, 6>> boxes;
  const CarveReport r = carve_into(silhouettes, nullptr, &boxes, start);
  if (report) *report = r;
  VoxelGrid out;
  out.voxel_size = layout_.voxel_size;
  if (r.occupied_voxels == 0) {  // as cropped_to_box of an empty grid
    out.dims = {1, 1, 1};
    out.origin = layout_.origin;
    out.occupied.assign(1, 0);
    return out;
  }
  const std::array<int, 3>& lo = r.occupied_min;
  out.dims = {r.occupied_max[0] - lo[0] + 1, r.occupied_max[1] - lo[1] + 1, r.occupied_max[2] - lo[2] + 1};
  if (static_cast<double>(out.dims[0]) * out.dims[1] * out.dims[2] > static_cast<double>(options_.max_voxels))
    throw OptionError("the hull's box of " + std::to_string(out.dims[0]) + "x" + std::to_string(out.dims[1]) + "x" +
                      std::to_string(out.dims[2]) +
                      " voxels exceeds max_voxels = " + std::to_string(options_.max_voxels) +
                      " (coarser voxels, smaller bounds, or masks that "
                      "hold less than the whole view)");
  out.origin = layout_.origin + layout_.voxel_size * Vec3(lo[0], lo[1], lo[2]);  // as cropped_to_box
  out.occupied.assign(static_cast<std::size_t>(out.dims[0]) * out.dims[1] * out.dims[2], 0);
  for (const auto& [i0, i1, j0, j1, k0, k1] : boxes)
    for (int i = i0; i < i1; ++i)
      for (int j = j0; j < j1; ++j)
        std::memset(out.occupied.data() + out.index(i - lo[0], j - lo[1], k0 - lo[2]), 1,
                    static_cast<std::size_t>(k1 - k0));
  return out;
}

CarveReport Carver::carve_into(const std::vector<Image>& silhouettes, std::uint8_t* occupied,
                               std::vector<std::array<int, 6>>* boxes, std::chrono::steady_clock::time_point start) {
  load(silhouettes);
  const VoxelGrid& out = layout_;
  const auto X = centres(out.origin.x(), out.voxel_size, out.dims[0]);
  const auto Y = centres(out.origin.y(), out.voxel_size, out.dims[1]);
  const auto Z = centres(out.origin.z(), out.voxel_size, out.dims[2]);
  const Octree<CameraData> octree{
      data_, X, Y, Z, out.dims[0], out.dims[1], out.dims[2], options_.near, options_.min_views, occupied};
  int root = 0;
  while ((1 << root) < std::max({out.dims[0], out.dims[1], out.dims[2]})) ++root;
  const std::uint64_t all = cameras_.size() == 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << cameras_.size()) - 1;

  Counters counters;
  std::vector<Task> tasks;
  octree.visit(0, 0, 0, root, all, 0, counters, root > kTaskLevel ? &tasks : nullptr);
  const int threads = options_.threads > 0 ? options_.threads : omp_get_max_threads();
  std::vector<Counters> per_task(tasks.size());
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)
  for (std::size_t t = 0; t < tasks.size(); ++t)
    octree.visit(tasks[t].i, tasks[t].j, tasks[t].k, kTaskLevel, tasks[t].undecided, tasks[t].seen, per_task[t],
                 nullptr);
  for (const Counters& n : per_task) counters.merge(n);
  if (boxes) *boxes = std::move(counters.boxes);
  CarveReport report;
  report.cells_visited = counters.cells;
  report.voxel_tests = counters.tests;
  report.occupied_voxels = counters.occupied;
  if (counters.occupied > 0) {
    report.occupied_min = counters.lo;
    report.occupied_max = counters.hi;
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

VoxelGrid Carver::carve(const std::vector<Image>& silhouettes, CarveReport* report) {
  VoxelGrid grid;
  const CarveReport r = carve(silhouettes, grid);
  if (report) *report = r;
  return grid;
}

VoxelGrid Carver::carve_per_voxel(const std::vector<Image>& silhouettes) {
  VoxelGrid grid = layout_;
  grid.occupied.assign(dense_size(layout_, options_), 0);
  load(silhouettes);
  const auto X = centres(grid.origin.x(), grid.voxel_size, grid.dims[0]);
  const auto Y = centres(grid.origin.y(), grid.voxel_size, grid.dims[1]);
  const auto Z = centres(grid.origin.z(), grid.voxel_size, grid.dims[2]);
  for (int i = 0; i < grid.dims[0]; ++i)
    for (int j = 0; j < grid.dims[1]; ++j)
      for (int k = 0; k < grid.dims[2]; ++k) {
        int seen = 0;
        bool inside = true;
        for (const CameraData& c : data_) {
          int col, row;
          if (!carve_detail::pixel_of(c.k, X[i], Y[j], Z[k], options_.near, col, row)) continue;
          if (!c.subject(col, row)) {
            inside = false;
            break;
          }
          ++seen;
        }
        grid.occupied[grid.index(i, j, k)] = inside && seen >= options_.min_views;
      }
  return grid;
}

}  // namespace kcgmm
