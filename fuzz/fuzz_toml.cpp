// TOML calibrations (anipose, Pose2Sim, ...): parsed with toml++ and every
// camera validated.
#include "fuzz_input.hpp"

#include <kcgmm/carve/camera_files.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = kcgmm::fuzz::as_text(data, size);
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::parse_toml_cameras(text, "fuzz.toml"); });
  return 0;
}
