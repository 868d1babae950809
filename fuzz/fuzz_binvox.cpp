// binvox frames: the run-length reader, as points and as a dense grid.
#include "fuzz_input.hpp"

#include <kcgmm/core/voxel_grid.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = kcgmm::fuzz::as_file(data, size, ".binvox");
  kcgmm::GridLimits limits;
  limits.max_bytes = std::size_t(256) << 20;  // inside scripts/fuzz.sh's -rss_limit_mb
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::read_binvox_points(path, limits); });
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::read_binvox(path, limits); });
  return 0;
}
