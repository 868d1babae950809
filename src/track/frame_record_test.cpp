// make_record of a tracked frame (track.hpp): every diagnostic reaches the
// poses file and reads back.
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>

#include <gtest/gtest.h>

#include "model/testing.hpp"

namespace kcgmm {
namespace {

TEST(FrameRecord, HoldsTheDiagnosticsOfATrackedFrameAndReadsBack) {
  const Model model = test_models::chain_model();
  Pose pose = rest_pose(model);
  pose.components[1].mu += Vec3(0.01, -0.02, 0.005);
  FrameResult result;
  result.pose = pose;
  result.name = "f/7.binvox";
  result.num_points = 999;
  result.report.iterations = 11;
  result.report.converged = true;
  result.report.objective = -5.5;
  result.report.seconds = 0.25;
  result.report.warnings = {"w"};
  result.report.residuals = {{1e-3, 0}, {2e-3, 0.1}, {3e-3, 0.2}};
  result.quality.explained = 0.75;
  result.quality.support.assign(model.segments.size(), SegmentSupport{5, 10});
  const PoseRecord d = parse_pose_json(to_json_line(make_record(model, result, 7)));
  EXPECT_EQ(d.iterations, 11);
  EXPECT_EQ(d.converged, true);
  EXPECT_EQ(d.objective, -5.5);
  EXPECT_EQ(d.seconds, 0.25);
  EXPECT_EQ(d.points, 999);
  EXPECT_EQ(d.source, "f/7.binvox");
  EXPECT_EQ(d.warnings, std::vector<std::string>{"w"});
  EXPECT_FALSE(d.empty);
  EXPECT_EQ(d.residuals.at("j1").position, 2e-3);
  EXPECT_EQ(d.residuals.at("j2").axis, 0.2);
  // The frame's quality, by segment name; no outlier fields when it was off.
  ASSERT_TRUE(d.quality.has_value());
  EXPECT_FALSE(d.quality->outlier_share.has_value());
  EXPECT_EQ(d.quality->support.size(), model.segments.size());
  EXPECT_EQ(d.quality->support.at(model.segments[1].name).expected, 10);
  EXPECT_EQ(d.quality->explained, 0.75);
  EXPECT_FALSE(d.quality->lost);
  EXPECT_EQ(d.segments.at(model.segments[1].name).center, pose.components[1].mu);  // the pose itself
}

}  // namespace
}  // namespace kcgmm
