// Export round trips: CSV parsed back, BVH read back with read_bvh and its own
// forward kinematics, glTF read back with tinygltf; bad poses files.
#include "io/test_scratch.hpp"

#include <kcgmm/bvh.hpp>
#include <kcgmm/error.hpp>
#include <kcgmm/export.hpp>
#include <kcgmm/model_file.hpp>
#include <kcgmm/pose.hpp>
#include <kcgmm/synth.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <set>
#include <sstream>

using namespace kcgmm;
using testing::HasSubstr;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Random motion of `model` as records, with the fit's diagnostics on odd frames.
PoseSequence random_sequence(const std::string& model_name, int frames, std::uint64_t seed = 7) {
  const Model model = resolve_model(model_name);
  std::vector<PoseRecord> records;
  const std::vector<JointAngles> motion = random_motion(model, frames, seed);
  for (int f = 0; f < frames; ++f) {
    PoseRecord r = make_record(model, forward_kinematics(model, motion[f]), 100 + f);
    if (f % 2) {
      r.iterations = 10 + f;
      r.objective = -1234.5 - f;
    }
    records.push_back(r);
  }
  return make_pose_sequence(model, records, "memory.jsonl");
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, sep)) out.push_back(cell);
  if (!line.empty() && line.back() == sep) out.push_back("");
  return out;
}

Mat3 y_up_to_world() {
  Mat3 C;
  C << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return C;
}

}  // namespace

// ---------------------------------------------------------------------------
// CSV

TEST(ExportCsv, HeaderNamesEveryJointSiteAndAngle) {
  const PoseSequence s = random_sequence("hand", 3);
  const std::string text = csv_text(s);
  const std::vector<std::string> header = split(text.substr(0, text.find('\n')), ',');
  std::vector<std::string> expected{"frame"};
  for (const Joint& j : s.model.joints)
    for (const char* c : {"_x", "_y", "_z"}) expected.push_back(j.name + c);
  for (const Site& site : s.model.sites)
    for (const char* c : {"_x", "_y", "_z"}) expected.push_back(site.name + c);
  for (const Joint& j : s.model.joints) {
    expected.push_back(j.name + "_flexion");
    if (j.type != JointType::revolute) expected.push_back(j.name + "_abduction");
    if (j.type == JointType::spherical) expected.push_back(j.name + "_twist");
  }
  expected.push_back("iterations");
  expected.push_back("objective");
  EXPECT_EQ(header, expected);
}

TEST(ExportCsv, ParsedBackEqualsThePosesAndItsAnglesRebuildThem) {
  for (const char* name : {"hand", "body19", "arm"}) {
    SCOPED_TRACE(name);
    const PoseSequence s = random_sequence(name, 6);
    std::istringstream in(csv_text(s));
    std::string line;
    std::getline(in, line);
    const std::vector<std::string> header = split(line, ',');
    int f = 0;
    while (std::getline(in, line)) {
      ASSERT_LT(f, 6);
      const PoseRecord& r = s.records[f];
      const std::vector<std::string> cells = split(line, ',');
      ASSERT_EQ(cells.size(), header.size());
      std::map<std::string, std::string> row;
      for (std::size_t c = 0; c < cells.size(); ++c) row[header[c]] = cells[c];
      EXPECT_EQ(std::stol(row["frame"]), r.frame);
      for (const auto& [point, x] : r.joints) {
        EXPECT_NEAR(std::stod(row[point + "_x"]), x.x(), 1e-9) << point;
        EXPECT_NEAR(std::stod(row[point + "_y"]), x.y(), 1e-9) << point;
        EXPECT_NEAR(std::stod(row[point + "_z"]), x.z(), 1e-9) << point;
      }
      // The angle columns, degrees → radians, through forward kinematics from
      // the root segment give back every joint position.
      JointAngles q;
      q.root_center = s.poses[f].components[s.model.root].mu;
      q.root_rotation = s.poses[f].components[s.model.root].R;
      for (const Joint& j : s.model.joints) {
        std::vector<double> a{std::stod(row.at(j.name + "_flexion")) * kPi / 180};
        if (j.type != JointType::revolute) a.push_back(std::stod(row.at(j.name + "_abduction")) * kPi / 180);
        if (j.type == JointType::spherical) a.push_back(std::stod(row.at(j.name + "_twist")) * kPi / 180);
        q.angles.push_back(a);
      }
      const Pose rebuilt = forward_kinematics(s.model, q);
      for (int j = 0; j < s.model.num_joints(); ++j)
        EXPECT_LT((joint_position(s.model, rebuilt, j) - r.joints.at(s.model.joints[j].name)).norm(), 1e-9);
      if (f % 2) {
        EXPECT_EQ(std::stoi(row["iterations"]), *r.iterations);
        EXPECT_NEAR(std::stod(row["objective"]), *r.objective, 1e-9);
      } else {
        EXPECT_EQ(row["iterations"], "");
        EXPECT_EQ(row["objective"], "");
      }
      ++f;
    }
    EXPECT_EQ(f, 6);
  }
}

