// Tests of the BVH reader, forward kinematics, units and HumanEva joints, on the
// real clips in data and on small hand-written files.
#include <kcgmm/core/bvh.hpp>
#include <kcgmm/core/error.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

namespace kcgmm {
namespace {

const std::string data = "data/";

struct ClipFacts {
  std::string path;
  std::size_t joints;     // not counting end sites
  std::size_t end_sites;  // CMU: toes, head, fingers, thumbs
  std::size_t frames;
  double rate_hz;
  BvhUnit unit;
  bool body;
};

const std::vector<ClipFacts>& clips() {
  static const std::vector<ClipFacts> facts = {
      {"mocap/cmu/131_02.bvh", 31, 7, 1247, 120, BvhUnit::cmu, true},
      {"mocap/cmu/01_01.bvh", 31, 7, 2752, 120, BvhUnit::cmu, true},
      {"mocap/bandai-namco/dataset-2_walk_normal_001.bvh", 22, 5, 273, 30, BvhUnit::centimetre, true},
      {"mocap/bandai-namco/dataset-2_run_normal_001.bvh", 22, 5, 68, 30, BvhUnit::centimetre, true},
      {"mocap/bandai-namco/dataset-1_kick_normal_001.bvh", 22, 5, 358, 30, BvhUnit::centimetre, true},
      {"hand/manipnet/cup1_rightHand.bvh", 17, 5, 4000, 120, BvhUnit::decimetre, false},
  };
  return facts;
}

const BvhClip& load(const std::string& path) {
  static std::map<std::string, BvhClip> cache;
  auto it = cache.find(path);
  if (it == cache.end()) it = cache.emplace(path, read_bvh(data + path)).first;
  return it->second;
}

BvhFkOptions metres(const BvhClip& clip) {
  BvhFkOptions options;
  options.scale = guess_scale(clip);
  return options;
}

// ---------------------------------------------------------------- real clips

TEST(BvhRealClips, JointFrameAndChannelCountsMatchTheDataReadme) {
  for (const ClipFacts& facts : clips()) {
    SCOPED_TRACE(facts.path);
    const BvhClip& clip = load(facts.path);
    EXPECT_EQ(clip.num_joints(), facts.joints);
    EXPECT_EQ(clip.num_end_sites(), facts.end_sites);
    EXPECT_EQ(clip.num_frames(), facts.frames);
    EXPECT_NEAR(1.0 / clip.frame_time, facts.rate_hz, 1e-3 * facts.rate_hz);
    // data/README.md's whole rates, from Frame Times written with a few digits.
    EXPECT_EQ(clip.frame_rate(), facts.rate_hz);
    for (const auto& frame : clip.frames) ASSERT_EQ(frame.size(), clip.num_channels());
  }
  // Channel layouts stated in data/README.md.
  EXPECT_EQ(load("mocap/cmu/131_02.bvh").num_channels(), 6u + 30u * 3u);
  EXPECT_EQ(load("mocap/bandai-namco/dataset-2_walk_normal_001.bvh").num_channels(), 22u * 6u);
  EXPECT_EQ(load("hand/manipnet/cup1_rightHand.bvh").num_channels(), 6u + 16u * 3u);
  const BvhClip& hand = load("hand/manipnet/cup1_rightHand.bvh");
  EXPECT_EQ(hand.joints[0].name, "WRIST");
  EXPECT_EQ(hand.joints[0].channels,
            (std::vector<BvhChannel>{BvhChannel::x_position, BvhChannel::y_position, BvhChannel::z_position,
                                     BvhChannel::y_rotation, BvhChannel::x_rotation, BvhChannel::z_rotation}));
  // 131_02 mixes ZYX legs with ZXY arms; the reader keeps each joint's order.
  const BvhClip& cmu = load("mocap/cmu/131_02.bvh");
  EXPECT_EQ(cmu.joints[cmu.find_joint("LeftElbow")].channels,
            (std::vector<BvhChannel>{BvhChannel::z_rotation, BvhChannel::x_rotation, BvhChannel::y_rotation}));
  EXPECT_EQ(cmu.joints[cmu.find_joint("LeftKnee")].channels,
            (std::vector<BvhChannel>{BvhChannel::z_rotation, BvhChannel::y_rotation, BvhChannel::x_rotation}));
}

TEST(BvhRealClips, BoneLengthsAreConstantOverEveryFrame) {
  for (const ClipFacts& facts : clips()) {
    SCOPED_TRACE(facts.path);
    const BvhClip& clip = load(facts.path);
    const BvhFkOptions options;  // file units, replace mode
    const BvhPose first = forward_kinematics(clip, 0, options);
    double worst = 0;
    for (std::size_t f = 0; f < clip.num_frames(); ++f) {
      const BvhPose pose = forward_kinematics(clip, f, options);
      for (std::size_t j = 0; j < clip.joints.size(); ++j) {
        const int p = clip.joints[j].parent;
        // Bandai's joint_Root is the world origin; Hips carries the global translation.
        if (p < 0 || clip.joints[j].name == "Hips") continue;
        const double d0 = (first.positions[j] - first.positions[p]).norm();
        const double d = (pose.positions[j] - pose.positions[p]).norm();
        worst = std::max(worst, std::abs(d - d0) / std::max(d0, 1e-3));
        ASSERT_LE(std::abs(d - d0), 1e-6 * d0 + 1e-9) << clip.joints[j].name << " frame " << f;
      }
    }
    std::printf("[bone lengths] %-50s worst relative change %.2e over %zu frames\n", facts.path.c_str(), worst,
                clip.num_frames());
  }
}

TEST(BvhRealClips, BandaiPositionChannelsAreTheBoneVectorsSoReplaceIsTheirConvention) {
  // In replace mode each bone of a Bandai clip is as long as its OFFSET; adding
  // the channels to the OFFSET would double every bone.
  const BvhClip& clip = load("mocap/bandai-namco/dataset-2_walk_normal_001.bvh");
  BvhFkOptions replace, add;
  add.position_mode = BvhPositionMode::add;
  const BvhPose r = forward_kinematics(clip, 100, replace);
  const BvhPose a = forward_kinematics(clip, 100, add);
  for (std::size_t j = 0; j < clip.joints.size(); ++j) {
    const BvhJoint& joint = clip.joints[j];
    if (joint.parent < 0 || joint.name == "Hips" || joint.end_site) continue;
    const double offset = joint.offset.norm();
    EXPECT_NEAR((r.positions[j] - r.positions[joint.parent]).norm(), offset, 1e-3 * offset) << joint.name;
    EXPECT_NEAR((a.positions[j] - a.positions[joint.parent]).norm(), 2 * offset, 1e-2 * offset) << joint.name;
  }
}

TEST(BvhRealClips, GuessedUnitsAreCmuCentimetreAndDecimetre) {
  for (const ClipFacts& facts : clips()) {
    SCOPED_TRACE(facts.path);
    EXPECT_EQ(guess_unit(load(facts.path)), facts.unit) << unit_name(guess_unit(load(facts.path)));
  }
  EXPECT_NEAR(unit_scale(BvhUnit::cmu), 0.056444, 1e-6);
}

// Percentile (0..1) over frames of a per-frame quantity.
template <typename F>
double percentile_over_frames(const BvhClip& clip, const BvhFkOptions& options, double q, F per_frame) {
  std::vector<double> values;
  for (std::size_t f = 0; f < clip.num_frames(); ++f) values.push_back(per_frame(forward_kinematics(clip, f, options)));
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(q * values.size()));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

TEST(BvhRealClips, BodiesHavePlausibleHeightsInMetres) {
  for (const ClipFacts& facts : clips()) {
    if (!facts.body) continue;
    SCOPED_TRACE(facts.path);
    const BvhClip& clip = load(facts.path);
    const BvhFkOptions options = metres(clip);
    const int head = humaneva_joint_indices(clip).at("head");
    // Head above the lowest point of the body (toe tips, heels): upright in the
    // upper frames, so the 95th percentile over the clip is a standing height.
    auto head_over_floor = [&](const BvhPose& pose) {
      double lo = 1e300;
      for (const Vec3& p : pose.positions) lo = std::min(lo, p.z());
      return pose.positions[head].z() - lo;
    };
    const double standing = percentile_over_frames(clip, options, 0.95, head_over_floor);
    const double median = percentile_over_frames(clip, options, 0.5, head_over_floor);
    const double first = head_over_floor(forward_kinematics(clip, 0, options));
    std::printf("[height] %-50s unit %s  head over lowest point: frame 0 %.3f m, median %.3f m, 95th pct %.3f m\n",
                facts.path.c_str(), unit_name(guess_unit(clip)), first, median, standing);
    // CMU's head is the top of the head (the Head end site). Bandai's Head is a
    // joint at the base of the skull with a zero-length end site, about a head's
    // height below the top. Wrong units would be off by 1.77× or more.
    const bool head_top = humaneva_naming(clip) != "bandai";
    EXPECT_GE(standing, head_top ? 1.35 : 1.25);
    EXPECT_LE(standing, head_top ? 2.0 : 1.85);
  }
}

TEST(BvhRealClips, ManipNetHandBonesAreAnatomicalInDecimetres) {
  const BvhClip& clip = load("hand/manipnet/cup1_rightHand.bvh");
  auto bone = [&](const char* name) { return 0.1 * clip.joints[clip.find_joint(name)].offset.norm(); };
  // Adult hand, metres: wrist → MCP 0.07–0.12, proximal phalanx 0.03–0.06, middle phalanx 0.015–0.04.
  for (const char* mcp : {"INDEX_MCP", "MIDDLE_MCP", "RING_MCP"}) {
    EXPECT_GE(bone(mcp), 0.07) << mcp;
    EXPECT_LE(bone(mcp), 0.12) << mcp;
  }
  for (const char* pip : {"INDEX_PIP_FE", "MIDDLE_PIP_FE", "RING_PIP_FE", "PINKY_PIP_FE"}) {
    EXPECT_GE(bone(pip), 0.03) << pip;
    EXPECT_LE(bone(pip), 0.06) << pip;
  }
  for (const char* dip : {"INDEX_DIP_FE", "MIDDLE_DIP_FE", "RING_DIP_FE", "PINKY_DIP_FE"}) {
    EXPECT_GE(bone(dip), 0.015) << dip;
    EXPECT_LE(bone(dip), 0.04) << dip;
  }
  // The wrist moves over a table-top range, not kilometres or millimetres.
  BvhFkOptions options;
  options.scale = guess_scale(clip);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (std::size_t f = 0; f < clip.num_frames(); ++f) {
    const Vec3 p = forward_kinematics(clip, f, options).positions[0];
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double range = (hi - lo).maxCoeff();
  std::printf("[hand] in dm: wrist→index MCP %.4f m, index phalanges %.4f %.4f m, wrist range %.3f m\n",
              bone("INDEX_MCP"), bone("INDEX_PIP_FE"), bone("INDEX_DIP_FE"), range);
  EXPECT_GE(range, 0.05);
  EXPECT_LE(range, 1.5);
}

TEST(BvhRealClips, HumanEvaLeftIsOnTheSubjectsLeftInEveryBodyClip) {
  // Which side is the subject's left, from anatomy alone: a knee only flexes
  // one way (the shank swings back), so (knee − hip) × (ankle − knee) points to
  // the subject's left for either leg, whatever the names say. Frames where the
  // knees are nearly straight (sum of sin(flexion) < 0.2) carry no signal.
  const std::vector<std::string> names = {"pelvis",      "thorax",     "head",           "left_shoulder",
                                          "left_elbow",  "left_wrist", "right_shoulder", "right_elbow",
                                          "right_wrist", "left_hip",   "left_knee",      "left_ankle",
                                          "right_hip",   "right_knee", "right_ankle"};
  for (const ClipFacts& facts : clips()) {
    if (!facts.body) continue;
    SCOPED_TRACE(facts.path);
    const BvhClip& clip = load(facts.path);
    const BvhFkOptions options = metres(clip);
    std::size_t flexed = 0, hips_left = 0, shoulders_left = 0;
    const std::size_t frames = clip.num_frames();
    std::vector<double> hip_gap, shoulder_gap;
    for (std::size_t f = 0; f < frames; ++f) {
      const auto j = humaneva_joints(clip, forward_kinematics(clip, f, options));
      ASSERT_EQ(j.size(), 15u);
      for (const std::string& name : names) ASSERT_TRUE(j.count(name)) << name;
      Vec3 left = Vec3::Zero();
      for (const char* side : {"left_", "right_"}) {
        const Vec3 thigh = j.at(std::string(side) + "knee") - j.at(std::string(side) + "hip");
        const Vec3 shank = j.at(std::string(side) + "ankle") - j.at(std::string(side) + "knee");
        left += thigh.cross(shank) / (thigh.norm() * shank.norm());
      }
      hip_gap.push_back((j.at("left_hip") - j.at("right_hip")).norm());
      shoulder_gap.push_back((j.at("left_shoulder") - j.at("right_shoulder")).norm());
      if (left.norm() < 0.2) continue;
      ++flexed;
      hips_left += (j.at("left_hip") - j.at("right_hip")).dot(left) > 0;
      shoulders_left += (j.at("left_shoulder") - j.at("right_shoulder")).dot(left) > 0;
    }
    std::printf(
        "[left/right] %-50s knees flexed in %zu/%zu frames; of those left hip on the subject's left in %zu, "
        "left shoulder in %zu; hip gap %.3f m, shoulder gap %.3f m\n",
        facts.path.c_str(), flexed, frames, hips_left, shoulders_left, hip_gap[0], shoulder_gap[0]);
    EXPECT_GE(flexed, frames / 10);
    EXPECT_GE(hips_left, flexed * 98 / 100);
    EXPECT_GE(shoulders_left, flexed * 95 / 100);
    // Bone-fixed distances of adult size (these skeletons' hip centres are
    // 0.13–0.15 m apart, a little narrower than the issue's 0.15).
    EXPECT_GE(hip_gap[0], 0.10);
    EXPECT_LE(hip_gap[0], 0.40);
    EXPECT_GE(*std::min_element(shoulder_gap.begin(), shoulder_gap.end()), 0.15);
    EXPECT_LE(*std::max_element(shoulder_gap.begin(), shoulder_gap.end()), 0.60);
  }
}

TEST(BvhRealClips, WalksAndRunsTravelForwardOfTheHumanEvaHips) {
  // Forward is left × up, left from the named hips: the pelvis must travel that
  // way in the locomotion clips.
  for (const char* path : {"mocap/cmu/131_02.bvh", "mocap/bandai-namco/dataset-2_walk_normal_001.bvh",
                           "mocap/bandai-namco/dataset-2_run_normal_001.bvh"}) {
    SCOPED_TRACE(path);
    const BvhClip& clip = load(path);
    const BvhFkOptions options = metres(clip);
    std::size_t ahead = 0, windows = 0;
    const std::size_t step = 10;
    for (std::size_t f = 0; f + step < clip.num_frames(); f += step) {
      const auto a = humaneva_joints(clip, forward_kinematics(clip, f, options));
      const auto b = humaneva_joints(clip, forward_kinematics(clip, f + step, options));
      Vec3 travel = b.at("pelvis") - a.at("pelvis");
      travel.z() = 0;
      if (travel.norm() < 0.3 * step * clip.frame_time) continue;  // standing: slower than 0.3 m/s
      ++windows;
      const Vec3 forward = (a.at("left_hip") - a.at("right_hip")).cross(Vec3::UnitZ());
      ahead += travel.dot(forward) > 0;
    }
    const auto all = [&](std::size_t f) {
      return humaneva_joints(clip, forward_kinematics(clip, f, options)).at("pelvis");
    };
    std::printf("[travel] %-50s pelvis moves forward in %zu of %zu moving windows of %zu frames, net %.2f m\n", path,
                ahead, windows, step, (all(clip.num_frames() - 1) - all(0)).head<2>().norm());
    EXPECT_GE(windows, 5u);
    EXPECT_GE(ahead, windows * 95 / 100);
  }
}

TEST(BvhRealClips, HumanEvaNamingsAreRecognised) {
  EXPECT_EQ(humaneva_naming(load("mocap/cmu/131_02.bvh")), "cmu-3dsmax");
  EXPECT_EQ(humaneva_naming(load("mocap/cmu/01_01.bvh")), "cmu-motionbuilder");
  EXPECT_EQ(humaneva_naming(load("mocap/bandai-namco/dataset-1_kick_normal_001.bvh")), "bandai");
  // head is the far end of the head bone.
  const BvhClip& cmu = load("mocap/cmu/01_01.bvh");
  EXPECT_EQ(cmu.joints[humaneva_joint_indices(cmu).at("head")].name, "Head_end");
  EXPECT_EQ(cmu.joints[humaneva_joint_indices(cmu).at("thorax")].name, "Neck1");
  try {
    humaneva_joints(load("hand/manipnet/cup1_rightHand.bvh"), rest_pose(load("hand/manipnet/cup1_rightHand.bvh")));
    FAIL() << "a hand has no HumanEva joints";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cup1_rightHand.bvh"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no known HumanEva joint mapping"), std::string::npos) << e.what();
  }
}

TEST(BvhRealClips, BandaiWalkMatchesTheExternallyMadeCaptureSampleTruth) {
  // capture-sample/truth.jsonl was made outside the project from frames 0..39
  // of this clip: the 15 joints in metres, Z up, rounded to 1e-5 m.
  const BvhClip& clip = load("mocap/bandai-namco/dataset-2_walk_normal_001.bvh");
  std::ifstream in(data + "capture-sample/truth.jsonl");
  ASSERT_TRUE(in) << "missing truth.jsonl";
  BvhFkOptions options;
  options.scale = unit_scale(BvhUnit::centimetre);
  std::string line;
  std::size_t frames = 0;
  double worst = 0;
  while (std::getline(in, line)) {
    const auto record = nlohmann::json::parse(line);
    const std::size_t frame = record.at("frame").get<std::size_t>();
    const auto joints = humaneva_joints(clip, forward_kinematics(clip, frame, options));
    ASSERT_EQ(record.at("joints").size(), joints.size());
    for (const auto& [name, value] : record.at("joints").items()) {
      const Vec3 truth(value[0].get<double>(), value[1].get<double>(), value[2].get<double>());
      const double error = (joints.at(name) - truth).norm();
      worst = std::max(worst, error);
      EXPECT_LT(error, 2e-5) << name << " frame " << frame;
    }
    ++frames;
  }
  std::printf("[truth] Bandai walk frames 0..%zu: worst joint error %.2e m\n", frames - 1, worst);
  EXPECT_EQ(frames, 40u);
}

// ------------------------------------------------------- hand-written files

// ROOT A (6 channels, ZXY rotation), JOINT B with an X position channel and YX
// rotation, JOINT C with XYZ rotation, End Site.
const char* tiny = R"(HIERARCHY
ROOT A
{
  OFFSET 1 2 3
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT B
  {
    OFFSET 0.5 1 0
    CHANNELS 3 Xposition Yrotation Xrotation
    JOINT C
    {
      OFFSET 2 0 0
      CHANNELS 3 Xrotation Yrotation Zrotation
      End Site
      {
        OFFSET 0 0 1
      }
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
10 20 30 90 90 0 5 90 90 90 0 90
0 0 0 0 0 0 0 0 0 0 0 0
)";

void expect_vec(const Vec3& actual, const Vec3& expected, const char* what) {
  EXPECT_NEAR((actual - expected).norm(), 0, 1e-12)
      << what << ": got " << actual.transpose() << ", expected " << expected.transpose();
}

TEST(BvhTinyFile, ForwardKinematicsMatchesHandComputedPositionsInReplaceMode) {
  const BvhClip clip = parse_bvh(tiny, "tiny.bvh");
  ASSERT_EQ(clip.joints.size(), 4u);
  EXPECT_EQ(clip.joints[3].name, "C_end");
  EXPECT_EQ(clip.joints[2].first_channel, 9);
  BvhFkOptions options;
  options.z_up = false;
  const BvhPose pose = forward_kinematics(clip, 0, options);
  // By hand: R_A = Rz(90)Rx(90); p_A = (10,20,30); t_B = (5,1,0) (X replaced),
  // R_A t_B = (0,5,1); R_B = Ry(90)Rx(90), R_A R_B (2,0,0) = (−2,0,0);
  // R_C = Rx(90)Rz(90), R_A R_B R_C (0,0,1) = (0,−1,0).
  expect_vec(pose.positions[0], {10, 20, 30}, "A");
  expect_vec(pose.positions[1], {10, 25, 31}, "B");
  expect_vec(pose.positions[2], {8, 25, 31}, "C");
  expect_vec(pose.positions[3], {8, 24, 31}, "C_end");
  // Rest frame 1 (all zero channels): positions replaced by zero.
  const BvhPose zero = forward_kinematics(clip, 1, options);
  expect_vec(zero.positions[1], {0, 1, 0}, "B at zero channels");
  expect_vec(zero.positions[3], {2, 1, 1}, "end at zero channels");
  // Rest pose: offsets, no channels.
  const BvhPose rest = rest_pose(clip, options);
  expect_vec(rest.positions[3], {3.5, 3, 4}, "end in the rest pose");
}

TEST(BvhTinyFile, ForwardKinematicsMatchesHandComputedPositionsInAddMode) {
  const BvhClip clip = parse_bvh(tiny, "tiny.bvh");
  BvhFkOptions options;
  options.z_up = false;
  options.position_mode = BvhPositionMode::add;
  const BvhPose pose = forward_kinematics(clip, 0, options);
  // p_A = (11,22,33); t_B = (5.5,1,0), R_A t_B = (0,5.5,1).
  expect_vec(pose.positions[0], {11, 22, 33}, "A");
  expect_vec(pose.positions[1], {11, 27.5, 34}, "B");
  expect_vec(pose.positions[2], {9, 27.5, 34}, "C");
  expect_vec(pose.positions[3], {9, 26.5, 34}, "C_end");
}

TEST(BvhTinyFile, ZUpIsTheProperRotationXYZToXMinusZYAndScaleIsMetresPerUnit) {
  const BvhClip clip = parse_bvh(tiny, "tiny.bvh");
  BvhFkOptions y_up, z_up;
  y_up.z_up = false;
  z_up.scale = 0.01;
  const BvhPose a = forward_kinematics(clip, 0, y_up);
  const BvhPose b = forward_kinematics(clip, 0, z_up);
  expect_vec(b.positions[3], {0.08, -0.31, 0.24}, "end, Z up, cm");
  Mat3 c;
  c << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_NEAR(c.determinant(), 1.0, 1e-15);
  for (std::size_t j = 0; j < clip.joints.size(); ++j) {
    EXPECT_NEAR((b.positions[j] - 0.01 * c * a.positions[j]).norm(), 0, 1e-12);
    EXPECT_NEAR((b.rotations[j] - c * a.rotations[j]).norm(), 0, 1e-12);
    EXPECT_NEAR(b.rotations[j].determinant(), 1.0, 1e-12);
  }
}

TEST(BvhTinyFile, RotationChannelsComposeInTheListedOrder) {
  // Same angles, two orders: ZX gives Rz(90)Rx(90), XZ gives Rx(90)Rz(90).
  auto end_of = [](const char* order) {
    std::string text = std::string("HIERARCHY\nROOT R\n{\nOFFSET 0 0 0\nCHANNELS 2 ") + order +
                       "\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 1\nFrame Time: 1\n90 90\n";
    BvhFkOptions options;
    options.z_up = false;
    return forward_kinematics(parse_bvh(text, "order.bvh"), 0, options).positions[1];
  };
  expect_vec(end_of("Zrotation Xrotation"), {0, 0, 1}, "Rz Rx (0,1,0)");   // Rx: (0,0,1); Rz keeps z
  expect_vec(end_of("Xrotation Zrotation"), {-1, 0, 0}, "Rx Rz (0,1,0)");  // Rz: (−1,0,0); Rx keeps x
}

// ------------------------------------------------------------ malformed files

struct Bad {
  const char* what;
  std::string text;
  int line;
  const char* message;
};

std::string with_motion(const std::string& hierarchy_body, const std::string& motion) {
  return "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n" + hierarchy_body + "}\n" + motion;
}

TEST(BvhMalformed, EveryKindOfBadFileIsRejectedWithFileAndLine) {
  const std::string channels3 = "  CHANNELS 3 Xposition Yposition Zposition\n";
  const std::string motion2 = "MOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3\n4 5 6\n";
  const std::vector<Bad> cases = {
      {"bad channel count", with_motion("  CHANNELS 7 Xposition Yposition Zposition\n", motion2), 5, "not in 0..6"},
      {"negative channel count", with_motion("  CHANNELS -1\n", motion2), 5, "not in 0..6"},
      {"unknown channel name", with_motion("  CHANNELS 3 Xposition Wrotation Zposition\n", motion2), 5,
       "unknown channel name 'Wrotation'"},
      {"too few channel names",
       with_motion("  CHANNELS 3 Xposition Yposition\n  JOINT K\n  {\n  OFFSET 0 1 0\n  }\n", motion2), 5,
       "lists only 2 channel names"},
      {"missing MOTION", with_motion(channels3, ""), 7, "missing MOTION"},
      {"frame line with too few values", with_motion(channels3, "MOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3\n4 5\n"), 11,
       "frame 1 has 2 values, expected 3"},
      {"frame line with too many values",
       with_motion(channels3, "MOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3 4\n4 5 6\n"), 10, "more than the 3 values"},
      {"truncated frames", with_motion(channels3, "MOTION\nFrames: 5\nFrame Time: 0.1\n1 2 3\n4 5 6\n"), 8,
       "truncated file"},
      {"non-numeric value", with_motion(channels3, "MOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3\n4 x5 6\n"), 11,
       "'x5' is not a number"},
      {"nan value", with_motion(channels3, "MOTION\nFrames: 2\nFrame Time: 0.1\n1 nan 3\n4 5 6\n"), 10, "not finite"},
      {"1e300 value", with_motion(channels3, "MOTION\nFrames: 2\nFrame Time: 0.1\n1 1e300 3\n4 5 6\n"), 10,
       "'1e300' is out of range"},
      {"unclosed brace",
       "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n" + channels3 + "  JOINT K\n  {\n  OFFSET 0 1 0\n}\n" + motion2, 10,
       "unbalanced braces: MOTION inside 'Hips'"},
      {"unclosed brace at end of file", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n", 5,
       "unbalanced braces: end of file"},
      {"extra closing brace", with_motion(channels3, "}\n" + motion2), 7, "'}' without a matching '{'"},
      {"absurd frame count", with_motion(channels3, "MOTION\nFrames: 1000000000000\nFrame Time: 0.1\n1 2 3\n"), 8,
       "could hold at most"},
      {"overflowing frame count",
       with_motion(channels3, "MOTION\nFrames: 99999999999999999999999999\nFrame Time: 0.1\n1 2 3\n"), 8,
       "could hold at most"},
      {"negative frame count", with_motion(channels3, "MOTION\nFrames: -3\nFrame Time: 0.1\n"), 8,
       "not a whole number"},
      {"more frames than declared", with_motion(channels3, "MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3\n4 5 6\n"), 11,
       "more frame lines"},
      {"zero frame time", with_motion(channels3, "MOTION\nFrames: 1\nFrame Time: 0\n1 2 3\n"), 9, "not positive"},
      {"OFFSET with two numbers", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n" + channels3 + "}\n" + motion2, 4,
       "OFFSET needs 3 numbers, found 2"},
      {"OFFSET not a number", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 zero 0\n" + channels3 + "}\n" + motion2, 4,
       "'zero' is not a number"},
      {"joint without OFFSET", "HIERARCHY\nROOT Hips\n{\n" + channels3 + "}\n" + motion2, 2, "'Hips' has no OFFSET"},
      {"missing HIERARCHY", "ROOT Hips\n{\n}\n", 1, "expected 'HIERARCHY'"},
      {"no ROOT", "HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 1\n", 2, "no ROOT"},
      {"JOINT without a name", with_motion(channels3 + "  JOINT\n  {\n  OFFSET 0 0 0\n  }\n", motion2), 6,
       "JOINT without a name"},
      {"duplicate joint name", with_motion(channels3 + "  JOINT Hips\n  {\n  OFFSET 0 0 0\n  }\n", motion2), 6,
       "duplicate joint name 'Hips'"},
      {"missing Frame Time", with_motion(channels3, "MOTION\nFrames: 1\n1 2 3\n"), 9, "expected 'Frame'"},
      {"CHANNELS in an End Site",
       with_motion(channels3 + "  End Site\n  {\n  OFFSET 0 0 0\n  CHANNELS 0\n  }\n", motion2), 9,
       "CHANNELS in an End Site"},
  };
  for (const Bad& bad : cases) {
    SCOPED_TRACE(bad.what);
    try {
      parse_bvh(bad.text, "bad.bvh");
      ADD_FAILURE() << "accepted: " << bad.what;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "bad.bvh");
      EXPECT_EQ(e.line(), bad.line) << e.what();
      EXPECT_NE(e.reason().find(bad.message), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("bad.bvh:" + std::to_string(bad.line) + ": ", 0), 0u) << e.what();
    }
  }
}

