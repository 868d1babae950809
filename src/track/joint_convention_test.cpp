// The joint convention from an init (joint_convention.hpp): offsets recovered
// exactly on a posed model, refused beyond their bound, and, on a carved walk
// whose truth and init joints carry a known constant offset in the torso's
// frame, the reported joints follow the shifted convention.
#include "walk_testing.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/initialize.hpp>
#include <kcgmm/core/joint_convention.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>

using namespace kcgmm;

namespace {

int segment_index(const Model& m, const std::string& name) {
  for (int i = 0; i < m.num_segments(); ++i)
    if (m.segments[i].name == name) return i;
  return -1;
}

// The body rest pose with every joint angle set to `angle` (radians), turned and moved.
Pose bent_pose(const Model& m, double angle, double yaw) {
  JointAngles q = zero_angles(m);
  q.root_rotation = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  q.root_center += Vec3(0.3, -1.2, 1.0);
  for (auto& a : q.angles)
    for (double& v : a) v = angle;
  return forward_kinematics(m, q);
}

TEST(JointConvention, OffsetsInTheSegmentFrameAreRecoveredAndTurnWithTheSegments) {
  const Model m = resolve_model("body");
  const Pose reference = bent_pose(m, 0.1, 0.4);
  // A site (pelvis on the torso, one frame) and a joint (left knee, between
  // thigh and shin: the offset is averaged over both frames).
  const int torso = segment_index(m, "torso");
  const Vec3 pelvis_local(0.01, 0.05, -0.06), knee_world(0.02, -0.03, 0.01);
  std::map<std::string, Vec3> init = named_points(m, reference);
  init["pelvis"] += reference.components[torso].R * pelvis_local;
  init["left_knee"] += knee_world;
  init["not_a_model_point"] = Vec3(1, 2, 3);
  JointConventionOptions own;  // each side as measured: the offsets exactly as put in
  own.pool_sides = false;
  const JointConvention c = estimate_joint_convention(m, reference, init, own);
  EXPECT_FALSE(c.empty());
  ASSERT_EQ(c.unmatched, std::vector<std::string>{"not_a_model_point"});
  for (const JointOffset& o : c.offsets) {
    EXPECT_FALSE(o.refused) << o.name;
    if (o.name == "pelvis") {
      ASSERT_EQ(o.segments, std::vector<int>{torso});
      EXPECT_LT((o.local[0] - pelvis_local).norm(), 1e-12);
    } else if (o.name == "left_knee") {
      EXPECT_EQ(o.segments.size(), 2u);
      EXPECT_NEAR(o.length, knee_world.norm(), 1e-12);
    } else {
      EXPECT_LT(o.length, 1e-9) << o.name;  // the model's own points: no offset
    }
  }
  // At the reference the reported points are the init's.
  std::map<std::string, Vec3> points = named_points(m, reference);
  apply_joint_convention(m, reference, c, points);
  for (const auto& [name, p] : points) EXPECT_LT((p - init.at(name)).norm(), 1e-12) << name;
  // At another pose the offset turns with its segments: an independent
  // computation of the pelvis (site offset + d in the torso frame) and the knee
  // (the mean of both segments' turned world offsets).
  const Pose other = bent_pose(m, -0.3, 2.0);
  points = named_points(m, other);
  apply_joint_convention(m, other, c, points);
  const auto& t = other.components[torso];
  const Site* pelvis = nullptr;
  for (const Site& s : m.sites)
    if (s.name == "pelvis") pelvis = &s;
  ASSERT_NE(pelvis, nullptr);
  EXPECT_LT((points.at("pelvis") - (t.mu + t.R * (pelvis->offset + pelvis_local))).norm(), 1e-12);
  const int thigh = segment_index(m, "left_thigh"), shin = segment_index(m, "left_shin");
  const Vec3 knee_shift = 0.5 * (other.components[thigh].R * reference.components[thigh].R.transpose() * knee_world +
                                 other.components[shin].R * reference.components[shin].R.transpose() * knee_world);
  EXPECT_LT((points.at("left_knee") - (named_points(m, other).at("left_knee") + knee_shift)).norm(), 1e-12);
}

// Left and right pooled (JointConventionOptions::pool_sides, the default): each
// side's offset in each of its segments' frames is the mean of its own and the
// other side's mirrored across the body's x = 0 plane, computed here from the
// unpooled offsets; a refused side is not pooled; a model that is not its own
// mirror image is never pooled.
TEST(JointConvention, LeftAndRightOffsetsArePooledAsMirrorImages) {
  const Model m = resolve_model("body");
  const Pose reference = bent_pose(m, 0.1, 0.4);
  std::map<std::string, Vec3> init = named_points(m, reference);
  init["left_knee"] += Vec3(0.02, -0.03, 0.01);
  init["right_knee"] += Vec3(-0.01, 0.02, 0.0);
  init["left_elbow"] += Vec3(0.0, 0.01, 0.02);
  init["left_wrist"] += Vec3(0.0, 0.0, -0.14);  // refused (longer than 0.75 of the hand)
  init["right_wrist"] += Vec3(0.01, 0.0, 0.0);
  init["pelvis"] += Vec3(0.01, 0.02, 0.03);
  JointConventionOptions own;
  own.pool_sides = false;
  const JointConvention apart = estimate_joint_convention(m, reference, init, own);
  const JointConvention pooled = estimate_joint_convention(m, reference, init);
  EXPECT_EQ(apart.pooled_pairs, 0u);
  EXPECT_EQ(pooled.pooled_pairs, 5u);  // shoulder, elbow, hip, knee, ankle; not the wrist
  auto find = [](const JointConvention& c, const std::string& name) -> const JointOffset& {
    for (const JointOffset& o : c.offsets)
      if (o.name == name) return o;
    throw std::runtime_error("no offset " + name);
  };
  const Vec3 flip(-1, 1, 1);
  for (const std::string joint : {"shoulder", "elbow", "hip", "knee", "ankle"}) {
    const JointOffset &l0 = find(apart, "left_" + joint), &r0 = find(apart, "right_" + joint);
    const JointOffset &l1 = find(pooled, "left_" + joint), &r1 = find(pooled, "right_" + joint);
    ASSERT_EQ(l1.local.size(), l0.local.size());
    for (std::size_t s = 0; s < l0.local.size(); ++s) {
      const Vec3 mean = 0.5 * (l0.local[s] + r0.local[s].cwiseProduct(flip));
      EXPECT_LT((l1.local[s] - mean).norm(), 1e-12) << joint;
      EXPECT_LT((r1.local[s] - mean.cwiseProduct(flip)).norm(), 1e-12) << joint;
    }
  }
  for (const std::string name : {"left_wrist", "right_wrist", "pelvis", "head"})
    EXPECT_LT((find(pooled, name).local[0] - find(apart, name).local[0]).norm(), 1e-12) << name;
  EXPECT_TRUE(find(pooled, "left_wrist").refused);
  EXPECT_NE(describe(m, pooled).find("left and right pooled as mirror images (5 pairs)"), std::string::npos)
      << describe(m, pooled);
  EXPECT_EQ(describe(m, apart).find("pooled"), std::string::npos) << describe(m, apart);

  // A knee whose hinge turns about another axis than its mirror's: the model
  // is not its own mirror image, so nothing is pooled; nor in a hand.
  Model lopsided = m;
  for (Joint& j : lopsided.joints)
    if (j.name == "right_knee") j.q_head = j.q_tail = Vec3::UnitY();
  EXPECT_EQ(estimate_joint_convention(lopsided, reference, init).pooled_pairs, 0u);
  const Model hand = resolve_model("hand");
  const Pose hand_pose = forward_kinematics(hand, zero_angles(hand));
  std::map<std::string, Vec3> hand_init = named_points(hand, hand_pose);
  for (auto& [name, p] : hand_init) p += Vec3(0.001, 0.0, 0.0);
  EXPECT_EQ(estimate_joint_convention(hand, hand_pose, hand_init).pooled_pairs, 0u);
}

TEST(JointConvention, AnOffsetLongerThanTheBoundIsRefusedAndNotApplied) {
  const Model m = resolve_model("body");
  const Pose reference = bent_pose(m, 0.0, 0.0);
  std::map<std::string, Vec3> init = named_points(m, reference);
  // The left wrist: the hand (17 cm long) is the shorter segment, bound 12.75 cm at 0.75.
  init["left_wrist"] += Vec3(0.0, 0.0, -0.14);  // an arm fitted 14 cm off: not a convention
  init["head"] += Vec3(0.0, 0.0, -0.05);
  const JointConvention c = estimate_joint_convention(m, reference, init);
  bool wrist_seen = false;
  for (const JointOffset& o : c.offsets) {
    if (o.name == "left_wrist") {
      wrist_seen = true;
      EXPECT_TRUE(o.refused);
      EXPECT_NEAR(o.bound, 0.75 * 0.17, 1e-9);
    } else {
      EXPECT_FALSE(o.refused) << o.name;
    }
  }
  EXPECT_TRUE(wrist_seen);
  std::map<std::string, Vec3> points = named_points(m, reference);
  apply_joint_convention(m, reference, c, points);
  EXPECT_LT((points.at("left_wrist") - named_points(m, reference).at("left_wrist")).norm(), 1e-12);
  EXPECT_LT((points.at("head") - init.at("head")).norm(), 1e-12);
  const std::string line = describe(m, c);
  EXPECT_NE(line.find("refused"), std::string::npos) << line;
  EXPECT_NE(line.find("left_wrist 14.0 cm (> 12.8 cm"), std::string::npos) << line;
  JointConventionOptions bad;
  bad.max_fraction = 0;
  EXPECT_THROW(estimate_joint_convention(m, reference, init, bad), OptionError);
}

TEST(JointConvention, AnInitWhoseLeftAndRightAreTheFitsOppositesGivesNoOffsets) {
  // An init with its limbs swapped, fitted as given, can leave the fit turned
  // about the init: its left hip sits on the fit's right hip. Offsets measured
  // then are a hip's width (23 cm on the kick, measured) and would move every
  // reported joint; the check refuses the whole convention, naming the joint.
  const Model m = resolve_model("body");
  const Pose reference = bent_pose(m, 0.1, 0.4);
  const std::map<std::string, Vec3> fit = named_points(m, reference);
  std::map<std::string, Vec3> init = fit;
  init["left_hip"] = fit.at("right_hip") + Vec3(0.01, 0.0, 0.0);
  init["right_hip"] = fit.at("left_hip");
  const JointConvention none = estimate_joint_convention(m, reference, init);
  EXPECT_TRUE(none.offsets.empty());
  EXPECT_TRUE(none.empty());
  EXPECT_NE(none.not_estimated.find("the init's left_hip is 1.0 cm from the fit's right_hip"), std::string::npos)
      << none.not_estimated;
  std::map<std::string, Vec3> points = fit;
  apply_joint_convention(m, reference, none, points);
  for (const auto& [name, p] : points) EXPECT_EQ(p, fit.at(name)) << name;
  EXPECT_NE(describe(m, none).find("model's convention is kept"), std::string::npos);
  // A hip moved towards the other, but still nearer its own, is a convention.
  const Vec3 across = fit.at("right_hip") - fit.at("left_hip");
  init = fit;
  init["left_hip"] += 0.45 * across;
  const JointConvention kept = estimate_joint_convention(m, reference, init);
  EXPECT_TRUE(kept.not_estimated.empty()) << kept.not_estimated;
  EXPECT_FALSE(kept.empty());
}

// The torso's frame from a record's joints: z from the pelvis to the thorax, x
// from the right hip to the left, orthogonalised.
Mat3 torso_frame(const PoseRecord& r) {
  const Vec3 z = (r.joints.at("thorax") - r.joints.at("pelvis")).normalized();
  Vec3 x = r.joints.at("left_hip") - r.joints.at("right_hip");
  x = (x - x.dot(z) * z).normalized();
  Mat3 R;
  R << x, z.cross(x), z;
  return R;
}

// Every record's pelvis and thorax moved by a constant offset in the torso's frame.
std::vector<PoseRecord> shifted(std::vector<PoseRecord> records, const Vec3& pelvis, const Vec3& thorax) {
  for (PoseRecord& r : records) {
    const Mat3 R = torso_frame(r);
    r.joints.at("pelvis") += R * pelvis;
    r.joints.at("thorax") += R * thorax;
  }
  return records;
}

struct Run {
  double pelvis = 0, thorax = 0, mean = 0;
};

// Tracks the carved clip from `init` (calibrated as kcgmm track does) and
// scores its joints against `truth` in the model's and in the init's convention.
std::pair<Run, Run> track_both(const test::ScratchDir& dir, const PoseRecord& init,
                               const std::vector<PoseRecord>& truth) {
  const StartingPoint start = starting_point(resolve_model("body"), init);
  const auto frames = open_frames(dir.file("frames"));
  TrackOptions options;
  const JointConvention convention =
      joint_convention_from_init(start.model, *frames, start.pose, options, start.joints);
  std::printf("%s\n", describe(start.model, convention).c_str());
  std::vector<PoseRecord> model_records, init_records;
  track(start.model, *frames, start.pose, options, [&](const FrameResult& r) {
    model_records.push_back(make_record(start.model, r, long(r.index)));
    init_records.push_back(make_record(start.model, r, long(r.index), convention));
  });
  auto score = [&](const std::vector<PoseRecord>& estimate) {
    const EvalReport e = evaluate(truth, estimate, EvalOptions{});
    return Run{e.per_joint.at("pelvis").mean, e.per_joint.at("thorax").mean, e.joint_error.mean};
  };
  return {score(model_records), score(init_records)};
}

TEST(JointConvention, AKnownConstantOffsetOfTheTruthIsRecoveredOnACarvedWalk) {
  test::ScratchDir dir("kcgmm_joint_convention");
  test::make_carved_clip(dir, 12);
  const std::vector<PoseRecord> truth = read_poses(dir.file("capture/truth.jsonl"));
  PoseRecord init = read_pose_file(dir.file("capture/init.json"));
  init.segments.clear();  // joints only, as a user's init
  // Another lab's pelvis 8 cm forward and down of ours, its thorax 6 cm back.
  const Vec3 pelvis_offset(0.0, 0.05, -0.06), thorax_offset(0.01, -0.06, 0.0);
  const std::vector<PoseRecord> moved_truth = shifted(truth, pelvis_offset, thorax_offset);
  PoseRecord moved_init = init;
  moved_init.joints = shifted({init}, pelvis_offset, thorax_offset)[0].joints;

  const auto [plain_model, plain_init] = track_both(dir, init, truth);
  const auto [moved_model, moved_init_run] = track_both(dir, moved_init, moved_truth);
  std::printf(
      "pelvis / thorax / all mean error (cm): unshifted, model %.2f / %.2f / %.2f, init %.2f / %.2f / %.2f; "
      "shifted, model %.2f / %.2f / %.2f, init %.2f / %.2f / %.2f\n",
      100 * plain_model.pelvis, 100 * plain_model.thorax, 100 * plain_model.mean, 100 * plain_init.pelvis,
      100 * plain_init.thorax, 100 * plain_init.mean, 100 * moved_model.pelvis, 100 * moved_model.thorax,
      100 * moved_model.mean, 100 * moved_init_run.pelvis, 100 * moved_init_run.thorax, 100 * moved_init_run.mean);
  // In the model's convention the shifted joints are off by about the offset.
  EXPECT_GT(moved_model.pelvis, plain_model.pelvis + 0.04);
  EXPECT_GT(moved_model.thorax, plain_model.thorax + 0.03);
  // In the init's convention the offset is recovered: within 1 cm of the
  // unshifted run's error on those joints.
  EXPECT_LT(moved_init_run.pelvis, plain_init.pelvis + 0.01);
  EXPECT_LT(moved_init_run.thorax, plain_init.thorax + 0.01);
  EXPECT_LT(moved_init_run.pelvis, 0.03);
  EXPECT_LT(moved_init_run.thorax, 0.03);
}

// An init of joints on several frames (JointConvention from later frames): the
// offsets' components are the median over them, so one misplaced annotation
// on the init's own frame is outvoted, and a frame labelled left for right is
// left out.
TEST(JointConvention, MeasuredOnSeveralFramesAMisplacedInitJointIsOutvoted) {
  test::ScratchDir dir("kcgmm_joint_convention_frames");
  test::make_carved_clip(dir, 12);
  const Vec3 pelvis_offset(0.0, 0.05, -0.06), thorax_offset(0.01, -0.06, 0.0);
  const std::vector<PoseRecord> truth =
      shifted(read_poses(dir.file("capture/truth.jsonl")), pelvis_offset, thorax_offset);
  ASSERT_GE(truth.size(), 12u);
  PoseRecord init = truth[0];
  init.segments.clear();
  init.joints.at("pelvis") += Vec3(0.04, 0.0, 0.0);  // a misplaced click on the init's frame
  std::map<std::size_t, std::map<std::string, Vec3>> later;
  for (std::size_t k = 1; k < 10; ++k) later[k] = truth[k].joints;
  for (const auto& [name, p] : truth[10].joints) later[10][swap_side(name)] = p;  // left for right

  const StartingPoint start = starting_point(resolve_model("body"), init);
  const auto frames = open_frames(dir.file("frames"));
  const TrackOptions options;
  const JointConvention one = joint_convention_from_init(start.model, *frames, start.pose, options, start.joints);
  const JointConvention many =
      joint_convention_from_init(start.model, *frames, start.pose, options, start.joints, {}, later);
  EXPECT_EQ(one.frames, 1u);
  EXPECT_EQ(many.frames, 10u);
  EXPECT_EQ(many.frames_left_out, 1u);
  EXPECT_NE(describe(start.model, many).find("measured on 10 frames"), std::string::npos)
      << describe(start.model, many);
  EXPECT_NE(describe(start.model, many).find("1 left out"), std::string::npos) << describe(start.model, many);

  std::vector<PoseRecord> with_one, with_many;
  track(start.model, *frames, start.pose, options, [&](const FrameResult& r) {
    with_one.push_back(make_record(start.model, r, long(r.index), one));
    with_many.push_back(make_record(start.model, r, long(r.index), many));
  });
  const double pelvis_one = evaluate(truth, with_one, EvalOptions{}).per_joint.at("pelvis").mean;
  const double pelvis_many = evaluate(truth, with_many, EvalOptions{}).per_joint.at("pelvis").mean;
  std::printf("pelvis mean error (cm): convention from the init's frame %.2f, from 10 frames %.2f\n", 100 * pelvis_one,
              100 * pelvis_many);
  EXPECT_GT(pelvis_one, 0.03);  // the misplaced click, carried into every record
  EXPECT_LT(pelvis_many, pelvis_one - 0.02);
  EXPECT_LT(pelvis_many, 0.02);
}

}  // namespace
