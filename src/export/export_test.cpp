// Export round trips: CSV parsed back, BVH read back with read_bvh and its own
// forward kinematics, glTF read back with tinygltf; bad poses files.
#include "io/test_scratch.hpp"

#include <kcgmm/core/bvh.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/export/export.hpp>
#include <kcgmm/synth/hand.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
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
// BVH rigs: T-pose rest, Mixamo and Unity names

namespace {

// Every bone of the Mixamo and Unity rigs with the model joint or site at its
// head ("" for the rigid Spine and Head). Names from Mixamo's rig
// (mixamorig:Hips, ..., LeftUpLeg, LeftLeg) and Unity's HumanBodyBones enum.
struct RigBone {
  const char* mixamo;
  const char* unity;
  const char* point;
};
constexpr RigBone kRig[] = {
    {"mixamorig:Hips", "Hips", "pelvis"},
    {"mixamorig:Spine", "Spine", ""},
    {"mixamorig:Neck", "Neck", "neck"},
    {"mixamorig:Head", "Head", ""},
    {"mixamorig:LeftArm", "LeftUpperArm", "left_shoulder"},
    {"mixamorig:LeftForeArm", "LeftLowerArm", "left_elbow"},
    {"mixamorig:LeftHand", "LeftHand", "left_wrist"},
    {"mixamorig:RightArm", "RightUpperArm", "right_shoulder"},
    {"mixamorig:RightForeArm", "RightLowerArm", "right_elbow"},
    {"mixamorig:RightHand", "RightHand", "right_wrist"},
    {"mixamorig:LeftUpLeg", "LeftUpperLeg", "left_hip"},
    {"mixamorig:LeftLeg", "LeftLowerLeg", "left_knee"},
    {"mixamorig:LeftFoot", "LeftFoot", "left_ankle"},
    {"mixamorig:RightUpLeg", "RightUpperLeg", "right_hip"},
    {"mixamorig:RightLeg", "RightLowerLeg", "right_knee"},
    {"mixamorig:RightFoot", "RightFoot", "right_ankle"},
};

const char* rig_name(const RigBone& b, BoneNames names) { return names == BoneNames::mixamo ? b.mixamo : b.unity; }

// The first child that is a joint, else the first End Site.
int bone_child(const BvhClip& clip, int j) {
  int child = -1;
  for (int c : clip.children(j))
    if (child < 0 || (clip.joints[child].end_site && !clip.joints[c].end_site)) child = c;
  return child;
}

}  // namespace

TEST(ExportBvhRig, PosesFileExportedAndReadBackGivesEveryTrackedJoint) {
  // Through the poses file, as `kcgmm export` runs: body (wrists and ankles are
  // joints) and body19 (they are sites), every naming, both axis conventions.
  test::ScratchDir dir("kcgmm_export_rig");
  for (const char* model_name : {"body", "body19"}) {
    const PoseSequence s = random_sequence(model_name, 6, 11);
    std::string lines;
    for (const PoseRecord& r : s.records) lines += to_json_line(r) + "\n";
    const std::string poses = dir.write(std::string(model_name) + ".jsonl", lines);
    for (BoneNames names : {BoneNames::kcgmm, BoneNames::mixamo, BoneNames::unity}) {
      for (bool y_up : {true, false}) {
        SCOPED_TRACE(std::string(model_name) + " " + to_string(names) + (y_up ? " y-up" : " z-up"));
        ExportOptions options;
        options.bone_names = names;
        options.y_up = y_up;
        const std::string out = dir.file(std::string(model_name) + "-" + to_string(names) + ".bvh");
        export_poses(poses, ExportFormat::bvh, out, "", options);
        const BvhClip clip = read_bvh(out);
        ASSERT_EQ(clip.num_frames(), 6u);
        std::set<std::string> got;
        for (const BvhJoint& j : clip.joints)
          if (!j.end_site) got.insert(j.name);
        std::set<std::string> want;
        if (names == BoneNames::kcgmm) {
          want.insert("torso");
          for (const Joint& j : s.model.joints) want.insert(j.name);
        } else {
          for (const RigBone& b : kRig) want.insert(rig_name(b, names));
        }
        EXPECT_EQ(got, want);
        if (names != BoneNames::kcgmm) {
          EXPECT_EQ(clip.joints[0].name, rig_name(kRig[0], names));
        }
        BvhFkOptions fk_options;
        fk_options.z_up = y_up;
        for (std::size_t f = 0; f < clip.num_frames(); ++f) {
          const BvhPose fk = forward_kinematics(clip, f, fk_options);
          const PoseRecord& r = s.records[f];
          if (names != BoneNames::kcgmm) {
            for (const RigBone& b : kRig) {
              if (!*b.point) continue;
              const int k = clip.find_joint(rig_name(b, names));
              ASSERT_GE(k, 0) << rig_name(b, names);
              EXPECT_LT((fk.positions[k] - r.joints.at(b.point)).norm(), 1e-6) << rig_name(b, names) << " frame " << f;
            }
          } else {
            for (const Joint& j : s.model.joints)
              EXPECT_LT((fk.positions[clip.find_joint(j.name)] - r.joints.at(j.name)).norm(), 1e-6) << j.name;
          }
          // Every joint and site of the record is a point of the skeleton.
          for (const auto& [name, x] : r.joints) {
            double best = 1e9;
            for (const Vec3& p : fk.positions) best = std::min(best, (p - x).norm());
            EXPECT_LT(best, 1e-6) << name << " frame " << f;
          }
        }
      }
    }
  }
}

