// Retargeting clips onto MakeHuman, posing the body model from joints, and a
// short `synth body` run end to end.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/synth/body.hpp>

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

const std::string kMocap = "data/mocap/";
const std::string kWalk = kMocap + "bandai-namco/dataset-2_walk_normal_001.bvh";
const std::string kCmuWalk = kMocap + "cmu/131_02.bvh";
const std::string kCmuJumps = kMocap + "cmu/01_01.bvh";

const MakeHumanBody& body() {
  static const MakeHumanBody b = load_makehuman("data/mesh/makehuman");
  return b;
}

const BvhClip& clip(const std::string& path) {
  static std::map<std::string, BvhClip> clips;
  auto it = clips.find(path);
  if (it == clips.end()) it = clips.emplace(path, read_bvh(path)).first;
  return it->second;
}

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / std::numbers::pi;
}

const std::vector<std::pair<std::string, std::string>> kLimbs = {
    {"left_shoulder", "left_elbow"}, {"left_elbow", "left_wrist"}, {"right_shoulder", "right_elbow"},
    {"right_elbow", "right_wrist"},  {"left_hip", "left_knee"},    {"left_knee", "left_ankle"},
    {"right_hip", "right_knee"},     {"right_knee", "right_ankle"}};

TEST(BodyRetarget, LimbsOfTheMeshPointExactlyAlongTheClipsBones) {
  for (const std::string& path : {kWalk, kCmuWalk}) {
    const BvhRetargeter r(body(), clip(path));
    for (std::size_t frame : {0ul, 60ul, 150ul}) {
      const auto mh = makehuman_humaneva_joints(body(), r.pose(frame));
      const auto cj = r.clip_joints(frame);
      for (const auto& [a, b] : kLimbs)
        EXPECT_LT(angle_deg(mh.at(b) - mh.at(a), cj.at(b) - cj.at(a)), 1e-6) << path << " frame " << frame << " " << a;
    }
  }
}

TEST(BodyRetarget, BandaiTruthIsTheClipsSkeletonWithMakeHumansProportions) {
  // The documented relation: MakeHuman's pelvis (hip midpoint) sits at scale ×
  // the clip's hip midpoint, the hip and shoulder axes and every limb point
  // exactly along the clip's, and the lengths are MakeHuman's. So the lower body
  // and the arms rebuild exactly from the clip's directions and MakeHuman's rest
  // lengths; the trunk (pelvis → thorax, blended over five spine bones) follows
  // within degrees. Against the plainly scaled clip joints the proportions show:
  // Bandai's skeleton has narrower hips (13 vs 22 cm) and shoulders (20 vs 34
  // cm) and a shorter trunk (41 vs 54 cm), so shoulders, elbows and wrists lie
  // up to 13 cm off, hips, knees and ankles up to 6 cm.
  const BvhRetargeter r(body(), clip(kWalk));
  EXPECT_FALSE(r.rest_calibrated());  // Bandai's rest lays the bones along local X
  EXPECT_NEAR(r.scale(), 1.0, 0.1);   // two adults of similar leg length
  const auto rest = makehuman_humaneva_joints(body(), rest_skeleton(body()));
  auto length = [&](const char* a, const char* b) { return (rest.at(b) - rest.at(a)).norm(); };
  auto unit = [](const Vec3& v) { return Vec3(v.normalized()); };
  double worst_lower = 0, worst_upper = 0;
  for (std::size_t frame : {0ul, 50ul, 100ul, 200ul, 272ul}) {
    const auto mh = makehuman_humaneva_joints(body(), r.pose(frame));
    const auto cj = r.clip_joints(frame);
    const Vec3 pelvis = r.scale() * 0.5 * (cj.at("left_hip") + cj.at("right_hip"));
    EXPECT_LT((mh.at("pelvis") - pelvis).norm(), 1e-9);
    std::map<std::string, Vec3> rebuilt;
    const Vec3 across = unit(cj.at("left_hip") - cj.at("right_hip"));
    rebuilt["left_hip"] = pelvis + 0.5 * length("right_hip", "left_hip") * across;
    rebuilt["right_hip"] = pelvis - 0.5 * length("right_hip", "left_hip") * across;
    for (const char* side : {"left_", "right_"}) {
      const std::string s = side;
      rebuilt[s + "knee"] = rebuilt[s + "hip"] + length((s + "hip").c_str(), (s + "knee").c_str()) *
                                                     unit(cj.at(s + "knee") - cj.at(s + "hip"));
      rebuilt[s + "ankle"] = rebuilt[s + "knee"] + length((s + "knee").c_str(), (s + "ankle").c_str()) *
                                                       unit(cj.at(s + "ankle") - cj.at(s + "knee"));
      rebuilt[s + "elbow"] = mh.at(s + "shoulder") + length((s + "shoulder").c_str(), (s + "elbow").c_str()) *
                                                         unit(cj.at(s + "elbow") - cj.at(s + "shoulder"));
      rebuilt[s + "wrist"] = rebuilt[s + "elbow"] + length((s + "elbow").c_str(), (s + "wrist").c_str()) *
                                                        unit(cj.at(s + "wrist") - cj.at(s + "elbow"));
    }
    for (const auto& [name, p] : rebuilt) EXPECT_LT((mh.at(name) - p).norm(), 1e-9) << frame << " " << name;
    // The clip's collar joints move its shoulders a little; MakeHuman's clavicles ride with the chest.
    EXPECT_LT(
        angle_deg(mh.at("left_shoulder") - mh.at("right_shoulder"), cj.at("left_shoulder") - cj.at("right_shoulder")),
        3)
        << frame;
    EXPECT_LT(angle_deg(mh.at("thorax") - mh.at("pelvis"), cj.at("thorax") - cj.at("pelvis")), 10) << frame;
    EXPECT_NEAR((mh.at("thorax") - mh.at("pelvis")).norm(), length("pelvis", "thorax"), 0.02) << frame;
    EXPECT_LT(angle_deg(mh.at("head") - mh.at("thorax"), cj.at("head") - cj.at("thorax")), 20) << frame;
    for (const auto& [name, p] : mh) {
      if (name == "head") continue;  // the clip's is the skull base
      const double error = (p - r.scale() * cj.at(name)).norm();
      const bool lower = name.find("hip") != std::string::npos || name.find("knee") != std::string::npos ||
                         name.find("ankle") != std::string::npos || name == "pelvis";
      (lower ? worst_lower : worst_upper) = std::max(lower ? worst_lower : worst_upper, error);
    }
  }
  EXPECT_LT(worst_lower, 0.08);
  EXPECT_LT(worst_upper, 0.16);
  RecordProperty("worst_lower_body_offset_m", std::to_string(worst_lower));
  RecordProperty("worst_upper_body_offset_m", std::to_string(worst_upper));
}

