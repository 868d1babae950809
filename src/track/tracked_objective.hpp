// Private to src/track: a start judged by the frames after it — the recovery's
// look-ahead, the automatic initialisation's choice by the motion, the hull
// search for a rejected init.
#pragma once

#include <kcgmm/core/fit.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/points.hpp>

#include <vector>

namespace kcgmm::detail {

// `start` tracked over `frames`, each frame fitted from the last one's fit
// (no motion prediction: measured, starting each look-ahead frame moved on at
// constant velocity changed the limb search's choices on the colour-image walk
// for the worse, docs/measurements.md "Tried and not kept"), and the summed EM objective of
// those fits.
double tracked_objective(const Model& model, const std::vector<PointSet>& frames, Pose start, const EmOptions& options);

}  // namespace kcgmm::detail
