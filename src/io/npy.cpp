// NumPy .npy frames (format 1.0, 2.0, 3.0; we parse the header ourselves).
//
//   "\x93NUMPY" major minor, header length (uint16 for 1.x, uint32 for 2.x/3.x),
//   then a Python dict literal {'descr': '<f4', 'fortran_order': False, 'shape': (N, 3), }
//   padded with spaces and '\n', then the raw array.
//
// A 3-D bool/uint8 array is an occupancy grid, axis 0/1/2 = x/y/z, nonzero =
// occupied; its voxel size and origin come from FrameReadOptions or from the
// sidecar <stem>.json {"voxel_size": s, "origin": [x, y, z]}. A 2-D N×3
// float32/float64 array is a list of points in metres.
#include "io/file_util.hpp"
#include "io/frame_readers.hpp"

#include <kcgmm/core/error.hpp>

#include <nlohmann/json.hpp>

#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace kcgmm::io {
namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 16;

struct NpyHeader {
  char kind = 0;      // 'b' bool, 'u' unsigned, 'f' float
  int item_size = 0;  // bytes
  bool big_endian = false;
  bool fortran_order = false;
  std::vector<std::uint64_t> shape;
  std::uint64_t count = 0;  // product of shape
  std::uint64_t data_offset = 0;
};

