// Dispatch from extension to reader: the built-in readers, then those other
// targets registered (kcgmm::vdb: ".vdb").
#include "io/frame_readers.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <mutex>
#include <utility>

namespace kcgmm {

namespace {

struct Registry {
  std::mutex mutex;
  std::vector<std::pair<std::string, FrameReader>> readers;  // registration order
};

Registry& registry() {
  static Registry r;
  return r;
}

const std::vector<std::string>& builtin_extensions() {
  static const std::vector<std::string> extensions = {".binvox", ".npy", ".ply", ".xyz", ".csv"};
  return extensions;
}

}  // namespace

void register_frame_reader(const std::string& extension, FrameReader reader) {
  if (extension.size() < 2 || extension[0] != '.' || extension.find('/') != std::string::npos)
    throw OptionError("register_frame_reader: the extension must be a dot and a name, got '" + extension + "'");
  for (const char c : extension)
    if (c >= 'A' && c <= 'Z')
      throw OptionError("register_frame_reader: the extension must be lower case, got '" + extension + "'");
  for (const auto& e : builtin_extensions())
    if (e == extension) throw OptionError("register_frame_reader: '" + extension + "' is a built-in format");
  if (!reader) throw OptionError("register_frame_reader: no reader given for '" + extension + "'");
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (auto& [e, f] : r.readers)
    if (e == extension) {
      f = std::move(reader);
      return;
    }
  r.readers.emplace_back(extension, std::move(reader));
}

namespace io {

std::vector<std::string> frame_reader_extensions() {
  std::vector<std::string> extensions = builtin_extensions();
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& entry : r.readers) extensions.push_back(entry.first);
  return extensions;
}

PointSet read_frame_by_extension(const std::string& path, const std::string& ext, const FrameReadOptions& options) {
  if (ext == ".binvox") {
    PointSet points = read_binvox_points(path, options.limits);
    return points;
  }
  if (ext == ".npy") return read_npy_points(path, options);
  if (ext == ".ply") return read_ply_points(path, options);
  if (ext == ".xyz" || ext == ".csv") return read_text_points(path, options);
  FrameReader reader;
  {
    Registry& r = registry();
    const std::lock_guard<std::mutex> lock(r.mutex);
    for (const auto& [e, f] : r.readers)
      if (e == ext) reader = f;
  }
  if (reader) return reader(path, options);
  std::string known;
  for (const auto& e : frame_reader_extensions()) known += (known.empty() ? "" : ", ") + e;
  if (ext == ".vdb")
    throw InputError(path,
                     "OpenVDB frames are read by the kcgmm::vdb library, not registered in this program "
                     "(link kcgmm::vdb and call kcgmm::register_vdb_frames(); known now: " +
                         known + ")");
  throw InputError(path, "unknown frame format '" + ext + "' (known: " + known + ")");
}

}  // namespace io
}  // namespace kcgmm
