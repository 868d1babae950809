// Compact encodings of the report's embedded data (report.hpp).
//
// Voxels of one frame: integer grid coordinates (i, j, k) ≥ 0 of the shown
// voxels relative to `origin` (the centre of cell (0,0,0)) with cell edge
// `cell`; the linear indices (i·ny + j)·nz + k sorted ascending, each stored as
// the difference to the previous one (the first as itself) in LEB128 varints,
// the byte string zlib-compressed and base64-encoded. The page decodes it with
// fflate (web/src/data.js).
#pragma once

#include <kcgmm/core/points.hpp>
#include <kcgmm/core/rotation.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace kcgmm::report {

// Text safe inside HTML elements and attribute values (& < > " ' escaped).
std::string html_escape(const std::string& s);

std::string base64(const std::uint8_t* data, std::size_t size);
std::string base64(const std::vector<std::uint8_t>& data);
// Little-endian float32 values, base64 (NaN for missing values).
std::string float32_base64(const std::vector<float>& values);

std::vector<std::uint8_t> zlib_compress(const std::vector<std::uint8_t>& data);
std::vector<std::uint8_t> zlib_decompress(const std::vector<std::uint8_t>& data, std::size_t max_size);

void append_varint(std::vector<std::uint8_t>& out, std::uint64_t value);

struct VoxelFrame {
  Vec3 origin = Vec3::Zero();  // centre of cell (0,0,0) (m)
  double cell = 0;             // cell edge (m)
  std::array<std::uint32_t, 3> dims{0, 0, 0};
  std::vector<std::uint64_t> indices;  // sorted linear indices of the shown voxels
  std::size_t input_points = 0;        // points of the frame before reduction
  int coarsening = 0;                  // the input cell was doubled this many times
};

// The frame's shown voxels: points snapped to the grid of their voxel size
// (bounding box / 1024 when the set has none), hidden interior voxels (all six
// face neighbours occupied) left out, and the cell doubled until at most
// `max_voxels` remain (0: no cap).
VoxelFrame reduce_voxels(const PointSet& points, std::size_t max_voxels);

// zlib(delta-varint(indices)), base64.
std::string encode_voxel_indices(const std::vector<std::uint64_t>& sorted_indices);
// The inverse, for tests. Throws kcgmm::Error on malformed input.
std::vector<std::uint64_t> decode_voxel_indices(const std::string& base64_text);

std::vector<std::uint8_t> base64_decode(const std::string& text);

}  // namespace kcgmm::report
