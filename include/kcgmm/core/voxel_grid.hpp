// Dense voxel grids and the binvox format.
//
// binvox (https://www.patrickmin.com/binvox/binvox.html): a text header
//   #binvox 1 / dim D H W / translate tx ty tz / scale s / data
// followed by run-length pairs (value, count) over the voxels in x-major,
// then z, then y (y fastest) order. The grid is a cube of side `scale` at
// `translate`: voxel (i,j,k) spans translate + (i,j,k)·scale/dim ... +1, and
// we report its centre: translate + (idx + 0.5)·scale/dim, in metres.
#pragma once

#include <kcgmm/core/points.hpp>
#include <kcgmm/core/rotation.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace kcgmm {

struct VoxelGrid {
  std::array<int, 3> dims{0, 0, 0};    // nx, ny, nz
  Vec3 origin = Vec3::Zero();          // corner of voxel (0,0,0) (m)
  double voxel_size = 0;               // edge length (m)
  std::vector<std::uint8_t> occupied;  // nx·ny·nz, index (i·ny + j)·nz + k

  std::size_t index(int i, int j, int k) const { return (static_cast<std::size_t>(i) * dims[1] + j) * dims[2] + k; }
  Vec3 center(int i, int j, int k) const { return origin + voxel_size * Vec3(i + 0.5, j + 0.5, k + 0.5); }
  // The centres of the occupied voxels.
  PointSet to_points() const;
};

// The smallest sub-grid holding every occupied voxel, on the same lattice
// (origin moved by whole voxels, same voxel size): what is worth writing out
// of a carve over a large volume. An empty grid gives one empty voxel at the
// same origin.
VoxelGrid cropped_to_occupied(const VoxelGrid& grid);
// The same for an occupied index box already known (inclusive; lo > hi on
// some axis: empty), e.g. CarveReport's: costs the box, not the grid.
VoxelGrid cropped_to_box(const VoxelGrid& grid, const std::array<int, 3>& lo, const std::array<int, 3>& hi);

// Limits that stop a malformed or hostile file from exhausting memory.
struct GridLimits {
  std::size_t max_voxels = std::size_t(1) << 31;  // nx·ny·nz (2 G voxels = 2 GiB dense)
  // Memory budget of reading one frame (bytes): the dense grid or slab a reader
  // needs and the points it returns (12 bytes each) are checked against it from
  // the header and the decoded count, before anything is allocated; over it, an
  // InputError names the file, the need and the flag to raise it
  // (`--max-memory MB` on the command line). 1 GiB holds 89 M points.
  std::size_t max_bytes = std::size_t(1) << 30;
};

// Throws InputError(path, reason) for a missing, truncated or malformed file.
VoxelGrid read_binvox(const std::string& path, const GridLimits& limits = {});
// Occupied voxel centres straight from the run lengths (no dense grid).
PointSet read_binvox_points(const std::string& path, const GridLimits& limits = {});
// The points read_binvox_points would give for the file write_binvox(grid)
// writes, bit for bit, without the file: the voxel size as the file restores
// it (scale / side, scale = voxel_size·side), the centres in VoxelGrid order.
// What an in-memory pipeline hands the tracker in place of a binvox round trip.
PointSet binvox_points(const VoxelGrid& grid, const std::string& source = "");
// binvox needs a cube: the grid is padded to max(nx,ny,nz)³. Writes to
// `path`.tmp and renames, so a failed write leaves no half file.
void write_binvox(const std::string& path, const VoxelGrid& grid);

}  // namespace kcgmm
