// The frame readers behind read_frame (private to io/). Each returns the points
// of one file and throws InputError(path, ...) for a bad file.
#pragma once

#include <kcgmm/frames.hpp>

#include <string>
#include <vector>

namespace kcgmm::io {

// Every extension read_frame_by_extension accepts, lower case with the dot.
std::vector<std::string> frame_reader_extensions();
// `ext` is lower case with the dot; throws InputError for an unknown one.
PointSet read_frame_by_extension(const std::string& path, const std::string& ext, const FrameReadOptions& options);

}  // namespace kcgmm::io
