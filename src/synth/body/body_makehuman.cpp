// The MakeHuman body: base.obj (skin), default.mhskel (bones), default_weights.mhw
// (linear blend skinning weights); rigid forward kinematics and skinning.
#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/body.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace kcgmm {

namespace {

using json = nlohmann::json;

constexpr double kDecimetre = 0.1;
// Limits checked before allocating: MakeHuman's mesh has 19158 vertices and
// 163 bones; a file beyond these is not a MakeHuman body.
constexpr std::size_t kMaxVertices = 10'000'000;
constexpr std::size_t kMaxBones = 100'000;

// base.obj (Y up, decimetres) → kcgmm world (Z up, metres): (x, y, z) → (x, −z, y).
Vec3 to_world(double x, double y, double z) { return kDecimetre * Vec3(x, -z, y); }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

json read_json(const std::string& path) {
  const std::string text = read_text(path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte: offset of the error; report its line.
    const std::size_t end = std::min<std::size_t>(e.byte, text.size());
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(end), '\n'));
    throw InputError(path, std::string("invalid JSON: ") + e.what(), line);
  }
}

bool parse_double(std::string_view s, double& out) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && p == end && std::isfinite(out);
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

struct Obj {
  std::vector<Vec3> vertices;                // all `v` lines, kcgmm world
  std::vector<std::vector<int>> body_faces;  // 0-based, group `body`
};

Obj read_obj(const std::string& path) {
  const std::string text = read_text(path);
  Obj obj;
  std::vector<int> face_lines;
  bool in_body = false;
  int line_number = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (line.size() < 2) continue;
    if (line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
      const auto f = split(line);
      double x, y, z;
      if (f.size() < 4 || !parse_double(f[1], x) || !parse_double(f[2], y) || !parse_double(f[3], z))
        throw InputError(path, "a vertex needs three finite numbers", line_number);
      if (obj.vertices.size() >= kMaxVertices)
        throw InputError(path, "more than " + std::to_string(kMaxVertices) + " vertices", line_number);
      obj.vertices.push_back(to_world(x, y, z));
    } else if (line[0] == 'g' && (line[1] == ' ' || line[1] == '\t')) {
      const auto f = split(line);
      in_body = f.size() >= 2 && f[1] == "body";
    } else if (line[0] == 'f' && (line[1] == ' ' || line[1] == '\t') && in_body) {
      const auto f = split(line);
      if (f.size() < 4) throw InputError(path, "a face needs at least three vertices", line_number);
      std::vector<int> face;
      for (std::size_t k = 1; k < f.size(); ++k) {
        const std::string_view index_text = f[k].substr(0, f[k].find('/'));
        long index = 0;
        auto [p, ec] = std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
        if (ec != std::errc() || p != index_text.data() + index_text.size() || index == 0)
          throw InputError(path, "bad face vertex index '" + std::string(f[k]) + "'", line_number);
        // Negative indices count back from the vertices read so far.
        const long resolved = index > 0 ? index - 1 : static_cast<long>(obj.vertices.size()) + index;
        if (resolved < 0 || resolved >= static_cast<long>(kMaxVertices))
          throw InputError(path, "face vertex index " + std::to_string(index) + " out of range", line_number);
        face.push_back(static_cast<int>(resolved));
      }
      obj.body_faces.push_back(std::move(face));
      face_lines.push_back(line_number);
    }
  }
  for (std::size_t i = 0; i < obj.body_faces.size(); ++i)
    for (int v : obj.body_faces[i])
      if (v >= static_cast<int>(obj.vertices.size()))
        throw InputError(
            path,
            "face vertex " + std::to_string(v + 1) + " beyond the " + std::to_string(obj.vertices.size()) + " vertices",
            face_lines[i]);
  if (obj.body_faces.empty()) throw InputError(path, "no faces in group 'body' (the skin)");
  return obj;
}

int vertex_index(const json& v, std::size_t num_vertices, const std::string& path, const std::string& what) {
  if (!v.is_number_integer()) throw InputError(path, what + ": vertex index must be an integer");
  const long long i = v.get<long long>();
  if (i < 0 || i >= static_cast<long long>(num_vertices))
    throw InputError(path, what + ": vertex " + std::to_string(i) + " outside the mesh's " +
                               std::to_string(num_vertices) + " vertices");
  return static_cast<int>(i);
}

}  // namespace

int MakeHumanBody::bone_index(const std::string& name) const {
  for (std::size_t b = 0; b < bones.size(); ++b)
    if (bones[b].name == name) return static_cast<int>(b);
  return -1;
}

std::vector<int> MakeHumanBody::dominant_bones() const {
  std::vector<int> out(weights.size(), 0);
  for (std::size_t v = 0; v < weights.size(); ++v) {
    double best = -1;
    for (const SkinWeight& w : weights[v])
      if (w.weight > best) {
        best = w.weight;
        out[v] = w.bone;
      }
  }
  return out;
}

