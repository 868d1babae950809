// binvox reading and writing (format: voxel_grid.hpp).
//
// Every header field is checked before anything is allocated: the declared grid
// must fit GridLimits and the file must be long enough to hold it (each run pair
// covers at most 255 voxels), so a hostile header cannot make us allocate.
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

namespace kcgmm {
namespace {

// Centre coordinate of voxel `index` along one axis; the one formula used by
// VoxelGrid::to_points and read_binvox_points so both give identical floats.
inline float voxel_center(double origin, double voxel_size, int index) {
  return static_cast<float>(origin + voxel_size * (index + 0.5));
}

struct BinvoxHeader {
  // As in the file: "dim d h w" = the run order's sizes, slowest first: x, z, y.
  std::int64_t size_x = 0, size_z = 0, size_y = 0;
  Vec3 translate = Vec3::Zero();
  double scale = 0;
  double voxel_size = 0;     // scale / max dim
  std::uint64_t voxels = 0;  // size_x·size_z·size_y
  std::uint64_t data_offset = 0;
  std::uint64_t data_bytes = 0;
};

constexpr std::size_t kMaxHeaderLine = 1024;
constexpr int kMaxHeaderLines = 64;

// Reads one '\n'-terminated line of at most kMaxHeaderLine bytes; false at EOF.
bool read_header_line(std::istream& in, const std::string& path, int line_number, std::string& line) {
  line.clear();
  char c;
  while (in.get(c)) {
    if (c == '\n') {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      return true;
    }
    if (line.size() >= kMaxHeaderLine)
      throw InputError(path,
                       "header line longer than " + std::to_string(kMaxHeaderLine) + " bytes (not a binvox file?)",
                       line_number);
    line.push_back(c);
  }
  if (!line.empty())
    throw InputError(path, "header ends without a 'data' line (last line '" + line + "')", line_number);
  return false;
}

BinvoxHeader read_header(std::ifstream& in, const std::string& path, const GridLimits& limits) {
  const std::uint64_t file_size = io::file_size_or_throw(path);
  BinvoxHeader h;
  std::string line;
  int line_number = 1;
  if (!read_header_line(in, path, line_number, line)) throw InputError(path, "empty file (not a binvox file)");
  {
    const auto tokens = io::split_whitespace(line);
    if (tokens.empty() || tokens[0] != "#binvox")
      throw InputError(path, "not a binvox file (first line must be '#binvox 1')", 1);
    std::int64_t version = 0;
    if (tokens.size() != 2 || !io::parse_int64(tokens[1], version))
      throw InputError(path, "malformed version line '" + line + "' (expected '#binvox 1')", 1);
    if (version != 1) throw InputError(path, "unsupported binvox version " + std::to_string(version) + " (only 1)", 1);
  }
  bool have_dim = false, have_translate = false, have_scale = false, have_data = false;
  while (!have_data) {
    ++line_number;
    if (line_number > kMaxHeaderLines) throw InputError(path, "header has no 'data' line in its first 64 lines");
    if (!read_header_line(in, path, line_number, line))
      throw InputError(path, "header ends without a 'data' line", line_number);
    const auto tokens = io::split_whitespace(line);
    if (tokens.empty()) continue;
    const std::string_view key = tokens[0];
    auto duplicate = [&](bool seen) {
      if (seen) throw InputError(path, "duplicate '" + std::string(key) + "' line", line_number);
    };
    if (key == "dim") {
      duplicate(have_dim);
      std::int64_t d[3];
      if (tokens.size() != 4 || !io::parse_int64(tokens[1], d[0]) || !io::parse_int64(tokens[2], d[1]) ||
          !io::parse_int64(tokens[3], d[2]))
        throw InputError(path, "malformed 'dim' line '" + line + "' (expected 'dim <d> <h> <w>')", line_number);
      if (d[0] <= 0 || d[1] <= 0 || d[2] <= 0)
        throw InputError(path, "dimensions must be positive, got '" + line + "'", line_number);
      // Overflow-safe product against the limit.
      const std::uint64_t max = limits.max_voxels;
      std::uint64_t product = 1;
      for (std::int64_t v : d) {
        if (std::uint64_t(v) > max || product > max / std::uint64_t(v))
          throw InputError(path,
                           "grid " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]) +
                               " exceeds the limit of " + std::to_string(max) + " voxels",
                           line_number);
        product *= std::uint64_t(v);
      }
      h.size_x = d[0];
      h.size_z = d[1];
      h.size_y = d[2];
      h.voxels = product;
      have_dim = true;
    } else if (key == "translate") {
      duplicate(have_translate);
      double t[3];
      if (tokens.size() != 4 || !io::parse_double(tokens[1], t[0]) || !io::parse_double(tokens[2], t[1]) ||
          !io::parse_double(tokens[3], t[2]))
        throw InputError(path, "malformed 'translate' line '" + line + "' (expected three numbers)", line_number);
      if (!std::isfinite(t[0]) || !std::isfinite(t[1]) || !std::isfinite(t[2]))
        throw InputError(path, "translate must be finite, got '" + line + "'", line_number);
      h.translate = Vec3(t[0], t[1], t[2]);
      have_translate = true;
    } else if (key == "scale") {
      duplicate(have_scale);
      double s = 0;
      if (tokens.size() != 2 || !io::parse_double(tokens[1], s))
        throw InputError(path, "malformed 'scale' line '" + line + "' (expected one number)", line_number);
      if (!std::isfinite(s) || !(s > 0))
        throw InputError(path, "scale must be finite and positive, got '" + line + "'", line_number);
      h.scale = s;
      have_scale = true;
    } else if (key == "data") {
      if (tokens.size() != 1) throw InputError(path, "malformed 'data' line '" + line + "'", line_number);
      have_data = true;
    } else {
      throw InputError(path, "unknown header line '" + line + "'", line_number);
    }
  }
  if (!have_dim) throw InputError(path, "header has no 'dim' line");
  if (!have_translate) throw InputError(path, "header has no 'translate' line");
  if (!have_scale) throw InputError(path, "header has no 'scale' line");
  h.voxel_size = h.scale / double(std::max({h.size_x, h.size_y, h.size_z}));
  if (!(h.voxel_size > 0) || !std::isfinite(h.voxel_size))
    throw InputError(path, "scale " + io::format_double(h.scale) + " gives a voxel size of zero");

