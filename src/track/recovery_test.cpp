// Recovery (TrackOptions::recovery, recovery.hpp): a walk tracked from a start
// deliberately turned 180° about the vertical, and from one with the limbs
// swapped left/right, with the recovery off and on for the same start; on, the
// track is back under 8 cm within 10 frames and the recovered frame is marked.
#include "io/test_scratch.hpp"
#include "track/body_hypotheses.hpp"
#include "track/walk_testing.hpp"

#include <kcgmm/carve/carve.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/initialize.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>
#include <kcgmm/synth/body.hpp>

#include <gtest/gtest.h>

#include <cstdio>

using namespace kcgmm;

namespace {

struct TrackRun {
  EvalReport eval;
  std::vector<PoseRecord> records;
};

class RecoveryWalk : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::ScratchDir("kcgmm_recovery_walk");
    test::make_carved_clip(*dir_, 15);
  }
  static void TearDownTestSuite() { delete dir_; }

  // Tracks from the true frame-0 pose, altered by `alter`, recovery on or off.
  static TrackRun run(bool recovery, Pose (*alter)(const Model&, const Pose&)) {
    const PoseRecord init = read_pose_file(dir_->file("capture/init.json"));
    const Model body = calibrate_lengths(resolve_model("body"), init.joints);
    const Pose start = alter(body, initial_pose(body, init));
    TrackOptions options;
    options.recovery.enabled = recovery;
    TrackRun out;
    const auto frames = open_frames(dir_->file("frames"));
    track(body, *frames, start, options,
          [&](const FrameResult& r) { out.records.push_back(make_record(body, r, static_cast<long>(r.index))); });
    EvalOptions eval;
    out.eval = evaluate(read_poses(dir_->file("capture/truth.jsonl")), out.records, eval);
    return out;
  }
  static void print(const char* what, const TrackRun& r) {
    std::printf("%s: mean %.2f cm, %zu lost; per frame (cm):", what, 100 * r.eval.joint_error.mean,
                r.eval.lost_frames.size());
    for (double e : r.eval.per_frame_joint_error) std::printf(" %.1f", 100 * e);
    std::printf("\n");
    for (const auto& rec : r.records)
      if (rec.recovered) std::printf("  frame %ld recovered from %s\n", rec.frame, rec.recovery.c_str());
  }
  static test::ScratchDir* dir_;
};
test::ScratchDir* RecoveryWalk::dir_ = nullptr;

Pose turned(const Model& m, const Pose& p) { return detail::turned_about_vertical(p, m.root, 3.14159265358979323846); }
Pose swapped(const Model& m, const Pose& p) { return detail::swapped_limbs(m, p); }

TEST_F(RecoveryWalk, StartTurned180DegreesIsBackUnder8CmWithin10Frames) {
  const TrackRun off = run(false, turned), on = run(true, turned);
  print("turned start, recovery off", off);
  print("turned start, recovery on ", on);
  ASSERT_EQ(on.eval.per_frame_joint_error.size(), 15u);
  for (std::size_t k = 10; k < 15; ++k) EXPECT_LT(on.eval.per_frame_joint_error[k], 0.08) << "frame " << k;
  EXPECT_EQ(on.eval.lost_frames.size(), 0u);
  bool marked = false;
  for (const auto& r : on.records) marked = marked || r.recovered;
  EXPECT_TRUE(marked);
  // Off, the same start stays turned: the recovery is what brings it back.
  EXPECT_GT(off.eval.joint_error.mean, 0.15);
  for (const auto& r : off.records) EXPECT_FALSE(r.recovered);
}

TEST_F(RecoveryWalk, StartWithTheLimbsSwappedIsBackUnder8CmWithin10Frames) {
  const TrackRun off = run(false, swapped), on = run(true, swapped);
  print("limbs-swapped start, recovery off", off);
  print("limbs-swapped start, recovery on ", on);
  ASSERT_EQ(on.eval.per_frame_joint_error.size(), 15u);
  for (std::size_t k = 10; k < 15; ++k) EXPECT_LT(on.eval.per_frame_joint_error[k], 0.08) << "frame " << k;
  // Not worse than without recovery (to 0.1 mm: when EM alone swaps the limbs
  // back, the two runs differ only in rounding).
  EXPECT_LE(on.eval.joint_error.mean, off.eval.joint_error.mean + 1e-4);
}

TEST(Recovery, RecoveredFramesRoundTripThroughThePosesFile) {
  PoseRecord r;
  r.frame = 3;
  r.recovered = true;
  r.recovery = "last good pose turned 180 deg";
  r.iterations = 4;  // an estimate: the diagnostics are written
  const PoseRecord back = parse_pose_json(to_json_line(r));
  EXPECT_TRUE(back.recovered);
  EXPECT_EQ(back.recovery, "last good pose turned 180 deg");
  EXPECT_NE(to_json_line(r).find("\"recovered\":true"), std::string::npos) << to_json_line(r);
}

}  // namespace
