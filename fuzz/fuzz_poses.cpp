// Poses files (kcgmm.pose/1 JSON lines): the file reader (torn last line
// included) and, for the hand model, the pose of each record.
#include "fuzz_input.hpp"

#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const kcgmm::Model hand = kcgmm::resolve_model("hand");
  const std::string path = kcgmm::fuzz::as_file(data, size, ".jsonl");
  kcgmm::fuzz::expect_result_or_error([&] {
    for (const kcgmm::PoseRecord& r : kcgmm::read_poses(path))
      if (r.model == "hand") kcgmm::pose_from_record(hand, r, path);
  });
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::read_pose_file(path); });
  return 0;
}
