// EasyMocap calibrations: intri.yml and extri.yml (OpenCV FileStorage), one
// input split in two at the first line "---extri---" (without it, the whole
// input is intri.yml and a fixed valid extri.yml goes beside it; seeds:
// scripts/fuzz.sh).
#include "fuzz_input.hpp"

#include <kcgmm/carve/camera_files.hpp>

#include <array>
#include <optional>

namespace {

const char* const kSeparator = "\n---extri---\n";
const char* const kExtri =
    "%YAML:1.0\n---\nnames:\n  - \"a\"\nR_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [0., 0., 0.]\n"
    "T_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [0., 0., 2.]\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = kcgmm::fuzz::as_text(data, size);
  const std::size_t cut = text.find(kSeparator);
  const std::string intri = cut == std::string::npos ? text : text.substr(0, cut + 1);
  const std::string extri = cut == std::string::npos ? kExtri : text.substr(cut + std::string(kSeparator).size());
  const auto* i = reinterpret_cast<const std::uint8_t*>(intri.data());
  const auto* e = reinterpret_cast<const std::uint8_t*>(extri.data());
  const std::string intri_path = kcgmm::fuzz::as_file(i, intri.size(), "-intri.yml");
  const std::string extri_path = kcgmm::fuzz::as_file(e, extri.size(), "-extri.yml");
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::read_easymocap_cameras(intri_path, extri_path); });
  kcgmm::fuzz::expect_result_or_error([&] {
    kcgmm::read_easymocap_cameras(intri_path, extri_path, std::array<int, 2>{640, 480});
  });
  return 0;
}
