// Retargeting a BVH clip onto the MakeHuman skeleton through anatomical segment
// frames (synth/body.hpp explains the method).
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/body.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kcgmm {

namespace {

enum Point {
  kPelvis,
  kHipL,
  kHipR,
  kKneeL,
  kKneeR,
  kAnkleL,
  kAnkleR,
  kToeL,
  kToeR,
  kThorax,
  kSkull,
  kHeadTop,
  kShoulderL,
  kShoulderR,
  kElbowL,
  kElbowR,
  kWristL,
  kWristR,
  kHandL,
  kHandR,
  kNumPoints
};

// How a segment's secondary (twist reference) vector is made from the points.
enum class Secondary { trunk_up, forward_lower, forward_upper, left_lower };

struct SegmentSpec {
  const char* name;
  Point from, to;  // primary = to − from (pelvis and chest: across the body)
  Secondary secondary;
  int parent;  // segment index, −1 for the pelvis
};

enum Segment {
  kPelvisSeg,
  kChest,
  kNeck,
  kHead,
  kUpperArmL,
  kLowerArmL,
  kHandSegL,
  kUpperArmR,
  kLowerArmR,
  kHandSegR,
  kThighL,
  kShinL,
  kFootL,
  kThighR,
  kShinR,
  kFootR,
  kNumSegments
};

const std::array<SegmentSpec, kNumSegments>& segment_specs() {
  static const std::array<SegmentSpec, kNumSegments> specs = {{
      {"pelvis", kHipR, kHipL, Secondary::trunk_up, -1},
      {"chest", kShoulderR, kShoulderL, Secondary::trunk_up, kPelvisSeg},
      {"neck", kThorax, kSkull, Secondary::forward_upper, kChest},
      {"head", kSkull, kHeadTop, Secondary::forward_upper, kNeck},
      {"left_upper_arm", kShoulderL, kElbowL, Secondary::forward_upper, kChest},
      {"left_lower_arm", kElbowL, kWristL, Secondary::forward_upper, kUpperArmL},
      {"left_hand", kWristL, kHandL, Secondary::forward_upper, kLowerArmL},
      {"right_upper_arm", kShoulderR, kElbowR, Secondary::forward_upper, kChest},
      {"right_lower_arm", kElbowR, kWristR, Secondary::forward_upper, kUpperArmR},
      {"right_hand", kWristR, kHandR, Secondary::forward_upper, kLowerArmR},
      {"left_thigh", kHipL, kKneeL, Secondary::forward_lower, kPelvisSeg},
      {"left_shin", kKneeL, kAnkleL, Secondary::forward_lower, kThighL},
      {"left_foot", kAnkleL, kToeL, Secondary::left_lower, kShinL},
      {"right_thigh", kHipR, kKneeR, Secondary::forward_lower, kPelvisSeg},
      {"right_shin", kKneeR, kAnkleR, Secondary::forward_lower, kThighR},
      {"right_foot", kAnkleR, kToeR, Secondary::left_lower, kShinR},
  }};
  return specs;
}

using Points = std::array<Vec3, kNumPoints>;

// Columns: the unit primary, the secondary made orthogonal to it, their cross
// product. `quality` gets |secondary ⊥ primary| / |secondary| (0: undefined twist).
Mat3 frame_from(const Vec3& primary, const Vec3& secondary, double* quality = nullptr) {
  const Vec3 e1 = primary.normalized();
  Vec3 e2 = secondary - secondary.dot(e1) * e1;
  const double s = secondary.norm();
  if (quality) *quality = s > 0 ? e2.norm() / s : 0.0;
  if (e2.norm() < 1e-12) {
    // Any perpendicular; weighted zero by the caller.
    e2 = std::abs(e1.x()) < 0.9 ? Vec3(Vec3::UnitX() - e1.x() * e1) : Vec3(Vec3::UnitY() - e1.y() * e1);
  }
  e2.normalize();
  Mat3 F;
  F.col(0) = e1;
  F.col(1) = e2;
  F.col(2) = e1.cross(e2);
  return F;
}

Vec3 secondary_vector(Secondary kind, const Points& p) {
  const Vec3 up = p[kThorax] - p[kPelvis];
  switch (kind) {
    case Secondary::trunk_up:
      return up;
    case Secondary::forward_lower:
      return (p[kHipL] - p[kHipR]).normalized().cross(up.normalized());
    case Secondary::forward_upper:
      return (p[kShoulderL] - p[kShoulderR]).normalized().cross(up.normalized());
    case Secondary::left_lower:
      return p[kHipL] - p[kHipR];
  }
  return up;
}

// Anatomical frames of every segment; a degenerate segment (zero-length bone)
// takes its parent's frame.
std::array<Mat3, kNumSegments> segment_frames(const Points& p, const std::array<bool, kNumSegments>& degenerate,
                                              std::array<double, kNumSegments>* quality = nullptr) {
  std::array<Mat3, kNumSegments> F;
  for (int s = 0; s < kNumSegments; ++s) {
    const SegmentSpec& spec = segment_specs()[s];
    if (degenerate[s]) {
      F[s] = F[spec.parent];
      if (quality) (*quality)[s] = (*quality)[spec.parent];
      continue;
    }
    double q = 0;
    F[s] = frame_from(p[spec.to] - p[spec.from], secondary_vector(spec.secondary, p), &q);
    if (quality) (*quality)[s] = q;
  }
  return F;
}

// Lowest common ancestor of clip joints.
int common_ancestor(const BvhClip& clip, const std::vector<int>& joints) {
  std::vector<int> path;
  for (int j = joints.front(); j >= 0; j = clip.joints[j].parent) path.push_back(j);
  for (int candidate : path) {
    bool all = true;
    for (int other : joints) {
      bool found = false;
      for (int j = other; j >= 0; j = clip.joints[j].parent)
        if (j == candidate) found = true;
      all = all && found;
    }
    if (all) return candidate;
  }
  return -1;
}

// How each MakeHuman bone gets its rotation.
struct BoneRule {
  enum Kind { inherit, direct, blend } kind = inherit;
  int segment = -1;
  double fraction = 0;  // blend: pelvis → chest
  bool half_twist = false;
};

}  // namespace

struct BvhRetargeter::Data {
  std::array<int, kNumPoints> clip_point{};        // clip joint per point
  std::array<int, kNumSegments> clip_joint{};      // rotation source per segment
  std::array<bool, kNumSegments> degenerate{};     // in the clip
  std::array<Mat3, kNumSegments> makehuman_frame;  // F_s^MH
  std::vector<BoneRule> rules;                     // per MakeHuman bone
  std::vector<Vec3> twist_axis;                    // per bone: unit rest direction
  Vec3 makehuman_pelvis = Vec3::Zero();            // rest hip midpoint
  BvhFkOptions fk;

  Points clip_points(const BvhPose& pose) const {
    Points p;
    for (int k = 0; k < kNumPoints; ++k)
      if (k != kPelvis) p[k] = pose.positions[clip_point[k]];
    p[kPelvis] = 0.5 * (p[kHipL] + p[kHipR]);
    return p;
  }
};

namespace {

Points makehuman_points(const MakeHumanBody& body, const SkeletonPose& pose) {
  auto head = [&](const char* name) {
    const int b = body.bone_index(name);
    if (b < 0) throw InputError(body.directory, std::string("the MakeHuman skeleton has no bone '") + name + "'");
    return pose.heads[b];
  };
  Points p;
  p[kHipL] = head("upperleg01.L");
  p[kHipR] = head("upperleg01.R");
  p[kPelvis] = 0.5 * (p[kHipL] + p[kHipR]);
  p[kKneeL] = head("lowerleg01.L");
  p[kKneeR] = head("lowerleg01.R");
  p[kAnkleL] = head("foot.L");
  p[kAnkleR] = head("foot.R");
  for (int side = 0; side < 2; ++side) {
    Vec3 sum = Vec3::Zero();
    for (int toe = 1; toe <= 5; ++toe)
      sum += head(("toe" + std::to_string(toe) + "-1." + (side == 0 ? "L" : "R")).c_str());
    p[side == 0 ? kToeL : kToeR] = sum / 5.0;
  }
  p[kThorax] = head("neck01");
  p[kSkull] = head("head");
  p[kHeadTop] = bone_tail(body, pose, body.bone_index("head"));
  p[kShoulderL] = head("upperarm01.L");
  p[kShoulderR] = head("upperarm01.R");
  p[kElbowL] = head("lowerarm01.L");
  p[kElbowR] = head("lowerarm01.R");
  p[kWristL] = head("wrist.L");
  p[kWristR] = head("wrist.R");
  p[kHandL] = head("finger3-1.L");
  p[kHandR] = head("finger3-1.R");
  return p;
}

std::vector<BoneRule> bone_rules(const MakeHumanBody& body) {
  const std::map<std::string, int> direct = {
      {"root", kPelvisSeg},
      {"pelvis.L", kPelvisSeg},
      {"pelvis.R", kPelvisSeg},
      {"spine05", kPelvisSeg},
      {"spine02", kChest},
      {"spine01", kChest},
      {"neck01", kNeck},
      {"neck02", kNeck},
      {"neck03", kNeck},
      {"head", kHead},
      {"upperarm01.L", kUpperArmL},
      {"upperarm02.L", kUpperArmL},
      {"lowerarm01.L", kLowerArmL},
      {"lowerarm02.L", kLowerArmL},
      {"wrist.L", kHandSegL},
      {"upperarm01.R", kUpperArmR},
      {"upperarm02.R", kUpperArmR},
      {"lowerarm01.R", kLowerArmR},
      {"lowerarm02.R", kLowerArmR},
      {"wrist.R", kHandSegR},
      {"upperleg01.L", kThighL},
      {"upperleg02.L", kThighL},
      {"lowerleg01.L", kShinL},
      {"lowerleg02.L", kShinL},
      {"foot.L", kFootL},
      {"upperleg01.R", kThighR},
      {"upperleg02.R", kThighR},
      {"lowerleg01.R", kShinR},
      {"lowerleg02.R", kShinR},
      {"foot.R", kFootR},
  };
  std::vector<BoneRule> rules(body.bones.size());
  int found = 0;
  for (std::size_t b = 0; b < body.bones.size(); ++b) {
    const std::string& name = body.bones[b].name;
    if (const auto it = direct.find(name); it != direct.end()) {
      const bool first_of_two = name.rfind("upperarm01", 0) == 0 || name.rfind("lowerarm01", 0) == 0 ||
                                name.rfind("upperleg01", 0) == 0 || name.rfind("lowerleg01", 0) == 0;
      rules[b] = {BoneRule::direct, it->second, 0, first_of_two};
      ++found;
    } else if (name == "spine04") {
      rules[b] = {BoneRule::blend, -1, 1.0 / 3.0, false};
      ++found;
    } else if (name == "spine03") {
      rules[b] = {BoneRule::blend, -1, 2.0 / 3.0, false};
      ++found;
    }
  }
  if (found != static_cast<int>(direct.size()) + 2)
    throw InputError(body.directory,
                     "the skeleton lacks some of MakeHuman's default bones (root, spine01-05, neck01-03, "
                     "head, upper/lower arm and leg bones, wrists, feet)");
  if (body.bones.front().name != "root") throw InputError(body.directory, "the skeleton's root bone is not 'root'");
  return rules;
}

// The clip joint that carries each point; throws when one is missing.
std::array<int, kNumPoints> clip_points_of(const BvhClip& clip) {
  const std::map<std::string, int> he = humaneva_joint_indices(clip);
  std::array<int, kNumPoints> p{};
  p[kPelvis] = he.at("pelvis");
  p[kHipL] = he.at("left_hip");
  p[kHipR] = he.at("right_hip");
  p[kKneeL] = he.at("left_knee");
  p[kKneeR] = he.at("right_knee");
  p[kAnkleL] = he.at("left_ankle");
  p[kAnkleR] = he.at("right_ankle");
  p[kThorax] = he.at("thorax");
  p[kHeadTop] = he.at("head");
  p[kSkull] = clip.joints[he.at("head")].parent;
  p[kShoulderL] = he.at("left_shoulder");
  p[kShoulderR] = he.at("right_shoulder");
  p[kElbowL] = he.at("left_elbow");
  p[kElbowR] = he.at("right_elbow");
  p[kWristL] = he.at("left_wrist");
  p[kWristR] = he.at("right_wrist");
  auto first_child = [&](int j, const char* what) {
    const std::vector<int> c = clip.children(j);
    if (c.empty()) throw InputError(clip.file, "joint '" + clip.joints[j].name + "' has no child for the " + what);
    return c.front();
  };
  p[kToeL] = first_child(p[kAnkleL], "toe");
  p[kToeR] = first_child(p[kAnkleR], "toe");
  // The hand's far end: down the first-child chain past zero-length links
  // (CMU: wrist → lhand (0) → LFingers); Bandai's hands end at the wrist.
  for (int side = 0; side < 2; ++side) {
    int j = p[side == 0 ? kWristL : kWristR];
    for (int step = 0; step < 3; ++step) {
      const std::vector<int> c = clip.children(j);
      if (c.empty()) break;
      j = c.front();
      if (clip.joints[j].offset.norm() > 0) break;
    }
    p[side == 0 ? kHandL : kHandR] = j;
  }
  return p;
}

}  // namespace

const std::vector<std::string>& body_segment_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const SegmentSpec& s : segment_specs()) n.push_back(s.name);
    return n;
  }();
  return names;
}

