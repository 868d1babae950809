// Dispatch from extension to reader: the built-in readers, then those other
// targets registered (kcgmm::vdb: ".vdb").
#include "io/frame_readers.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <mutex>
#include <utility>

namespace kcgmm {

namespace {

// Every reader, the built-in ones first, in the order their extensions are
// listed; registered ones appended.
struct Entry {
  std::string extension;
  FrameReader read;
  bool builtin = false;
};

struct Registry {
  std::mutex mutex;
  std::vector<Entry> readers = {
      {".binvox", [](const std::string& path, const FrameReadOptions& o) { return read_binvox_points(path, o.limits); },
       true},
      {".npy", io::read_npy_points, true},
      {".ply", io::read_ply_points, true},
      {".xyz", io::read_text_points, true},
      {".csv", io::read_text_points, true},
  };
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_frame_reader(const std::string& extension, FrameReader reader) {
  if (extension.size() < 2 || extension[0] != '.' || extension.find('/') != std::string::npos)
    throw OptionError("register_frame_reader: the extension must be a dot and a name, got '" + extension + "'");
  for (const char c : extension)
    if (c >= 'A' && c <= 'Z')
      throw OptionError("register_frame_reader: the extension must be lower case, got '" + extension + "'");
  if (!reader) throw OptionError("register_frame_reader: no reader given for '" + extension + "'");
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (Entry& e : r.readers)
    if (e.extension == extension) {
      if (e.builtin) throw OptionError("register_frame_reader: '" + extension + "' is a built-in format");
      e.read = std::move(reader);
      return;
    }
  r.readers.push_back({extension, std::move(reader), false});
}

namespace io {

std::vector<std::string> frame_reader_extensions() {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> extensions;
  for (const Entry& e : r.readers) extensions.push_back(e.extension);
  return extensions;
}

PointSet read_frame_by_extension(const std::string& path, const std::string& ext, const FrameReadOptions& options) {
  FrameReader reader;
  {
    Registry& r = registry();
    const std::lock_guard<std::mutex> lock(r.mutex);
    for (const Entry& e : r.readers)
      if (e.extension == ext) reader = e.read;
  }
  if (reader) return reader(path, options);
  std::string known;
  for (const auto& e : frame_reader_extensions()) known += (known.empty() ? "" : ", ") + e;
  if (ext == ".vdb")
    throw InputError(path, "OpenVDB frames are read by the kcgmm::vdb library, not registered in this program "
                           "(link kcgmm::vdb and call kcgmm::register_vdb_frames(); known now: " + known + ")");
  throw InputError(path, "unknown frame format '" + ext + "' (known: " + known + ")");
}

}  // namespace io
}  // namespace kcgmm