TEST(ExportCsv, NoDiagnosticColumnsForTruth) {
  const Model model = resolve_model("arm");
  const PoseSequence s = make_pose_sequence(model, {make_record(model, rest_pose(model), 0)});
  const std::string text = csv_text(s);
  EXPECT_EQ(text.find("iterations"), std::string::npos);
  EXPECT_EQ(text.find("objective"), std::string::npos);
}

// ---------------------------------------------------------------------------
// BVH

TEST(ExportBvh, ReadBackByReadBvhReproducesJointAndSitePositions) {
  for (bool y_up : {true, false}) {
    for (const char* name : {"hand", "body", "arm"}) {
      SCOPED_TRACE(std::string(name) + (y_up ? " y-up" : " z-up"));
      const PoseSequence s = random_sequence(name, 5);
      ExportOptions options;
      options.y_up = y_up;
      options.frame_rate = 30;
      const BvhClip clip = parse_bvh(bvh_text(s, options), "export.bvh");
      ASSERT_EQ(clip.num_frames(), 5u);
      EXPECT_NEAR(clip.frame_time, 1.0 / 30, 1e-15);
      EXPECT_EQ(clip.num_joints(), s.model.joints.size() + 1);
      EXPECT_EQ(clip.joints[0].name, s.model.segments[s.model.root].name);
      EXPECT_EQ(clip.joints[0].channels.size(), 6u);
      std::set<std::string> names, expected;
      for (const BvhJoint& j : clip.joints)
        if (!j.end_site && j.parent >= 0) names.insert(j.name);
      for (const Joint& j : s.model.joints) expected.insert(j.name);
      EXPECT_EQ(names, expected);

      BvhFkOptions fk_options;
      fk_options.z_up = y_up;
      for (std::size_t f = 0; f < 5; ++f) {
        const BvhPose fk = forward_kinematics(clip, f, fk_options);
        const PoseRecord& r = s.records[f];
        EXPECT_LT((fk.positions[0] - s.poses[f].components[s.model.root].mu).norm(), 1e-9);
        for (const Joint& j : s.model.joints)
          EXPECT_LT((fk.positions[clip.find_joint(j.name)] - r.joints.at(j.name)).norm(), 1e-6) << j.name;
        // Each site is an End Site of the BVH joint that starts its segment.
        for (const Site& site : s.model.sites) {
          double best = 1e9;
          for (std::size_t k = 0; k < clip.joints.size(); ++k)
            if (clip.joints[k].end_site) best = std::min(best, (fk.positions[k] - r.joints.at(site.name)).norm());
          EXPECT_LT(best, 1e-6) << site.name;
        }
      }
    }
  }
}

TEST(ExportBvh, RestSkeletonIsUprightInYUp) {
  // body: the neck is above the hips in the model's +z, so in the file's +y.
  const Model model = resolve_model("body");
  const PoseSequence s = make_pose_sequence(model, {make_record(model, rest_pose(model), 0)});
  const BvhClip clip = parse_bvh(bvh_text(s), "rest.bvh");
  BvhFkOptions keep_axes;
  keep_axes.z_up = false;
  const BvhPose rest = rest_pose(clip, keep_axes);
  const int neck = clip.find_joint("neck");
  ASSERT_GE(neck, 0);
  const Vec3 up = rest.positions[neck] - rest.positions[0];
  EXPECT_GT(up.y(), 0.2);
  // Model (x, y, z) is written as (x, z, −y).
  const Vec3 d = joint_position(model, rest_pose(model), model.joint_index("neck")) - model.rest_centers[model.root];
  EXPECT_LT((up - Vec3(d.x(), d.z(), -d.y())).norm(), 1e-12);
}

