// End to end on a short synthetic hand sequence: synthesise (the paper's wave,
// 0.5 cm voxels), track from the frame-0 pose, evaluate against the exact truth.
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>
#include <kcgmm/synth/hand.hpp>

#include <gtest/gtest.h>

using namespace kcgmm;

namespace {

// Frames voxelised on demand from a motion (no files).
class MotionFrames : public FrameSource {
 public:
  MotionFrames(const Model& m, std::vector<JointAngles> motion, double voxel)
      : m_(m), motion_(std::move(motion)), voxel_(voxel) {}
  std::size_t size() const override { return motion_.size(); }
  std::string name(std::size_t i) const override { return "frame " + std::to_string(i); }
  PointSet load(std::size_t i) const override {
    return voxelize(m_, forward_kinematics(m_, motion_[i]), voxel_).to_points();
  }

 private:
  const Model& m_;
  std::vector<JointAngles> motion_;
  double voxel_;
};

struct WaveRun {
  EvalReport eval;
  int flagged_lost = 0, predicted = 0;
};

WaveRun track_wave_run(MStep step, int every, int frames, double motion_prediction = TrackOptions{}.motion_prediction) {
  const Model hand = resolve_model("hand");
  const std::vector<JointAngles> wave = wave_motion(hand, 430);
  std::vector<JointAngles> motion;
  for (int k = 0; k < frames; ++k) motion.push_back(wave[k * every]);
  MotionFrames source(hand, motion, 0.005);
  std::vector<PoseRecord> truth, estimate;
  for (int k = 0; k < frames; ++k) truth.push_back(make_record(hand, forward_kinematics(hand, motion[k]), k));
  TrackOptions options;
  options.em.m_step = step;
  options.motion_prediction = motion_prediction;
  WaveRun run;
  track(hand, source, forward_kinematics(hand, motion[0]), options, [&](const FrameResult& r) {
    estimate.push_back(make_record(hand, r, static_cast<long>(r.index)));
    run.flagged_lost += r.quality.lost;
    run.predicted += r.predicted;
  });
  run.eval = evaluate(truth, estimate);
  return run;
}

EvalReport track_wave(MStep step, int every, int frames) { return track_wave_run(step, every, frames).eval; }

}  // namespace

TEST(TrackHand, DefaultMStepFollowsTheWaveWithinHalfAVoxel) {
  // Every 4th frame of the first 120 of the 430: the fingers start closing.
  const EvalReport r = track_wave(MStep::gauss_newton, 4, 30);
  EXPECT_EQ(r.frames.evaluated.size(), 30u);
  EXPECT_LT(r.joint_error.mean, 0.0025);  // half a 0.5 cm voxel
  EXPECT_LT(r.center_error->mean, 0.0020);
  EXPECT_LT(r.angle_error_deg->mean, 4.0);
  EXPECT_TRUE(r.lost_frames.empty());
}

TEST(TrackHand, PaperMStepMeetsThePapersFigures) {
  // The paper's tracking: each frame from the last estimate (no motion prediction).
  const EvalReport r = track_wave_run(MStep::paper, 4, 30, 0.0).eval;
  EXPECT_LT(r.joint_error.mean, 0.005);      // paper: 0.5 cm
  EXPECT_LT(r.center_error->mean, 0.0033);   // paper: 0.33 cm
  EXPECT_LT(r.angle_error_deg->mean, 8.51);  // paper: 8.51°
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
  track(hand, source, start, options, [&](const FrameResult& r) {
    expected.push_back(to_json_line(make_record(hand, r, static_cast<long>(r.index))));
  });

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

TEST(TrackHand, WellTrackedFramesAreNotFlaggedLost) {
  const WaveRun run = track_wave_run(MStep::gauss_newton, 4, 30);
  EXPECT_LT(run.eval.joint_error.mean, 0.0025);
  EXPECT_EQ(run.flagged_lost, 0);
  EXPECT_EQ(run.predicted, 28);  // motion prediction (the default) from the third frame on
}

TEST(TrackHand, ConstantVelocityPredictionStartsFromTheThirdFrameAndTracks) {
  // Every 8th frame: twice the motion per frame of the test above.
  const WaveRun off = track_wave_run(MStep::gauss_newton, 8, 15, 0.0);
  const WaveRun on = track_wave_run(MStep::gauss_newton, 8, 15, 1.0);
  std::printf("wave every 8th frame: mean joint error %.5f m without prediction, %.5f m with\n",
              off.eval.joint_error.mean, on.eval.joint_error.mean);
  EXPECT_EQ(on.predicted, 13);  // frames 2..14
  EXPECT_LT(on.eval.joint_error.mean, 0.0025);
  EXPECT_EQ(on.flagged_lost, 0);
}

TEST(Track, PredictPoseExtrapolatesConstantMotion) {
  Pose a, b;
  a.components.resize(2);
  b.components.resize(2);
  const Mat3 step = so3::exp(Vec3(0.1, -0.05, 0.2));
  for (int i = 0; i < 2; ++i) {
    a.components[i].mu = Vec3(0.1 * i, 0.2, 0.3);
    a.components[i].R = so3::exp(Vec3(0.3 * i, 0.1, -0.2));
    b.components[i].mu = a.components[i].mu + Vec3(0.01, -0.02, 0.005);
    b.components[i].R = step * a.components[i].R;
    b.components[i].pi = 0.5;
  }
  const Pose c = predict_pose(a, b, 1.0);
  const Pose half = predict_pose(a, b, 0.5);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT((c.components[i].mu - (b.components[i].mu + Vec3(0.01, -0.02, 0.005))).norm(), 1e-12);
    EXPECT_LT(so3::geodesic_angle(c.components[i].R, step * b.components[i].R), 1e-9);
    EXPECT_LT((half.components[i].mu - (b.components[i].mu + Vec3(0.005, -0.01, 0.0025))).norm(), 1e-12);
    EXPECT_NEAR(so3::geodesic_angle(half.components[i].R, b.components[i].R), 0.5 * so3::log(step).norm(), 1e-9);
    EXPECT_EQ(c.components[i].pi, 0.5);
  }
  const Pose off = predict_pose(a, b, 0.0);
  EXPECT_EQ(off.components[1].mu, b.components[1].mu);
  TrackOptions bad;
  bad.motion_prediction = -1;
  EXPECT_FALSE(bad.validate().empty());
}
