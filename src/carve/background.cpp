// A background plate from the footage itself: the per-pixel temporal median
// (silhouette.hpp, median_background).
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/error.hpp>

#include <algorithm>

namespace kcgmm {

Image median_background(const CameraFootage& footage, int samples) {
  if (samples < 1) throw OptionError("median_background: samples must be >= 1");
  const long n = std::min<long>(samples, footage.frames);
  // Frames spread evenly over the sequence, read in order.
  std::vector<long> picks;
  for (long k = 0; k < n; ++k) picks.push_back(n == 1 ? 0 : (k * (footage.frames - 1)) / (n - 1));
  picks.erase(std::unique(picks.begin(), picks.end()), picks.end());
  FootageReader reader(footage);
  std::vector<Image> frames;
  for (const long k : picks) frames.push_back(reader.read(k));
  Image median(footage.width, footage.height, 3);
  median.source = footage.path + " (median of " + std::to_string(frames.size()) + " frames)";
  std::vector<std::uint8_t> values(frames.size());
  const std::size_t half = values.size() / 2;
  for (std::size_t i = 0; i < median.pixels.size(); ++i) {
    for (std::size_t f = 0; f < frames.size(); ++f) values[f] = frames[f].pixels[i];
    std::nth_element(values.begin(), values.begin() + static_cast<long>(half), values.end());
    median.pixels[i] = values[half];
  }
  return median;
}

}  // namespace kcgmm
