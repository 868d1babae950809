// Private to src/carve: the EasyMocap reader's guarded file check, for telling
// intri.yml from extri.yml by their keys (camera_files.cpp).
#pragma once

#include <string>

namespace kcgmm::detail {

// Whether the OpenCV FileStorage YAML file holds a K_<camera> key (an
// intri.yml), after the reader's own checks (size, text, nesting, well-formed
// YAML, a map at the top): an InputError naming the file otherwise.
bool easymocap_holds_intrinsics(const std::string& path);

}  // namespace kcgmm::detail
