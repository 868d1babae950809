// The third built-in model, models/arm.yaml (a six-axis robot arm, every joint
// revolute): it loads, its rest pose has the dimensions written in the file,
// and a random motion synthesised through the same path as `kcgmm synth`
// (write_sequence: binvox frames, truth.jsonl, init.json) is tracked from the
// frame-0 truth within half a voxel.
#include "io/test_scratch.hpp"

#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>
#include <kcgmm/synth/hand.hpp>

#include <gtest/gtest.h>

#include <cstdio>

using namespace kcgmm;

TEST(ArmModel, LoadsAsSevenSegmentsAndSixRevoluteJoints) {
  const Model arm = resolve_model("arm");
  EXPECT_EQ(arm.name, "arm");
  EXPECT_EQ(arm.num_segments(), 7);
  ASSERT_EQ(arm.num_joints(), 6);
  for (const Joint& j : arm.joints) {
    EXPECT_EQ(j.type, JointType::revolute) << j.name;
    ASSERT_EQ(j.range.size(), 1u) << j.name;
  }
  EXPECT_EQ(arm.degrees_of_freedom(), 12);
  EXPECT_EQ(arm.segments[arm.root].name, "base");
}

TEST(ArmModel, RestPoseStandsStraightUpWithTheToolCentreAt126Centimetres) {
  // Heights in the file: base 10 cm, turret 16, upper arm 40, forearm 34,
  // wrist 10, tool mount 8, gripper 6, the tool centre 5 cm above the gripper's centre.
  const Model arm = resolve_model("arm");
  const auto points = named_points(arm, rest_pose(arm));
  EXPECT_LT((points.at("tool_center") - Vec3(0, 0, 0.10 + 0.16 + 0.40 + 0.34 + 0.10 + 0.08 + 0.03 + 0.05)).norm(),
            1e-12);
  EXPECT_LT((points.at("elbow") - Vec3(0, 0, 0.10 + 0.16 + 0.40)).norm(), 1e-12);
}

TEST(ArmModel, PositiveShoulderPitchSwingsTheArmForward) {
  const Model arm = resolve_model("arm");
  JointAngles q = zero_angles(arm);
  q.angles[arm.joint_index("shoulder")] = {0.5};
  const auto points = named_points(arm, forward_kinematics(arm, q));
  EXPECT_GT(points.at("elbow").y(), 0.15);  // 0.40 m · sin 0.5 = 0.19 m toward +y
  EXPECT_NEAR(points.at("elbow").x(), 0, 1e-12);
}

TEST(ArmModel, RandomMotionIsTrackedFromTheFrameZeroTruthWithinHalfAVoxel) {
  const Model arm = resolve_model("arm");
  const double voxel = 0.01;
  const int frames = 40;
  test::ScratchDir dir("kcgmm_arm_track");
  const SynthReport synth = write_sequence(dir.path().string(), arm, random_motion(arm, frames, 11), voxel);
  ASSERT_EQ(synth.frames.size(), static_cast<std::size_t>(frames));

  const std::vector<PoseRecord> truth = read_poses(dir.file("truth.jsonl"));
  const Pose start = pose_from_record(arm, read_pose_file(dir.file("init.json")), dir.file("init.json"));
  const std::unique_ptr<FrameSource> source = open_frames(dir.file("frames"));
  std::vector<PoseRecord> estimate;
  track(arm, *source, start, TrackOptions{},
        [&](const FrameResult& r) { estimate.push_back(make_record(arm, r, static_cast<long>(r.index))); });
  const EvalReport r = evaluate(truth, estimate);
  std::printf(
      "arm, %d frames, voxel %.3f m, %.0f voxels per frame: joint error mean %.5f m, max %.5f m; "
      "centre error mean %.5f m; angle error mean %.3f deg\n",
      frames, voxel, synth.mean_occupied, r.joint_error.mean, r.joint_error.max, r.center_error->mean,
      r.angle_error_deg->mean);
  EXPECT_EQ(r.frames.evaluated.size(), static_cast<std::size_t>(frames));
  // Measured 0.00172 m (max 0.00369 m), angle error 0.54°: the thresholds sit
  // a little above, the joint error well inside half a voxel (0.005 m).
  EXPECT_LT(r.joint_error.mean, 0.0020);
  EXPECT_LT(r.angle_error_deg->mean, 0.7);
  EXPECT_LT(r.joint_error.max, 0.5 * voxel);
  EXPECT_TRUE(r.lost_frames.empty());
}
