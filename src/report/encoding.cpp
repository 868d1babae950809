// Encodings of the report's embedded data (encoding.hpp).
#include "report/encoding.hpp"

#include <kcgmm/core/error.hpp>

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace kcgmm::report {
namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

// The page decodes linear indices into JavaScript numbers, exact below 2^53:
// with every dimension ≤ 2^17 the product stays below 2^51.
constexpr std::uint64_t kMaxDim = std::uint64_t(1) << 17;

std::vector<std::uint64_t> occupied_at(const std::vector<std::array<std::uint32_t, 3>>& cells, int level,
                                       const std::array<std::uint32_t, 3>& dims) {
  std::vector<std::uint64_t> out;
  out.reserve(cells.size());
  for (const auto& c : cells)
    out.push_back((std::uint64_t(c[0] >> level) * dims[1] + (c[1] >> level)) * dims[2] + (c[2] >> level));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Voxels with at least one empty (or outside) face neighbour.
std::vector<std::uint64_t> surface(const std::vector<std::uint64_t>& occupied,
                                   const std::array<std::uint32_t, 3>& dims) {
  const std::uint64_t ny = dims[1], nz = dims[2];
  auto has = [&](std::uint64_t index) { return std::binary_search(occupied.begin(), occupied.end(), index); };
  std::vector<std::uint64_t> out;
  out.reserve(occupied.size());
  for (const std::uint64_t v : occupied) {
    const std::uint64_t k = v % nz, j = (v / nz) % ny, i = v / (nz * ny);
    const bool interior = i > 0 && i + 1 < dims[0] && j > 0 && j + 1 < ny && k > 0 && k + 1 < nz && has(v - ny * nz) &&
                          has(v + ny * nz) && has(v - nz) && has(v + nz) && has(v - 1) && has(v + 1);
    if (!interior) out.push_back(v);
  }
  return out;
}

}  // namespace

std::string base64(const std::uint8_t* data, std::size_t size) {
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const std::uint32_t v = (std::uint32_t(data[i]) << 16) | (std::uint32_t(data[i + 1]) << 8) | data[i + 2];
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == size) {
    const std::uint32_t v = std::uint32_t(data[i]) << 16;
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == size) {
    const std::uint32_t v = (std::uint32_t(data[i]) << 16) | (std::uint32_t(data[i + 1]) << 8);
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string base64(const std::vector<std::uint8_t>& data) { return base64(data.data(), data.size()); }

std::vector<std::uint8_t> base64_decode(const std::string& text) {
  int table[256];
  std::fill(std::begin(table), std::end(table), -1);
  for (int c = 0; c < 64; ++c) table[static_cast<unsigned char>(kAlphabet[c])] = c;
  if (text.size() % 4 != 0) throw Error("base64: length is not a multiple of 4");
  std::vector<std::uint8_t> out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    std::uint32_t v = 0;
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const unsigned char c = static_cast<unsigned char>(text[i + k]);
      if (c == '=' && i + 4 == text.size() && k >= 2) {
        ++pad;
        v <<= 6;
        continue;
      }
      if (table[c] < 0 || pad > 0) throw Error("base64: invalid character");
      v = (v << 6) | std::uint32_t(table[c]);
    }
    out.push_back(std::uint8_t(v >> 16));
    if (pad < 2) out.push_back(std::uint8_t(v >> 8));
    if (pad < 1) out.push_back(std::uint8_t(v));
  }
  return out;
}

std::string float32_base64(const std::vector<float>& values) {
  static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4);
  std::vector<std::uint8_t> bytes(values.size() * 4);
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, &values[i], 4);
    for (int b = 0; b < 4; ++b) bytes[4 * i + b] = std::uint8_t(bits >> (8 * b));  // little-endian
  }
  return base64(bytes);
}

std::vector<std::uint8_t> zlib_compress(const std::vector<std::uint8_t>& data) {
  uLongf size = compressBound(static_cast<uLong>(data.size()));
  std::vector<std::uint8_t> out(size);
  if (compress2(out.data(), &size, data.data(), static_cast<uLong>(data.size()), 6) != Z_OK)
    throw Error("zlib: compression failed");
  out.resize(size);
  return out;
}

