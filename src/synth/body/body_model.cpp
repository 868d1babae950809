// The body model posed from HumanEva joints and tessellated for rendering;
// colours and shading shared with the MakeHuman body.
#include "body_internal.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace kcgmm {

namespace body_detail {

namespace {

const Vec3 kShirt(0.72, 0.13, 0.13);
const Vec3 kTrousers(0.14, 0.2, 0.58);
const Vec3 kSkin(0.86, 0.62, 0.47);
const Vec3 kShoes(0.11, 0.09, 0.09);

Vec3 segment_color(const std::string& name) {
  if (name.find("torso") != std::string::npos || name.find("upper_arm") != std::string::npos) return kShirt;
  if (name.find("thigh") != std::string::npos || name.find("shin") != std::string::npos) return kTrousers;
  if (name.find("foot") != std::string::npos) return kShoes;
  return kSkin;
}

}  // namespace

const std::vector<std::string>& humaneva_names() {
  static const std::vector<std::string> names = {"pelvis",      "thorax",     "head",           "left_shoulder",
                                                 "left_elbow",  "left_wrist", "right_shoulder", "right_elbow",
                                                 "right_wrist", "left_hip",   "left_knee",      "left_ankle",
                                                 "right_hip",   "right_knee", "right_ankle"};
  return names;
}

std::vector<Vec3> makehuman_bone_colors(const MakeHumanBody& body) {
  auto region = [](const std::string& n) -> const Vec3* {
    auto starts = [&](const char* p) { return n.rfind(p, 0) == 0; };
    if (n == "root" || n == "spine05" || starts("pelvis.") || starts("upperleg") || starts("lowerleg"))
      return &kTrousers;
    if (starts("spine") || starts("clavicle") || starts("shoulder01") || starts("upperarm") || starts("breast"))
      return &kShirt;
    if (starts("neck") || n == "head" || starts("lowerarm") || starts("wrist")) return &kSkin;
    if (starts("foot")) return &kShoes;
    return nullptr;
  };
  std::vector<Vec3> out(body.bones.size(), kSkin);
  for (std::size_t b = 0; b < body.bones.size(); ++b) {
    for (int a = static_cast<int>(b); a >= 0; a = body.bones[a].parent)
      if (const Vec3* c = region(body.bones[a].name)) {
        out[b] = *c;
        break;
      }
  }
  return out;
}

std::vector<Vec3> vertex_normals(const std::vector<Vec3>& vertices, const std::vector<Triangle>& triangles) {
  std::vector<Vec3> n(vertices.size(), Vec3::Zero());
  for (const Triangle& t : triangles) {
    const Vec3 face = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    for (int k : t) n[k] += face;
  }
  for (Vec3& v : n) {
    const double len = v.norm();
    v = len > 0 ? Vec3(v / len) : Vec3::UnitZ();
  }
  return n;
}

std::vector<Vec3> shade_vertices(const std::vector<Vec3>& normals, const std::vector<Vec3>& base,
                                 const SceneOptions& scene) {
  const Vec3 l = scene.light.normalized();
  std::vector<Vec3> out(normals.size());
  for (std::size_t v = 0; v < normals.size(); ++v)
    out[v] = base[v] * (scene.ambient + (1 - scene.ambient) * std::max(0.0, normals[v].dot(l)));
  return out;
}

ColoredMesh tessellate_model(const Model& model, const Pose& pose, int slices) {
  slices = std::max(slices, 8);
  ColoredMesh mesh;
  const double pi = std::numbers::pi;
  for (int s = 0; s < model.num_segments(); ++s) {
    const Shape& shape = model.segments[s].shape;
    const Vec3& mu = pose.components[s].mu;
    const Mat3& R = pose.components[s].R;
    const Vec3 color = segment_color(model.segments[s].name);
    const int base = static_cast<int>(mesh.vertices.size());
    std::vector<Vec3> local;
    std::vector<Triangle> tris;
    const Vec3& h = shape.half_extents;
    if (shape.type == ShapeType::cylinder) {
      const int a = shape.axis, b = (a + 1) % 3, c = (a + 2) % 3;
      for (int end = 0; end < 2; ++end)
        for (int i = 0; i < slices; ++i) {
          const double t = 2 * pi * i / slices;
          Vec3 p = Vec3::Zero();
          p[a] = end == 0 ? -h[a] : h[a];
          p[b] = h[b] * std::cos(t);
          p[c] = h[c] * std::sin(t);
          local.push_back(p);
        }
      Vec3 bottom = Vec3::Zero(), top = Vec3::Zero();
      bottom[a] = -h[a];
      top[a] = h[a];
      local.push_back(bottom);
      local.push_back(top);
      for (int i = 0; i < slices; ++i) {
        const int j = (i + 1) % slices;
        tris.push_back({i, j, slices + j});
        tris.push_back({i, slices + j, slices + i});
        tris.push_back({2 * slices, j, i});
        tris.push_back({2 * slices + 1, slices + i, slices + j});
      }
    } else if (shape.type == ShapeType::ellipsoid) {
      const int stacks = std::max(4, slices / 2);
      local.push_back(Vec3(0, 0, -h.z()));
      for (int k = 1; k < stacks; ++k) {
        const double phi = pi * k / stacks - pi / 2;
        for (int i = 0; i < slices; ++i) {
          const double t = 2 * pi * i / slices;
          local.push_back(
              Vec3(h.x() * std::cos(phi) * std::cos(t), h.y() * std::cos(phi) * std::sin(t), h.z() * std::sin(phi)));
        }
      }
      local.push_back(Vec3(0, 0, h.z()));
      const int top = static_cast<int>(local.size()) - 1;
      auto ring = [&](int k, int i) { return 1 + (k - 1) * slices + (i % slices); };
      for (int i = 0; i < slices; ++i) {
        tris.push_back({0, ring(1, i + 1), ring(1, i)});
        tris.push_back({top, ring(stacks - 1, i), ring(stacks - 1, i + 1)});
        for (int k = 1; k + 1 < stacks; ++k) {
          tris.push_back({ring(k, i), ring(k, i + 1), ring(k + 1, i + 1)});
          tris.push_back({ring(k, i), ring(k + 1, i + 1), ring(k + 1, i)});
        }
      }
    } else {
      for (int k = 0; k < 8; ++k)
        local.push_back(Vec3(k & 1 ? h.x() : -h.x(), k & 2 ? h.y() : -h.y(), k & 4 ? h.z() : -h.z()));
      const int faces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
      for (const auto& f : faces) {
        tris.push_back({f[0], f[1], f[2]});
        tris.push_back({f[0], f[2], f[3]});
      }
    }
    // Outward: the shapes are convex around their centre.
    for (Triangle& t : tris) {
      const Vec3 n = (local[t[1]] - local[t[0]]).cross(local[t[2]] - local[t[0]]);
      if (n.dot(local[t[0]] + local[t[1]] + local[t[2]]) < 0) std::swap(t[1], t[2]);
      mesh.triangles.push_back({base + t[0], base + t[1], base + t[2]});
    }
    for (const Vec3& p : local) {
      mesh.vertices.push_back(mu + R * p);
      mesh.colors.push_back(color);
    }
  }
  return mesh;
}

}  // namespace body_detail

