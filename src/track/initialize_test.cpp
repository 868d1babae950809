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