  const auto offset = in.tellg();
  if (offset < 0) throw InputError(path, "cannot read: " + io::errno_text());
  h.data_offset = std::uint64_t(offset);
  h.data_bytes = file_size - h.data_offset;
  if (h.data_bytes == 0) throw InputError(path, "no voxel data after the 'data' line");
  // Each (value, count) pair covers at most 255 voxels.
  const std::uint64_t min_bytes = 2 * ((h.voxels + 254) / 255);
  if (h.data_bytes < min_bytes)
    throw InputError(path, "truncated: " + std::to_string(h.data_bytes) + " bytes of voxel data cannot cover " +
                               std::to_string(h.voxels) + " voxels (at least " + std::to_string(min_bytes) +
                               " needed)");
  return h;
}

// Decodes the runs, calling on_run(start, count) for every run of occupied
// voxels, in file order; validates every pair and the total.
template <class OnRun>
void decode_runs(std::ifstream& in, const std::string& path, const BinvoxHeader& h, OnRun&& on_run) {
  std::vector<unsigned char> buffer(std::size_t(1) << 16);
  std::uint64_t position = 0;  // voxels covered so far
  std::uint64_t offset = h.data_offset;
  bool have_value = false;
  unsigned char value = 0;
  while (true) {
    in.read(reinterpret_cast<char*>(buffer.data()), std::streamsize(buffer.size()));
    const std::size_t got = std::size_t(in.gcount());
    if (got == 0) break;
    for (std::size_t b = 0; b < got; ++b, ++offset) {
      if (!have_value) {
        value = buffer[b];
        if (position == h.voxels)
          throw InputError(path, std::to_string(h.data_offset + h.data_bytes - offset) +
                                     " bytes of extra data after the last voxel (byte offset " +
                                     std::to_string(offset) + ")");
        if (value > 1)
          throw InputError(path, "run at byte offset " + std::to_string(offset) + " has value " +
                                     std::to_string(int(value)) + " (must be 0 or 1)");
        have_value = true;
        continue;
      }
      have_value = false;
      const unsigned count = buffer[b];
      if (count == 0) throw InputError(path, "run at byte offset " + std::to_string(offset - 1) + " has count 0");
      if (position + count > h.voxels)
        throw InputError(path, "runs overflow the grid: run at byte offset " + std::to_string(offset - 1) +
                                   " ends at voxel " + std::to_string(position + count) + " of " +
                                   std::to_string(h.voxels));
      if (value) on_run(position, count);
      position += count;
    }
    if (!in) break;
  }
  if (in.bad()) throw InputError(path, "read error: " + io::errno_text());
  if (have_value) throw InputError(path, "truncated: data ends inside a (value, count) pair");
  if (position < h.voxels)
    throw InputError(path, "truncated: voxel data covers only " + std::to_string(position) + " of " +
                               std::to_string(h.voxels) + " voxels");
}

