// The MakeHuman body: loading, rigid forward kinematics and skinning, checked
// against an independent reading of base.obj.
#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/body.hpp>

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

const std::string kDir = "data/mesh/makehuman";

const MakeHumanBody& body() {
  static const MakeHumanBody b = load_makehuman(kDir);
  return b;
}

// base.obj read line by line: every `v`, and per group the vertex indices its faces use.
struct RawObj {
  std::vector<Vec3> v;  // file units and axes
  std::map<std::string, std::vector<int>> group_vertices;
  std::size_t body_quads = 0;
};

RawObj read_raw_obj() {
  RawObj raw;
  std::ifstream in(kDir + "/base.obj");
  std::string line, group;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string key;
    s >> key;
    if (key == "v") {
      double x, y, z;
      s >> x >> y >> z;
      raw.v.emplace_back(x, y, z);
    } else if (key == "g") {
      s >> group;
    } else if (key == "f") {
      std::string item;
      int n = 0;
      while (s >> item) {
        raw.group_vertices[group].push_back(std::stoi(item.substr(0, item.find('/'))) - 1);
        ++n;
      }
      if (group == "body" && n == 4) ++raw.body_quads;
    }
  }
  return raw;
}

Vec3 obj_to_world(const Vec3& p) { return 0.1 * Vec3(p.x(), -p.z(), p.y()); }

Vec3 centroid(const RawObj& raw, const std::string& group) {
  const auto& idx = raw.group_vertices.at(group);
  std::map<int, bool> unique;
  for (int i : idx) unique[i] = true;
  Vec3 sum = Vec3::Zero();
  for (const auto& [i, _] : unique) sum += raw.v[i];
  return obj_to_world(sum / static_cast<double>(unique.size()));
}

TEST(MakeHumanBody, SkinnedRestMeshEqualsBaseObjInMetresZUp) {
  const RawObj raw = read_raw_obj();
  const MakeHumanBody& b = body();
  ASSERT_EQ(raw.v.size(), 19158u);
  EXPECT_EQ(b.vertices.size(), 13380u);  // the skin only: group `body`
  EXPECT_EQ(b.triangles.size(), 2 * raw.body_quads);
  EXPECT_EQ(b.bones.size(), 163u);
  const std::vector<Vec3> skinned = skin(b, rest_skeleton(b));
  ASSERT_EQ(skinned.size(), b.vertices.size());
  double worst = 0;
  for (std::size_t i = 0; i < skinned.size(); ++i)
    worst = std::max(worst, (skinned[i] - obj_to_world(raw.v[b.obj_index[i]])).norm());
  EXPECT_LT(worst, 1e-12);
  // 1.67 m tall, feet down, facing -y (the nose is the most negative y of the head).
  double zmin = 1e9, zmax = -1e9;
  for (const Vec3& v : skinned) {
    zmin = std::min(zmin, v.z());
    zmax = std::max(zmax, v.z());
  }
  EXPECT_NEAR(zmax - zmin, 1.666, 0.002);
}

TEST(MakeHumanBody, JointsAreTheJointCubeCentroids) {
  const RawObj raw = read_raw_obj();
  const auto j = makehuman_humaneva_joints(body(), rest_skeleton(body()));
  const std::map<std::string, std::string> cubes = {{"left_shoulder", "joint-l-shoulder"},
                                                    {"left_elbow", "joint-l-elbow"},
                                                    {"left_wrist", "joint-l-hand"},
                                                    {"left_hip", "joint-l-upper-leg"},
                                                    {"left_knee", "joint-l-knee"},
                                                    {"left_ankle", "joint-l-ankle"},
                                                    {"right_shoulder", "joint-r-shoulder"},
                                                    {"right_knee", "joint-r-knee"},
                                                    {"thorax", "joint-neck"},
                                                    {"head", "joint-head-2"}};
  for (const auto& [name, cube] : cubes) EXPECT_LT((j.at(name) - centroid(raw, cube)).norm(), 1e-3) << name;
  // Left is +x, the body is symmetric.
  EXPECT_GT(j.at("left_shoulder").x(), 0.1);
  EXPECT_NEAR(j.at("left_shoulder").x(), -j.at("right_shoulder").x(), 1e-6);
  EXPECT_NEAR(j.at("pelvis").x(), 0, 1e-9);
}