TEST(BodyRetarget, PosedSkeletonKeepsEveryBoneLength) {
  const BvhRetargeter r(body(), clip(kCmuWalk));
  const SkeletonPose pose = r.pose(400);
  for (std::size_t b = 0; b < body().bones.size(); ++b) {
    const double rest = (body().bones[b].tail - body().bones[b].head).norm();
    EXPECT_NEAR((bone_tail(body(), pose, static_cast<int>(b)) - pose.heads[b]).norm(), rest, 1e-12);
    ASSERT_TRUE(so3::is_rotation(pose.rotations[b], 1e-9)) << body().bones[b].name;
  }
}

TEST(BodyRetarget, TwistFromTheClipAverageAgreesWithTheRestPoseOnCmu) {
  // CMU files stand in their rest pose, so both calibrations are possible there;
  // their agreement is the evidence for the average used on Bandai clips.
  RetargetOptions rest, average;
  rest.calibration = RetargetCalibration::rest;
  average.calibration = RetargetCalibration::average;
  const BvhRetargeter a(body(), clip(kCmuWalk), rest), b(body(), clip(kCmuWalk), average);
  const BvhRetargeter automatic(body(), clip(kCmuWalk));
  EXPECT_TRUE(automatic.rest_calibrated());
  const auto& names = body_segment_names();
  for (std::size_t s = 0; s < names.size(); ++s) {
    const double angle = so3::geodesic_angle(a.local_frames()[s], b.local_frames()[s]) * 180 / std::numbers::pi;
    // The pelvis, chest, head and legs: the walk's average twist is within 25°
    // of the rest pose's (the feet: the walk turns the toes out).
    // (The arms are not compared: in this walk they hang turned inward and the
    // right forearm is turned ~160° from the rest pose about its bone.)
    const bool arm = names[s].find("arm") != std::string::npos || names[s].find("hand") != std::string::npos;
    if (!arm) {
      EXPECT_LT(angle, 25.0) << names[s];
    }
  }
}

