// End to end on a short synthetic hand sequence: synthesise (the paper's wave,
// 0.5 cm voxels), track from the frame-0 pose, evaluate against the exact truth.
#include <kcgmm/eval.hpp>
#include <kcgmm/model_file.hpp>
#include <kcgmm/poses.hpp>
#include <kcgmm/synth.hpp>
#include <kcgmm/track.hpp>

#include <gtest/gtest.h>

using namespace kcgmm;

namespace {

// Frames voxelised on demand from a motion (no files).
class MotionFrames : public FrameSource {
 public:
  MotionFrames(const Model& m, std::vector<JointAngles> motion, double voxel) : m_(m), motion_(std::move(motion)), voxel_(voxel) {}
  std::size_t size() const override { return motion_.size(); }
  std::string name(std::size_t i) const override { return "frame " + std::to_string(i); }
  PointSet load(std::size_t i) const override { return voxelize(m_, forward_kinematics(m_, motion_[i]), voxel_).to_points(); }

 private:
  const Model& m_;
  std::vector<JointAngles> motion_;
  double voxel_;
};

EvalReport track_wave(MStep step, int every, int frames) {
  const Model hand = resolve_model("hand");
  const std::vector<JointAngles> wave = wave_motion(hand, 430);
  std::vector<JointAngles> motion;
  for (int k = 0; k < frames; ++k) motion.push_back(wave[k * every]);
  MotionFrames source(hand, motion, 0.005);
  std::vector<PoseRecord> truth, estimate;
  for (int k = 0; k < frames; ++k) truth.push_back(make_record(hand, forward_kinematics(hand, motion[k]), k));
  TrackOptions options;
  options.em.m_step = step;
  track(hand, source, forward_kinematics(hand, motion[0]), options,
        [&](const FrameResult& r) { estimate.push_back(make_record(hand, r, static_cast<long>(r.index))); });
  return evaluate(truth, estimate);
}

}  // namespace

TEST(TrackHand, DefaultMStepFollowsTheWaveWithinHalfAVoxel) {
  // Every 4th frame of the first 120 of the 430: the fingers start closing.
  const EvalReport r = track_wave(MStep::gauss_newton, 4, 30);
  EXPECT_EQ(r.frames.evaluated.size(), 30u);
  EXPECT_LT(r.joint_error.mean, 0.0025);       // half a 0.5 cm voxel
  EXPECT_LT(r.center_error->mean, 0.0020);
  EXPECT_LT(r.angle_error_deg->mean, 4.0);
  EXPECT_TRUE(r.lost_frames.empty());
}

TEST(TrackHand, PaperMStepMeetsThePapersFigures) {
  const EvalReport r = track_wave(MStep::paper, 4, 30);
  EXPECT_LT(r.joint_error.mean, 0.005);        // paper: 0.5 cm
  EXPECT_LT(r.center_error->mean, 0.0033);     // paper: 0.33 cm
  EXPECT_LT(r.angle_error_deg->mean, 8.51);    // paper: 8.51°
}

TEST(TrackToFile, WritesTheRecordOfEveryFrameAsTrackHandsItOut) {
  const Model hand = resolve_model("hand");
  const std::vector<JointAngles> wave = wave_motion(hand, 430);
  const std::vector<JointAngles> motion(wave.begin(), wave.begin() + 5);
  MotionFrames source(hand, motion, 0.005);
  const Pose start = forward_kinematics(hand, motion[0]);
  TrackOptions options;
  options.em.threads = 1;
  std::vector<std::string> expected;
  track(hand, source, start, options,
        [&](const FrameResult& r) { expected.push_back(to_json_line(make_record(hand, r, static_cast<long>(r.index)))); });

  const std::string path = testing::TempDir() + "kcgmm_track_to_file_test.jsonl";
  std::vector<std::size_t> lines_when_called;
  const TrackSummary summary = track_to_file(hand, source, start, options, path, [&](const FrameResult&) {
    // The frame's line is on disk (flushed) before on_frame is called.
    lines_when_called.push_back(read_poses(path).size());
  });
  EXPECT_EQ(summary.frames, 5u);
  EXPECT_EQ(lines_when_called, (std::vector<std::size_t>{1, 2, 3, 4, 5}));
  const std::vector<PoseRecord> written = read_poses(path);
  ASSERT_EQ(written.size(), expected.size());
  // Identical records apart from the time each frame took.
  auto without_time = [](PoseRecord r) {
    r.seconds.reset();
    return to_json_line(r);
  };
  for (std::size_t k = 0; k < expected.size(); ++k)
    EXPECT_EQ(without_time(written[k]), without_time(parse_pose_json(expected[k]))) << "frame " << k;
  std::remove(path.c_str());
}
