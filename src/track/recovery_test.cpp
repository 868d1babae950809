// Recovery (TrackOptions::recovery, recovery.hpp): a walk tracked from a start
// deliberately turned 180° about the vertical, and from one with the limbs
// swapped left/right, with the recovery off and on for the same start; on, the
// track is back under 8 cm within 10 frames and the recovered frame is marked;
// with the margin, the right start is tracked as without recovery. The limb
// twists of body_hypotheses.hpp, and the options' validation.
#include "track/recovery.hpp"
#include "io/test_scratch.hpp"
#include "track/body_hypotheses.hpp"
#include "track/walk_testing.hpp"

#include <kcgmm/carve/carve.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/initialize.hpp>
#include <kcgmm/core/joint_convention.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>
#include <kcgmm/core/voxel_grid.hpp>
#include <kcgmm/synth/body.hpp>
#include <kcgmm/synth/hand.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
  static TrackRun run(bool recovery, Pose (*alter)(const Model&, const Pose&),
                      double min_gain = RecoveryOptions{}.min_gain_per_point, bool hull_search = true) {
    const PoseRecord init = read_pose_file(dir_->file("capture/init.json"));
    const Model body = calibrate_lengths(resolve_model("body"), init.joints);
    const Pose start = alter(body, initial_pose(body, init));
    TrackOptions options;
    options.recovery.enabled = recovery;
    options.recovery.min_gain_per_point = min_gain;
    options.recovery.hull_search = hull_search;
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

Pose unchanged(const Model&, const Pose& p) { return p; }

// RecoveryOptions::hull_search (on by default): the first frame's search
// rejects the turned start; the body is then also searched for as without an
// init, and that search's choice starts the run only when it fits the first
// frames better than the look-alike by the margin per point. Here the
// look-alike is the body exactly and the search's choice fits better by 0.029
// nats per point (measured): under the default margin, 0.05, the look-alike is
// kept (as without the hull search); under 0.02 the search's choice is taken.
// Both are back under 8 cm by frame 10; the look-alike is the closer (4.06
// against 5.51 cm measured).
TEST_F(RecoveryWalk, AStartTheFirstSearchRejectsIsAlsoSearchedForFromTheHull) {
  EXPECT_TRUE(RecoveryOptions{}.hull_search);
  const double gain = RecoveryOptions{}.min_gain_per_point;
  const TrackRun kept = run(true, turned, gain, true), without = run(true, turned, gain, false),
                 taken = run(true, turned, 0.02, true);
  print("turned start, hull search, margin 0.05", kept);
  print("turned start, no hull search", without);
  print("turned start, hull search, margin 0.02", taken);
  for (const TrackRun* r : {&kept, &without, &taken}) ASSERT_EQ(r->records.size(), 15u);
  EXPECT_EQ(kept.records[0].recovery, "last good pose turned 180 deg");
  EXPECT_EQ(without.records[0].recovery, "last good pose turned 180 deg");
  EXPECT_EQ(taken.records[0].recovery.rfind("hull search: ", 0), 0u) << taken.records[0].recovery;
  for (std::size_t k = 0; k < 15; ++k)
    EXPECT_EQ(kept.eval.per_frame_joint_error[k], without.eval.per_frame_joint_error[k]) << "frame " << k;
  for (const TrackRun* r : {&kept, &taken})
    for (std::size_t k = 10; k < 15; ++k) EXPECT_LT(r->eval.per_frame_joint_error[k], 0.08) << "frame " << k;
  EXPECT_LT(kept.eval.joint_error.mean, taken.eval.joint_error.mean);
}

// RecoveryOptions::hull_every (10 by default): a flagged stretch searches the
// body on the hull as without an init, at its hull_every-th frame in a row
// (here 2: the clip has 15 frames). Here the first-frame search and the
// look-alikes are off, and the start is the body turned a quarter round and
// moved 25 cm aside, which EM alone does not leave: without the hull search
// every frame is lost against the truth; with it, the first frame the lost
// rule flags places the body again, and the track stays under 8 cm.
Pose quarter_turned_aside(const Model& m, const Pose& p) {
  Pose q = detail::turned_about_vertical(p, m.root, 3.14159265358979323846 / 2);
  for (auto& c : q.components) c.mu += Vec3(0.25, 0.0, 0.0);
  return q;
}

TEST_F(RecoveryWalk, AFlaggedStretchIsSearchedOnTheHull) {
  EXPECT_EQ(RecoveryOptions{}.hull_every, 10);
  const PoseRecord init = read_pose_file(dir_->file("capture/init.json"));
  const Model body = calibrate_lengths(resolve_model("body"), init.joints);
  const Pose start = quarter_turned_aside(body, initial_pose(body, init));
  const auto frames = open_frames(dir_->file("frames"));
  const auto truth = read_poses(dir_->file("capture/truth.jsonl"));
  auto run_with = [&](int hull_every) {
    TrackOptions options;
    options.recovery.check_first = false;
    options.recovery.look_alikes = false;
    options.recovery.hull_every = hull_every;
    TrackRun out;
    track(body, *frames, start, options,
          [&](const FrameResult& r) { out.records.push_back(make_record(body, r, static_cast<long>(r.index))); });
    out.eval = evaluate(truth, out.records, EvalOptions{});
    return out;
  };
  const TrackRun off = run_with(0), on = run_with(2);
  print("quarter turned and aside, no hull search", off);
  print("quarter turned and aside, hull search at the 2nd flagged frame in a row", on);
  ASSERT_EQ(off.records.size(), 15u);
  ASSERT_EQ(on.records.size(), 15u);
  EXPECT_EQ(off.eval.lost_frames.size(), 15u);  // truth-lost throughout
  // The second of two flagged frames in a row (measured: frames 9 and 10; the
  // rule does not see this pose at once) is where the hull search replaces
  // the estimate.
  std::size_t searched = 15;
  for (std::size_t k = 1; k < 15 && searched == 15; ++k)
    if (off.records[k - 1].quality && off.records[k - 1].quality->lost && off.records[k].quality &&
        off.records[k].quality->lost)
      searched = k;
  ASSERT_LT(searched, 13u);
  for (std::size_t k = 0; k < searched; ++k)
    EXPECT_EQ(on.eval.per_frame_joint_error[k], off.eval.per_frame_joint_error[k]) << "frame " << k;
  EXPECT_EQ(on.records[searched].recovery.rfind("hull search: ", 0), 0u) << on.records[searched].recovery;
  EXPECT_TRUE(on.records[searched].recovered);
  for (std::size_t k = searched; k < 15; ++k) {
    EXPECT_LT(on.eval.per_frame_joint_error[k], 0.08) << "frame " << k;
    EXPECT_GT(off.eval.per_frame_joint_error[k], 0.15) << "frame " << k;
  }
}

TEST_F(RecoveryWalk, RightStartWithTheMarginIsTrackedAsWithoutRecovery) {
  // The searches (frame 0, and any drop) find no start better by 0.05 nats per
  // point over the frame and the look-ahead: every frame is the same.
  ASSERT_EQ(RecoveryOptions{}.min_gain_per_point, 0.05);
  const TrackRun off = run(false, unchanged), on = run(true, unchanged);
  print("right start, recovery off", off);
  print("right start, recovery on (margin 0.05)", on);
  ASSERT_EQ(on.records.size(), off.records.size());
  for (std::size_t k = 0; k < on.records.size(); ++k) {
    EXPECT_FALSE(on.records[k].recovered) << "frame " << k << ": " << on.records[k].recovery;
    EXPECT_EQ(on.eval.per_frame_joint_error[k], off.eval.per_frame_joint_error[k]) << "frame " << k;
  }
  EXPECT_LT(on.eval.joint_error.mean, 0.05);
}

TEST_F(RecoveryWalk, StartTurned180DegreesIsBackWithoutTheMarginToo) {
  const TrackRun on = run(true, turned, 0);
  print("turned start, recovery on, margin 0", on);
  ASSERT_EQ(on.eval.per_frame_joint_error.size(), 15u);
  for (std::size_t k = 10; k < 15; ++k) EXPECT_LT(on.eval.per_frame_joint_error[k], 0.08) << "frame " << k;
  EXPECT_TRUE(on.records.front().recovered);
}

TEST_F(RecoveryWalk, AnInitTheFirstSearchRejectsGivesNoJointConvention) {
  // joint_convention_from_init with the recovery on: the first frame's search
  // turns a turned start back, so that start's joints say nothing about the
  // user's convention (offsets against either pose would be a hip's width);
  // the right start keeps its offsets.
  const PoseRecord init = read_pose_file(dir_->file("capture/init.json"));
  const Model body = calibrate_lengths(resolve_model("body"), init.joints);
  const Pose right = initial_pose(body, init);
  const Pose wrong = turned(body, right);
  const auto frames = open_frames(dir_->file("frames"));
  TrackOptions options;
  options.recovery.enabled = true;
  const JointConvention kept = joint_convention_from_init(body, *frames, right, options, init.joints);
  EXPECT_TRUE(kept.not_estimated.empty()) << kept.not_estimated;
  EXPECT_FALSE(kept.offsets.empty());
  const JointConvention none = joint_convention_from_init(body, *frames, wrong, options, init.joints);
  EXPECT_TRUE(none.offsets.empty());
  EXPECT_TRUE(none.empty());
  EXPECT_NE(none.not_estimated.find("turned 180 deg"), std::string::npos) << none.not_estimated;
  EXPECT_NE(describe(body, none).find("model's convention is kept"), std::string::npos);
  // Without the recovery nothing is searched, and EM from the turned init
  // brings the legs back to the body's sides: the init's left ankle lies on the
  // fit's right one (5.3 cm from it, 25.3 from its own, measured), and the
  // side check of estimate_joint_convention gives no offsets either.
  options.recovery.enabled = false;
  const JointConvention unsearched = joint_convention_from_init(body, *frames, wrong, options, init.joints);
  std::printf("turned init, recovery off: %s\n", describe(body, unsearched).c_str());
  EXPECT_TRUE(unsearched.offsets.empty());
  EXPECT_NE(unsearched.not_estimated.find("left and right are not the fit's"), std::string::npos)
      << unsearched.not_estimated;
}

TEST_F(RecoveryWalk, AFlaggedFrameIsFittedOnPastTheParameterTest) {
  // TrackOptions::full_fit_when_lost: with the parameter test on, a frame the
  // lost rule flags runs on to the objective test; one it does not flag stops
  // where the test stops it. A rule that flags every frame (explained < 1)
  // against one that flags none (explained < 0), on and off.
  const PoseRecord init = read_pose_file(dir_->file("capture/init.json"));
  const Model body = calibrate_lengths(resolve_model("body"), init.joints);
  const Pose start = initial_pose(body, init);
  const auto frames = open_frames(dir_->file("frames"));
  const auto iterations = [&](bool full, double min_explained) {
    TrackOptions options;
    options.em.parameter_tolerance = 0.05;
    options.limb_search.enabled = false;
    options.full_fit_when_lost = full;
    options.lost_rule.min_explained = min_explained;
    std::vector<int> out;
    std::vector<bool> converged_by_objective;
    track(body, *frames, start, options, [&](const FrameResult& r) {
      out.push_back(r.report.iterations);
      const auto& h = r.report.objective_history;
      ASSERT_GE(h.size(), 2u);
      converged_by_objective.push_back(std::abs(h.back() - h[h.size() - 2]) <=
                                       options.em.tolerance * std::abs(h.back()));
      EXPECT_EQ(h.size(), static_cast<std::size_t>(r.report.iterations) + 1) << "frame " << r.index;
    });
    return std::make_pair(out, converged_by_objective);
  };
  const auto [flagged_on, objective_on] = iterations(true, 1.0);
  const auto [flagged_off, objective_off] = iterations(false, 1.0);
  const auto [none_on, none_objective] = iterations(true, 0.0);
  ASSERT_EQ(flagged_on.size(), 15u);
  int longer = 0;
  for (std::size_t k = 0; k < flagged_on.size(); ++k) {
    EXPECT_TRUE(objective_on[k] || flagged_on[k] == EmOptions{}.max_iterations)
        << "frame " << k << ": flagged, so stopped by the objective test or the iteration cap (" << flagged_on[k]
        << " iterations, " << flagged_off[k] << " without)";
    longer += flagged_on[k] > flagged_off[k];
  }
  EXPECT_GE(longer, 10) << "the parameter test stops most frames before the objective test does";
  // A frame the rule does not flag keeps the parameter test's early stop, and
  // the first frame (the same start) stops exactly where the test stops it.
  EXPECT_EQ(none_on.front(), flagged_off.front());
  int stopped_early = 0;
  for (std::size_t k = 0; k < none_on.size(); ++k) stopped_early += !none_objective[k];
  EXPECT_GE(stopped_early, 10);
}

TEST(LimbTwist, TheBodysShouldersAndHipsAreTheTwistableJoints) {
  const Model body = resolve_model("body");
  std::vector<std::string> names;
  for (int j : detail::twistable_joints(body)) names.push_back(body.joints[j].name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"left_hip", "left_shoulder", "right_hip", "right_shoulder"}));
}