TEST(BodyRetarget, CmuTPoseFrameGivesHorizontalArms) {
  const BvhRetargeter r(body(), clip(kCmuJumps));
  EXPECT_TRUE(r.rest_calibrated());
  const auto j = makehuman_humaneva_joints(body(), r.pose(0));
  const Vec3 left = (j.at("left_elbow") - j.at("left_shoulder")).normalized();
  const Vec3 right = (j.at("right_elbow") - j.at("right_shoulder")).normalized();
  EXPECT_LT(std::abs(left.z()), 0.15);
  EXPECT_LT(std::abs(right.z()), 0.15);
  EXPECT_GT(left.x(), 0.9);
  EXPECT_LT(right.x(), -0.9);
  // Standing: head above thorax above pelvis above the ankles.
  EXPECT_GT(j.at("head").z(), j.at("thorax").z() + 0.15);
  EXPECT_GT(j.at("pelvis").z(), j.at("left_ankle").z() + 0.7);
}

TEST(BodyRetarget, MeshFacesWhereTheClipFaces) {
  for (const std::string& path : {kWalk, kCmuWalk}) {
    const BvhRetargeter r(body(), clip(path));
    for (std::size_t frame : {10ul, 120ul}) {
      const auto mh = makehuman_humaneva_joints(body(), r.pose(frame));
      const auto cj = r.clip_joints(frame);
      auto forward = [](const std::map<std::string, Vec3>& j) {
        return Vec3((j.at("left_hip") - j.at("right_hip")).cross(j.at("thorax") - j.at("pelvis")));
      };
      EXPECT_LT(angle_deg(forward(mh), forward(cj)), 10) << path << " " << frame;
    }
  }
}

TEST(BodyModelPose, ConstraintsHoldAndLimbsFollowTheJoints) {
  const Model model = resolve_model("body");
  const BvhClip& c = clip(kWalk);
  BvhFkOptions fk;
  fk.scale = guess_scale(c);
  auto joints = humaneva_joints(c, forward_kinematics(c, 80, fk));
  joints["pelvis"] = 0.5 * (joints.at("left_hip") + joints.at("right_hip"));
  const Pose pose = pose_model_from_joints(model, joints);
  for (const Joint& j : model.joints) {
    const auto& h = pose.components[j.head];
    const auto& t = pose.components[j.tail];
    EXPECT_LT((h.mu + h.R * j.a_head - t.mu - t.R * j.a_tail).norm(), 1e-9) << j.name;
    if (j.type == JointType::revolute) {
      EXPECT_LT((h.R * j.q_head - t.R * j.q_tail).norm(), 1e-9) << j.name;
    }
  }
  const auto points = named_points(model, pose);
  EXPECT_LT((points.at("pelvis") - joints.at("pelvis")).norm(), 1e-9);
  for (const auto& [a, b] : kLimbs) {
    if (a.find("knee") != std::string::npos || a.find("elbow") != std::string::npos) continue;  // hinge-projected
    EXPECT_LT(angle_deg(points.at(b) - points.at(a), joints.at(b) - joints.at(a)), 1e-6) << a;
  }
}

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("kcgmm_body_synth_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path path;
};

