// What a BVH skeleton is: its HumanEva joints under the known namings, and its
// length unit guessed from its size.
#include <kcgmm/core/bvh.hpp>
#include <kcgmm/core/error.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>

namespace kcgmm {

namespace {

constexpr std::array<const char*, 15> humaneva_names = {"pelvis",      "thorax",     "head",           "left_shoulder",
                                                        "left_elbow",  "left_wrist", "right_shoulder", "right_elbow",
                                                        "right_wrist", "left_hip",   "left_knee",      "left_ankle",
                                                        "right_hip",   "right_knee", "right_ankle"};

struct Naming {
  const char* id;
  const char* description;
  // BVH joint names in the order of humaneva_names; "head" names the head
  // joint, whose first child is the head's far end.
  std::array<const char*, 15> joints;
};

const std::array<Naming, 3>& namings() {
  static const std::array<Naming, 3> table = {{
      {"cmu-3dsmax",
       "CMU \"3ds Max\" (LeftHip, LeftKnee, LeftAnkle, LeftShoulder, LeftElbow, LeftWrist, Neck, Head)",
       {"Hips", "Neck", "Head", "LeftShoulder", "LeftElbow", "LeftWrist", "RightShoulder", "RightElbow", "RightWrist",
        "LeftHip", "LeftKnee", "LeftAnkle", "RightHip", "RightKnee", "RightAnkle"}},
      {"cmu-motionbuilder",
       "CMU \"MotionBuilder\" (LeftUpLeg, LeftLeg, LeftFoot, LeftArm, LeftForeArm, LeftHand, Neck1, Head)",
       {"Hips", "Neck1", "Head", "LeftArm", "LeftForeArm", "LeftHand", "RightArm", "RightForeArm", "RightHand",
        "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot"}},
      {"bandai",
       "Bandai-Namco (UpperLeg_L, LowerLeg_L, Foot_L, UpperArm_L, LowerArm_L, Hand_L, Neck, Head)",
       {"Hips", "Neck", "Head", "UpperArm_L", "LowerArm_L", "Hand_L", "UpperArm_R", "LowerArm_R", "Hand_R",
        "UpperLeg_L", "LowerLeg_L", "Foot_L", "UpperLeg_R", "LowerLeg_R", "Foot_R"}},
  }};
  return table;
}

int missing_count(const BvhClip& clip, const Naming& naming) {
  int missing = 0;
  for (const char* name : naming.joints) {
    int j = clip.find_joint(name);
    if (j < 0 || clip.joints[j].end_site) ++missing;
  }
  return missing;
}

const Naming& match_naming(const BvhClip& clip) {
  const Naming* best = nullptr;
  int best_missing = std::numeric_limits<int>::max();
  for (const Naming& naming : namings()) {
    int missing = missing_count(clip, naming);
    if (missing == 0) return naming;
    if (missing < best_missing) {
      best_missing = missing;
      best = &naming;
    }
  }
  std::string missing_names;
  for (const char* name : best->joints)
    if (clip.find_joint(name) < 0) missing_names += std::string(missing_names.empty() ? "" : ", ") + name;
  std::string root = clip.joints.empty() ? "" : clip.joints.front().name;
  throw InputError(clip.file, "no known HumanEva joint mapping for this skeleton (root '" + root +
                                  "'); known namings: CMU 3ds Max, CMU MotionBuilder, Bandai-Namco; the nearest, " +
                                  best->description + ", lacks " + missing_names);
}

// Sum of bone lengths (|OFFSET|) on the tree path between joints a and b.
double path_length(const BvhClip& clip, int a, int b) {
  std::vector<int> ancestors_a;
  for (int j = a; j >= 0; j = clip.joints[j].parent) ancestors_a.push_back(j);
  double length_b = 0;
  int common = b;
  while (std::find(ancestors_a.begin(), ancestors_a.end(), common) == ancestors_a.end()) {
    if (clip.joints[common].parent < 0) return std::numeric_limits<double>::infinity();  // different roots
    length_b += clip.joints[common].offset.norm();
    common = clip.joints[common].parent;
  }
  double length_a = 0;
  for (int j = a; j != common; j = clip.joints[j].parent) length_a += clip.joints[j].offset.norm();
  return length_a + length_b;
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::map<std::string, int> humaneva_joint_indices(const BvhClip& clip) {
  const Naming& naming = match_naming(clip);
  std::map<std::string, int> out;
  for (std::size_t k = 0; k < humaneva_names.size(); ++k) {
    int j = clip.find_joint(naming.joints[k]);
    if (std::string(humaneva_names[k]) == "head") {
      std::vector<int> children = clip.children(j);
      if (!children.empty()) j = children.front();
    }
    out[humaneva_names[k]] = j;
  }
  return out;
}

std::map<std::string, Vec3> humaneva_joints(const BvhClip& clip, const BvhPose& pose) {
  if (pose.positions.size() != clip.joints.size())
    throw OptionError("humaneva_joints: pose has " + std::to_string(pose.positions.size()) +
                      " positions for a skeleton of " + std::to_string(clip.joints.size()));
  std::map<std::string, Vec3> out;
  for (const auto& [name, j] : humaneva_joint_indices(clip)) out[name] = pose.positions[j];
  return out;
}

std::string humaneva_naming(const BvhClip& clip) { return match_naming(clip).id; }

double unit_scale(BvhUnit unit) {
  switch (unit) {
    case BvhUnit::metre:
      return 1.0;
    case BvhUnit::decimetre:
      return 0.1;
    case BvhUnit::centimetre:
      return 0.01;
    case BvhUnit::millimetre:
      return 0.001;
    case BvhUnit::inch:
      return 0.0254;
    case BvhUnit::foot:
      return 0.3048;
    case BvhUnit::cmu:
      return 0.0254 / 0.45;
  }
  return 1.0;
}

const char* unit_name(BvhUnit unit) {
  switch (unit) {
    case BvhUnit::metre:
      return "m";
    case BvhUnit::decimetre:
      return "dm";
    case BvhUnit::centimetre:
      return "cm";
    case BvhUnit::millimetre:
      return "mm";
    case BvhUnit::inch:
      return "in";
    case BvhUnit::foot:
      return "ft";
    case BvhUnit::cmu:
      return "cmu";
  }
  return "?";
}

BvhUnit guess_unit(const BvhClip& clip) {
  // Typical sizes in metres: an adult's bone path top-of-head (or head joint)
  // → ankle, and a hand's wrist → last middle-finger joint.
  constexpr double body_path_m = 1.5;
  constexpr double hand_path_m = 0.17;
  double length = 0, target = 0;
  bool body = false;
  for (const Naming& naming : namings()) body = body || missing_count(clip, naming) == 0;
  if (body) {
    auto joints = humaneva_joint_indices(clip);
    length = std::max(path_length(clip, joints["head"], joints["left_ankle"]),
                      path_length(clip, joints["head"], joints["right_ankle"]));
    target = body_path_m;
  } else {
    int wrist = -1, middle = -1;
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
      std::string name = upper(clip.joints[j].name);
      if (clip.joints[j].end_site) continue;
      if (wrist < 0 && name.find("WRIST") != std::string::npos) wrist = static_cast<int>(j);
      if (name.rfind("MIDDLE", 0) == 0) middle = static_cast<int>(j);  // the last one, deepest in file order
    }
    if (wrist < 0 || middle < 0)
      throw InputError(clip.file,
                       "cannot guess the length unit: the skeleton is neither a body with a known naming "
                       "nor a hand with WRIST and MIDDLE_* joints; give the scale explicitly");
    length = path_length(clip, wrist, middle);
    target = hand_path_m;
  }
  if (!(length > 0) || !std::isfinite(length))
    throw InputError(clip.file, "cannot guess the length unit: the skeleton's bones have no length");
  BvhUnit best = BvhUnit::metre;
  double best_error = std::numeric_limits<double>::infinity();
  for (BvhUnit unit : {BvhUnit::metre, BvhUnit::decimetre, BvhUnit::centimetre, BvhUnit::millimetre, BvhUnit::inch,
                       BvhUnit::foot, BvhUnit::cmu}) {
    double error = std::abs(std::log(length * unit_scale(unit) / target));
    if (error < best_error) {
      best_error = error;
      best = unit;
    }
  }
  return best;
}

double guess_scale(const BvhClip& clip) { return unit_scale(guess_unit(clip)); }

}  // namespace kcgmm
