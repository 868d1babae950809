#include "fit/em_workspace.hpp"
#include "fit/e_step.hpp"
#include "fit/fit_testing.hpp"
#include "fit/m_steps.hpp"
#include "model/testing.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>

#include <gtest/gtest.h>

using namespace kcgmm;

namespace {

void expect_same_pose(const Pose& a, const Pose& b, const std::string& where) {
  ASSERT_EQ(a.components.size(), b.components.size());
  for (std::size_t i = 0; i < a.components.size(); ++i) {
    EXPECT_EQ(a.components[i].mu, b.components[i].mu) << where << " segment " << i;
    EXPECT_EQ(a.components[i].R, b.components[i].R) << where << " segment " << i;
    EXPECT_EQ(a.components[i].pi, b.components[i].pi) << where << " segment " << i;
  }
}

// Frames of a hand closing a little more each frame.
std::vector<PointSet> closing_hand(const Model& m, int frames) {
  std::vector<PointSet> out;
  for (int t = 0; t < frames; ++t) {
    JointAngles q = zero_angles(m);
    for (auto& angles : q.angles) angles[0] = 0.08 * (t + 1);
    out.push_back(test_models::sample_pose(m, forward_kinematics(m, q), 60, 10 + t));
  }
  return out;
}

}  // namespace

// The workspace holds structure and scratch only: one kept across the frames
// of a track (and across both M-steps) gives every frame exactly the pose,
// objective and iteration count of fits that each build their own.
TEST(EmWorkspace, KeptAcrossFramesAndMStepsGivesFreshFitsResultsBitForBit) {
  const Model m = load_model("models/hand.yaml");
  const std::vector<PointSet> frames = closing_hand(m, 4);
  EmWorkspace kept(m);
  Pose fresh_pose = rest_pose(m), kept_pose = fresh_pose;
  for (std::size_t t = 0; t < frames.size(); ++t) {
    EmOptions options;
    options.threads = 1;
    options.max_iterations = 15;
    options.m_step = t % 2 == 0 ? MStep::gauss_newton : MStep::paper;  // both parts of the workspace, interleaved
    const EmReport fresh = fit(m, frames[t], fresh_pose, options);
    const EmReport reused = fit(m, frames[t], kept_pose, options, kept);
    const std::string where = "frame " + std::to_string(t);
    expect_same_pose(fresh_pose, kept_pose, where);
    EXPECT_EQ(fresh.objective, reused.objective) << where;
    EXPECT_EQ(fresh.iterations, reused.iterations) << where;
    EXPECT_EQ(fresh.objective_history, reused.objective_history) << where;
  }
}

// Eq. 16 with the pattern and symbolic factorisation kept, also when the
// pattern changes in between (w = 0 drops the joints' blocks).
TEST(EmWorkspace, KeptMeanSystemSolvesAsAFreshOneAcrossPatternChanges) {
  const Model m = test_models::chain_model();
  const PointSet points = test_models::sample_pose(m, rest_pose(m), 200, 3);
  const Pose start = rest_pose(m);
  const SufficientStatistics stats = e_step(m, points, start, 1);
  MeanSystem kept;
  for (const double w : {1.0, 1.0, 0.0, 0.5}) {
    Pose fresh = start, reused = start;
    solve_means(m, stats, fresh, w);
    solve_means(m, stats, reused, w, kept);
    expect_same_pose(fresh, reused, "w " + std::to_string(w));
    EXPECT_EQ(kept.coupled, w > 0);
  }
}

TEST(EmWorkspace, AWorkspaceOfAnotherModelIsRefused) {
  const Model chain = test_models::chain_model();
  const Model hand = load_model("models/hand.yaml");
  EmWorkspace workspace(chain);
  Pose pose = rest_pose(hand);
  const PointSet points = test_models::sample_pose(hand, pose, 10, 1);
  EXPECT_THROW(fit(hand, points, pose, {}, workspace), OptionError);
  Model stale = chain;
  stale.joints[2].head = 0;  // its stored tree no longer matches
  EXPECT_THROW(EmWorkspace{stale}, OptionError);
}