TEST(LimbTwist, TurnsTheLimbBelowAboutTheUpperSegmentsAxisAndKeepsTheJoints) {
  const Model body = resolve_model("body");
  JointAngles q = zero_angles(body);
  const int shoulder = body.joint_index("left_shoulder"), elbow = body.joint_index("left_elbow");
  q.angles[elbow][0] = 1.2;  // bent: the forearm is off the upper arm's axis
  const Pose p = forward_kinematics(body, q);
  const Pose t = detail::twisted_limb(body, p, shoulder, 3.14159265358979323846 / 2);
  const int upper = body.segment_index("left_upper_arm"), lower = body.segment_index("left_lower_arm"),
            hand = body.segment_index("left_hand");
  // Nothing above the shoulder moves, and the upper arm's centre (on its axis) stays.
  for (const char* name : {"torso", "head", "right_upper_arm", "left_thigh"}) {
    const int i = body.segment_index(name);
    EXPECT_LT((t.components[i].mu - p.components[i].mu).norm(), 1e-12) << name;
    EXPECT_LT((t.components[i].R - p.components[i].R).norm(), 1e-12) << name;
  }
  EXPECT_LT((t.components[upper].mu - p.components[upper].mu).norm(), 1e-9);
  // The forearm and the hand swing a quarter turn about the upper arm's axis:
  // the bend is the same, its direction is not.
  const Vec3 axis = -p.components[upper].R.col(2);
  const Vec3 elbow_at = joint_position(body, p, elbow);
  const auto off_axis = [&](const Vec3& x) {
    const Vec3 d = x - elbow_at;
    return Vec3(d - d.dot(axis) * axis);
  };
  for (int i : {lower, hand}) {
    const Vec3 a = off_axis(p.components[i].mu), b = off_axis(t.components[i].mu);
    EXPECT_GT(a.norm(), 0.05);
    EXPECT_NEAR(a.norm(), b.norm(), 1e-9);
    EXPECT_NEAR(a.dot(b), 0, 1e-9) << "a quarter turn";
  }
  // Every joint still holds, and the elbow's angle is unchanged.
  for (int j = 0; j < body.num_joints(); ++j) {
    const Joint& J = body.joints[j];
    const Vec3 head_end = t.components[J.head].mu + t.components[J.head].R * J.a_head;
    const Vec3 tail_end = t.components[J.tail].mu + t.components[J.tail].R * J.a_tail;
    EXPECT_LT((head_end - tail_end).norm(), 1e-9) << J.name;
  }
  EXPECT_NEAR(joint_angles(body, t).angles[elbow][0], 1.2, 1e-9);
}

