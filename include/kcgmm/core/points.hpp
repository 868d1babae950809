// One frame of volumetric data: the centres of the occupied voxels (or any 3-D
// points), stored as structure-of-arrays in single precision (metres).
//
// Coordinates are float: 24 bits of mantissa resolve 0.1 µm at 1 m, far below any
// voxel; every sum over points is accumulated in double (fit/).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace kcgmm {

struct PointSet {
  std::vector<float> x, y, z;
  double voxel_size = 0.0;  // edge length of the voxels (m), 0 when not a grid
  std::string source;       // the file it came from, for messages

  std::size_t size() const { return x.size(); }
  bool empty() const { return x.empty(); }
  void reserve(std::size_t n) {
    x.reserve(n);
    y.reserve(n);
    z.reserve(n);
  }
  void push_back(float px, float py, float pz) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
  }
};

// Throws InputError(source, ...) when any coordinate is NaN or infinite.
void check_finite(const PointSet& points);

}  // namespace kcgmm
