// The OpenVDB module's interface (private to src/vdb; io/module_loader.hpp says
// why OpenVDB is a module): what libkcgmm_openvdb.so (src/vdb/openvdb/) exports
// and vdb.cpp calls in its sandboxed child. Built by the same build with the same
// compiler, so C++ types cross the boundary; `version` refuses a module of
// another build.
#pragma once

#include <kcgmm/core/frames.hpp>

#include <string>

namespace kcgmm::vdb_module {

struct Entry {
  static constexpr int kVersion = 1;
  static constexpr const char* kModule = "kcgmm_openvdb";  // libkcgmm_openvdb.so
  static constexpr const char* kSymbol = "kcgmm_openvdb_entry";
  int version = kVersion;
  // The chosen grid's points (vdb.cpp's header comment), read by libopenvdb on
  // one thread; throws InputError naming the file. Memory and time are bounded
  // by the caller (a forked child with rlimits), not here.
  PointSet (*read)(const std::string& path, const FrameReadOptions& options) = nullptr;
};

}  // namespace kcgmm::vdb_module