TEST(RecoveryOptions, RefusesTurnsTwistsAndMarginsOutOfRange) {
  const auto why = [](void (*set)(RecoveryOptions&)) {
    RecoveryOptions r;
    set(r);
    return r.validate();
  };
  EXPECT_EQ(why([](RecoveryOptions&) {}), "");
  EXPECT_NE(why([](RecoveryOptions& r) { r.turns_deg = {0}; }).find("turns"), std::string::npos);
  EXPECT_NE(why([](RecoveryOptions& r) { r.turns_deg = {180}; }).find("turns"), std::string::npos);
  EXPECT_NE(why([](RecoveryOptions& r) { r.min_gain_per_point = -1; }).find("min_gain"), std::string::npos);
  EXPECT_NE(why([](RecoveryOptions& r) { r.lost_every = -1; }).find("lost_every"), std::string::npos);
  EXPECT_NE(why([](RecoveryOptions& r) { r.hull_every = -1; }).find("hull_every"), std::string::npos);
}

TEST(LimbSearch, ALimbIsSearchedWhenItsHingedSegmentLacksSupport) {
  const Model body = resolve_model("body");
  std::vector<SegmentSupport> support(body.segments.size(), SegmentSupport{100, 100});
  EXPECT_TRUE(detail::unsupported_limbs(body, support, 0.3, 10).empty());
  support[body.segment_index("left_lower_arm")] = {29, 100};  // below 0.3 of expected
  support[body.segment_index("right_shin")] = {30, 100};      // at 0.3: not below
  support[body.segment_index("left_hand")] = {0, 100};        // below a wrist: no hinge, not judged
  support[body.segment_index("left_upper_arm")] = {0, 100};   // the twisted segment itself: not judged
  const std::vector<int> weak = detail::unsupported_limbs(body, support, 0.3, 10);
  ASSERT_EQ(weak.size(), 1u);
  EXPECT_EQ(body.joints[weak[0]].name, "left_shoulder");
  support[body.segment_index("right_shin")] = {5, 9};  // expected fewer than 10: not judged
  EXPECT_EQ(detail::unsupported_limbs(body, support, 0.3, 10).size(), 1u);

  // limbs_due: off, no twists, or within `every` frames of the last search: none,
  // unless the limb has just lost its support (at_loss).
  TrackOptions options;
  EXPECT_TRUE(options.limb_search.enabled);  // on by default (docs/measurements.md, Limb search)
  EXPECT_TRUE(options.limb_search.at_loss);
  options.limb_search.at_loss = false;
  detail::RecoveryMonitor monitor(options.recovery);
  // The first frames wait as after a search (`every` − 1 of them).
  EXPECT_TRUE(detail::limbs_due(body, options, monitor, support).empty());
  for (int k = 0; k < options.limb_search.every - 1; ++k) monitor.accept(1.0, false);
  EXPECT_EQ(detail::limbs_due(body, options, monitor, support).size(), 1u);
  monitor.accept(1.0, /*searched=*/true);
  EXPECT_TRUE(detail::limbs_due(body, options, monitor, support).empty());
  for (int k = 0; k < options.limb_search.every - 1; ++k) monitor.accept(1.0, false);
  EXPECT_EQ(detail::limbs_due(body, options, monitor, support).size(), 1u);

  // at_loss: within `every` of the last search, a limb supported on the last
  // accepted frame is searched on the frame it loses its support, once.
  options.limb_search.at_loss = true;
  const std::vector<int> weak_limbs = detail::unsupported_limbs(body, options, support);
  ASSERT_EQ(weak_limbs, weak);
  monitor.accept(1.0, /*searched=*/true);  // the last frame: every limb supported
  ASSERT_FALSE(monitor.limb_search_due(options.limb_search.every));
  EXPECT_EQ(detail::limbs_due(body, options, monitor, support), weak);
  monitor.accept(1.0, /*searched=*/false, weak_limbs);  // still unsupported after the search
  EXPECT_TRUE(detail::limbs_due(body, options, monitor, support).empty());
  monitor.accept(1.0, false, {});  // supported again, then lost again: searched again
  EXPECT_EQ(detail::limbs_due(body, options, monitor, support), weak);
  options.limb_search.at_loss = false;
  for (int k = 0; k < options.limb_search.every - 3; ++k) monitor.accept(1.0, false);
  EXPECT_EQ(detail::limbs_due(body, options, monitor, support).size(), 1u);
  options.limb_search.enabled = false;
  EXPECT_TRUE(detail::limbs_due(body, options, monitor, support).empty());
  options.limb_search.enabled = true;
  options.limb_search.twists_deg.clear();
  EXPECT_TRUE(detail::limbs_due(body, options, monitor, support).empty());
}