std::ifstream open_binary(const std::string& path) {
  io::file_size_or_throw(path);  // names a missing file or a directory
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open: " + io::errno_text());
  return in;
}

// The centres of `grid`'s occupied voxels in VoxelGrid order, spaced `voxel_size`.
PointSet centres(const VoxelGrid& grid, double voxel_size) {
  PointSet points;
  points.voxel_size = voxel_size;
  points.reserve(
      std::size_t(std::count_if(grid.occupied.begin(), grid.occupied.end(), [](std::uint8_t v) { return v != 0; })));
  for (int i = 0; i < grid.dims[0]; ++i)
    for (int j = 0; j < grid.dims[1]; ++j)
      for (int k = 0; k < grid.dims[2]; ++k)
        if (grid.occupied[grid.index(i, j, k)])
          points.push_back(voxel_center(grid.origin.x(), voxel_size, i), voxel_center(grid.origin.y(), voxel_size, j),
                           voxel_center(grid.origin.z(), voxel_size, k));
  return points;
}

}  // namespace

PointSet VoxelGrid::to_points() const { return centres(*this, voxel_size); }

// A first pass over the runs: validates all of them and counts the occupied
// voxels, so nothing is allocated for a file that turns out to be bad and the
// points can be reserved exactly. Leaves `in` at the start of the data again.
std::uint64_t count_occupied(std::ifstream& in, const std::string& path, const BinvoxHeader& h) {
  std::uint64_t occupied = 0;
  decode_runs(in, path, h, [&](std::uint64_t, unsigned count) { occupied += count; });
  in.clear();
  in.seekg(std::streamoff(h.data_offset));
  if (!in) throw InputError(path, "cannot seek: " + io::errno_text());
  return occupied;
}

// Visits every voxel of the run [start, start + count) as (x, y, z), in file
// order (y fastest): divisions once per run, not per voxel.
template <class OnVoxel>
void for_each_voxel(const BinvoxHeader& h, std::uint64_t start, unsigned count, OnVoxel&& on_voxel) {
  const std::uint64_t ny = std::uint64_t(h.size_y), nz = std::uint64_t(h.size_z);
  std::uint64_t x = start / (ny * nz), r = start % (ny * nz);
  std::uint64_t z = r / ny, y = r % ny;
  for (unsigned n = 0; n < count; ++n) {
    on_voxel(x, y, z);
    if (++y == ny) {
      y = 0;
      if (++z == nz) z = 0, ++x;
    }
  }
}

VoxelGrid read_binvox(const std::string& path, const GridLimits& limits) {
  std::ifstream in = open_binary(path);
  const BinvoxHeader h = read_header(in, path, limits);
  VoxelGrid grid;
  grid.dims = {int(h.size_x), int(h.size_y), int(h.size_z)};
  grid.origin = h.translate;
  grid.voxel_size = h.voxel_size;
  io::check_memory(path, h.voxels, limits, "the dense grid of " + std::to_string(h.voxels) + " voxels");
  count_occupied(in, path, h);
  grid.occupied.assign(h.voxels, 0);
  const std::uint64_t ny = std::uint64_t(h.size_y), nz = std::uint64_t(h.size_z);
  decode_runs(in, path, h, [&](std::uint64_t start, unsigned count) {
    for_each_voxel(h, start, count, [&](std::uint64_t x, std::uint64_t y, std::uint64_t z) {
      grid.occupied[(x * ny + y) * nz + z] = 1;
    });
  });
  return grid;
}

