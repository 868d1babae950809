// PNG silhouettes and colour images (libpng's simplified API behind read_png).
#include "fuzz_input.hpp"

#include <kcgmm/carve/silhouette.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = kcgmm::fuzz::as_file(data, size, ".png");
  kcgmm::ImageLimits limits;
  limits.max_bytes = std::size_t(64) << 20;
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::read_png(path, 1, limits); });
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::read_png(path, 3, limits); });
  return 0;
}