TEST(ExportBvh, ChannelsKeepSegmentRotationsOfAPoseViolatingItsJoints) {
  // A revolute arm joint twisted off its axis: the BVH still carries the
  // segments' own rotations (R_world = R_segment C, bvh.hpp's z_up).
  const Model model = resolve_model("arm");
  Pose pose = forward_kinematics(model, random_motion(model, 1, 3)[0]);
  for (auto& c : pose.components) c.R = c.R * so3::exp(Vec3(0.05, -0.08, 0.11));
  const PoseSequence s = make_pose_sequence(model, {make_record(model, pose, 0)});
  const BvhClip clip = parse_bvh(bvh_text(s), "twisted.bvh");
  const BvhPose fk = forward_kinematics(clip, 0);
  const Mat3 C = y_up_to_world();
  EXPECT_LT((fk.rotations[0] * C.transpose() - pose.components[model.root].R).norm(), 1e-9);
  for (const Joint& j : model.joints)
    EXPECT_LT((fk.rotations[clip.find_joint(j.name)] * C.transpose() - pose.components[j.tail].R).norm(), 1e-9)
        << j.name;
}

TEST(ExportBvh, GimbalLockedRotationIsWrittenExactly) {
  const Model model = resolve_model("arm");
  Pose pose = rest_pose(model);
  // Cᵀ R C with a ±90° turn about the file's Y: Euler ZYX's singular case.
  const Mat3 C = y_up_to_world();
  for (double sign : {1.0, -1.0}) {
    pose.components[model.root].R = C * so3::axis_angle(Vec3::UnitY(), sign * kPi / 2) * C.transpose();
    const PoseSequence s = make_pose_sequence(model, {make_record(model, pose, 0)});
    const BvhPose fk = forward_kinematics(parse_bvh(bvh_text(s), "lock.bvh"), 0);
    EXPECT_LT((fk.rotations[0] * C.transpose() - pose.components[model.root].R).norm(), 1e-12);
  }
}

TEST(ExportBvh, SkeletonHasAnEndSiteForEveryLeafSegmentWithoutSites) {
  // arm: every segment either starts a joint, carries a site, or gets "<segment>_end".
  const Model model = resolve_model("arm");
  const std::vector<BvhExportJoint> skeleton = bvh_skeleton(model);
  for (std::size_t k = 0; k < skeleton.size(); ++k) {
    if (skeleton[k].end_site) continue;
    bool has_child = false;
    for (const BvhExportJoint& b : skeleton) has_child = has_child || b.parent == static_cast<int>(k);
    EXPECT_TRUE(has_child) << skeleton[k].name;
  }
}

// ---------------------------------------------------------------------------
// glTF

namespace {

tinygltf::Model load_gltf(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  const bool ok = path.size() > 4 && path.substr(path.size() - 4) == ".glb"
                      ? loader.LoadBinaryFromFile(&m, &err, &warn, path)
                      : loader.LoadASCIIFromFile(&m, &err, &warn, path);
  EXPECT_TRUE(ok) << err << warn;
  return m;
}

std::vector<float> floats(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors.at(accessor);
  const tinygltf::BufferView& v = m.bufferViews.at(a.bufferView);
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const int n = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  std::vector<float> out(a.count * n);
  std::memcpy(out.data(), m.buffers.at(v.buffer).data.data() + v.byteOffset + a.byteOffset, out.size() * sizeof(float));
  return out;
}

int node_named(const tinygltf::Model& m, const std::string& name) {
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (m.nodes[i].name == name) return static_cast<int>(i);
  ADD_FAILURE() << "no node " << name;
  return 0;
}

Mat3 rotation_of(const std::vector<double>& xyzw) {
  if (xyzw.empty()) return Mat3::Identity();
  return Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]).normalized().toRotationMatrix();
}
Mat3 rotation_of(const float* xyzw) { return rotation_of(std::vector<double>(xyzw, xyzw + 4)); }
Vec3 vector_of(const std::vector<double>& v) { return v.empty() ? Vec3::Zero() : Vec3(v[0], v[1], v[2]); }

}  // namespace