TEST(ExportBvhRig, TrackedPosesAreReproducedWithinTheirJointResiduals) {
  // A tracked pose does not meet its joints exactly: segment centres off by
  // ~1 mm and rotations by ~0.3° (as EM leaves them, σ_s = 1 mm). The record's
  // joint is the midpoint of its two anchor points H_j (head side) and T_j
  // (tail side); the BVH chains from the root, so joint j lands at
  // H_j + Σ_ancestors (H_i − T_i): off the record by at most
  // Σ_ancestors |H_i − T_i| + |H_j − T_j| / 2 — the bound asserted, joint by joint.
  const Model model = resolve_model("body");
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<PoseRecord> records;
  std::vector<Pose> poses;
  for (const JointAngles& angles : random_motion(model, 8, 23)) {
    Pose pose = forward_kinematics(model, angles);
    for (auto& c : pose.components) {
      c.mu += 0.001 * Vec3(noise(rng), noise(rng), noise(rng));
      c.R = c.R * so3::exp(0.005 * Vec3(noise(rng), noise(rng), noise(rng)));
    }
    records.push_back(make_record(model, pose, static_cast<long>(records.size())));
    poses.push_back(pose);
  }
  const PoseSequence s = make_pose_sequence(model, records, "tracked.jsonl");
  for (BoneNames names : {BoneNames::kcgmm, BoneNames::mixamo, BoneNames::unity}) {
    SCOPED_TRACE(to_string(names));
    ExportOptions options;
    options.bone_names = names;
    const BvhClip clip = parse_bvh(bvh_text(s, options), "tracked.bvh");
    double worst = 0, worst_bound = 0;
    for (std::size_t f = 0; f < poses.size(); ++f) {
      const BvhPose fk = forward_kinematics(clip, f);
      auto gap = [&](int j) {
        const Joint& J = model.joints[j];
        const ComponentState &h = poses[f].components[J.head], &t = poses[f].components[J.tail];
        return ((h.mu + h.R * J.a_head) - (t.mu + t.R * J.a_tail)).norm();
      };
      for (int j = 0; j < model.num_joints(); ++j) {
        double bound = 0.5 * gap(j);
        for (int seg = model.joints[j].head; seg != model.root;) {  // the ancestors' joints
          int parent = -1;
          for (int i = 0; i < model.num_joints(); ++i)
            if (model.joints[i].tail == seg) parent = i;
          bound += gap(parent);
          seg = model.joints[parent].head;
        }
        std::string bone = model.joints[j].name;
        if (names != BoneNames::kcgmm) {
          // The humanoid rigs have no bone for the pelvis segment's lumbar joint.
          const bool in_rig =
              std::any_of(std::begin(kRig), std::end(kRig), [&](const RigBone& b) { return bone == b.point; });
          if (!in_rig) continue;
          for (const RigBone& b : kRig)
            if (bone == b.point) bone = rig_name(b, names);
        }
        const double e = (fk.positions[clip.find_joint(bone)] - records[f].joints.at(model.joints[j].name)).norm();
        EXPECT_LE(e, bound + 1e-9) << bone << " frame " << f;
        worst = std::max(worst, e);
        worst_bound = std::max(worst_bound, bound);
      }
    }
    // The residuals are real (a test of exact poses would not need the bound).
    EXPECT_GT(worst, 1e-4);
    std::printf("[ tracked ] %s: largest joint distance %.2f mm (bound up to %.2f mm)\n", to_string(names),
                1000 * worst, 1000 * worst_bound);
  }
}