TEST(LimbAim, TurnsTheLimbAtTheTargetAboutItsJointAndKeepsTheRest) {
  const Model body = resolve_model("body");
  const Pose p = forward_kinematics(body, zero_angles(body));  // arms hanging
  const int shoulder = body.joint_index("left_shoulder"), hand = body.segment_index("left_hand");
  const Vec3 at = joint_position(body, p, shoulder);
  const Vec3 target = at + Vec3(0, -0.5, 0);  // straight ahead of the shoulder
  const Pose a = detail::aimed_limb(body, p, shoulder, target);
  // The hand (the farthest centre below the shoulder) is now on the line to the target, as far away as before.
  const Vec3 d = a.components[hand].mu - at;
  EXPECT_NEAR(d.normalized().dot(Vec3(0, -1, 0)), 1, 1e-9);
  EXPECT_NEAR(d.norm(), (p.components[hand].mu - at).norm(), 1e-9);
  for (const char* name : {"torso", "head", "hips", "right_upper_arm", "left_thigh"}) {
    const int i = body.segment_index(name);
    EXPECT_LT((a.components[i].mu - p.components[i].mu).norm(), 1e-12) << name;
  }
  for (int j = 0; j < body.num_joints(); ++j) {  // a rigid turn about the joint: every joint holds
    const Joint& J = body.joints[j];
    EXPECT_LT((a.components[J.head].mu + a.components[J.head].R * J.a_head - a.components[J.tail].mu -
               a.components[J.tail].R * J.a_tail)
                  .norm(),
              1e-9)
        << J.name;
  }
  ASSERT_EQ(detail::hinges_below(body, shoulder).size(), 1u);
  EXPECT_EQ(body.joints[detail::hinges_below(body, shoulder)[0]].name, "left_elbow");
  EXPECT_TRUE(detail::hinges_below(body, body.joint_index("left_elbow")).empty());
}

