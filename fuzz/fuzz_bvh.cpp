// BVH motion capture: hierarchy and motion, then forward kinematics of a frame.
#include "fuzz_input.hpp"

#include <kcgmm/core/bvh.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = kcgmm::fuzz::as_text(data, size);
  kcgmm::fuzz::expect_result_or_error([&] {
    const kcgmm::BvhClip clip = kcgmm::parse_bvh(text, "fuzz.bvh");
    if (!clip.frames.empty()) kcgmm::forward_kinematics(clip, clip.frames.size() - 1);
  });
  return 0;
}