std::string default_makehuman_directory() {
  if (const char* env = std::getenv("KCGMM_MAKEHUMAN_DIR"); env && *env) return env;
#ifdef KCGMM_SOURCE_DIR
  return std::string(KCGMM_SOURCE_DIR) + "/data/mesh/makehuman";
#else
  return "data/mesh/makehuman";
#endif
}

MakeHumanBody load_makehuman(const std::string& directory) {
  namespace fs = std::filesystem;
  const std::string obj_path = (fs::path(directory) / "base.obj").string();
  const std::string skel_path = (fs::path(directory) / "default.mhskel").string();
  const std::string weights_path = (fs::path(directory) / "default_weights.mhw").string();

  const Obj obj = read_obj(obj_path);
  const std::size_t n_all = obj.vertices.size();

  MakeHumanBody body;
  body.directory = directory;
  // Skin vertices: those the body faces use, in base.obj order.
  std::vector<int> skin_index(n_all, -1);
  for (const auto& face : obj.body_faces)
    for (int v : face) skin_index[v] = 0;
  for (std::size_t v = 0; v < n_all; ++v)
    if (skin_index[v] == 0) {
      skin_index[v] = static_cast<int>(body.vertices.size());
      body.vertices.push_back(obj.vertices[v]);
      body.obj_index.push_back(static_cast<int>(v));
    }
  for (const auto& face : obj.body_faces)
    for (std::size_t k = 1; k + 1 < face.size(); ++k)
      body.triangles.push_back({skin_index[face[0]], skin_index[face[k]], skin_index[face[k + 1]]});

  // Skeleton.
  const json skel = read_json(skel_path);
  if (!skel.is_object() || !skel.contains("bones") || !skel["bones"].is_object() || !skel.contains("joints") ||
      !skel["joints"].is_object())
    throw InputError(skel_path, "expected an object with \"bones\" and \"joints\" objects");
  const json& bones = skel["bones"];
  const json& joints = skel["joints"];
  if (bones.empty()) throw InputError(skel_path, "no bones");
  if (bones.size() > kMaxBones) throw InputError(skel_path, "more than " + std::to_string(kMaxBones) + " bones");
  auto joint_position = [&](const std::string& bone, const char* end) -> Vec3 {
    const json& b = bones[bone];
    if (!b.contains(end) || !b[end].is_string())
      throw InputError(skel_path, "bone '" + bone + "': \"" + end + "\" must name a joint");
    const std::string name = b[end].get<std::string>();
    if (!joints.contains(name) || !joints[name].is_array() || joints[name].empty())
      throw InputError(skel_path, "bone '" + bone + "': joint '" + name + "' has no vertex list");
    Vec3 sum = Vec3::Zero();
    for (const json& v : joints[name]) sum += obj.vertices[vertex_index(v, n_all, skel_path, "joint '" + name + "'")];
    return sum / static_cast<double>(joints[name].size());
  };
  std::map<std::string, std::string> parent_of;
  for (const auto& [name, b] : bones.items()) {
    if (!b.is_object()) throw InputError(skel_path, "bone '" + name + "' must be an object");
    const json parent = b.value("parent", json());
    if (parent.is_null()) {
      parent_of[name] = "";
    } else if (parent.is_string()) {
      if (!bones.contains(parent.get<std::string>()))
        throw InputError(skel_path, "bone '" + name + "': unknown parent '" + parent.get<std::string>() + "'");
      parent_of[name] = parent.get<std::string>();
    } else {
      throw InputError(skel_path, "bone '" + name + "': \"parent\" must be a bone name or null");
    }
  }
  // Order: parents first (breadth by depth, names in order within a depth).
  std::map<std::string, int> depth;
  for (const auto& [name, parent] : parent_of) {
    int d = 0;
    for (std::string p = parent; !p.empty(); p = parent_of[p])
      if (++d > static_cast<int>(parent_of.size()))
        throw InputError(skel_path, "bone '" + name + "' is in a parent cycle");
    depth[name] = d;
  }
  std::vector<std::string> order;
  for (const auto& [name, d] : depth) order.push_back(name);
  std::stable_sort(order.begin(), order.end(),
                   [&](const std::string& a, const std::string& b) { return depth[a] < depth[b]; });
  if (depth[order.front()] != 0 || (order.size() > 1 && depth[order[1]] == 0))
    throw InputError(skel_path, "the skeleton must have exactly one root bone");
  std::map<std::string, int> index;
  for (const std::string& name : order) {
    MakeHumanBone bone;
    bone.name = name;
    bone.parent = parent_of[name].empty() ? -1 : index.at(parent_of[name]);
    bone.head = joint_position(name, "head");
    bone.tail = joint_position(name, "tail");
    index[name] = static_cast<int>(body.bones.size());
    body.bones.push_back(std::move(bone));
  }

  // Weights.
  const json weights = read_json(weights_path);
  if (!weights.is_object() || !weights.contains("weights") || !weights["weights"].is_object())
    throw InputError(weights_path, "expected an object with a \"weights\" object");
  body.weights.assign(body.vertices.size(), {});
  for (const auto& [bone, list] : weights["weights"].items()) {
    const auto it = index.find(bone);
    if (it == index.end()) throw InputError(weights_path, "weights for unknown bone '" + bone + "'");
    if (!list.is_array()) throw InputError(weights_path, "weights of bone '" + bone + "' must be a list");
    for (const json& pair : list) {
      if (!pair.is_array() || pair.size() != 2 || !pair[1].is_number())
        throw InputError(weights_path, "bone '" + bone + "': each weight must be [vertex, weight]");
      const int v = vertex_index(pair[0], n_all, weights_path, "bone '" + bone + "'");
      const double w = pair[1].get<double>();
      if (!std::isfinite(w) || w < 0)
        throw InputError(weights_path, "bone '" + bone + "': weight of vertex " + std::to_string(v) +
                                           " is not a finite non-negative number");
      if (skin_index[v] >= 0 && w > 0) body.weights[skin_index[v]].push_back({it->second, w});
    }
  }
  for (std::size_t v = 0; v < body.weights.size(); ++v) {
    double total = 0;
    for (const SkinWeight& w : body.weights[v]) total += w.weight;
    if (!(total > 0))
      throw InputError(weights_path, "skin vertex " + std::to_string(body.obj_index[v]) + " has no weight");
    for (SkinWeight& w : body.weights[v]) w.weight /= total;
  }
  return body;
}