TEST(SynthBody, ThreeFramesWriteTheWholeLayout) {
  ScratchDir dir("mesh");
  BodySynthOptions o;
  o.motion = kWalk;
  o.makehuman = "data/mesh/makehuman";
  o.first = 10;
  o.every = 2;
  o.frames = 3;
  o.scene.image_noise = 2;  // sensor noise for the background subtraction below
  const BodySynthReport report = synthesize_body(dir.path.string(), o);
  EXPECT_EQ(report.frames, 3u);
  EXPECT_EQ(report.naming, "bandai");
  EXPECT_EQ(report.border_frames, 0u);
  EXPECT_EQ(report.empty_silhouettes, 0u);
  const std::vector<Camera> cams = read_cameras((dir.path / "cameras.json").string());
  ASSERT_EQ(cams.size(), 4u);
  const std::vector<PoseRecord> truth = read_poses((dir.path / "truth.jsonl").string());
  ASSERT_EQ(truth.size(), 3u);
  for (long k = 0; k < 3; ++k) {
    EXPECT_EQ(truth[k].frame, k);
    EXPECT_EQ(truth[k].joints.size(), 15u);
    EXPECT_EQ(truth[k].source, "dataset-2_walk_normal_001.bvh#" + std::to_string(10 + 2 * k));
  }
  const PoseRecord init = read_pose_file((dir.path / "init.json").string());
  EXPECT_EQ(init.frame, 0);
  EXPECT_EQ(init.joints.size(), 15u);
  EXPECT_TRUE(init.segments.empty());
  for (const auto& [name, p] : init.joints) EXPECT_LT((p - truth[0].joints.at(name)).norm(), 1e-9) << name;

  double iou_sum = 0;
  std::size_t shadow = 0;
  for (const Camera& cam : cams) {
    const Image background = read_png((dir.path / "background" / (cam.name + ".png")).string(), 3);
    for (long k = 0; k < 3; ++k) {
      char name[16];
      std::snprintf(name, sizeof name, "%06ld.png", k);
      const Image mask = read_png((dir.path / "silhouettes" / cam.name / name).string(), 1);
      const Image image = read_png((dir.path / "images" / cam.name / name).string(), 3);
      ASSERT_EQ(mask.width, 656);
      ASSERT_EQ(mask.height, 490);
      std::size_t subject = 0;
      for (auto v : mask.pixels) subject += v >= 128;
      EXPECT_GT(subject, 500u) << cam.name << " " << name;
      // Every true joint lies on the silhouette it cast (within a pixel or two).
      for (const auto& [joint, p] : truth[k].joints) {
        int col, row;
        ASSERT_TRUE(cam.sees(p, 0.01, &col, &row)) << joint;
        bool near = false;
        for (int dr = -2; dr <= 2; ++dr)
          for (int dc = -2; dc <= 2; ++dc) {
            const int c = std::clamp(col + dc, 0, 655), r = std::clamp(row + dr, 0, 489);
            near = near || mask.at(c, r) >= 128;
          }
        EXPECT_TRUE(near) << cam.name << " frame " << k << " " << joint;
      }
      // Background subtraction with shadow suppression recovers the mask.
      SilhouetteReport sr;
      const Image extracted = extract_silhouette(image, background, SilhouetteOptions{}, &sr);
      std::size_t both = 0, either = 0;
      for (std::size_t i = 0; i < mask.pixels.size(); ++i) {
        both += mask.pixels[i] >= 128 && extracted.pixels[i] >= 128;
        either += mask.pixels[i] >= 128 || extracted.pixels[i] >= 128;
      }
      iou_sum += double(both) / either;
      shadow += sr.shadow_pixels;
    }
  }
  EXPECT_GT(iou_sum / 12, 0.9);
  EXPECT_GT(shadow, 1000u);  // the floor shadow is there and is taken for shadow
}

TEST(SynthBody, ModelBodyAndThreadCountGiveTheSameFiles) {
  ScratchDir one("model1"), two("model2");
  BodySynthOptions o;
  o.motion = kCmuWalk;
  o.body = SynthBodyKind::model;
  o.frames = 2;
  o.images = false;
  o.threads = 1;
  const BodySynthReport a = synthesize_body(one.path.string(), o);
  o.threads = 2;
  synthesize_body(two.path.string(), o);
  EXPECT_EQ(a.every, 2);  // 120 Hz → HumanEva's 60 Hz
  EXPECT_EQ(a.empty_silhouettes, 0u);
  EXPECT_FALSE(fs::exists(one.path / "images"));
  const std::vector<PoseRecord> truth = read_poses((one.path / "truth.jsonl").string());
  ASSERT_EQ(truth.size(), 2u);
  EXPECT_EQ(truth[0].model, "body");
  EXPECT_EQ(truth[0].segments.size(), 15u);  // models/body.yaml's segments
  for (const Camera& cam : read_cameras((one.path / "cameras.json").string()))
    for (const char* name : {"000000.png", "000001.png"}) {
      const Image x = read_png((one.path / "silhouettes" / cam.name / name).string(), 1);
      const Image y = read_png((two.path / "silhouettes" / cam.name / name).string(), 1);
      EXPECT_EQ(x.pixels, y.pixels);
    }
  std::ifstream ta(one.path / "truth.jsonl"), tb(two.path / "truth.jsonl");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(ta), {}), std::string(std::istreambuf_iterator<char>(tb), {}));
}

TEST(SynthBody, BadOptionsAreOptionErrors) {
  BodySynthOptions o;
  EXPECT_FALSE(o.validate().empty());  // no motion
  o.motion = kWalk;
  o.frames = -1;
  EXPECT_FALSE(o.validate().empty());
  o.frames = 0;
  o.first = 5000;
  EXPECT_THROW(synthesize_body("/tmp/kcgmm_never_written", o), OptionError);
  o.first = 0;
  o.motion = "/nonexistent.bvh";
  EXPECT_THROW(synthesize_body("/tmp/kcgmm_never_written", o), InputError);
  EXPECT_FALSE(fs::exists("/tmp/kcgmm_never_written"));
}

}  // namespace
}  // namespace kcgmm
