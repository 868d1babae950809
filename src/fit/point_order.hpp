// Points reordered along a Z-order (Morton) curve, so that consecutive points
// are spatial neighbours: the E-step's blocks of 256 then cover small boxes and
// skip the components far from them (e_step.cpp). A voxel file lists its
// points by columns, which cross the whole body; any order gives the same
// statistics up to float rounding.
#pragma once

#include <kcgmm/core/points.hpp>

namespace kcgmm {

// Reorders `points` in place along the Z-order curve of cells of the voxel
// size (or of 1/1024 of the largest extent when that is coarser or there is
// no grid). The set of points is unchanged.
void order_by_locality(PointSet& points);

}  // namespace kcgmm