std::string RetargetOptions::validate() const {
  if (!(clip_scale >= 0) || !std::isfinite(clip_scale) || clip_scale > 1e3)
    return "retarget clip_scale must be between 0 (0: guess) and 1000 metres per clip unit, got " +
           io::format_double(clip_scale);
  return {};
}

BvhRetargeter::BvhRetargeter(const MakeHumanBody& body, const BvhClip& clip, const RetargetOptions& options)
    : body_(&body), clip_(&clip) {
  throw_if_invalid(options.validate());
  if (clip.num_frames() == 0) throw InputError(clip.file, "the clip has no frames");
  auto data = std::make_shared<Data>();
  naming_ = humaneva_naming(clip);
  data->clip_point = clip_points_of(clip);
  clip_scale_ = options.clip_scale > 0 ? options.clip_scale : guess_scale(clip);
  data->fk.scale = clip_scale_;
  data->fk.z_up = true;

  // Which clip joint carries each segment, and which segments have no length.
  const BvhPose rest = rest_pose(clip, data->fk);
  const Points rest_points = data->clip_points(rest);
  const double size =
      (rest_points[kHeadTop] - rest_points[kAnkleL]).norm() + (rest_points[kThorax] - rest_points[kPelvis]).norm();
  for (int s = 0; s < kNumSegments; ++s) {
    const SegmentSpec& spec = segment_specs()[s];
    if (s == kPelvisSeg) {
      data->clip_joint[s] = data->clip_point[kPelvis];
    } else if (s == kChest) {
      data->clip_joint[s] = common_ancestor(
          clip, {data->clip_point[kShoulderL], data->clip_point[kShoulderR], data->clip_point[kThorax]});
      if (data->clip_joint[s] < 0) throw InputError(clip.file, "the shoulders and the neck have no common ancestor");
    } else {
      const double length = (rest_points[spec.to] - rest_points[spec.from]).norm();
      data->degenerate[s] = !(length > 1e-6 * std::max(size, 1e-9));
      data->clip_joint[s] =
          data->degenerate[s] ? data->clip_point[spec.from] : clip.joints[data->clip_point[spec.to]].parent;
    }
    if (data->clip_joint[s] < 0)
      throw InputError(clip.file, std::string("no joint carries the ") + spec.name + " segment");
  }

  // MakeHuman side.
  data->rules = bone_rules(body);
  for (const MakeHumanBone& b : body.bones) {
    const Vec3 d = b.tail - b.head;
    data->twist_axis.push_back(d.norm() > 0 ? Vec3(d.normalized()) : Vec3::UnitZ());
  }
  const SkeletonPose mh_rest = rest_skeleton(body);
  const Points mh = makehuman_points(body, mh_rest);
  data->makehuman_pelvis = mh[kPelvis];
  data->makehuman_frame = segment_frames(mh, std::array<bool, kNumSegments>{});

  // Scale: leg length (hip-knee-ankle, both legs averaged).
  auto leg = [](const Points& p) {
    return 0.5 * ((p[kKneeL] - p[kHipL]).norm() + (p[kAnkleL] - p[kKneeL]).norm() + (p[kKneeR] - p[kHipR]).norm() +
                  (p[kAnkleR] - p[kKneeR]).norm());
  };
  const Points first_points = data->clip_points(forward_kinematics(clip, 0, data->fk));
  const double clip_leg = leg(first_points);
  if (!(clip_leg > 0)) throw InputError(clip.file, "the clip's legs have no length");
  scale_ = leg(mh) / clip_leg;

  // Calibration: which poses show the clip's anatomical frames.
  bool use_rest = options.calibration == RetargetCalibration::rest;
  if (options.calibration == RetargetCalibration::automatic) {
    const Vec3 up = (rest_points[kThorax] - rest_points[kPelvis]).normalized();
    const Vec3 leg_l = (rest_points[kAnkleL] - rest_points[kHipL]).normalized();
    const Vec3 leg_r = (rest_points[kAnkleR] - rest_points[kHipR]).normalized();
    const Vec3 head = (rest_points[kHeadTop] - rest_points[kThorax]);
    use_rest =
        up.z() > 0.9 && leg_l.z() < -0.8 && leg_r.z() < -0.8 && (head.norm() == 0 || head.normalized().z() > 0.5);
  }
  rest_calibrated_ = use_rest;
  std::vector<std::size_t> calibration_frames;
  if (!use_rest) {
    const std::size_t n = clip.num_frames(), step = std::max<std::size_t>(1, n / 400);
    for (std::size_t f = 0; f < n; f += step) calibration_frames.push_back(f);
  }
  std::array<Mat3, kNumSegments> sum;
  std::array<double, kNumSegments> total{};
  for (Mat3& m : sum) m.setZero();
  auto accumulate = [&](const BvhPose& pose) {
    std::array<double, kNumSegments> quality{};
    const auto F = segment_frames(data->clip_points(pose), data->degenerate, &quality);
    for (int s = 0; s < kNumSegments; ++s) {
      const double w = quality[s] * quality[s];
      sum[s] += w * pose.rotations[data->clip_joint[s]].transpose() * F[s];
      total[s] += w;
    }
  };
  if (use_rest) {
    accumulate(rest);
  } else {
    for (std::size_t f : calibration_frames) accumulate(forward_kinematics(clip, f, data->fk));
  }
  local_frames_.resize(kNumSegments);
  for (int s = 0; s < kNumSegments; ++s) {
    if (!(total[s] > 1e-9))
      throw InputError(clip.file, std::string("cannot calibrate the ") + segment_specs()[s].name +
                                      " segment: its twist reference is parallel to the bone in every " +
                                      (use_rest ? "rest pose" : "frame"));
    local_frames_[s] = so3::project(sum[s] / total[s]);
  }
  data_ = std::move(data);
}