TEST(LimbSearch, AnArmOffItsVoxelsIsFoundByTheVoxelsNoSegmentExplains) {
  const Model body = resolve_model("body");
  const double voxel = 0.02;
  const int shoulder = body.joint_index("left_shoulder");
  JointAngles q = zero_angles(body);
  q.angles[shoulder][1] = -0.8;  // the left arm held out sideways, clear of the torso
  const Pose truth = forward_kinematics(body, q);
  const PointSet points = binvox_points(voxelize(body, truth, voxel));
  q.angles[shoulder][0] = -1.5;  // the estimate: swung up in front instead
  const Pose wrong = forward_kinematics(body, q);
  // The true pose leaves a few voxels unexplained (at the thin hands' and feet's
  // surfaces) and no limb's worth; the raised arm leaves its own unexplained.
  std::vector<SegmentSupport> support;
  for (const Segment& seg : body.segments) support.push_back({0, seg.shape.volume() / (voxel * voxel * voxel)});
  const auto rest = detail::unexplained_clusters(body, points, truth, 1.5 * voxel);
  std::printf("true pose: %zu clusters, the largest %zu voxels\n", rest.size(), rest.empty() ? 0 : rest[0].size());
  EXPECT_TRUE(detail::unexplained_limbs(body, truth, rest, support, 0.5).empty());
  const auto clusters = detail::unexplained_clusters(body, points, wrong, 1.5 * voxel);
  ASSERT_FALSE(clusters.empty());
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& y : clusters[0]) centroid += y;
  centroid /= double(clusters[0].size());
  const Vec3 forearm = truth.components[body.segment_index("left_lower_arm")].mu;
  EXPECT_LT((centroid - forearm).norm(), 0.12) << "the largest cluster is where the arm is";
  const std::vector<detail::LimbAim> aims = detail::unexplained_limbs(body, wrong, clusters, support, 0.5);
  const auto left = std::find_if(aims.begin(), aims.end(), [&](const auto& a) { return a.joint == shoulder; });
  ASSERT_NE(left, aims.end());
  EXPECT_LE(aims.size(), 2u * clusters.size());
  // Re-aimed at the cluster, the arm is back: the hand within 5 cm of where it truly is.
  const int hand = body.segment_index("left_hand");
  const Pose aimed = detail::aimed_limb(body, wrong, shoulder, left->target);
  EXPECT_GT((wrong.components[hand].mu - truth.components[hand].mu).norm(), 0.4);
  EXPECT_LT((aimed.components[hand].mu - truth.components[hand].mu).norm(), 0.05);
  // A cluster smaller than the share of the forearm and hand's expected points is no one's.
  EXPECT_TRUE(detail::unexplained_limbs(body, wrong, clusters, support, 1e6).empty());
  // The plan: off at 0, else the limb twisted and re-aimed (at most every `every` frames).
  TrackOptions options;
  detail::RecoveryMonitor monitor(options.recovery);
  for (int k = 0; k < options.limb_search.every - 1; ++k) monitor.accept(1.0, false);
  const detail::SearchPlan plan = detail::limb_search_plan(body, options, monitor, points, wrong, support);
  EXPECT_FALSE(plan.aims.empty());
  EXPECT_TRUE(std::any_of(plan.aims.begin(), plan.aims.end(), [&](const auto& a) { return a.joint == shoulder; }));
  options.limb_search.min_unexplained = 0;
  EXPECT_TRUE(detail::limb_search_plan(body, options, monitor, points, wrong, support).aims.empty());
}

