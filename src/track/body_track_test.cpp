// End to end on bodies: silhouettes → visual hull → tracking → HumanEva error.
//  * a short clip of real motion capture (Bandai walk) on the MakeHuman mesh in
//    the synthetic 4-camera rig, carved at 2 cm, tracked from frame 0's joints;
//  * the shared capture sample made by another tool (capsule body), unchanged.
// Accuracy bounds are the Must (10 cm mean) tightened to what the code
// reaches with margin; the full clips are in scripts/body-accuracy.sh.
#include "io/test_scratch.hpp"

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

// carve → track --model body --init INIT → eval, all through the public API;
// with `in_init_convention`, the same run's joints in the init's convention
// (--joint-convention init, joint_convention.hpp) are scored into it.
EvalReport carve_track_eval(const std::string& cameras_file, const std::string& silhouettes, const std::string& init,
                            const std::string& truth, const std::string& scratch, const std::optional<Bounds>& bounds,
                            const TrackOptions& options = {}, EvalReport* in_init_convention = nullptr) {
  const std::vector<Camera> cameras = read_cameras(cameras_file);
  CarveOptions carve;
  carve.voxel_size = 0.02;
  const CarveSequenceReport carved = carve_sequence(cameras, silhouettes, scratch + "/frames", bounds, carve);
  EXPECT_GT(carved.frames.size(), 0u);
  const PoseRecord init_record = read_pose_file(init);
  const Model body = calibrate_lengths(resolve_model("body"), init_record.joints);  // as kcgmm track does
  const auto frames = open_frames(scratch + "/frames");
  const Pose start = initial_pose(body, init_record, init);
  const JointConvention convention = joint_convention_from_init(body, *frames, start, options, init_record.joints);
  std::vector<PoseRecord> estimate, converted;
  track(body, *frames, start, options, [&](const FrameResult& r) {
    estimate.push_back(make_record(body, r, static_cast<long>(r.index)));
    converted.push_back(make_record(body, r, static_cast<long>(r.index), convention));
  });
  EvalOptions eval;
  eval.relative_to = "pelvis";
  if (in_init_convention) *in_init_convention = evaluate(read_poses(truth), converted, eval);
  return evaluate(read_poses(truth), estimate, eval);
}

void print(const char* what, const EvalReport& r) {
  std::printf("%s: %zu frames, mean joint error %.2f cm (relative %.2f cm), 95th %.2f cm, max %.2f cm, %zu lost\n",
              what, r.frames.evaluated.size(), 100 * r.joint_error.mean, 100 * r.relative_joint_error->mean,
              100 * r.joint_error.p95, 100 * r.joint_error.max, r.lost_frames.size());
}

TEST(BodyTracking, MakeHumanWalkInTheSyntheticRigIsTrackedWithinSevenCentimetres) {
  test::ScratchDir dir("kcgmm_body_walk");
  BodySynthOptions synth;
  synth.motion = "data/mocap/bandai-namco/dataset-2_walk_normal_001.bvh";
  synth.frames = 40;
  synth.images = false;
  const BodySynthReport made = synthesize_body(dir.file("capture"), synth);
  ASSERT_EQ(made.frames, 40u);
  const EvalReport r =
      carve_track_eval(dir.file("capture/cameras.json"), dir.file("capture/silhouettes"), dir.file("capture/init.json"),
                       dir.file("capture/truth.jsonl"), dir.path().string(), std::nullopt);
  print("MakeHuman walk, 40 frames", r);
  ASSERT_EQ(r.frames.evaluated.size(), 40u);
  EXPECT_EQ(r.per_joint.size(), 15u);   // all HumanEva joints scored
  EXPECT_LT(r.joint_error.mean, 0.07);  // measured 5.07 cm (5.2 before the pelvis segment)
  EXPECT_LT(r.relative_joint_error->mean, 0.07);
  EXPECT_EQ(r.lost_frames.size(), 0u);
}

TEST(BodyTracking, SharedCaptureSampleWorksUnchangedFromJointsOnlyInit) {
  const std::string root = "data/capture-sample/";
  test::ScratchDir dir("kcgmm_body_sample");
  EvalReport converted;
  const EvalReport r = carve_track_eval(root + "cameras.json", root + "silhouettes", root + "init_joints.json",
                                        root + "truth.jsonl", dir.path().string(), std::nullopt, {}, &converted);
  print("capture sample, 40 frames", r);
  print("capture sample, 40 frames, in the init's joint convention", converted);
  ASSERT_EQ(r.frames.evaluated.size(), 40u);
  EXPECT_LT(r.joint_error.mean, 0.10);
  EXPECT_EQ(r.lost_frames.size(), 0u);
  // The sample's head is the base of the skull, the model's the top of it
  // (15 cm on that joint alone): learnt from the init (measured 6.44 -> 4.09 cm).
  EXPECT_LT(converted.joint_error.mean, 0.045);
  EXPECT_LT(converted.per_joint.at("head").mean, 0.05);
  EXPECT_LT(converted.joint_error.mean, r.joint_error.mean - 0.015);
  EXPECT_EQ(converted.lost_frames.size(), 0u);
}

}  // namespace
