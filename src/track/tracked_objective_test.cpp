// tracked_objective (tracked_objective.hpp): each frame fitted from the last
// one's fit, the first from the start; the objectives summed.
#include "track/tracked_objective.hpp"

#include <kcgmm/core/model_file.hpp>
#include <kcgmm/synth/hand.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace kcgmm;

TEST(TrackedObjective, SumsTheFitsOfEachFrameFromTheLastOnesFit) {
  const Model hand = resolve_model("hand");
  const std::vector<JointAngles> wave = wave_motion(hand, 60);
  std::vector<PointSet> frames;
  for (int k = 1; k <= 4; ++k)
    frames.push_back(voxelize(hand, forward_kinematics(hand, wave[8 * k]), 0.005).to_points());
  const Pose start = forward_kinematics(hand, wave[0]);
  EmOptions em;
  const double total = detail::tracked_objective(hand, frames, start, em);
  double expected = 0;
  Pose p = start;
  for (const PointSet& f : frames) expected += fit(hand, f, p, em).objective;
  EXPECT_EQ(total, expected);
  // Each frame from the start itself instead (not tracked): another, lower sum.
  double untracked = 0;
  for (const PointSet& f : frames) {
    Pose q = start;
    untracked += fit(hand, f, q, em).objective;
  }
  EXPECT_TRUE(std::isfinite(total));
  EXPECT_GT(total, untracked);
  EXPECT_EQ(detail::tracked_objective(hand, {}, start, em), 0.0);
}