// A knee bent far beyond its range (the shin folded forward, as the run's
// lost frames had it) is brought back to the end of its range, on any frame
// the lost rule's limit flags a hinge, due or not; refitted from there, the
// leg is back.
// LimbSearchOptions::min_gain_with_images: a start past the lower margin but
// not the voxels' own is kept only when the images agree better with it
// (recover()'s `agrees`); past the voxels' margin the images are not asked.
TEST(LimbSearch, AStartPastTheLowerMarginOnlyIsKeptWhenTheImagesAgree) {
  const Model body = resolve_model("body");
  const double voxel = 0.02;
  const int shoulder = body.joint_index("left_shoulder");
  JointAngles q = zero_angles(body);
  q.angles[shoulder][1] = -0.8;
  const Pose truth = forward_kinematics(body, q);
  const PointSet points = binvox_points(voxelize(body, truth, voxel));
  q.angles[shoulder][0] = -1.5;  // swung up in front
  const Pose wrong = forward_kinematics(body, q);
  std::vector<SegmentSupport> support;
  for (const Segment& seg : body.segments) support.push_back({0, seg.shape.volume() / (voxel * voxel * voxel)});
  detail::SearchPlan plan;  // aimed at the arm's voxels the raised arm leaves unexplained
  plan.aims = detail::unexplained_limbs(body, wrong, detail::unexplained_clusters(body, points, wrong, 1.5 * voxel),
                                        support, 0.5);
  Pose current = wrong;  // EM from there: the estimate the search competes with
  const EmOptions em;
  const EmReport report = fit(body, points, current, em);
  ASSERT_FALSE(plan.aims.empty());
  const auto found = detail::recover(body, points, current, current, report, em, {}, plan);
  ASSERT_TRUE(found.has_value());
  const double gain = (found->report.objective - report.objective) / double(points.size());
  std::printf("the re-aimed arm gains %.3f nats per point (%s)\n", gain, found->from.c_str());
  ASSERT_GT(gain, 0.01);
  // The voxels' margin above that gain, the lower one below it.
  plan.min_gain_per_point = 2 * gain;
  plan.min_gain_confirmed = 0.5 * gain;
  EXPECT_FALSE(detail::recover(body, points, current, current, report, em, {}, plan).has_value());
  int asked = 0;
  const Pose* shown = nullptr;
  const auto no = [&](const Pose& p) {
    ++asked;
    shown = &p;
    return false;
  };
  EXPECT_FALSE(detail::recover(body, points, current, current, report, em, {}, plan, 3, no).has_value());
  EXPECT_GE(asked, 1);
  const auto kept =
      detail::recover(body, points, current, current, report, em, {}, plan, 3, [](const Pose&) { return true; });
  ASSERT_TRUE(kept.has_value());
  EXPECT_NE(kept->from.find("(confirmed by the silhouettes)"), std::string::npos) << kept->from;
  const int hand = body.segment_index("left_hand");
  EXPECT_LT((kept->pose.components[hand].mu - truth.components[hand].mu).norm(), 0.05);
  // Above the lower margin too: the start is below it and nothing is asked.
  plan.min_gain_confirmed = 2 * gain;
  asked = 0;
  EXPECT_FALSE(detail::recover(body, points, current, current, report, em, {}, plan, 3, no).has_value());
  EXPECT_EQ(asked, 0);
  // Past the voxels' margin the images are not asked.
  plan.min_gain_per_point = plan.min_gain_confirmed = 0.5 * gain;
  const auto past = detail::recover(body, points, current, current, report, em, {}, plan, 3, no);
  ASSERT_TRUE(past.has_value());
  EXPECT_EQ(asked, 0);
  EXPECT_EQ(past->from.find("confirmed"), std::string::npos) << past->from;
}

