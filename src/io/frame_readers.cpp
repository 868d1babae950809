// Dispatch from extension to reader.
#include "io/frame_readers.hpp"

#include <kcgmm/error.hpp>
#include <kcgmm/voxel_grid.hpp>

namespace kcgmm::io {

std::vector<std::string> frame_reader_extensions() { return {".binvox"}; }

PointSet read_frame_by_extension(const std::string& path, const std::string& ext, const FrameReadOptions& options) {
  if (ext == ".binvox") return read_binvox_points(path, options.limits);
  std::string known;
  for (const auto& e : frame_reader_extensions()) known += (known.empty() ? "" : ", ") + e;
  throw InputError(path, "unknown frame format '" + ext + "' (known: " + known + ")");
}

}  // namespace kcgmm::io