PointSet read_binvox_points(const std::string& path, const GridLimits& limits) {
  std::ifstream in = open_binary(path);
  const BinvoxHeader h = read_header(in, path, limits);
  PointSet points;
  points.voxel_size = h.voxel_size;
  points.source = path;
  // The slab and the points are checked against the budget before either is
  // allocated: a short run-length file can declare a huge grid (each pair of
  // bytes covers 255 voxels).
  const std::uint64_t slab_bytes = std::uint64_t(h.size_y) * std::uint64_t(h.size_z);
  io::check_memory(path, slab_bytes, limits,
                   "a slab of " + std::to_string(h.size_y) + "x" + std::to_string(h.size_z) + " voxels");
  const std::uint64_t occupied = count_occupied(in, path, h);
  io::check_memory(path, slab_bytes + io::point_bytes(occupied), limits, std::to_string(occupied) + " occupied voxels");
  points.reserve(occupied);
  // One x-slab at a time, stored y-major (z fastest) so that it is emitted in
  // VoxelGrid order and the result equals read_binvox().to_points(): memory
  // O(ny·nz), never the dense grid.
  const std::uint64_t ny = std::uint64_t(h.size_y), nz = std::uint64_t(h.size_z);
  std::vector<std::uint8_t> slab(ny * nz, 0);
  std::vector<float> center_y(ny), center_z(nz);
  for (std::uint64_t j = 0; j < ny; ++j) center_y[j] = voxel_center(h.translate.y(), h.voxel_size, int(j));
  for (std::uint64_t k = 0; k < nz; ++k) center_z[k] = voxel_center(h.translate.z(), h.voxel_size, int(k));
  std::uint64_t slab_x = 0;
  bool slab_used = false;
  auto flush = [&]() {
    if (!slab_used) return;
    const float px = voxel_center(h.translate.x(), h.voxel_size, int(slab_x));
    for (std::uint64_t n = 0; n < slab.size(); ++n)
      if (slab[n]) points.push_back(px, center_y[n / nz], center_z[n % nz]);
    std::fill(slab.begin(), slab.end(), 0);
    slab_used = false;
  };
  decode_runs(in, path, h, [&](std::uint64_t start, unsigned count) {
    for_each_voxel(h, start, count, [&](std::uint64_t x, std::uint64_t y, std::uint64_t z) {
      if (x != slab_x) {
        flush();
        slab_x = x;
      }
      slab[y * nz + z] = 1;
      slab_used = true;
    });
  });
  flush();
  return points;
}

PointSet binvox_points(const VoxelGrid& grid, const std::string& source) {
  // write_binvox stores scale = voxel_size·side exactly (shortest round-trip
  // text) and read_header divides it by the side again, which need not give
  // voxel_size back to the last bit; the padding to a cube holds no voxel.
  const double side = double(std::max({grid.dims[0], grid.dims[1], grid.dims[2]}));
  PointSet points = centres(grid, grid.voxel_size * side / side);
  points.source = source;
  return points;
}

VoxelGrid cropped_to_occupied(const VoxelGrid& grid) {
  std::array<int, 3> lo{grid.dims[0], grid.dims[1], grid.dims[2]}, hi{-1, -1, -1};
  for (int i = 0; i < grid.dims[0]; ++i)
    for (int j = 0; j < grid.dims[1]; ++j) {
      const std::uint8_t* row = grid.occupied.data() + grid.index(i, j, 0);
      for (int k = 0; k < grid.dims[2]; ++k) {
        if (!row[k]) continue;
        lo = {std::min(lo[0], i), std::min(lo[1], j), std::min(lo[2], k)};
        hi = {std::max(hi[0], i), std::max(hi[1], j), std::max(hi[2], k)};
      }
    }
  return cropped_to_box(grid, lo, hi);
}