TEST(LimbSearch, AKneeBentBeyondItsRangeIsBroughtBackIntoIt) {
  const Model body = resolve_model("body");
  const int hip = body.joint_index("right_hip"), knee = body.joint_index("right_knee");
  JointAngles q = zero_angles(body);
  q.angles[hip][0] = 0.5;                                   // the right thigh forward
  q.angles[knee][0] = body.joints[knee].range[0][1] - 0.6;  // the knee bent, within its range
  const Pose truth = forward_kinematics(body, q);
  const PointSet points = binvox_points(voxelize(body, truth, 0.02));
  q.angles[knee][0] = body.joints[knee].range[0][0] - 1.8;  // the estimate: folded 103 deg the wrong way
  const Pose wrong = forward_kinematics(body, q);
  const LimitExcess limit = limit_excess(body, wrong);
  ASSERT_EQ(limit.joint, knee);
  EXPECT_NEAR(limit.angle, 1.8, 1e-6);

  const Pose back = detail::joint_into_range(body, wrong, knee);
  EXPECT_EQ(limit_excess(body, back).joint, -1);  // every angle within its range now
  const auto moved = detail::segments_below(body, knee);
  for (int i = 0; i < body.num_segments(); ++i)
    if (std::find(moved.begin(), moved.end(), i) == moved.end()) {
      EXPECT_EQ(back.components[i].mu, wrong.components[i].mu) << body.segments[i].name;
    }
  EXPECT_LT((joint_position(body, back, knee) - joint_position(body, wrong, knee)).norm(), 1e-9);

  // The plan holds the knee on a frame the limb search is not due on.
  TrackOptions options;
  detail::RecoveryMonitor monitor(options.recovery);
  monitor.accept(1.0, true);  // searched on the last frame: not due
  std::vector<SegmentSupport> support(body.segments.size(), SegmentSupport{100, 100});
  const detail::SearchPlan plan = detail::limb_search_plan(body, options, monitor, points, wrong, support, limit);
  EXPECT_EQ(plan.into_range, std::vector<int>{knee});
  EXPECT_TRUE(plan.twist_joints.empty() && plan.aims.empty());
  LimitExcess small = limit;
  small.displacement = 0.5 * options.lost_rule.max_limit_displacement;
  EXPECT_TRUE(detail::limb_search_plan(body, options, monitor, points, wrong, support, small).empty());
  LimitExcess twist = limit;  // a spherical joint's excess is left to the twists and aims
  twist.joint = body.joint_index("lumbar");
  EXPECT_TRUE(detail::limb_search_plan(body, options, monitor, points, wrong, support, twist).empty());

  // The search keeps it: the foot ends within 3 cm of the truth's.
  EmOptions em;
  Pose fitted = wrong;
  const EmReport report = fit(body, points, fitted, em);
  const auto r = detail::recover(body, points, fitted, fitted, report, em, {}, plan);
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->from.find("right_knee brought into its range"), std::string::npos) << r->from;
  const int foot = body.segment_index("right_foot");
  EXPECT_GT((fitted.components[foot].mu - truth.components[foot].mu).norm(), 0.2);
  EXPECT_LT((r->pose.components[foot].mu - truth.components[foot].mu).norm(), 0.03);
}

