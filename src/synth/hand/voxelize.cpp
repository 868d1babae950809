// Voxelization of a posed model: every segment is the solid of its Shape; a
// voxel is occupied when its centre lies inside some segment (synth/hand.hpp).
#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/hand.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace kcgmm {

namespace {

// Shortest readable form of a length for messages ("0.005", "1e-06").
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// |x / voxel_size| beyond this could overflow the int lattice indices.
constexpr double kMaxLatticeIndex = 1 << 29;

struct IndexBox {
  std::array<long, 3> lo, hi;  // inclusive voxel indices on the world lattice
};

// World-axis half widths of the segment's solid (its support function along
// each world axis e): box Σ_k |R_ek| h_k; ellipsoid sqrt(Σ_k (R_ek h_k)²);
// cylinder |R_ea| h_a + sqrt((R_eb r_b)² + (R_ec r_c)²) for axis a, radii r_b, r_c.
Vec3 world_half_widths(const Shape& shape, const Mat3& R) {
  const Vec3& h = shape.half_extents;
  switch (shape.type) {
    case ShapeType::box:
      return R.cwiseAbs() * h;
    case ShapeType::ellipsoid:
      return (R * h.asDiagonal()).rowwise().norm();
    case ShapeType::cylinder: {
      const int a = shape.axis, b = (a + 1) % 3, c = (a + 2) % 3;
      Vec3 w;
      for (int e = 0; e < 3; ++e) w[e] = std::abs(R(e, a)) * h[a] + std::hypot(R(e, b) * h[b], R(e, c) * h[c]);
      return w;
    }
  }
  return R.cwiseAbs() * h;
}

// Lattice indices of the voxels whose centres (i + 0.5)·s lie in [lo, hi]
// (widened by a rounding guard; contains() decides occupancy).
IndexBox index_box(const Vec3& lo, const Vec3& hi, double s) {
  constexpr double guard = 1e-9;
  IndexBox b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = static_cast<long>(std::ceil(lo[a] / s - 0.5 - guard));
    b.hi[a] = static_cast<long>(std::floor(hi[a] / s - 0.5 + guard));
    if (b.hi[a] < b.lo[a]) b.hi[a] = b.lo[a];  // thinner than a voxel: keep the box non-empty
  }
  return b;
}

void check_voxel_size(double voxel_size) {
  if (!std::isfinite(voxel_size) || !(voxel_size > 0))
    throw OptionError("voxel size must be finite and positive (metres), got " + number(voxel_size));
}

// The lattice box of every segment, and the grid around their union.
VoxelGrid bounds(const Model& model, const Pose& pose, double s, std::size_t max_voxels,
                 std::vector<IndexBox>* segment_boxes) {
  check_voxel_size(s);
  if (pose.components.size() != model.segments.size())
    throw OptionError("voxelize: pose has " + std::to_string(pose.components.size()) + " components, model '" +
                      model.name + "' has " + std::to_string(model.segments.size()) + " segments");
  if (model.segments.empty()) throw OptionError("voxelize: model '" + model.name + "' has no segments");
  Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
  if (segment_boxes) segment_boxes->clear();
  for (int i = 0; i < model.num_segments(); ++i) {
    const ComponentState& c = pose.components[i];
    if (!c.mu.allFinite() || !c.R.allFinite())
      throw OptionError("voxelize: segment '" + model.segments[i].name + "' has a non-finite pose");
    const Vec3 h = world_half_widths(model.segments[i].shape, c.R);
    const Vec3 a = c.mu - h, b = c.mu + h;
    if ((a / s).cwiseAbs().maxCoeff() > kMaxLatticeIndex || (b / s).cwiseAbs().maxCoeff() > kMaxLatticeIndex)
      throw OptionError("voxelize: segment '" + model.segments[i].name + "' lies too far from the origin (" +
                        number(c.mu.norm()) + " m) for voxels of " + number(s) + " m");
    lo = lo.cwiseMin(a);
    hi = hi.cwiseMax(b);
    if (segment_boxes) segment_boxes->push_back(index_box(a, b, s));
  }
  const IndexBox all = index_box(lo, hi, s);
  VoxelGrid grid;
  grid.voxel_size = s;
  std::array<long, 3> first{};
  for (int a = 0; a < 3; ++a) {
    first[a] = all.lo[a] - kVoxelMargin;
    const long n = all.hi[a] + kVoxelMargin - first[a] + 1;
    if (n > long(kMaxLatticeIndex)) throw OptionError("voxelize: grid too large");
    grid.dims[a] = static_cast<int>(n);
  }
  const std::size_t side = static_cast<std::size_t>(std::max({grid.dims[0], grid.dims[1], grid.dims[2]}));
  // binvox stores the cube side³, so bound that rather than nx·ny·nz.
  if (side > 1u << 20 || side * side * side > max_voxels)
    throw OptionError("voxel size " + number(s) + " m gives a " + std::to_string(grid.dims[0]) + "x" +
                      std::to_string(grid.dims[1]) + "x" + std::to_string(grid.dims[2]) + " grid (binvox cube " +
                      std::to_string(side) + "^3), over the limit of " + std::to_string(max_voxels) +
                      " voxels per frame; use a larger voxel size");
  // Corner of voxel (0,0,0): an integer multiple of s, so frames share a lattice.
  grid.origin = s * Vec3(double(first[0]), double(first[1]), double(first[2]));
  if (segment_boxes)
    for (IndexBox& b : *segment_boxes)
      for (int a = 0; a < 3; ++a) {
        b.lo[a] -= first[a];
        b.hi[a] -= first[a];
      }
  return grid;
}

}  // namespace

VoxelGrid voxel_grid_bounds(const Model& model, const Pose& pose, double voxel_size, std::size_t max_voxels) {
  return bounds(model, pose, voxel_size, max_voxels, nullptr);
}

VoxelGrid voxelize(const Model& model, const Pose& pose, double voxel_size, std::size_t max_voxels) {
  std::vector<IndexBox> boxes;
  VoxelGrid grid = bounds(model, pose, voxel_size, max_voxels, &boxes);
  const double s = voxel_size;
  grid.occupied.assign(std::size_t(grid.dims[0]) * grid.dims[1] * grid.dims[2], 0);
  for (int seg = 0; seg < model.num_segments(); ++seg) {
    const Shape& shape = model.segments[seg].shape;
    const ComponentState& c = pose.components[seg];
    const Mat3 Rt = c.R.transpose();
    const IndexBox& b = boxes[seg];
    // Voxel centres in the segment's frame, local = Rᵀ(centre − μ), stepped along
    // the row by s·Rᵀ e_z.
    const Vec3 step_k = s * Rt.col(2);
    for (long i = std::max(0L, b.lo[0]); i <= std::min<long>(grid.dims[0] - 1, b.hi[0]); ++i) {
      for (long j = std::max(0L, b.lo[1]); j <= std::min<long>(grid.dims[1] - 1, b.hi[1]); ++j) {
        const long k0 = std::max(0L, b.lo[2]), k1 = std::min<long>(grid.dims[2] - 1, b.hi[2]);
        Vec3 local = Rt * (grid.center(int(i), int(j), int(k0)) - c.mu);
        std::uint8_t* row = &grid.occupied[grid.index(int(i), int(j), 0)];
        for (long k = k0; k <= k1; ++k, local += step_k)
          if (!row[k] && shape.contains(local)) row[k] = 1;
      }
    }
  }
  return grid;
}

}  // namespace kcgmm