TEST(ExportBvhRig, RestPoseOfABodyIsATPoseFacingPlusZ) {
  // All channels zero, in the file's own Y-up axes: arm bones along ±X
  // (the character's left at +X), leg bones straight down −Y, the feet and
  // the face toward +Z, the head above the hips.
  for (const char* model_name : {"body", "body19"}) {
    const Model model = resolve_model(model_name);
    const PoseSequence s = random_sequence(model_name, 1, 5);
    for (BoneNames names : {BoneNames::kcgmm, BoneNames::mixamo, BoneNames::unity}) {
      SCOPED_TRACE(std::string(model_name) + " " + to_string(names));
      ExportOptions options;
      options.bone_names = names;
      const BvhClip clip = parse_bvh(bvh_text(s, options), "tpose.bvh");
      BvhFkOptions keep_axes;
      keep_axes.z_up = false;
      const BvhPose rest = rest_pose(clip, keep_axes);
      auto bone_of = [&](const std::string& point) {
        if (names == BoneNames::kcgmm) return clip.find_joint(point);
        for (const RigBone& b : kRig)
          if (point == b.point) return clip.find_joint(rig_name(b, names));
        return -1;
      };
      int arm_bones = 0;
      for (const std::string side : {"left_", "right_"}) {
        const double outward = side == "left_" ? 1.0 : -1.0;
        for (const char* p : {"shoulder", "elbow", "wrist"}) {
          const int k = bone_of(side + p);
          if (k < 0) continue;  // body19 kcgmm: the wrist is an End Site
          const Vec3 d = rest.positions[bone_child(clip, k)] - rest.positions[k];
          EXPECT_GT(d.norm(), 0.05) << side << p;
          EXPECT_LT((d.normalized() - Vec3(outward, 0, 0)).norm(), 1e-9) << side << p << ": " << d.transpose();
          ++arm_bones;
        }
        for (const char* p : {"hip", "knee"}) {
          const int k = bone_of(side + p);
          const Vec3 d = rest.positions[bone_child(clip, k)] - rest.positions[k];
          EXPECT_LT((d.normalized() - Vec3(0, -1, 0)).norm(), 1e-9) << side << p << ": " << d.transpose();
        }
        // The left shoulder is at +X of the right one: facing +Z.
        EXPECT_GT(outward * rest.positions[bone_of(side + "shoulder")].x(), 0.1);
        const int ankle = bone_of(side + "ankle");
        if (ankle >= 0) {
          EXPECT_GT(rest.positions[bone_child(clip, ankle)].z() - rest.positions[ankle].z(), 0.05);
        }
      }
      EXPECT_GE(arm_bones, 4);
      EXPECT_GT(rest.positions[bone_of("neck")].y() - rest.positions[0].y(), 0.2);
    }
  }
  // Palms down: the hand's forward axis (the palm side in the model's rest,
  // −y) points down (−z, model axes) in the T-pose; the elbow's hinge axis is
  // vertical (flexion swings the forearm forward, horizontally); legs unturned.
  for (const char* model_name : {"body", "body19"}) {
    const Model model = resolve_model(model_name);
    const std::vector<BvhExportJoint> skeleton = bvh_skeleton(model);
    int hands = 0;
    for (const BvhExportJoint& b : skeleton) {
      if (b.end_site) continue;
      const std::string point = b.joint >= 0 ? model.joints[b.joint].name : b.site >= 0 ? model.sites[b.site].name : "";
      if (point.find("wrist") != std::string::npos) {
        EXPECT_LT((b.rest * Vec3(0, -1, 0) - Vec3(0, 0, -1)).norm(), 1e-12) << model_name << " " << point;
        ++hands;
      }
      if (point.find("shoulder") != std::string::npos) {
        const Joint& elbow = model.joints[model.joint_index(point.substr(0, point.find('_')) + "_elbow")];
        EXPECT_NEAR(std::abs((b.rest * elbow.q_head).z()), 1.0, 1e-12)
            << "hinge not vertical: " << model_name << " " << point;
      }
      if (point.find("hip") != std::string::npos || point.find("knee") != std::string::npos) {
        EXPECT_LT((b.rest - Mat3::Identity()).norm(), 1e-12) << model_name << " " << point;
      }
    }
    EXPECT_EQ(hands, std::string(model_name) == "body" ? 2 : 0);  // body19: wrists are End Sites here
  }
  // --rest model keeps the arms hanging, and other models keep their rest.
  ExportOptions hanging;
  hanging.rest = RestPose::model;
  const BvhClip clip = parse_bvh(bvh_text(random_sequence("body", 1), hanging), "hanging.bvh");
  BvhFkOptions keep_axes;
  keep_axes.z_up = false;
  const BvhPose rest = rest_pose(clip, keep_axes);
  const int elbow = clip.find_joint("left_elbow");
  EXPECT_LT((rest.positions[elbow] - rest.positions[clip.find_joint("left_shoulder")]).normalized().y(), -0.99);
}