namespace {

// Smooth 0 → 1 between a and b.
double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

Vec3 perpendicular_unit(const Vec3& v, const Vec3& axis, const Vec3& fallback) {
  Vec3 p = v - v.dot(axis) * axis;
  if (p.norm() < 1e-9) p = fallback - fallback.dot(axis) * axis;
  if (p.norm() < 1e-9) p = axis.unitOrthogonal();
  return p.normalized();
}

Mat3 frame_xz(const Vec3& x, const Vec3& z) {
  Mat3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

}  // namespace

Pose pose_model_from_joints(const Model& model, const std::map<std::string, Vec3>& joints) {
  const std::string where = "model '" + model.name + "'";
  auto joint = [&](const std::string& name) {
    const auto it = joints.find(name);
    if (it == joints.end()) throw InputError(where, "pose_model_from_joints: joint '" + name + "' missing");
    return it->second;
  };
  auto segment = [&](const std::string& name) {
    const int s = model.segment_index(name);
    if (s < 0) throw InputError(where, "pose_model_from_joints needs segment '" + name + "' (models/body.yaml)");
    return s;
  };
  const int torso = segment("torso");
  // Each segment's +z axis: from its distal joint towards its proximal one
  // (the torso: pelvis → thorax), as in models/body.yaml's rest pose.
  struct Axis {
    const char* segment;
    const char* from;
    const char* to;
  };
  const Axis axes[] = {{"torso", "pelvis", "thorax"},
                       {"head", "thorax", "head"},
                       {"left_upper_arm", "left_elbow", "left_shoulder"},
                       {"left_lower_arm", "left_wrist", "left_elbow"},
                       {"right_upper_arm", "right_elbow", "right_shoulder"},
                       {"right_lower_arm", "right_wrist", "right_elbow"},
                       {"left_thigh", "left_knee", "left_hip"},
                       {"left_shin", "left_ankle", "left_knee"},
                       {"right_thigh", "right_knee", "right_hip"},
                       {"right_shin", "right_ankle", "right_knee"}};
  std::vector<Vec3> z(model.num_segments(), Vec3::UnitZ());
  std::vector<bool> known(model.num_segments(), false);
  for (const Axis& a : axes) {
    const int s = segment(a.segment);
    const Vec3 d = joint(a.to) - joint(a.from);
    known[s] = true;
    z[s] = d.norm() > 1e-9 ? Vec3(d.normalized()) : Vec3::UnitZ();
  }
  std::vector<Mat3> R(model.num_segments(), Mat3::Identity());
  const Vec3 across = (joint("left_hip") - joint("right_hip")) + (joint("left_shoulder") - joint("right_shoulder"));
  const Vec3 x_torso = perpendicular_unit(across, z[torso], Vec3::UnitX());
  R[torso] = frame_xz(x_torso, z[torso]);
  std::vector<bool> done(model.num_segments(), false);
  done[torso] = true;
  // Revolute joints: the hinge axis follows the plane of the bend.
  for (const Joint& j : model.joints) {
    if (j.type != JointType::revolute) continue;
    if (std::abs(std::abs(j.q_head.x()) - 1) > 1e-9 || (j.q_head - j.q_tail).norm() > 1e-9)
      throw InputError(
          where, "pose_model_from_joints supports revolute joints about the segments' x axis only ('" + j.name + "')");
    const Vec3& zh = z[j.head];
    const Vec3& zt = z[j.tail];
    const Vec3 x_ref = perpendicular_unit(x_torso, zh, Vec3::UnitX());
    const Vec3 a = zh.cross(zt);
    const double sin_bend = a.norm();
    Vec3 x = x_ref;
    if (sin_bend > 1e-9) {
      // Positive flexion about q = ±x: the world hinge R q is along zh × zt.
      Vec3 x_bend = a / sin_bend * j.q_head.x();
      if (x_bend.dot(x_ref) < 0) x_bend = -x_bend;  // hyperextension: a negative angle
      const double w =
          smoothstep(std::sin(10 * std::numbers::pi / 180), std::sin(25 * std::numbers::pi / 180), sin_bend);
      x = perpendicular_unit(w * x_bend + (1 - w) * x_ref, zh, x_ref);
    }
    R[j.head] = frame_xz(x, zh);
    const Vec3 zt_in_plane = perpendicular_unit(zt, x, zh);
    R[j.tail] = frame_xz(x, zt_in_plane);
    done[j.head] = done[j.tail] = true;
  }
  for (int s = 0; s < model.num_segments(); ++s) {
    if (done[s]) continue;
    if (!known[s]) z[s] = z[torso];
    R[s] = frame_xz(perpendicular_unit(x_torso, z[s], Vec3::UnitX()), z[s]);
  }
  // Place the torso by the pelvis site, the rest by the joints (c_s = 0).
  const Site* pelvis = nullptr;
  for (const Site& site : model.sites)
    if (site.name == "pelvis") pelvis = &site;
  if (!pelvis || pelvis->segment != torso)
    throw InputError(where, "pose_model_from_joints needs a 'pelvis' site on the torso");
  Pose pose;
  pose.components.resize(model.num_segments());
  for (int s = 0; s < model.num_segments(); ++s) pose.components[s].R = R[s];
  pose.components[torso].mu = joint("pelvis") - R[torso] * pelvis->offset;
  for (int k : model.tree().joint_order) {
    const Joint& j = model.joints[k];
    pose.components[j.tail].mu = pose.components[j.head].mu + R[j.head] * j.a_head - R[j.tail] * j.a_tail;
  }
  double volume = 0;
  for (const Segment& s : model.segments) volume += s.shape.volume();
  for (int s = 0; s < model.num_segments(); ++s) pose.components[s].pi = model.segments[s].shape.volume() / volume;
  return pose;
}

}  // namespace kcgmm