TEST(ExportGltf, ReadBackHasTheNodesSamplersAndFirstFramePoses) {
  test::ScratchDir dir("kcgmm_export_gltf");
  for (const char* file : {"hand.gltf", "hand.glb"}) {
    SCOPED_TRACE(file);
    const PoseSequence s = random_sequence("hand", 7);
    const Model& model = s.model;
    const std::string path = dir.file(file);
    write_gltf(path, s);
    const tinygltf::Model m = load_gltf(path);
    const std::size_t S = model.segments.size(), J = model.joints.size(), N = model.sites.size();
    EXPECT_EQ(m.nodes.size(), 1 + 2 * S + (1 + J) + N);
    ASSERT_EQ(m.animations.size(), 1u);
    EXPECT_EQ(m.animations[0].samplers.size(), 2 * S + 2 + J);
    EXPECT_EQ(m.animations[0].channels.size(), 2 * S + 2 + J);
    for (const auto& sampler : m.animations[0].samplers) {
      EXPECT_EQ(m.accessors[sampler.input].count, 7u);
      EXPECT_EQ(m.accessors[sampler.output].count, 7u);
    }
    const std::vector<float> times = floats(m, m.animations[0].samplers[0].input);
    EXPECT_NEAR(times[6], 6.0 / 60, 1e-7);
    // The top node turns Z-up into Y-up: model +z becomes +y.
    const tinygltf::Node& top = m.nodes[m.scenes[m.defaultScene].nodes.at(0)];
    EXPECT_EQ(top.name, "kcgmm");
    EXPECT_LT((rotation_of(top.rotation) * Vec3::UnitZ() - Vec3::UnitY()).norm(), 1e-12);

    for (int i = 0; i < model.num_segments(); ++i) {
      const ComponentState& c = s.poses[0].components[i];
      const tinygltf::Node& n = m.nodes[node_named(m, "segment-" + model.segments[i].name)];
      EXPECT_LT((vector_of(n.translation) - c.mu).norm(), 1e-12);
      EXPECT_LT((rotation_of(n.rotation) - c.R).norm(), 1e-9);
      const tinygltf::Node& e = m.nodes[node_named(m, "ellipsoid-" + model.segments[i].name)];
      EXPECT_LT((vector_of(e.scale) - 2.0 * model.segments[i].lambda.cwiseSqrt()).norm(), 1e-12);
    }
    // Every key of every segment channel equals that frame's pose (float).
    for (const auto& ch : m.animations[0].channels) {
      const std::string& name = m.nodes[ch.target_node].name;
      if (name.rfind("segment-", 0) != 0) continue;
      const int i = model.segment_index(name.substr(8));
      const std::vector<float> out = floats(m, m.animations[0].samplers[ch.sampler].output);
      for (int f = 0; f < 7; ++f) {
        const ComponentState& c = s.poses[f].components[i];
        if (ch.target_path == "translation")
          EXPECT_LT((Vec3(out[3 * f], out[3 * f + 1], out[3 * f + 2]) - c.mu).norm(), 1e-6);
        else
          EXPECT_LT((rotation_of(&out[4 * f]) - c.R).norm(), 1e-6);
      }
    }
  }
}

TEST(ExportGltf, SkeletonNodesComposeToTheFirstFrameJointPositions) {
  test::ScratchDir dir("kcgmm_export_gltf_skeleton");
  const PoseSequence s = random_sequence("body", 2);
  const std::string path = dir.file("body.gltf");
  write_gltf(path, s);
  const tinygltf::Model m = load_gltf(path);
  // World transforms below the top node (kcgmm's frame) by walking parents.
  std::vector<int> parent(m.nodes.size(), -1);
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    for (int c : m.nodes[i].children) parent[c] = static_cast<int>(i);
  auto world = [&](int node) {
    Mat3 R = Mat3::Identity();
    Vec3 t = Vec3::Zero();
    for (int n = node; m.nodes[n].name != "kcgmm"; n = parent[n]) {
      const Mat3 Rn = rotation_of(m.nodes[n].rotation);
      t = Rn * t + vector_of(m.nodes[n].translation);
      R = Rn * R;
    }
    return std::make_pair(R, t);
  };
  for (const auto& [name, x] : s.records[0].joints) {
    const int node = s.model.joint_index(name) >= 0 ? node_named(m, "joint-" + name) : node_named(m, "site-" + name);
    EXPECT_LT((world(node).second - x).norm(), 1e-9) << name;
  }
  for (const Joint& j : s.model.joints)
    EXPECT_LT((world(node_named(m, "joint-" + j.name)).first - s.poses[0].components[j.tail].R).norm(), 1e-9);
}