TEST(ExportBvhRig, RigOrTPoseOfAModelThatIsNotHumanoidIsRefused) {
  const PoseSequence hand = random_sequence("hand", 1);
  std::string why;
  EXPECT_FALSE(is_humanoid(hand.model, &why));
  EXPECT_THAT(why, HasSubstr("hand"));
  EXPECT_TRUE(is_humanoid(resolve_model("body")));
  EXPECT_TRUE(is_humanoid(resolve_model("body19")));
  ExportOptions options;
  options.bone_names = BoneNames::unity;
  EXPECT_THROW(bvh_text(hand, options), OptionError);
  options.bone_names = BoneNames::kcgmm;
  options.rest = RestPose::t_pose;
  EXPECT_THROW(bvh_text(hand, options), OptionError);
  EXPECT_EQ(parse_bone_names("mixamo"), BoneNames::mixamo);
  EXPECT_THROW(parse_bone_names("fbx"), OptionError);
  EXPECT_EQ(parse_rest_pose("tpose"), RestPose::t_pose);
  EXPECT_THROW(parse_rest_pose("apose"), OptionError);
  // The hand's skeleton is the one written before rigs existed (rest = I).
  for (const BvhExportJoint& b : bvh_skeleton(hand.model)) EXPECT_TRUE(b.rest.isIdentity()) << b.name;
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
        else EXPECT_LT((rotation_of(&out[4 * f]) - c.R).norm(), 1e-6);
      }
    }
  }
}