std::vector<Mat3> BvhRetargeter::bone_rotations(std::size_t frame) const {
  if (frame >= clip_->num_frames())
    throw OptionError("BvhRetargeter: frame " + std::to_string(frame) + " of " + std::to_string(clip_->num_frames()));
  const BvhPose pose = forward_kinematics(*clip_, frame, data_->fk);
  std::array<Mat3, kNumSegments> G;
  for (int s = 0; s < kNumSegments; ++s)
    G[s] = pose.rotations[data_->clip_joint[s]] * local_frames_[s] * data_->makehuman_frame[s].transpose();
  const Vec3 bend = so3::log(G[kPelvisSeg].transpose() * G[kChest]);
  std::vector<Mat3> out(body_->bones.size());
  for (std::size_t b = 0; b < body_->bones.size(); ++b) {
    const BoneRule& rule = data_->rules[b];
    const int parent = body_->bones[b].parent;
    switch (rule.kind) {
      case BoneRule::direct:
        out[b] = G[rule.segment];
        break;
      case BoneRule::blend:
        out[b] = G[kPelvisSeg] * so3::exp(rule.fraction * bend);
        break;
      case BoneRule::inherit:
        out[b] = parent < 0 ? G[kPelvisSeg] : out[parent];
        break;
    }
    if (rule.half_twist && parent >= 0) {
      // The first of a limb's two bones takes half of the limb's twist about
      // the bone relative to its parent (what MakeHuman's 01/02 bones are for),
      // so linear blend skinning does not pinch the joint. Rotating about its
      // own axis leaves the bone's direction and tail where they were.
      const Eigen::Quaterniond q(out[parent].transpose() * out[b]);
      const Vec3& axis = data_->twist_axis[b];
      const double theta = 2 * std::atan2(q.vec().dot(axis), q.w());
      out[b] = out[b] * so3::axis_angle(axis, -0.5 * theta);
    }
  }
  return out;
}

SkeletonPose BvhRetargeter::pose(std::size_t frame) const {
  const std::vector<Mat3> rotations = bone_rotations(frame);
  const Points p = data_->clip_points(forward_kinematics(*clip_, frame, data_->fk));
  // The hip midpoint is rigid with the root bone (root and pelvis.L/R share the
  // pelvis rotation), so place the root's head to put it at scale · clip's.
  const Vec3 target = scale_ * p[kPelvis];
  const Vec3 root_head = target - rotations[0] * (data_->makehuman_pelvis - body_->bones[0].head);
  return pose_skeleton(*body_, rotations, root_head);
}

std::vector<Mat3> BvhRetargeter::clip_segment_frames(std::size_t frame) const {
  const auto F = segment_frames(data_->clip_points(forward_kinematics(*clip_, frame, data_->fk)), data_->degenerate);
  return std::vector<Mat3>(F.begin(), F.end());
}

std::map<std::string, Vec3> BvhRetargeter::clip_joints(std::size_t frame) const {
  return humaneva_joints(*clip_, forward_kinematics(*clip_, frame, data_->fk));
}

}  // namespace kcgmm
