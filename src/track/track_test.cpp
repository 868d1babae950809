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
