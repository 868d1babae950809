// A frame format through read_frame, the format chosen by the extension this
// program is built with (KCGMM_FUZZ_EXTENSION: fuzz_npy, fuzz_ply, fuzz_xyz,
// fuzz_csv, fuzz_vdb), the memory budget lowered to fit the fuzzer's limits.
#include "fuzz_input.hpp"

#include <kcgmm/frames.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = kcgmm::fuzz::as_file(data, size, KCGMM_FUZZ_EXTENSION);
  kcgmm::FrameReadOptions options;
  options.limits.max_bytes = std::size_t(256) << 20;
  options.voxel_size = 0.01;  // .npy grids need one (no sidecar)
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::read_frame(path, options); });
  return 0;
}