TEST(MakeHumanBody, WeightsAreNormalisedAndBonesOrderedParentsFirst) {
  const MakeHumanBody& b = body();
  for (const auto& w : b.weights) {
    double sum = 0;
    for (const SkinWeight& s : w) sum += s.weight;
    ASSERT_NEAR(sum, 1.0, 1e-12);
  }
  EXPECT_EQ(b.bones.front().name, "root");
  for (std::size_t i = 1; i < b.bones.size(); ++i) ASSERT_LT(b.bones[i].parent, static_cast<int>(i)) << b.bones[i].name;
}

TEST(MakeHumanBody, IdentityRotationsReproduceTheRestMesh) {
  const MakeHumanBody& b = body();
  const SkeletonPose pose = pose_skeleton(b, std::vector<Mat3>(b.bones.size(), Mat3::Identity()), b.bones[0].head);
  for (std::size_t i = 0; i < b.bones.size(); ++i) ASSERT_LT((pose.heads[i] - b.bones[i].head).norm(), 1e-12);
  const std::vector<Vec3> skinned = skin(b, pose);
  double worst = 0;
  for (std::size_t i = 0; i < skinned.size(); ++i) worst = std::max(worst, (skinned[i] - b.vertices[i]).norm());
  EXPECT_LT(worst, 1e-12);
}

TEST(MakeHumanBody, OneRotationForEveryBoneMovesTheMeshRigidly) {
  const MakeHumanBody& b = body();
  const Mat3 R = so3::exp(Vec3(0.3, -0.7, 1.1));
  const Vec3 p(1.0, -2.0, 0.5);
  const std::vector<Vec3> skinned = skin(b, pose_skeleton(b, std::vector<Mat3>(b.bones.size(), R), p));
  double worst = 0;
  for (std::size_t i = 0; i < skinned.size(); ++i)
    worst = std::max(worst, (skinned[i] - (R * (b.vertices[i] - b.bones[0].head) + p)).norm());
  EXPECT_LT(worst, 1e-12);
}

TEST(MakeHumanBody, PosedSkeletonKeepsBoneLengthsAndAttachments) {
  const MakeHumanBody& b = body();
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.8);
  std::vector<Mat3> rotations;
  for (std::size_t i = 0; i < b.bones.size(); ++i) rotations.push_back(so3::exp(Vec3(n(rng), n(rng), n(rng))));
  const SkeletonPose pose = pose_skeleton(b, rotations, Vec3(0.2, 0.1, 1.0));
  for (std::size_t i = 0; i < b.bones.size(); ++i) {
    const double rest = (b.bones[i].tail - b.bones[i].head).norm();
    EXPECT_NEAR((bone_tail(b, pose, static_cast<int>(i)) - pose.heads[i]).norm(), rest, 1e-12) << b.bones[i].name;
    const int p = b.bones[i].parent;
    if (p < 0) continue;
    // The head sits where it did in its parent's frame.
    const Vec3 local = rotations[p].transpose() * (pose.heads[i] - pose.heads[p]);
    EXPECT_LT((local - (b.bones[i].head - b.bones[p].head)).norm(), 1e-12) << b.bones[i].name;
  }
}

class ScratchDir {
 public:
  ScratchDir() {
    path = fs::temp_directory_path() / ("kcgmm_body_mh_" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path path;
};

TEST(MakeHumanBody, MissingFolderIsAnInputErrorNamingTheFile) {
  try {
    load_makehuman("/nonexistent/makehuman");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("base.obj"), std::string::npos) << e.what();
  }
}

TEST(MakeHumanBody, WeightOutsideTheMeshIsAnInputErrorNamingTheWeightsFile) {
  ScratchDir dir;
  fs::copy_file(kDir + "/base.obj", dir.path / "base.obj");
  fs::copy_file(kDir + "/default.mhskel", dir.path / "default.mhskel");
  std::ofstream(dir.path / "default_weights.mhw") << R"({"weights": {"head": [[19158, 1.0]]}})";
  try {
    load_makehuman(dir.path.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("default_weights.mhw"), std::string::npos) << what;
    EXPECT_NE(what.find("19158"), std::string::npos) << what;
  }
}

TEST(MakeHumanBody, BoneWithUnknownParentIsAnInputError) {
  ScratchDir dir;
  fs::copy_file(kDir + "/base.obj", dir.path / "base.obj");
  fs::copy_file(kDir + "/default_weights.mhw", dir.path / "default_weights.mhw");
  std::ofstream(dir.path / "default.mhskel")
      << R"({"bones": {"root": {"head": "a", "tail": "b", "parent": "nobody"}}, "joints": {"a": [0], "b": [1]}})";
  try {
    load_makehuman(dir.path.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("default.mhskel"), std::string::npos) << what;
    EXPECT_NE(what.find("nobody"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace kcgmm
