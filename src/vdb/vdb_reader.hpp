// The OpenVDB frame reader behind kcgmm::vdb (private to src/vdb; the
// registration is public: kcgmm/vdb/vdb.hpp).
#pragma once

#include <kcgmm/core/frames.hpp>

#include <cstdint>
#include <string>

namespace kcgmm::io {

// OpenVDB .vdb: the active voxels (a level set's interior) of a float/double/bool grid.
PointSet read_vdb_points(const std::string& path, const FrameReadOptions& options);
// The CPU time (s) libopenvdb may take on a file of `file_bytes` in the VDB
// reader's sandbox: 10 s + 1 s per MiB (a real frame takes milliseconds to a
// few seconds; a hostile one can loop for minutes), or `vdb_cpu_seconds_override`
// when positive (tests and the fuzz targets lower it).
double vdb_cpu_seconds(std::uintmax_t file_bytes);
extern double vdb_cpu_seconds_override;

}  // namespace kcgmm::io
