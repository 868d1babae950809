// The frame readers behind read_frame (private to io/). Each returns the points
// of one file and throws InputError(path, ...) for a bad file; every size read
// from a file is checked (against the file's length and GridLimits) before it
// is used to allocate. Formats: docs/input-formats.md.
#pragma once

#include <kcgmm/core/frames.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace kcgmm::io {

// Every extension read_frame_by_extension accepts, lower case with the dot:
// the built-in readers, then the registered ones in registration order.
std::vector<std::string> frame_reader_extensions();
// `ext` is lower case with the dot; throws InputError for an unknown one.
PointSet read_frame_by_extension(const std::string& path, const std::string& ext, const FrameReadOptions& options);

// NumPy .npy: a 3-D bool/uint8 occupancy grid (geometry from options or the
// sidecar <stem>.json) or an N×3 float32/float64 array of points.
PointSet read_npy_points(const std::string& path, const FrameReadOptions& options);
// PLY point cloud (ascii, binary little/big endian): the x, y, z of element vertex.
PointSet read_ply_points(const std::string& path, const FrameReadOptions& options);
// Text point lists (.xyz, .csv): one point per line, whitespace or comma
// separated, optional header line naming the columns, '#' comments.
PointSet read_text_points(const std::string& path, const FrameReadOptions& options);

}  // namespace kcgmm::io
