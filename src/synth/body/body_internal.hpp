// Private pieces of the body capture synthesis shared by src/synth/body/*.cpp.
#pragma once

#include <kcgmm/synth/body.hpp>

#include <string>
#include <vector>

namespace kcgmm::body_detail {

// A coloured triangle mesh: what the renderer draws.
struct ColoredMesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
  std::vector<Vec3> colors;  // per vertex, RGB in [0, 1]
};

// The solid of every segment of `model` placed by `pose`, as triangles facing
// outward (cylinders: `slices` around, with caps; ellipsoids: slices × slices/2;
// boxes: 12 triangles), coloured by segment.
ColoredMesh tessellate_model(const Model& model, const Pose& pose, int slices = 32);

// Clothing colour of each MakeHuman bone (shirt, trousers, skin, shoes), by the
// first of its ancestors with a known region.
std::vector<Vec3> makehuman_bone_colors(const MakeHumanBody& body);

// Per-vertex unit normals (area-weighted face normals).
std::vector<Vec3> vertex_normals(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles);

// Lambert shading of per-vertex base colours.
std::vector<Vec3> shade_vertices(const std::vector<Vec3>& normals, const std::vector<Vec3>& base,
                                 const SceneOptions& scene);

// The 15 HumanEva joint names, in the order truth lines list them.
const std::vector<std::string>& humaneva_names();

}  // namespace kcgmm::body_detail