TEST(ExportGltf, SkeletonNodesComposeToTheJointPositionsAndRestInATPose) {
  test::ScratchDir dir("kcgmm_export_gltf_skeleton");
  for (BoneNames names : {BoneNames::kcgmm, BoneNames::unity, BoneNames::mixamo}) {
    SCOPED_TRACE(to_string(names));
    const PoseSequence s = random_sequence("body", 3);
    const std::string path = dir.file(std::string("body-") + to_string(names) + ".gltf");
    ExportOptions options;
    options.bone_names = names;
    write_gltf(path, s, options);
    const tinygltf::Model m = load_gltf(path);
    std::vector<int> parent(m.nodes.size(), -1);
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      for (int c : m.nodes[i].children) parent[c] = static_cast<int>(i);
    // Node transforms of frame f: the animation's keys where a channel targets them, else the node's own.
    std::vector<std::vector<double>> translation(m.nodes.size()), rotation(m.nodes.size());
    auto set_frame = [&](int f) {
      for (std::size_t i = 0; i < m.nodes.size(); ++i) {
        translation[i] = m.nodes[i].translation;
        rotation[i] = m.nodes[i].rotation;
      }
      for (const auto& ch : m.animations[0].channels) {
        const std::vector<float> out = floats(m, m.animations[0].samplers[ch.sampler].output);
        const int n = ch.target_path == "translation" ? 3 : 4;
        auto& target = n == 3 ? translation[ch.target_node] : rotation[ch.target_node];
        target.assign(out.begin() + n * f, out.begin() + n * (f + 1));
      }
    };
    // World transforms below the top node (kcgmm's frame) by walking parents.
    auto world = [&](int node) {
      Mat3 R = Mat3::Identity();
      Vec3 t = Vec3::Zero();
      for (int n = node; m.nodes[n].name != "kcgmm"; n = parent[n]) {
        const Mat3 Rn = rotation_of(rotation[n]);
        t = Rn * t + vector_of(translation[n]);
        R = Rn * R;
      }
      return std::make_pair(R, t);
    };
    auto node_of = [&](const std::string& point) {
      if (names == BoneNames::kcgmm)
        return s.model.joint_index(point) >= 0 ? node_named(m, "joint-" + point) : node_named(m, "site-" + point);
      for (const RigBone& b : kRig)
        if (point == b.point) return node_named(m, rig_name(b, names));
      return node_named(m, "site-" + point);
    };
    for (int f = 0; f < 3; ++f) {
      set_frame(f);
      for (const auto& [name, x] : s.records[f].joints) {
        if (names != BoneNames::kcgmm && name == "thorax") continue;  // the Neck's point, no node of its own
        if (names != BoneNames::kcgmm && name == "lumbar") continue;  // the pelvis segment: not in the humanoid rigs
        EXPECT_LT((world(node_of(name)).second - x).norm(), 2e-6) << name << " frame " << f;
      }
    }
    // Rest values: the T-pose (arms along the world's ±x, kcgmm's axes below the top node).
    for (std::size_t i = 0; i < m.nodes.size(); ++i) {
      translation[i] = m.nodes[i].translation;
      rotation[i] = m.nodes[i].rotation;
    }
    const Vec3 upper = world(node_of("left_elbow")).second - world(node_of("left_shoulder")).second;
    const Vec3 lower = world(node_of("left_wrist")).second - world(node_of("left_elbow")).second;
    EXPECT_LT((upper.normalized() - Vec3::UnitX()).norm(), 1e-9);
    EXPECT_LT((lower.normalized() - Vec3::UnitX()).norm(), 1e-9);
    // One skin over the skeleton's joints (Blender makes an armature of it).
    ASSERT_EQ(m.skins.size(), 1u);
    EXPECT_EQ(m.skins[0].joints.size(), names == BoneNames::kcgmm ? s.model.joints.size() + 1 : std::size(kRig));
    EXPECT_EQ(m.accessors[m.skins[0].inverseBindMatrices].count, m.skins[0].joints.size());
    // Each inverse bind matrix undoes its joint's rest placement below the top node.
    const std::vector<float> ibm = floats(m, m.skins[0].inverseBindMatrices);
    for (std::size_t j = 0; j < m.skins[0].joints.size(); ++j) {
      const auto [R, t] = world(m.skins[0].joints[j]);
      EXPECT_LT((R - Mat3::Identity()).norm(), 1e-9);
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(ibm[16 * j + 12 + r], -t[r], 1e-6);  // column-major: the translation is elements 12..14
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(ibm[16 * j + 4 * c + r], r == c ? 1.0 : 0.0, 1e-7);
      }
    }
  }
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
  EXPECT_FALSE(o.validate().empty());
  o.frame_rate = 0;  // from the records' "time"
  EXPECT_EQ(o.validate(), "");
  o.frame_rate = 60;
  o.ellipsoid_sigmas = std::nan("");
  EXPECT_FALSE(o.validate().empty());
}
