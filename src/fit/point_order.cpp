#include "fit/point_order.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace kcgmm {

namespace {

constexpr int kBits = 10;  // cells per axis: 2^10
constexpr std::uint32_t kCells = 1u << kBits;

// The 10 bits of v spread to every third bit (v9 … v0 → v9 0 0 v8 … 0 0 v0).
std::uint32_t spread_bits(std::uint32_t v) {
  v = (v | (v << 16)) & 0x030000FFu;
  v = (v | (v << 8)) & 0x0300F00Fu;
  v = (v | (v << 4)) & 0x030C30C3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

}  // namespace

void order_by_locality(PointSet& points) {
  const std::size_t n = points.size();
  if (n < 2 || n > 0xFFFFFFFFu) return;  // the key holds a 32-bit index
  const auto [x0, x1] = std::minmax_element(points.x.begin(), points.x.end());
  const auto [y0, y1] = std::minmax_element(points.y.begin(), points.y.end());
  const auto [z0, z1] = std::minmax_element(points.z.begin(), points.z.end());
  const double extent = std::max({double(*x1 - *x0), double(*y1 - *y0), double(*z1 - *z0)});
  const double cell = std::max(points.voxel_size, extent / (kCells - 1));
  if (!(cell > 0)) return;  // every point at one place
  const auto quantise = [&](float v, float lo) {
    return std::min<std::uint32_t>(kCells - 1, static_cast<std::uint32_t>((double(v) - double(lo)) / cell));
  };
  // (Morton key << 32 | index), sorted by three passes of a 10-bit radix sort
  // on the key (stable, so ties keep their input order): O(n), no comparisons.
  // Scratch kept per thread: a frame's few hundred KB, allocated afresh, cost
  // more in page faults than the sort itself.
  thread_local std::vector<std::uint64_t> keys, sorted;
  thread_local std::vector<float> buffer;
  keys.resize(n);
  sorted.resize(n);
  buffer.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t code = spread_bits(quantise(points.x[i], *x0)) |
                               (spread_bits(quantise(points.y[i], *y0)) << 1) |
                               (spread_bits(quantise(points.z[i], *z0)) << 2);
    keys[i] = (std::uint64_t(code) << 32) | std::uint64_t(i);
  }
  for (int shift = 32; shift < 32 + 3 * kBits; shift += kBits) {
    std::array<std::uint32_t, kCells + 1> start{};
    for (const std::uint64_t k : keys) ++start[((k >> shift) & (kCells - 1)) + 1];
    for (std::uint32_t d = 0; d < kCells; ++d) start[d + 1] += start[d];
    for (const std::uint64_t k : keys) sorted[start[(k >> shift) & (kCells - 1)]++] = k;
    keys.swap(sorted);
  }
  for (std::vector<float>* axis : {&points.x, &points.y, &points.z}) {
    for (std::size_t i = 0; i < n; ++i) buffer[i] = (*axis)[keys[i] & 0xFFFFFFFFu];
    std::copy(buffer.begin(), buffer.begin() + std::ptrdiff_t(n), axis->begin());
  }
}

}  // namespace kcgmm