// ---------------------------------------------------------------------------
// Files and errors

TEST(ExportPoses, WritesEveryFormatFromAPosesFileUsingItsModelField) {
  test::ScratchDir dir("kcgmm_export_files");
  const PoseSequence s = random_sequence("arm", 4);
  std::string lines;
  for (const PoseRecord& r : s.records) lines += to_json_line(r) + "\n";
  const std::string poses = dir.write("poses.jsonl", lines);
  const ExportReport bvh = export_poses(poses, ExportFormat::bvh, dir.file("a.bvh"));
  EXPECT_EQ(bvh.frames, 4u);
  EXPECT_EQ(bvh.model, "arm");
  EXPECT_EQ(read_bvh(dir.file("a.bvh")).num_frames(), 4u);
  export_poses(poses, ExportFormat::csv, dir.file("a.csv"));
  std::ifstream csv(dir.file("a.csv"));
  std::string line;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 5);
  export_poses(poses, ExportFormat::gltf, dir.file("a.glb"), "models/arm.yaml");
  EXPECT_EQ(load_gltf(dir.file("a.glb")).animations.size(), 1u);
}

TEST(ExportPoses, EmptyOrMalformedPosesFileIsAnErrorNamingIt) {
  test::ScratchDir dir("kcgmm_export_errors");
  const auto message = [&](const std::string& name, const std::string& content, const std::string& model = "") {
    const std::string path = dir.write(name, content);
    try {
      export_poses(path, ExportFormat::csv, dir.file("out.csv"), model);
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path));
      return std::string(e.what());
    }
    ADD_FAILURE() << name << ": no error";
    return std::string();
  };
  EXPECT_THAT(message("empty.jsonl", ""), HasSubstr("no poses"));
  EXPECT_THAT(message("blank.jsonl", "\n  \n"), HasSubstr("no poses"));
  EXPECT_THAT(message("garbage.jsonl", "{\"schema\": \"kcgmm.pose/1\", \"frame\": 0,\n"), HasSubstr(":1:"));
  const Model arm = resolve_model("arm");
  PoseRecord r = make_record(arm, rest_pose(arm), 3);
  r.model.clear();
  EXPECT_THAT(message("nomodel.jsonl", to_json_line(r) + "\n"), HasSubstr("--model"));
  r.model = "arm";
  PoseRecord other = r;
  other.model = "hand";
  EXPECT_THAT(message("mixed.jsonl", to_json_line(r) + "\n" + to_json_line(other) + "\n"), HasSubstr("differs"));
  PoseRecord missing = r;
  missing.joints.erase(arm.joints[2].name);
  EXPECT_THAT(message("missing.jsonl", to_json_line(missing) + "\n"), HasSubstr("'" + arm.joints[2].name + "'"));
  // A record of another model.
  EXPECT_THAT(message("wrong_model.jsonl", to_json_line(r) + "\n", "hand"), HasSubstr("missing"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.csv")));
  EXPECT_THROW(export_poses(dir.file("absent.jsonl"), ExportFormat::bvh, dir.file("out.bvh")), InputError);
}

TEST(ExportOptions, RejectsBadFormatAndRates) {
  EXPECT_EQ(parse_export_format("gltf"), ExportFormat::gltf);
  EXPECT_THROW(parse_export_format("fbx"), OptionError);
  ExportOptions o;
  o.frame_rate = -1;
  EXPECT_THROW(o.validate(), OptionError);
  o.frame_rate = 0;  // from the records' "time"
  EXPECT_NO_THROW(o.validate());
  o.frame_rate = 60;
  o.ellipsoid_sigmas = std::nan("");
  EXPECT_THROW(o.validate(), OptionError);
}
