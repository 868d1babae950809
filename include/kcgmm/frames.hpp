// Frame sequences on disk: a directory of frame files sorted by name (or a glob).
#pragma once

#include <kcgmm/track.hpp>

#include <memory>
#include <string>
#include <vector>

namespace kcgmm {

// Reads one frame file, format chosen by extension (.binvox; more in io/).
PointSet read_frame(const std::string& path);

// Frames in `dir_or_glob`: a directory (every file with a known frame extension,
// sorted by name) or a glob pattern. Throws InputError when nothing matches.
std::unique_ptr<FrameSource> open_frames(const std::string& dir_or_glob);

// A FrameSource over explicit file paths.
class FileFrameSource : public FrameSource {
 public:
  explicit FileFrameSource(std::vector<std::string> paths) : paths_(std::move(paths)) {}
  std::size_t size() const override { return paths_.size(); }
  std::string name(std::size_t index) const override { return paths_.at(index); }
  PointSet load(std::size_t index) const override { return read_frame(paths_.at(index)); }

 private:
  std::vector<std::string> paths_;
};

}  // namespace kcgmm
