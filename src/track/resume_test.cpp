// A run continued after its records (TrackStart, check_resume) gives the frames
// the uninterrupted run gave, bit for bit: with motion prediction (its last two
// estimates come from the records), recovery's periodic search (its monitor is
// replayed) and an empty frame in the middle (which breaks the prediction's
// chain); and check_resume refuses records that another run wrote.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/resume.hpp>
#include <kcgmm/core/track.hpp>
#include <kcgmm/synth/hand.hpp>

#include <gtest/gtest.h>

using namespace kcgmm;

namespace {

// Every 6th frame of the wave, voxelised on demand; frame `empty` has no voxels.
class WaveFrames : public FrameSource {
 public:
  WaveFrames(const Model& m, std::size_t count, std::size_t empty) : m_(m), empty_(empty) {
    const std::vector<JointAngles> wave = wave_motion(m, 430);
    for (std::size_t k = 0; k < count; ++k) motion_.push_back(wave[k * 6]);
  }
  std::size_t size() const override { return motion_.size(); }
  std::string name(std::size_t i) const override { return "frame " + std::to_string(i); }
  PointSet load(std::size_t i) const override {
    if (i == empty_) return {};
    return voxelize(m_, forward_kinematics(m_, motion_[i]), 0.005).to_points();
  }
  Pose truth(std::size_t i) const { return forward_kinematics(m_, motion_[i]); }

 private:
  const Model& m_;
  std::size_t empty_;
  std::vector<JointAngles> motion_;
};

// The records as a poses file holds them (through JSON and back), "seconds" cleared.
std::vector<PoseRecord> run(const Model& hand, const WaveFrames& frames, const TrackStart& start,
                            const TrackOptions& options, TrackSummary* summary = nullptr) {
  std::vector<PoseRecord> out;
  const TrackSummary s = track(hand, frames, start, options, [&](const FrameResult& r) {
    PoseRecord rec = parse_pose_json(to_json_line(make_record(hand, r, long(r.index))));
    rec.seconds.reset();
    out.push_back(std::move(rec));
  });
  if (summary) *summary = s;
  return out;
}

// Every run continued after the first `cut` records of `whole` (check_resume
// first) gives the rest of `whole`, record for record.
void expect_continuations_match(const Model& hand, const WaveFrames& frames, const Pose& start,
                                const TrackOptions& options, const std::vector<PoseRecord>& whole,
                                std::initializer_list<std::size_t> cuts) {
  for (std::size_t cut : cuts) {
    SCOPED_TRACE("cut after " + std::to_string(cut) + " records");
    const std::vector<PoseRecord> done(whole.begin(), whole.begin() + long(cut));
    const ResumePoint point = check_resume(hand, frames, start, options, done, "poses.jsonl");
    EXPECT_EQ(point.done, cut);
    ASSERT_EQ(point.next_frame, cut);
    TrackOptions rest = options;
    rest.first_frame = point.next_frame;
    const std::vector<PoseRecord> continued = run(hand, frames, TrackStart(start, done, "poses.jsonl"), rest);
    ASSERT_EQ(continued.size(), whole.size() - cut);
    for (std::size_t k = 0; k < continued.size(); ++k)
      EXPECT_EQ(to_json_line(continued[k]), to_json_line(whole[cut + k])) << "frame " << cut + k;
  }
}

TrackOptions options_with_history() {
  TrackOptions options;
  options.motion_prediction = 1;
  options.recovery.enabled = true;
  options.recovery.check_every = 4;  // the monitor's count matters
  options.recovery.on_lost = true;   // and the lost-flag trigger is replayed
  options.recovery.lookahead = 1;
  return options;
}

}  // namespace

TEST(Resume, ContinuedRunIsTheUninterruptedRunBitForBit) {
  const Model hand = resolve_model("hand");
  const WaveFrames frames(hand, 14, 7);
  const TrackOptions options = options_with_history();
  const Pose start = frames.truth(0);
  const std::vector<PoseRecord> whole = run(hand, frames, start, options);
  ASSERT_EQ(whole.size(), 14u);
  ASSERT_TRUE(whole[7].empty);
  expect_continuations_match(hand, frames, start, options, whole, {1, 2, 5, 7, 8, 9, 13});
}

TEST(Resume, TheLimbSearchesSpacingIsReplayedFromTheRecordsSupport) {
  // Recovery's periodic search and the limb search share the monitor's count of
  // frames since the last search: a continued run must see the limb searches
  // the records' support implies, or its periodic search falls on other frames.
  const Model hand = resolve_model("hand");
  const WaveFrames frames(hand, 14, 99);
  TrackOptions options = options_with_history();
  options.limb_search.enabled = true;
  options.limb_search.min_support = 1.0;  // every hinged finger segment short of its volume triggers
  options.limb_search.every = 3;
  const Pose start = frames.truth(0);
  TrackSummary summary;
  const std::vector<PoseRecord> whole = run(hand, frames, start, options, &summary);
  ASSERT_EQ(whole.size(), 14u);
  EXPECT_GT(summary.searches, 4u) << "the limb search runs between the periodic ones";
  // (Each record says whether a search ran on it: the comparison below sees the spacing.)
  std::size_t marked = 0;
  for (const PoseRecord& r : whole) marked += r.searched;
  EXPECT_EQ(marked, summary.searches);
  expect_continuations_match(hand, frames, start, options, whole, {2, 4, 6, 9, 12});
}

TEST(Resume, WithoutTheHistoryPredictionWouldDiffer) {
  // The check above can fail: a start from the last record alone (the history
  // dropped) changes the next frame when motion prediction is on.
  const Model hand = resolve_model("hand");
  const WaveFrames frames(hand, 6, 99);
  const TrackOptions options = options_with_history();
  const Pose start = frames.truth(0);
  const std::vector<PoseRecord> whole = run(hand, frames, start, options);
  TrackOptions rest = options;
  rest.first_frame = 3;
  const std::vector<PoseRecord> bare = run(hand, frames, pose_from_record(hand, whole[2]), rest);
  ASSERT_EQ(bare.size(), 3u);
  EXPECT_NE(to_json_line(bare[0]), to_json_line(whole[3]));
}

TEST(Resume, RefusesRecordsOfAnotherRun) {
  const Model hand = resolve_model("hand");
  const WaveFrames frames(hand, 6, 99);
  const Pose start = frames.truth(0);
  TrackOptions unpredicted;
  unpredicted.motion_prediction = 0;
  const std::vector<PoseRecord> plain = run(hand, frames, start, unpredicted);
  // Written without prediction, continued with it: the last record is not reproduced.
  TrackOptions predicted = options_with_history();
  const std::vector<PoseRecord> done(plain.begin(), plain.begin() + 4);
  EXPECT_THROW(check_resume(hand, frames, start, predicted, done, "poses.jsonl"), InputError);
  // Records out of order.
  std::vector<PoseRecord> shuffled = {plain[0], plain[2]};
  EXPECT_THROW(check_resume(hand, frames, start, unpredicted, shuffled, "poses.jsonl"), InputError);
  // A continuation whose records do not end just before first_frame.
  TrackOptions wrong;
  wrong.first_frame = 5;
  EXPECT_THROW(track(hand, frames, TrackStart(start, done), wrong, [](const FrameResult&) {}), OptionError);
}
