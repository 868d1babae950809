// OpenVDB frames (.vdb), from the kcgmm::vdb library: libopenvdb and its
// dependencies (TBB, Imath, blosc) stay out of kcgmm::core. Reading is
// described in docs/input-formats.md; the grid is chosen by
// FrameReadOptions::vdb_grid.
#pragma once

namespace kcgmm {

// Registers the ".vdb" reader with read_frame, list_frames and FrameSource
// (core's frame reader registry: frames.hpp, register_frame_reader). Call it
// once before reading frames; calling it again does nothing. The kcgmm
// command line and the Python module call it at start.
void register_vdb_frames();

}  // namespace kcgmm
