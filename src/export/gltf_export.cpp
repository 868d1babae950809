// glTF export: the fitted ellipsoids and the skeleton as nodes, animated over
// the records (layout in export.hpp). Written with tinygltf (Debian's shared
// libtinygltf).
#include "export/export_internal.hpp"
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace kcgmm {

namespace {

constexpr double kPi = 3.14159265358979323846;

// One buffer grown view by view; every view starts 4-byte aligned.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model& m) : m_(m) { m_.buffers.emplace_back(); }

  int add_view(const void* bytes, std::size_t size, int target) {
    auto& data = m_.buffers[0].data;
    while (data.size() % 4) data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = size;
    view.target = target;
    const auto* b = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), b, b + size);
    m_.bufferViews.push_back(view);
    return static_cast<int>(m_.bufferViews.size()) - 1;
  }

  // A FLOAT accessor of `components` per element (1 SCALAR, 3 VEC3, 4 VEC4,
  // 16 MAT4) with its own view; min/max written except for MAT4 (required for
  // POSITION and animation inputs, harmless elsewhere).
  int add_floats(const std::vector<float>& values, int components, int target = 0) {
    const int view = add_view(values.data(), values.size() * sizeof(float), target);
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = values.size() / components;
    a.type = components == 1   ? TINYGLTF_TYPE_SCALAR
             : components == 3 ? TINYGLTF_TYPE_VEC3
             : components == 4 ? TINYGLTF_TYPE_VEC4
                               : TINYGLTF_TYPE_MAT4;
    if (components == 16) {  // inverse bind matrices: no bounds
      m_.accessors.push_back(a);
      return static_cast<int>(m_.accessors.size()) - 1;
    }
    a.minValues.assign(components, std::numeric_limits<double>::infinity());
    a.maxValues.assign(components, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < values.size(); ++i) {
      const int c = static_cast<int>(i % components);
      a.minValues[c] = std::min<double>(a.minValues[c], values[i]);
      a.maxValues[c] = std::max<double>(a.maxValues[c], values[i]);
    }
    m_.accessors.push_back(a);
    return static_cast<int>(m_.accessors.size()) - 1;
  }

  int add_indices(const std::vector<std::uint32_t>& indices) {
    const int view =
        add_view(indices.data(), indices.size() * sizeof(std::uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.count = indices.size();
    a.type = TINYGLTF_TYPE_SCALAR;
    m_.accessors.push_back(a);
    return static_cast<int>(m_.accessors.size()) - 1;
  }

 private:
  tinygltf::Model& m_;
};

struct SphereMesh {
  std::vector<float> positions;  // unit sphere; also its normals
  std::vector<std::uint32_t> indices;
};

// A UV sphere of radius 1 (seam vertices duplicated).
SphereMesh unit_sphere(int rings = 16, int sectors = 32) {
  SphereMesh s;
  for (int i = 0; i <= rings; ++i) {
    const double theta = kPi * i / rings;
    for (int j = 0; j <= sectors; ++j) {
      const double phi = 2 * kPi * j / sectors;
      s.positions.push_back(static_cast<float>(std::sin(theta) * std::cos(phi)));
      s.positions.push_back(static_cast<float>(std::sin(theta) * std::sin(phi)));
      s.positions.push_back(static_cast<float>(std::cos(theta)));
    }
  }
  const auto at = [&](int i, int j) { return static_cast<std::uint32_t>(i * (sectors + 1) + j); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < sectors; ++j) {
      // Counter-clockwise seen from outside.
      if (i > 0) s.indices.insert(s.indices.end(), {at(i, j), at(i + 1, j), at(i, j + 1)});
      if (i < rings - 1) s.indices.insert(s.indices.end(), {at(i, j + 1), at(i + 1, j), at(i + 1, j + 1)});
    }
  return s;
}

std::vector<double> quaternion(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  return {q.x(), q.y(), q.z(), q.w()};
}

std::vector<double> vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

int add_material(tinygltf::Model& m, const std::string& name, std::vector<double> rgba, bool blend) {
  tinygltf::Material material;
  material.name = name;
  material.pbrMetallicRoughness.baseColorFactor = std::move(rgba);
  material.pbrMetallicRoughness.metallicFactor = 0;
  material.pbrMetallicRoughness.roughnessFactor = 0.8;
  if (blend) material.alphaMode = "BLEND";
  material.doubleSided = blend;
  m.materials.push_back(material);
  return static_cast<int>(m.materials.size()) - 1;
}

int add_mesh(tinygltf::Model& m, const std::string& name, int positions, int normals, int indices, int material) {
  tinygltf::Primitive p;
  p.attributes["POSITION"] = positions;
  p.attributes["NORMAL"] = normals;
  p.indices = indices;
  p.material = material;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(p);
  m.meshes.push_back(mesh);
  return static_cast<int>(m.meshes.size()) - 1;
}

int add_node(tinygltf::Model& m, tinygltf::Node node) {
  m.nodes.push_back(std::move(node));
  return static_cast<int>(m.nodes.size()) - 1;
}

// Per animated node: translations and rotations per key; quaternion signs kept
// continuous so LINEAR (slerp) takes the short way between keys.
struct Track {
  int node = -1;
  bool translation = true;
  std::vector<float> t, r;
  void add(const Vec3& x, const Mat3& R) {
    for (int k = 0; k < 3; ++k) t.push_back(static_cast<float>(x[k]));
    Eigen::Quaterniond q(R);
    q.normalize();
    const double v[4] = {q.x(), q.y(), q.z(), q.w()};
    double dot = 0;
    if (r.size() >= 4)
      for (int k = 0; k < 4; ++k) dot += v[k] * r[r.size() - 4 + k];
    const double sign = dot < 0 ? -1.0 : 1.0;
    for (int k = 0; k < 4; ++k) r.push_back(static_cast<float>(sign * v[k]));
  }
};

tinygltf::Model build_scene(const PoseSequence& sequence, const ExportOptions& options) {
  const Model& model = sequence.model;
  const std::vector<BvhExportJoint> skeleton = bvh_skeleton(model, options);
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "kcgmm export";
  BufferBuilder buffer(m);

  const SphereMesh sphere = unit_sphere();
  const int sphere_positions = buffer.add_floats(sphere.positions, 3, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int sphere_normals = buffer.add_floats(sphere.positions, 3, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int sphere_indices = buffer.add_indices(sphere.indices);
  // Joint markers: a sphere of the smallest 1σ semi-axis of any segment.
  double marker_radius = std::numeric_limits<double>::infinity();
  for (const Segment& s : model.segments) marker_radius = std::min(marker_radius, s.lambda.cwiseSqrt().minCoeff());
  std::vector<float> marker = sphere.positions;
  for (float& v : marker) v = static_cast<float>(v * marker_radius);
  const int marker_positions = buffer.add_floats(marker, 3, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int ellipsoid_mesh = add_mesh(m, "ellipsoid", sphere_positions, sphere_normals, sphere_indices,
                                      add_material(m, "segment", {0.85, 0.55, 0.35, 0.45}, true));
  const int marker_mesh = add_mesh(m, "joint_marker", marker_positions, sphere_normals, sphere_indices,
                                   add_material(m, "joint", {0.15, 0.2, 0.6, 1.0}, false));

  tinygltf::Node top;
  top.name = "kcgmm";
  if (options.y_up) top.rotation = quaternion(exporting::y_up_to_world(true).transpose());
  const int top_index = add_node(m, top);
  std::vector<Track> tracks;

  const Pose& first = sequence.poses.front();
  std::vector<int> segment_node(model.segments.size());
  for (int i = 0; i < model.num_segments(); ++i) {
    const Segment& s = model.segments[i];
    tinygltf::Node ellipsoid;
    ellipsoid.name = "ellipsoid-" + s.name;
    ellipsoid.mesh = ellipsoid_mesh;
    ellipsoid.scale = vec(options.ellipsoid_sigmas * s.lambda.cwiseSqrt());
    const int ellipsoid_index = add_node(m, ellipsoid);
    tinygltf::Node node;
    node.name = "segment-" + s.name;
    node.translation = vec(first.components[i].mu);
    node.rotation = quaternion(first.components[i].R);
    node.children = {ellipsoid_index};
    segment_node[i] = add_node(m, node);
    m.nodes[top_index].children.push_back(segment_node[i]);
    Track t;
    t.node = segment_node[i];
    for (const Pose& p : sequence.poses) t.add(p.components[i].mu, p.components[i].R);
    tracks.push_back(std::move(t));
  }

  // The skeleton: node transforms are its rest pose (every joint rotation the
  // identity: the T-pose for a humanoid body; the root at the first frame's
  // position), the animation moves it.
  const bool rig = options.bone_names != BoneNames::kcgmm;
  std::vector<int> skeleton_node(skeleton.size(), -1);
  std::vector<Vec3> rest_position(skeleton.size(), Vec3::Zero());  // below the top node
  tinygltf::Skin skin;
  skin.name = "skeleton";
  std::vector<float> inverse_bind;
  for (std::size_t k = 0; k < skeleton.size(); ++k) {
    const BvhExportJoint& b = skeleton[k];
    if (b.end_site && b.site < 0) continue;  // BVH-only far ends
    tinygltf::Node node;
    node.name = b.end_site ? "site-" + b.name : rig ? b.name : "joint-" + b.name;
    Track t;
    if (b.parent < 0) {
      rest_position[k] = exporting::bvh_root_position(b, first);
      node.translation = vec(rest_position[k]);
      for (const Pose& p : sequence.poses)
        t.add(exporting::bvh_root_position(b, p), exporting::bvh_local_rotation(skeleton, k, p));
    } else {
      const Vec3 offset = exporting::bvh_rest_offset(skeleton, k);
      rest_position[k] = rest_position[b.parent] + offset;
      node.translation = vec(offset);
      t.translation = false;
      if (!b.end_site)
        for (const Pose& p : sequence.poses) t.add(offset, exporting::bvh_local_rotation(skeleton, k, p));
    }
    node.mesh = marker_mesh;
    skeleton_node[k] = add_node(m, node);
    if (b.parent < 0) m.nodes[top_index].children.push_back(skeleton_node[k]);
    else m.nodes[skeleton_node[b.parent]].children.push_back(skeleton_node[k]);
    if (!b.end_site) {
      t.node = skeleton_node[k];
      tracks.push_back(std::move(t));
      // Inverse bind matrix: the inverse of the joint's rest transform in the
      // space of the skeleton's parent (the top node: no skinned mesh gives
      // another; Blender's importer reads it so), x ↦ x + rest_position.
      skin.joints.push_back(skeleton_node[k]);
      Eigen::Matrix4d inverse = Eigen::Matrix4d::Identity();
      inverse.topRightCorner<3, 1>() = -rest_position[k];
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) inverse_bind.push_back(static_cast<float>(inverse(r, c)));  // column-major
    }
  }
  skin.skeleton = skeleton_node[0];
  skin.inverseBindMatrices = buffer.add_floats(inverse_bind, 16);
  m.skins.push_back(skin);

  std::vector<float> times;
  for (std::size_t f = 0; f < sequence.poses.size(); ++f)
    times.push_back(static_cast<float>(static_cast<double>(f) / exporting::frame_rate_or_default(options)));
  const int input = buffer.add_floats(times, 1);
  tinygltf::Animation animation;
  animation.name = "motion";
  auto add_channel = [&](int node, const std::vector<float>& values, int components, const char* path) {
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = buffer.add_floats(values, components);
    sampler.interpolation = "LINEAR";
    animation.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
    channel.target_node = node;
    channel.target_path = path;
    animation.channels.push_back(channel);
  };
  for (const Track& t : tracks) {
    if (t.translation) add_channel(t.node, t.t, 3, "translation");
    add_channel(t.node, t.r, 4, "rotation");
  }
  m.animations.push_back(animation);

  tinygltf::Scene scene;
  scene.name = model.name;
  scene.nodes = {top_index};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  return m;
}

}  // namespace

void write_gltf(const std::string& path, const PoseSequence& sequence, const ExportOptions& options) {
  throw_if_invalid(options.validate());
  if (sequence.poses.empty()) throw InputError(sequence.file, "no poses to export");
  const tinygltf::Model m = build_scene(sequence, options);
  const bool binary = io::lower_extension(path) == ".glb";
  io::write_atomically(path, [&](std::ostream& out) {
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&m, out, !binary, binary)) throw InputError(path, "glTF serialisation failed");
  });
}

}  // namespace kcgmm