// A tiny parser for the header's Python literal.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& path) : s_(text), path_(path) {}

  void fail(const std::string& what) const {
    throw InputError(path_, "malformed .npy header (" + what + "): " + std::string(s_));
  }
  void skip_space() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool accept(char c) {
    skip_space();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!accept(c)) fail(std::string("expected '") + c + "'");
  }
  bool at(char c) {
    skip_space();
    return pos_ < s_.size() && s_[pos_] == c;
  }
  std::string string() {
    skip_space();
    if (pos_ >= s_.size() || (s_[pos_] != '\'' && s_[pos_] != '"')) fail("expected a string");
    const char quote = s_[pos_++];
    const std::size_t end = s_.find(quote, pos_);
    if (end == std::string_view::npos) fail("unterminated string");
    std::string out(s_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return out;
  }
  bool boolean() {
    skip_space();
    if (s_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (s_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    fail("expected True or False");
    return false;
  }
  std::vector<std::uint64_t> tuple() {
    expect('(');
    std::vector<std::uint64_t> values;
    while (!accept(')')) {
      skip_space();
      std::uint64_t v = 0;
      std::size_t digits = 0;
      while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
        if (v > (UINT64_MAX - 9) / 10) fail("dimension too large");
        v = v * 10 + std::uint64_t(s_[pos_++] - '0');
        ++digits;
      }
      if (pos_ < s_.size() && s_[pos_] == 'L') ++pos_;  // Python 2 long
      if (digits == 0) fail("shape must be a tuple of non-negative integers");
      values.push_back(v);
      if (values.size() > 32) fail("too many dimensions");
      if (!accept(',')) {
        expect(')');
        break;
      }
    }
    return values;
  }
  // Skips any other value (for keys we do not use).
  void skip_value() {
    if (at('\'') || at('"')) {
      string();
    } else if (at('(')) {
      tuple();
    } else if (at('[') || at('{')) {
      fail("unsupported nested value");
    } else {
      while (pos_ < s_.size() && s_[pos_] != ',' && s_[pos_] != '}') ++pos_;
    }
  }

 private:
  std::string_view s_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

std::string shape_text(const std::vector<std::uint64_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

NpyHeader read_header(std::ifstream& in, const std::string& path, std::uint64_t file_size) {
  char magic[10];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    throw InputError(path, "not a NumPy .npy file (missing \\x93NUMPY magic)");
  const int major = static_cast<unsigned char>(magic[6]);
  std::uint64_t header_len = 0;
  std::uint64_t prefix = 0;
  if (major == 1) {
    unsigned char b[2];
    if (!in.read(reinterpret_cast<char*>(b), 2)) throw InputError(path, "truncated .npy header");
    header_len = b[0] | (std::uint64_t(b[1]) << 8);
    prefix = 10;
  } else if (major == 2 || major == 3) {
    unsigned char b[4];
    if (!in.read(reinterpret_cast<char*>(b), 4)) throw InputError(path, "truncated .npy header");
    header_len = b[0] | (std::uint64_t(b[1]) << 8) | (std::uint64_t(b[2]) << 16) | (std::uint64_t(b[3]) << 24);
    prefix = 12;
  } else {
    throw InputError(path, "unsupported .npy format version " + std::to_string(major));
  }
  if (header_len > kMaxHeaderBytes)
    throw InputError(path, ".npy header of " + std::to_string(header_len) + " bytes is too long");
  if (prefix + header_len > file_size) throw InputError(path, "truncated .npy header");
  std::string text(header_len, '\0');
  if (!in.read(text.data(), std::streamsize(header_len))) throw InputError(path, "truncated .npy header");
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ' || text.back() == '\0')) text.pop_back();

  HeaderParser p(text, path);
  NpyHeader h;
  std::string descr;
  bool have_descr = false, have_order = false, have_shape = false;
  p.expect('{');
  while (!p.accept('}')) {
    const std::string key = p.string();
    p.expect(':');
    if (key == "descr") {
      if (p.at('['))
        throw InputError(path, "structured .npy dtypes are not supported (need bool, uint8, float32 or float64)");
      descr = p.string();
      have_descr = true;
    } else if (key == "fortran_order") {
      h.fortran_order = p.boolean();
      have_order = true;
    } else if (key == "shape") {
      h.shape = p.tuple();
      have_shape = true;
    } else {
      p.skip_value();
    }
    if (!p.accept(',')) {
      p.expect('}');
      break;
    }
  }
  if (!have_descr || !have_order || !have_shape)
    throw InputError(path, "malformed .npy header (needs 'descr', 'fortran_order' and 'shape'): " + text);

  if (descr == "|b1") {
    h.kind = 'b', h.item_size = 1;
  } else if (descr == "|u1" || descr == "<u1" || descr == ">u1") {
    h.kind = 'u', h.item_size = 1;
  } else if (descr == "<f4" || descr == ">f4" || descr == "<f8" || descr == ">f8") {
    h.kind = 'f', h.item_size = descr[2] - '0', h.big_endian = descr[0] == '>';
  } else {
    throw InputError(path,
                     "unsupported .npy dtype '" + descr + "' (need |b1 bool, |u1 uint8, <f4 float32 or <f8 float64)");
  }
  h.count = 1;
  for (std::uint64_t d : h.shape) {
    if (d != 0 && h.count > UINT64_MAX / d / 8) throw InputError(path, ".npy shape is too large");
    h.count *= d;
  }
  h.data_offset = prefix + header_len;
  const std::uint64_t data_bytes = h.count * std::uint64_t(h.item_size);
  const std::uint64_t have = file_size - h.data_offset;  // read_header checked file_size >= data_offset
  if (have < data_bytes)
    throw InputError(path, "truncated: the array " + shape_text(h.shape) + " needs " + std::to_string(data_bytes) +
                               " bytes of data, the file has " + std::to_string(have));
  if (have > data_bytes)
    throw InputError(path, std::to_string(have - data_bytes) + " bytes after the end of the array");
  return h;
}

struct GridGeometry {
  double voxel_size = 0;
  Vec3 origin = Vec3::Zero();
};

// Options first, then the sidecar <stem>.json.
GridGeometry grid_geometry(const std::string& path, const FrameReadOptions& options) {
  GridGeometry g;
  const std::string sidecar = std::filesystem::path(path).replace_extension(".json").string();
  std::error_code ec;
  const bool have_sidecar = std::filesystem::is_regular_file(sidecar, ec);
  if (have_sidecar) {
    std::ifstream in(sidecar, std::ios::binary);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(sidecar, std::string("invalid JSON in the grid sidecar: ") + e.what());
    }
    if (!j.is_object())
      throw InputError(sidecar, "grid sidecar must be a JSON object {\"voxel_size\": s, \"origin\": [x, y, z]}");
    if (j.contains("voxel_size")) {
      const auto& v = j["voxel_size"];
      if (!v.is_number() || !std::isfinite(v.get<double>()) || !(v.get<double>() > 0))
        throw InputError(sidecar, "\"voxel_size\" must be a positive number (metres)");
      g.voxel_size = v.get<double>();
    }
    if (j.contains("origin")) {
      const auto& o = j["origin"];
      if (!o.is_array() || o.size() != 3 || !o[0].is_number() || !o[1].is_number() || !o[2].is_number())
        throw InputError(sidecar, "\"origin\" must be [x, y, z] (metres)");
      g.origin = Vec3(o[0].get<double>(), o[1].get<double>(), o[2].get<double>());
      if (!g.origin.allFinite()) throw InputError(sidecar, "\"origin\" must be finite");
    }
  }
  if (options.voxel_size > 0) g.voxel_size = options.voxel_size;
  if (options.origin) g.origin = *options.origin;
  if (!(g.voxel_size > 0))
    throw InputError(path, "a voxel grid needs its voxel size: write " + sidecar +
                               " {\"voxel_size\": s, \"origin\": [x, y, z]} or pass the voxel size" +
                               (have_sidecar ? " (the sidecar has no \"voxel_size\")" : ""));
  return g;
}

inline float voxel_center(double origin, double voxel_size, std::uint64_t index) {
  return static_cast<float>(origin + voxel_size * (double(index) + 0.5));
}

PointSet read_grid(std::ifstream& in, const std::string& path, const NpyHeader& h, const FrameReadOptions& options) {
  const auto nx = h.shape[0], ny = h.shape[1], nz = h.shape[2];
  if (h.count > options.limits.max_voxels)
    throw InputError(path, "grid " + shape_text(h.shape) + " exceeds the limit of " +
                               std::to_string(options.limits.max_voxels) + " voxels");
  const GridGeometry g = grid_geometry(path, options);
  PointSet points;
  points.voxel_size = g.voxel_size;
  points.source = path;
  // The points grow with the grid's occupancy, which the header does not say:
  // checked against the budget as they grow.
  const std::uint64_t max_points = options.limits.max_bytes / io::point_bytes(1);
  auto emit = [&](std::uint64_t i, std::uint64_t j, std::uint64_t k) {
    if (points.size() >= max_points)
      io::check_memory(path, io::point_bytes(points.size() + 1), options.limits,
                       "more than " + std::to_string(points.size()) + " occupied voxels");
    points.push_back(voxel_center(g.origin.x(), g.voxel_size, i), voxel_center(g.origin.y(), g.voxel_size, j),
                     voxel_center(g.origin.z(), g.voxel_size, k));
  };
  if (!h.fortran_order) {
    // C order is VoxelGrid order (z fastest): stream it.
    std::vector<char> buffer(1 << 16);
    std::uint64_t n = 0;
    while (n < h.count) {
      const std::size_t chunk = std::size_t(std::min<std::uint64_t>(buffer.size(), h.count - n));
      if (!in.read(buffer.data(), std::streamsize(chunk))) throw InputError(path, "read error: " + errno_text());
      for (std::size_t b = 0; b < chunk; ++b, ++n)
        if (buffer[b]) emit(n / (ny * nz), (n / nz) % ny, n % nz);
    }
  } else {
    // Fortran order (x fastest): read the grid (bounded by the limit above) and
    // emit in C order, so the points do not depend on the storage order.
    io::check_memory(path, h.count, options.limits, "the Fortran-order grid " + shape_text(h.shape));
    std::vector<char> grid(h.count);
    if (!in.read(grid.data(), std::streamsize(h.count))) throw InputError(path, "read error: " + errno_text());
    for (std::uint64_t i = 0; i < nx; ++i)
      for (std::uint64_t j = 0; j < ny; ++j)
        for (std::uint64_t k = 0; k < nz; ++k)
          if (grid[i + nx * (j + ny * k)]) emit(i, j, k);
  }
  return points;
}

template <class T>
T load(const char* p, bool swap) {
  T v;
  if (!swap) {
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  char r[sizeof(T)];
  for (std::size_t b = 0; b < sizeof(T); ++b) r[b] = p[sizeof(T) - 1 - b];
  std::memcpy(&v, r, sizeof v);
  return v;
}

PointSet read_point_array(std::ifstream& in, const std::string& path, const NpyHeader& h,
                          const FrameReadOptions& options) {
  const std::uint64_t n = h.shape[0];
  if (n > options.limits.max_voxels)
    throw InputError(path,
                     std::to_string(n) + " points exceed the limit of " + std::to_string(options.limits.max_voxels));
  // Size checked against the file in read_header: at most 24 bytes per point.
  io::check_memory(path, h.count * std::uint64_t(h.item_size) + io::point_bytes(n), options.limits,
                   std::to_string(n) + " points");
  std::vector<char> data(h.count * std::uint64_t(h.item_size));
  if (!in.read(data.data(), std::streamsize(data.size()))) throw InputError(path, "read error: " + errno_text());
  const bool swap = h.big_endian != (std::endian::native == std::endian::big);
  PointSet points;
  points.source = path;
  points.voxel_size = options.voxel_size;
  points.reserve(n);
  auto value = [&](std::uint64_t row, int col) -> double {
    const std::uint64_t index = h.fortran_order ? row + n * std::uint64_t(col) : row * 3 + std::uint64_t(col);
    const char* p = data.data() + index * std::uint64_t(h.item_size);
    return h.item_size == 4 ? double(load<float>(p, swap)) : load<double>(p, swap);
  };
  for (std::uint64_t r = 0; r < n; ++r) {
    const double x = value(r, 0), y = value(r, 1), z = value(r, 2);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      throw InputError(path, "point " + std::to_string(r) + " is not finite");
    points.push_back(float(x), float(y), float(z));
  }
  return points;
}

}  // namespace

PointSet read_npy_points(const std::string& path, const FrameReadOptions& options) {
  const std::uint64_t file_size = file_size_or_throw(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open: " + errno_text());
  const NpyHeader h = read_header(in, path, file_size);
  if (h.shape.size() == 3) {
    if (h.kind == 'f')
      throw InputError(path, "a 3-D .npy array must be a bool or uint8 occupancy grid, not float (shape " +
                                 shape_text(h.shape) + ")");
    return read_grid(in, path, h, options);
  }
  if (h.shape.size() == 2 && h.shape[1] == 3) {
    if (h.kind != 'f')
      throw InputError(path,
                       "an N×3 .npy array of points must be float32 or float64 (shape " + shape_text(h.shape) + ")");
    return read_point_array(in, path, h, options);
  }
  throw InputError(path,
                   "unsupported .npy shape " + shape_text(h.shape) + " (need a 3-D occupancy grid or N×3 points)");
}

}  // namespace kcgmm::io
