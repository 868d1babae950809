#include "model/testing.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/initialize.hpp>
#include <kcgmm/core/model_file.hpp>

#include <gtest/gtest.h>

using namespace kcgmm;

TEST(Initialize, RecoversABodyPoseFromItsJointPositions) {
  const Model body = resolve_model("body");
  JointAngles q = zero_angles(body);
  q.root_rotation = euler::to_matrix(Vec3(0.05, -0.1, 2.0));  // turned around, slightly leaning
  q.root_center = Vec3(1.5, -0.7, 1.0);
  for (std::size_t j = 0; j < q.angles.size(); ++j)
    for (std::size_t d = 0; d < q.angles[j].size(); ++d) q.angles[j][d] = 0.3 * std::sin(1.0 + j + 2.0 * d);
  const Pose truth = forward_kinematics(body, q);
  std::map<std::string, Vec3> joints;
  for (const auto& [name, p] : named_points(body, truth)) joints[name] = p;
  PointFitReport report;
  const Pose fitted = pose_from_points(body, joints, &report);
  EXPECT_LT(report.rms_error, 1e-6);
  for (const auto& [name, p] : named_points(body, fitted)) EXPECT_LT((p - joints.at(name)).norm(), 1e-5) << name;
}

TEST(Initialize, NeedsThreeMatchingNames) {
  const Model m = test_models::chain_model();
  EXPECT_THROW(pose_from_points(m, {{"tip", Vec3::Zero()}, {"nose", Vec3::Ones()}}), OptionError);
}

namespace {

// The body's joints at a walking pose, turned and moved across the room.
std::map<std::string, Vec3> walking_joints(const Model& body) {
  JointAngles q = zero_angles(body);
  q.root_rotation = euler::to_matrix(Vec3(0.0, 0.0, 2.3));
  q.root_center = Vec3(-1.2, 0.8, 1.0);
  q.angles[body.joint_index("left_shoulder")] = {0.4, 0.1, 0.0};
  q.angles[body.joint_index("right_shoulder")] = {-0.5, -0.1, 0.0};
  q.angles[body.joint_index("left_elbow")] = {0.6};
  q.angles[body.joint_index("left_hip")] = {-0.4, 0.0, 0.0};
  q.angles[body.joint_index("right_hip")] = {0.3, 0.0, 0.0};
  q.angles[body.joint_index("right_knee")] = {0.5};
  std::map<std::string, Vec3> joints;
  for (const auto& [name, p] : named_points(body, forward_kinematics(body, q))) joints[name] = p;
  return joints;
}

std::map<std::string, Vec3> renamed(std::map<std::string, Vec3> joints, const std::vector<std::string>& limb) {
  std::map<std::string, Vec3> out;
  for (const auto& [name, p] : joints) {
    const bool in = std::any_of(limb.begin(), limb.end(), [&](const std::string& part) {
      return name == "left_" + part || name == "right_" + part;
    });
    out[in ? swap_side(name) : name] = p;
  }
  return out;
}

}  // namespace

TEST(ExchangedSides, AnInitWhoseArmsAreLabelledTheOtherWayRoundIsTakenExchanged) {
  const Model body = resolve_model("body");
  const std::map<std::string, Vec3> truth = walking_joints(body);
  std::map<std::string, Vec3> joints = renamed(truth, {"shoulder", "elbow", "wrist", "hand_tip"});
  const std::vector<ExchangedSides> found = exchanged_sides(body, joints);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].pair, "shoulder");
  EXPECT_GT(found[0].rms_given, 0.05);
  EXPECT_LT(found[0].rms_exchanged, 0.01);
  EXPECT_EQ(joints, truth);  // renamed back
  // Through starting_point: the pose sits on the truth's joints; --init-as-given keeps the labels.
  PoseRecord init;
  init.joints = renamed(truth, {"shoulder", "elbow", "wrist", "hand_tip"});
  const StartingPoint start = starting_point(body, init);
  ASSERT_EQ(start.exchanged.size(), 1u);
  EXPECT_EQ(start.joints, truth);
  for (const auto& [name, p] : named_points(start.model, start.pose)) {
    if (truth.count(name)) {
      EXPECT_LT((p - truth.at(name)).norm(), 0.01) << name;
    }
  }
  const StartingPoint as_given = starting_point(body, init, "", true, false);
  EXPECT_TRUE(as_given.exchanged.empty());
  EXPECT_EQ(as_given.joints, init.joints);
}

TEST(ExchangedSides, LegsLabelledTheOtherWayRoundAreFoundAsWell) {
  const Model body = resolve_model("body");
  const std::map<std::string, Vec3> truth = walking_joints(body);
  std::map<std::string, Vec3> joints = renamed(truth, {"hip", "knee", "ankle", "toe"});
  const std::vector<ExchangedSides> found = exchanged_sides(body, joints);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].pair, "hip");
  EXPECT_EQ(joints, truth);
}

TEST(ExchangedSides, RightLabelsAndAWholeBodyMirroredAreLeftAsGiven) {
  const Model body = resolve_model("body");
  std::map<std::string, Vec3> joints = walking_joints(body);
  const std::map<std::string, Vec3> truth = joints;
  EXPECT_TRUE(exchanged_sides(body, joints).empty());
  EXPECT_EQ(joints, truth);
  // Every limb exchanged: the body turned round fits as well; that is the
  // recovery's to settle (a look-alike), not a labelling slip.
  std::map<std::string, Vec3> mirrored;
  for (const auto& [name, p] : truth) mirrored[swap_side(name)] = p;
  const std::map<std::string, Vec3> given = mirrored;
  EXPECT_TRUE(exchanged_sides(body, mirrored).empty());
  EXPECT_EQ(mirrored, given);
}