SkeletonPose rest_skeleton(const MakeHumanBody& body) {
  SkeletonPose pose;
  pose.rotations.assign(body.bones.size(), Mat3::Identity());
  for (const MakeHumanBone& b : body.bones) pose.heads.push_back(b.head);
  return pose;
}

SkeletonPose pose_skeleton(const MakeHumanBody& body, const std::vector<Mat3>& rotations, const Vec3& root_head) {
  if (rotations.size() != body.bones.size())
    throw OptionError("pose_skeleton: " + std::to_string(rotations.size()) + " rotations for " +
                      std::to_string(body.bones.size()) + " bones");
  SkeletonPose pose;
  pose.rotations = rotations;
  pose.heads.resize(body.bones.size());
  for (std::size_t b = 0; b < body.bones.size(); ++b) {
    const int p = body.bones[b].parent;
    pose.heads[b] = p < 0 ? root_head : Vec3(pose.heads[p] + rotations[p] * (body.bones[b].head - body.bones[p].head));
  }
  return pose;
}

std::vector<Vec3> skin(const MakeHumanBody& body, const SkeletonPose& pose) {
  if (pose.rotations.size() != body.bones.size() || pose.heads.size() != body.bones.size())
    throw OptionError("skin: pose does not match the skeleton");
  // x' = Σ w_b (G_b x + (p_b − G_b h_b)).
  std::vector<Vec3> offset(body.bones.size());
  for (std::size_t b = 0; b < body.bones.size(); ++b)
    offset[b] = pose.heads[b] - pose.rotations[b] * body.bones[b].head;
  std::vector<Vec3> out(body.vertices.size());
  for (std::size_t v = 0; v < body.vertices.size(); ++v) {
    Vec3 sum = Vec3::Zero();
    for (const SkinWeight& w : body.weights[v])
      sum += w.weight * (pose.rotations[w.bone] * body.vertices[v] + offset[w.bone]);
    out[v] = sum;
  }
  return out;
}

Vec3 bone_tail(const MakeHumanBody& body, const SkeletonPose& pose, int bone) {
  const MakeHumanBone& b = body.bones.at(bone);
  return pose.heads[bone] + pose.rotations[bone] * (b.tail - b.head);
}

std::map<std::string, Vec3> makehuman_humaneva_joints(const MakeHumanBody& body, const SkeletonPose& pose) {
  auto head_of = [&](const char* name) {
    const int b = body.bone_index(name);
    if (b < 0) throw InputError(body.directory, std::string("the skeleton has no bone '") + name + "'");
    return pose.heads[b];
  };
  const int head_bone = body.bone_index("head");
  if (head_bone < 0) throw InputError(body.directory, "the skeleton has no bone 'head'");
  std::map<std::string, Vec3> j;
  j["left_hip"] = head_of("upperleg01.L");
  j["right_hip"] = head_of("upperleg01.R");
  j["pelvis"] = 0.5 * (j["left_hip"] + j["right_hip"]);
  j["thorax"] = head_of("neck01");
  j["head"] = bone_tail(body, pose, head_bone);
  j["left_shoulder"] = head_of("upperarm01.L");
  j["right_shoulder"] = head_of("upperarm01.R");
  j["left_elbow"] = head_of("lowerarm01.L");
  j["right_elbow"] = head_of("lowerarm01.R");
  j["left_wrist"] = head_of("wrist.L");
  j["right_wrist"] = head_of("wrist.R");
  j["left_knee"] = head_of("lowerleg01.L");
  j["right_knee"] = head_of("lowerleg01.R");
  j["left_ankle"] = head_of("foot.L");
  j["right_ankle"] = head_of("foot.R");
  return j;
}

}  // namespace kcgmm
