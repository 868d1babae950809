// Frame sequences on disk: a directory of frame files sorted by name (or a glob).
//
// Formats by extension, case-insensitive (docs/input-formats.md): .binvox,
// .npy (occupancy grid or N×3 points), .ply, .xyz, .csv; .vdb once the kcgmm::vdb
// library has registered its reader (kcgmm/vdb/vdb.hpp; the CLI and Python do).
// Every reader validates sizes before allocating and throws InputError naming the
// file; the points it returns are finite.
#pragma once

#include <kcgmm/core/points.hpp>
#include <kcgmm/core/voxel_grid.hpp>

#include <cstddef>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

// A sequence of frames read lazily, one at a time (memory does not grow with
// the sequence's length).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual std::size_t size() const = 0;
  // The frame's name for messages (usually its file path).
  virtual std::string name(std::size_t index) const = 0;
  // Reads frame `index`; throws InputError for a missing or malformed frame.
  virtual PointSet load(std::size_t index) const = 0;
};

struct FrameReadOptions {
  // Dense-grid formats without their own geometry (.npy grids): voxel edge
  // length (m) and the corner of voxel (0,0,0) (m). Set, they override the
  // sidecar JSON. For point formats (.npy N×3, .ply, .xyz, .csv) a voxel_size
  // > 0 is recorded as the points' spacing (PointSet::voxel_size).
  double voxel_size = 0;  // 0: from the sidecar
  std::optional<Vec3> origin;
  // 0: every point. Otherwise at most this many points, kept by deterministic
  // voxel-grid subsampling (see subsample_points).
  std::size_t max_points = 0;
  // .vdb: the grid to read by name; empty: the first float, double or bool grid
  // in name order.
  std::string vdb_grid;
  // Largest grid (voxels) or point count a file may declare.
  GridLimits limits;

  // Empty when valid, else the reason (names the field).
  std::string validate() const;
};

// The extensions read_frame knows, lower case with the dot (".binvox", ...):
// the built-in ones, then those registered (register_frame_reader).
std::vector<std::string> frame_extensions();

// A reader of one frame format: the points of the file, InputError(path, ...)
// for a bad file.
using FrameReader = std::function<PointSet(const std::string& path, const FrameReadOptions& options)>;

// Adds a frame format that core does not read itself, for read_frame,
// list_frames and FrameSource: another target registers its reader (kcgmm::vdb
// registers ".vdb": kcgmm/vdb/vdb.hpp, register_vdb_frames). `extension` is
// lower case with the dot; registering an extension again replaces its
// reader; a built-in extension is refused (OptionError). Thread-safe.
void register_frame_reader(const std::string& extension, FrameReader reader);

// Reads one frame file, format chosen by extension (case-insensitive).
// Throws InputError(path, ...) for an unknown extension or a bad file, and
// OptionError for invalid options.
PointSet read_frame(const std::string& path, const FrameReadOptions& options = {});

// At most `max_points` points, deterministically (voxel-grid subsampling): the
// points are binned in cubic cells of 2, 4, 8, ... voxel sizes (for a point
// cloud with voxel_size 0, of its bounding box's longest side / 1024, doubled
// likewise), cell faces on voxel faces, with the smallest such cell that leaves
// at most max_points occupied cells; each occupied cell becomes the centroid of
// its points, in the order the cells are first met. The result's voxel_size is
// the cell size. Returned unchanged when max_points is 0 or not exceeded.
PointSet subsample_points(const PointSet& points, std::size_t max_points);

// Frames in `dir_or_glob`: a directory (every file with a known frame extension),
// a glob pattern (glob(3); files with a known extension) or a single frame file.
// Sorted by file name in natural order (digit runs compare as numbers, so
// "f9" < "f10"). Throws InputError when the path is missing or nothing matches.
// Frames are read lazily, one per load().
std::unique_ptr<FrameSource> open_frames(const std::string& dir_or_glob, const FrameReadOptions& options = {});

// A FrameSource over explicit file paths; reads a file only when loaded.
class FileFrameSource : public FrameSource {
 public:
  explicit FileFrameSource(std::vector<std::string> paths, FrameReadOptions options = {})
      : paths_(std::move(paths)), options_(std::move(options)) {}
  std::size_t size() const override { return paths_.size(); }
  std::string name(std::size_t index) const override { return paths_.at(index); }
  PointSet load(std::size_t index) const override { return read_frame(paths_.at(index), options_); }
  const std::vector<std::string>& paths() const { return paths_; }

 private:
  std::vector<std::string> paths_;
  FrameReadOptions options_;
};

}  // namespace kcgmm