// A shin folded up behind the thigh, within the knee's range (the run's frames
// 27-33: the right shin held 0-12 % of its points, the ankle 60-70 cm off) is
// not undone by a twist: the thigh turned about its own axis swings the shin
// round it, still folded. The limb search also starts it with the knee
// straightened, and EM bends it from there.
TEST(LimbSearch, AShinFoldedBehindTheThighIsStraightenedAndRefitted) {
  const Model body = resolve_model("body");
  const int hip = body.joint_index("right_hip"), knee = body.joint_index("right_knee");
  JointAngles q = zero_angles(body);
  q.angles[knee][0] = 0.3;  // the truth: the knee a little bent
  const Pose truth = forward_kinematics(body, q);
  const PointSet points = binvox_points(voxelize(body, truth, 0.02));
  q.angles[knee][0] = body.joints[knee].range[0][1] - 0.1;  // the estimate: folded up behind, within its range
  const Pose folded = forward_kinematics(body, q);

  const Pose straight = detail::hinge_straightened(body, folded, knee);
  EXPECT_LT((joint_position(body, straight, knee) - joint_position(body, folded, knee)).norm(), 1e-9);
  const auto moved = detail::segments_below(body, knee);
  for (int i = 0; i < body.num_segments(); ++i)
    if (std::find(moved.begin(), moved.end(), i) == moved.end()) {
      EXPECT_EQ(straight.components[i].mu, folded.components[i].mu) << body.segments[i].name;
    }
  const int shin = body.segment_index("right_shin"), foot = body.segment_index("right_foot");
  const Pose rest = forward_kinematics(body, zero_angles(body));
  EXPECT_LT((straight.components[foot].mu - rest.components[foot].mu).norm(), 1e-9);  // as at rest

  // The limb search of the hip (its shin unsupported) keeps the straightened start.
  EmOptions em;
  Pose fitted = folded;
  const EmReport report = fit(body, points, fitted, em);
  ASSERT_GT((fitted.components[shin].mu - truth.components[shin].mu).norm(), 0.2);  // EM alone keeps the fold
  const detail::SearchPlan plan = detail::limb_plan(TrackOptions{}, {hip});
  const auto r = detail::recover(body, points, fitted, fitted, report, em, {}, plan);
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->from.find("right_knee straightened"), std::string::npos) << r->from;
  EXPECT_LT((r->pose.components[foot].mu - truth.components[foot].mu).norm(), 0.03);
}

TEST(LimbSearchOptions, RefusesTwistsSupportsAndSpacingsOutOfRange) {
  const auto why = [](void (*set)(LimbSearchOptions&)) {
    TrackOptions t;
    set(t.limb_search);
    return t.validate();
  };
  EXPECT_EQ(why([](LimbSearchOptions&) {}), "");
  EXPECT_NE(why([](LimbSearchOptions& l) { l.twists_deg = {200}; }).find("twists"), std::string::npos);
  EXPECT_NE(why([](LimbSearchOptions& l) { l.twists_deg = {0}; }).find("twists"), std::string::npos);
  EXPECT_NE(why([](LimbSearchOptions& l) { l.twists_deg = {std::nan("")}; }).find("twists"), std::string::npos);
  EXPECT_NE(why([](LimbSearchOptions& l) { l.min_support = 1.5; }).find("min_support"), std::string::npos);
  EXPECT_NE(why([](LimbSearchOptions& l) { l.every = 0; }).find("every"), std::string::npos);
  EXPECT_NE(why([](LimbSearchOptions& l) { l.min_gain_per_point = -0.1; }).find("min_gain"), std::string::npos);
  EXPECT_NE(why([](LimbSearchOptions& l) { l.min_unexplained = -1; }).find("min_unexplained"), std::string::npos);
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
