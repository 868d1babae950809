// The front-end bundle (web/: three.js, Chart.js, fflate and the page's own
// code, bundled by esbuild) and its style sheet, embedded at build time by
// src/report/CMakeLists.txt into a generated report_assets.cpp.
#pragma once

#include <cstddef>
#include <string_view>

namespace kcgmm::report {

// Empty when the library was built without the front-end (KCGMM_BUILD_REPORT=OFF).
std::string_view report_script();
std::string_view report_style();

}  // namespace kcgmm::report
