// Dispatch from extension to reader.
#include "io/frame_readers.hpp"

#include <kcgmm/error.hpp>
#include <kcgmm/voxel_grid.hpp>

namespace kcgmm::io {

std::vector<std::string> frame_reader_extensions() { return {".binvox", ".npy", ".ply", ".xyz", ".csv", ".vdb"}; }

PointSet read_frame_by_extension(const std::string& path, const std::string& ext, const FrameReadOptions& options) {
  if (ext == ".binvox") {
    PointSet points = read_binvox_points(path, options.limits);
    return points;
  }
  if (ext == ".npy") return read_npy_points(path, options);
  if (ext == ".ply") return read_ply_points(path, options);
  if (ext == ".xyz" || ext == ".csv") return read_text_points(path, options);
  if (ext == ".vdb") return read_vdb_points(path, options);
  std::string known;
  for (const auto& e : frame_reader_extensions()) known += (known.empty() ? "" : ", ") + e;
  throw InputError(path, "unknown frame format '" + ext + "' (known: " + known + ")");
}

}  // namespace kcgmm::io