TEST(BvhMalformed, AbsurdFrameCountIsRejectedBeforeAllocating) {
  // A 10^15-frame claim in a tiny file: rejected at once (an attempt to reserve
  // would throw bad_alloc or take seconds, not an InputError).
  const std::string text =
      "HIERARCHY\nROOT H\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n}\n"
      "MOTION\nFrames: 1000000000000000\nFrame Time: 0.01\n0 0 0 0 0 0\n";
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(parse_bvh(text, "absurd.bvh"), InputError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.5);
}

TEST(BvhMalformed, ReadBvhNamesTheFileForMissingAndTruncatedFiles) {
  EXPECT_THROW(read_bvh("/nonexistent/clip.bvh"), InputError);
  try {
    read_bvh("/nonexistent/clip.bvh");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/clip.bvh"), std::string::npos);
  }
  // The real 131_02 file cut in the middle of its motion data (CRLF lines kept).
  std::ifstream in(data + "mocap/cmu/131_02.bvh", std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(text.size(), 100000u);
  const std::string cut = text.substr(0, text.rfind('\n', text.size() / 2) + 1);
  const std::string path = "/tmp/kcgmm_bvh_test_truncated.bvh";
  {
    std::ofstream out(path, std::ios::binary);
    out << cut;
  }
  try {
    read_bvh(path);
    ADD_FAILURE() << "truncated file accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(e.reason().find("truncated file: 'Frames: 1247'"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(BvhTinyFile, AcceptsCrlfSameLineBracesLowercaseNamesAndMultiWordJointNames) {
  const std::string text =
      "HIERARCHY\r\nROOT Hips {\r\n  OFFSET 0 0 0\r\n  CHANNELS 3 xposition YPOSITION Zposition\r\n"
      "  JOINT Left Up Leg\r\n  {\r\n    offset +1 -2 .5\r\n    channels 1 zrotation\r\n"
      "    End Site\r\n    {\r\n      OFFSET 0 -1 0\r\n    }\r\n  }\r\n}\r\n"
      "MOTION\r\nFrames:\t2\r\nFrame Time:\t0.0333333\r\n1 2 3 90\r\n\r\n4 5 6 0\r\n\r\n";
  const BvhClip clip = parse_bvh(text, "crlf.bvh");
  ASSERT_EQ(clip.joints.size(), 3u);
  EXPECT_EQ(clip.joints[1].name, "Left Up Leg");
  EXPECT_EQ(clip.joints[2].name, "Left Up Leg_end");
  expect_vec(clip.joints[1].offset, {1, -2, 0.5}, "offset");
  EXPECT_EQ(clip.num_frames(), 2u);
  BvhFkOptions options;
  options.z_up = false;
  // Frame 0: root at (1,2,3), leg at +(1,−2,0.5), Rz(90) sends the end's (0,−1,0) to (1,0,0).
  expect_vec(forward_kinematics(clip, 0, options).positions[2], {3, 0, 3.5}, "end");
}

TEST(BvhMalformed, CorruptedCopiesOfARealFileFailCleanlyOrParse) {
  // Deterministic corruptions of the run clip's text (truncations, deleted and
  // replaced bytes): every outcome is a parsed clip or an InputError.
  std::ifstream in(data + "mocap/bandai-namco/dataset-2_run_normal_001.bvh", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(text.size(), 10000u);
  const std::string junk = "{}\n -.eE+x9:";
  std::uint64_t state = 12345;
  auto next = [&] { return state = state * 6364136223846793005ull + 1442695040888963407ull, state >> 33; };
  std::size_t rejected = 0, trials = 300;
  for (std::size_t trial = 0; trial < trials; ++trial) {
    std::string bad = text;
    // Most edits land in the hierarchy (the first ~4 kB), the rest anywhere.
    const std::size_t limit = trial % 3 == 0 ? bad.size() : 4000;
    const std::size_t at = next() % limit;
    switch (trial % 3) {
      case 0:
        bad.resize(at);
        break;
      case 1:
        bad.erase(at, 1 + next() % 8);
        break;
      default:
        bad[at] = junk[next() % junk.size()];
        break;
    }
    try {
      const BvhClip clip = parse_bvh(bad, "corrupt.bvh");
      for (const auto& frame : clip.frames) ASSERT_EQ(frame.size(), clip.num_channels());
    } catch (const InputError& e) {
      ++rejected;
      ASSERT_EQ(e.file(), "corrupt.bvh");
      ASSERT_GT(e.line(), 0) << e.what();
    }
  }
  EXPECT_GT(rejected, trials / 2);
}

TEST(BvhOptions, NonPositiveScaleIsAnOptionError) {
  const BvhClip clip = parse_bvh(tiny, "tiny.bvh");
  BvhFkOptions options;
  options.scale = 0;
  EXPECT_THROW(forward_kinematics(clip, 0, options), OptionError);
  EXPECT_THROW(forward_kinematics(clip, 2, BvhFkOptions{}), OptionError);
}

TEST(BvhOptions, GuessUnitRefusesAnUnknownSkeleton) {
  EXPECT_THROW(guess_unit(parse_bvh(tiny, "tiny.bvh")), InputError);
}

}  // namespace
}  // namespace kcgmm