VoxelGrid cropped_to_box(const VoxelGrid& grid, const std::array<int, 3>& lo_in, const std::array<int, 3>& hi_in) {
  std::array<int, 3> lo, hi;
  bool empty = false;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(lo_in[a], 0);
    hi[a] = std::min(hi_in[a], grid.dims[a] - 1);
    empty = empty || lo[a] > hi[a];
  }
  VoxelGrid out;
  out.voxel_size = grid.voxel_size;
  if (empty) {
    out.dims = {1, 1, 1};
    out.origin = grid.origin;
    out.occupied.assign(1, 0);
    return out;
  }
  out.dims = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
  out.origin = grid.origin + grid.voxel_size * Vec3(lo[0], lo[1], lo[2]);
  out.occupied.resize(std::size_t(out.dims[0]) * out.dims[1] * out.dims[2]);
  for (int i = 0; i < out.dims[0]; ++i)
    for (int j = 0; j < out.dims[1]; ++j)
      std::copy_n(grid.occupied.data() + grid.index(lo[0] + i, lo[1] + j, lo[2]), out.dims[2],
                  out.occupied.data() + out.index(i, j, 0));
  return out;
}

void write_binvox(const std::string& path, const VoxelGrid& grid) {
  const int nx = grid.dims[0], ny = grid.dims[1],
            nz = grid.dims[2];  // not a structured binding: clang 14 cannot capture one
  if (nx <= 0 || ny <= 0 || nz <= 0)
    throw InputError(path, "cannot write a grid with dimensions " + std::to_string(nx) + "x" + std::to_string(ny) +
                               "x" + std::to_string(nz));
  const std::uint64_t voxels = std::uint64_t(nx) * std::uint64_t(ny) * std::uint64_t(nz);
  if (grid.occupied.size() != voxels)
    throw InputError(path, "cannot write: grid has " + std::to_string(grid.occupied.size()) + " cells for " +
                               std::to_string(voxels) + " voxels");
  if (!(grid.voxel_size > 0) || !std::isfinite(grid.voxel_size))
    throw InputError(path, "cannot write: voxel size must be finite and positive");
  if (!grid.origin.allFinite()) throw InputError(path, "cannot write: origin is not finite");
  const std::uint64_t side = std::uint64_t(std::max({nx, ny, nz}));
  const GridLimits limits;
  if (side * side * side > limits.max_voxels)
    throw InputError(path, "cannot write: binvox pads to a cube of " + std::to_string(side) + "^3 voxels, over the " +
                               std::to_string(limits.max_voxels) + " the reader accepts");
  const double scale = grid.voxel_size * double(side);

  io::write_atomically(path, [&](std::ostream& out) {
    out << "#binvox 1\n"
        << "dim " << side << ' ' << side << ' ' << side << '\n'
        << "translate " << io::format_double(grid.origin.x()) << ' ' << io::format_double(grid.origin.y()) << ' '
        << io::format_double(grid.origin.z()) << '\n'
        << "scale " << io::format_double(scale) << '\n'
        << "data\n";
    std::string buffer;
    buffer.reserve(1 << 16);
    unsigned char value = 0;
    unsigned count = 0;
    auto emit = [&]() {
      if (count == 0) return;
      buffer.push_back(char(value));
      buffer.push_back(char(count));
      if (buffer.size() >= (1u << 16) - 2) {
        out.write(buffer.data(), std::streamsize(buffer.size()));
        buffer.clear();
      }
      count = 0;
    };
    // binvox order: x slowest, then z, then y fastest.
    for (std::uint64_t x = 0; x < side; ++x)
      for (std::uint64_t z = 0; z < side; ++z)
        for (std::uint64_t y = 0; y < side; ++y) {
          const bool inside = x < std::uint64_t(nx) && y < std::uint64_t(ny) && z < std::uint64_t(nz);
          const unsigned char v = inside && grid.occupied[grid.index(int(x), int(y), int(z))] ? 1 : 0;
          if (v != value || count == 255) {
            emit();
            value = v;
          }
          ++count;
        }
    emit();
    out.write(buffer.data(), std::streamsize(buffer.size()));
  });
}

}  // namespace kcgmm