std::vector<std::uint8_t> zlib_decompress(const std::vector<std::uint8_t>& data, std::size_t max_size) {
  std::vector<std::uint8_t> out(max_size);
  uLongf size = static_cast<uLongf>(max_size);
  if (uncompress(out.data(), &size, data.data(), static_cast<uLong>(data.size())) != Z_OK)
    throw Error("zlib: corrupt data or larger than expected");
  out.resize(size);
  return out;
}

void append_varint(std::vector<std::uint8_t>& out, std::uint64_t value) {
  while (value >= 0x80) {
    out.push_back(std::uint8_t(value | 0x80));
    value >>= 7;
  }
  out.push_back(std::uint8_t(value));
}

VoxelFrame reduce_voxels(const PointSet& points, std::size_t max_voxels) {
  VoxelFrame frame;
  frame.input_points = points.size();
  if (points.empty()) return frame;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t n = 0; n < points.size(); ++n) {
    const Vec3 p(points.x[n], points.y[n], points.z[n]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).maxCoeff();
  double cell = points.voxel_size > 0 ? points.voxel_size : (extent > 0 ? extent / 1024 : 1e-3);
  while (extent / cell + 1 >= double(kMaxDim)) cell *= 2;  // a voxel size far too small for the extent

  std::vector<std::array<std::uint32_t, 3>> cells(points.size());
  std::array<std::uint32_t, 3> fine_dims{1, 1, 1};
  for (std::size_t n = 0; n < points.size(); ++n) {
    const double p[3] = {points.x[n] - lo.x(), points.y[n] - lo.y(), points.z[n] - lo.z()};
    for (int a = 0; a < 3; ++a) {
      cells[n][a] = static_cast<std::uint32_t>(std::llround(p[a] / cell));
      fine_dims[a] = std::max(fine_dims[a], cells[n][a] + 1);
    }
  }
  for (int level = 0;; ++level) {
    std::array<std::uint32_t, 3> dims;
    for (int a = 0; a < 3; ++a) dims[a] = ((fine_dims[a] - 1) >> level) + 1;
    std::vector<std::uint64_t> shown = surface(occupied_at(cells, level, dims), dims);
    if (max_voxels == 0 || shown.size() <= max_voxels || (dims[0] == 1 && dims[1] == 1 && dims[2] == 1)) {
      const double scale = std::ldexp(1.0, level);
      frame.cell = cell * scale;
      frame.origin = lo + Vec3::Constant(cell * (scale - 1) / 2);
      frame.dims = dims;
      frame.indices = std::move(shown);
      frame.coarsening = level;
      return frame;
    }
  }
}

std::string encode_voxel_indices(const std::vector<std::uint64_t>& sorted_indices) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(sorted_indices.size() * 2);
  std::uint64_t previous = 0;
  for (const std::uint64_t v : sorted_indices) {
    append_varint(bytes, v - previous);
    previous = v;
  }
  return base64(zlib_compress(bytes));
}

std::vector<std::uint64_t> decode_voxel_indices(const std::string& base64_text) {
  const std::vector<std::uint8_t> compressed = base64_decode(base64_text);
  const std::vector<std::uint8_t> bytes =
      zlib_decompress(compressed, std::min(std::size_t(1) << 26, compressed.size() * 1100 + 64));
  std::vector<std::uint64_t> out;
  std::uint64_t value = 0, previous = 0;
  int shift = 0;
  for (const std::uint8_t b : bytes) {
    if (shift > 63) throw Error("varint: too long");
    value |= std::uint64_t(b & 0x7f) << shift;
    if (b & 0x80) {
      shift += 7;
      continue;
    }
    previous += value;
    out.push_back(previous);
    value = 0;
    shift = 0;
  }
  if (shift != 0) throw Error("varint: truncated");
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace kcgmm::report
