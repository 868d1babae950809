// Frame files and sequences: dispatch by extension, directory/glob listing,
// deterministic subsampling.
#include "io/file_util.hpp"
#include "io/frame_readers.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>

#include <glob.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <unordered_map>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

bool known_extension(const std::vector<std::string>& known, const std::string& path) {
  const std::string ext = io::lower_extension(path);
  return std::find(known.begin(), known.end(), ext) != known.end();
}

std::string extension_list(const std::vector<std::string>& known) {
  std::string s;
  for (const auto& e : known) s += (s.empty() ? "" : ", ") + e;
  return s;
}

void sort_by_name(std::vector<std::string>& paths) {
  std::sort(paths.begin(), paths.end(), [](const std::string& a, const std::string& b) {
    const std::string na = fs::path(a).filename().string(), nb = fs::path(b).filename().string();
    if (na != nb) return io::natural_less(na, nb);
    return a < b;
  });
}

bool is_regular_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);  // follows symlinks
}

}  // namespace

std::string FrameReadOptions::validate() const {
  if (!std::isfinite(voxel_size) || voxel_size < 0) return "voxel_size must be finite and >= 0 (0: from the sidecar)";
  if (origin && !origin->allFinite()) return "origin must be finite";
  if (limits.max_voxels == 0) return "limits.max_voxels must be positive";
  return {};
}

std::vector<std::string> frame_extensions() { return io::frame_reader_extensions(); }

PointSet read_frame(const std::string& path, const FrameReadOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("frame options: " + why);
  const std::string ext = io::lower_extension(path);
  PointSet points = io::read_frame_by_extension(path, ext, options);
  if (points.source.empty()) points.source = path;
  check_finite(points);
  if (options.max_points > 0) points = subsample_points(points, options.max_points);
  return points;
}

PointSet subsample_points(const PointSet& points, std::size_t max_points) {
  if (max_points == 0 || points.size() <= max_points) return points;
  check_finite(points);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  for (std::size_t n = 0; n < points.size(); ++n) {
    const Eigen::Vector3d p(points.x[n], points.y[n], points.z[n]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).maxCoeff();
  // Cell indices must fit 21 bits per axis for the key.
  constexpr double kMaxCells = double(1 << 20);
  // Voxel centres: put the cell boundaries on voxel faces, never through a centre.
  if (points.voxel_size > 0) lo -= Eigen::Vector3d::Constant(0.5 * points.voxel_size);
  double cell = points.voxel_size > 0 ? 2 * points.voxel_size : extent / 1024.0;
  if (!(cell > 0)) cell = 1.0;  // all points coincide
  cell = std::max(cell, extent / kMaxCells);

  struct Cell {
    double sx = 0, sy = 0, sz = 0;
    std::size_t count = 0;
  };
  std::unordered_map<std::uint64_t, std::size_t> index;
  std::vector<Cell> cells;
  for (int attempt = 0; attempt < 64; ++attempt) {
    index.clear();
    cells.clear();
    bool too_many = false;
    for (std::size_t n = 0; n < points.size() && !too_many; ++n) {
      const auto bin = [&](float v, double origin) {
        return std::uint64_t(std::floor((v - origin) / cell)) & 0x1FFFFF;
      };
      const std::uint64_t key =
          bin(points.x[n], lo.x()) << 42 | bin(points.y[n], lo.y()) << 21 | bin(points.z[n], lo.z());
      auto [it, inserted] = index.try_emplace(key, cells.size());
      if (inserted) {
        cells.emplace_back();
        if (cells.size() > max_points) too_many = true;
      }
      Cell& c = cells[it->second];
      c.sx += points.x[n];
      c.sy += points.y[n];
      c.sz += points.z[n];
      ++c.count;
    }
    if (!too_many) break;
    cell *= 2;
  }
  PointSet out;
  out.source = points.source;
  out.voxel_size = cell;
  out.reserve(cells.size());
  for (const Cell& c : cells)
    out.push_back(float(c.sx / double(c.count)), float(c.sy / double(c.count)), float(c.sz / double(c.count)));
  return out;
}

std::unique_ptr<FrameSource> open_frames(const std::string& dir_or_glob, const FrameReadOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("frame options: " + why);
  if (dir_or_glob.empty()) throw InputError("<frames>", "no frame directory or pattern given");
  const std::vector<std::string> known = frame_extensions();  // once, not per file
  std::vector<std::string> paths;
  std::error_code ec;
  if (fs::is_directory(dir_or_glob, ec)) {
    for (fs::directory_iterator it(dir_or_glob, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string p = it->path().string();
      if (known_extension(known, p) && is_regular_file(p)) paths.push_back(p);
    }
    if (ec) throw InputError(dir_or_glob, "cannot list directory: " + ec.message());
    if (paths.empty()) throw InputError(dir_or_glob, "no frame files (" + extension_list(known) + ") in the directory");
  } else if (dir_or_glob.find_first_of("*?[") != std::string::npos) {
    glob_t matches{};
    const int rc = ::glob(dir_or_glob.c_str(), GLOB_ERR, nullptr, &matches);
    if (rc == 0) {
      for (std::size_t n = 0; n < matches.gl_pathc; ++n) {
        const std::string p = matches.gl_pathv[n];
        if (known_extension(known, p) && is_regular_file(p)) paths.push_back(p);
      }
    }
    const std::size_t matched = rc == 0 ? matches.gl_pathc : 0;
    globfree(&matches);
    if (rc != 0 && rc != GLOB_NOMATCH) throw InputError(dir_or_glob, "cannot expand the pattern: " + io::errno_text());
    if (matched == 0) throw InputError(dir_or_glob, "no files match the pattern");
    if (paths.empty())
      throw InputError(dir_or_glob,
                       std::to_string(matched) + " files match but none is a frame file (" + extension_list(known) + ")");
  } else if (is_regular_file(dir_or_glob)) {
    if (!known_extension(known, dir_or_glob))
      throw InputError(dir_or_glob, "unknown frame format '" + io::lower_extension(dir_or_glob) +
                                        "' (known: " + extension_list(known) + ")");
    paths.push_back(dir_or_glob);
  } else {
    throw InputError(dir_or_glob, "no such file or directory");
  }
  sort_by_name(paths);
  return std::make_unique<FileFrameSource>(std::move(paths), options);
}

}  // namespace kcgmm
