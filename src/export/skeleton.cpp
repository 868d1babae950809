// The BVH/glTF skeleton: the model's joint tree or a humanoid rig (Mixamo or
// Unity bone names), with the model's rest pose or a T-pose (export.hpp).
#include "export/export_internal.hpp"

#include <kcgmm/core/error.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <tuple>

namespace kcgmm {

namespace {

// The far end of a segment without children: opposite its parent joint, or
// along its longest semi-axis for a lone root.
Vec3 far_end(const Segment& segment, const Vec3& anchor) {
  if (anchor.norm() > 0) return -2.0 * anchor;
  int k = 0;
  segment.shape.half_extents.maxCoeff(&k);
  Vec3 e = Vec3::Zero();
  e[k] = segment.shape.half_extents[k];
  return e;
}

int site_index(const Model& model, const std::string& name) {
  for (int s = 0; s < static_cast<int>(model.sites.size()); ++s)
    if (model.sites[s].name == name) return s;
  return -1;
}

void add_segment(const Model& model, int node, std::vector<BvhExportJoint>& out) {
  const int segment = out[node].segment;
  const Vec3 anchor = out[node].anchor;
  bool has_child = false;
  for (int j : model.tree().child_joints[segment]) {
    const Joint& J = model.joints[j];
    BvhExportJoint b;
    b.name = J.name;
    b.parent = node;
    b.offset = J.a_head - anchor;
    b.anchor = J.a_tail;
    b.segment = J.tail;
    b.joint = j;
    out.push_back(b);
    has_child = true;
    add_segment(model, static_cast<int>(out.size()) - 1, out);
  }
  for (int s = 0; s < static_cast<int>(model.sites.size()); ++s) {
    const Site& site = model.sites[s];
    if (site.segment != segment) continue;
    BvhExportJoint b;
    b.name = site.name;
    b.parent = node;
    b.offset = site.offset - anchor;
    b.anchor = site.offset;
    b.segment = segment;
    b.site = s;
    b.end_site = true;
    out.push_back(b);
    has_child = true;
  }
  if (!has_child) {
    BvhExportJoint b;
    b.name = model.segments[segment].name + "_end";
    b.parent = node;
    b.offset = far_end(model.segments[segment], anchor);
    b.anchor = anchor + b.offset;
    b.segment = segment;
    b.end_site = true;
    out.push_back(b);
  }
}

std::vector<BvhExportJoint> model_skeleton(const Model& model) {
  std::vector<BvhExportJoint> out;
  BvhExportJoint root;
  root.name = model.segments[model.root].name;
  // BVH names share one namespace: a joint named like the root segment keeps
  // its name and the root becomes "<root>_root".
  if (model.joint_index(root.name) >= 0) root.name += "_root";
  root.segment = model.root;
  out.push_back(root);
  add_segment(model, 0, out);
  return out;
}

// A humanoid's limb end: the wrist or ankle as a joint (body) or as a site on
// the forearm or shin (body19).
struct LimbEnd {
  int joint = -1, site = -1;
};
LimbEnd limb_end(const Model& model, const std::string& name, int segment) {
  LimbEnd e;
  e.joint = model.joint_index(name);
  if (e.joint >= 0 && model.joints[e.joint].head != segment) e.joint = -1;
  if (e.joint < 0) {
    e.site = site_index(model, name);
    if (e.site >= 0 && model.sites[e.site].segment != segment) e.site = -1;
  }
  return e;
}

// Bone names per rig: {kcgmm point, mixamo, unity}.
struct RigName {
  const char* role;
  const char* mixamo;
  const char* unity;
};
constexpr RigName kRigNames[] = {
    {"hips", "Hips", "Hips"},
    {"spine", "Spine", "Spine"},
    {"neck", "Neck", "Neck"},
    {"head", "Head", "Head"},
    {"left_shoulder", "LeftArm", "LeftUpperArm"},
    {"left_elbow", "LeftForeArm", "LeftLowerArm"},
    {"left_wrist", "LeftHand", "LeftHand"},
    {"right_shoulder", "RightArm", "RightUpperArm"},
    {"right_elbow", "RightForeArm", "RightLowerArm"},
    {"right_wrist", "RightHand", "RightHand"},
    {"left_hip", "LeftUpLeg", "LeftUpperLeg"},
    {"left_knee", "LeftLeg", "LeftLowerLeg"},
    {"left_ankle", "LeftFoot", "LeftFoot"},
    {"right_hip", "RightUpLeg", "RightUpperLeg"},
    {"right_knee", "RightLeg", "RightLowerLeg"},
    {"right_ankle", "RightFoot", "RightFoot"},
};

std::string rig_name(const std::string& role, BoneNames names) {
  for (const RigName& r : kRigNames)
    if (role == r.role) return names == BoneNames::mixamo ? std::string("mixamorig:") + r.mixamo : r.unity;
  throw std::logic_error("rig_name: no bone for " + role);
}

int add(std::vector<BvhExportJoint>& out, BvhExportJoint b) {
  if (b.parent >= 0) b.offset -= out[b.parent].anchor;  // b.offset came as the point in the parent's segment frame
  out.push_back(std::move(b));
  return static_cast<int>(out.size()) - 1;
}

BvhExportJoint bone(std::string name, int parent, int segment, const Vec3& point_in_parent, const Vec3& anchor) {
  BvhExportJoint b;
  b.name = std::move(name);
  b.parent = parent;
  b.segment = segment;
  b.offset = point_in_parent;
  b.anchor = anchor;
  return b;
}

void add_end(std::vector<BvhExportJoint>& out, int parent, const std::string& name, const Vec3& offset, int site = -1) {
  BvhExportJoint b = bone(name, parent, out[parent].segment, out[parent].anchor + offset, out[parent].anchor + offset);
  b.end_site = true;
  b.site = site;
  add(out, b);
}

// Mixamo / Unity rig on a humanoid model (is_humanoid holds).
std::vector<BvhExportJoint> humanoid_skeleton(const Model& model, BoneNames names) {
  std::vector<BvhExportJoint> out;
  const int torso = model.root;
  const int pelvis = site_index(model, "pelvis");
  BvhExportJoint hips = bone(rig_name("hips", names), -1, torso, Vec3::Zero(), model.sites[pelvis].offset);
  hips.site = pelvis;
  const int h = add(out, hips);
  const int spine = add(out, bone(rig_name("spine", names), h, torso, Vec3::Zero(), Vec3::Zero()));

  auto joint_bone = [&](const std::string& role, int parent) {
    const int j = model.joint_index(role);
    const Joint& J = model.joints[j];
    BvhExportJoint b = bone(rig_name(role, names), parent, J.tail, J.a_head, J.a_tail);
    b.joint = j;
    return add(out, b);
  };
  const int neck = joint_bone("neck", spine);
  const Joint& N = model.joints[model.joint_index("neck")];
  const int head = add(out, bone(rig_name("head", names), neck, N.tail, 0.5 * N.a_tail, 0.5 * N.a_tail));
  const int head_site = site_index(model, "head");
  add_end(out, head, "head", model.sites[head_site].offset - out[head].anchor, head_site);

  // A limb: upper bone, lower bone, end bone (joint, or a rigid bone at the
  // end site with a stub: half the lower bone further, or 10 cm forward).
  auto limb = [&](const std::string& side, const char* upper, const char* lower, const char* end, int parent) {
    const int u = joint_bone(side + upper, parent);
    const int l = joint_bone(side + lower, u);
    const int lower_segment = out[l].segment;
    const LimbEnd e = limb_end(model, side + end, lower_segment);
    if (e.joint >= 0) {
      const int k = joint_bone(side + end, l);
      const Joint& J = model.joints[e.joint];
      bool has_site = false;
      for (int s = 0; s < static_cast<int>(model.sites.size()); ++s)
        if (model.sites[s].segment == J.tail) {
          add_end(out, k, model.sites[s].name, model.sites[s].offset - J.a_tail, s);
          has_site = true;
        }
      if (!has_site) add_end(out, k, model.segments[J.tail].name + "_end", far_end(model.segments[J.tail], J.a_tail));
    } else {
      const Vec3 at = model.sites[e.site].offset;
      BvhExportJoint b = bone(rig_name(side + end, names), l, lower_segment, at, at);
      b.site = e.site;
      const int k = add(out, b);
      const bool arm = std::string(end) == "wrist";
      const Vec3 stub = arm ? Vec3(0.5 * out[k].offset) : Vec3(0, -0.1, 0);
      add_end(out, k, model.sites[e.site].name + "_end", stub);
    }
  };
  for (const std::string side : {"left_", "right_"}) limb(side, "shoulder", "elbow", "wrist", spine);
  for (const std::string side : {"left_", "right_"}) limb(side, "hip", "knee", "ankle", h);
  return out;
}

// The T-pose: each arm bone turned (the shortest way) from its rest direction
// to the horizontal line through the shoulders, outward, the hand then rolled
// about itself so that the palm faces down; each leg bone turned to straight down
// (kcgmm's −z). The rest of the body keeps the model's rest.
void make_t_pose(const Model& model, std::vector<BvhExportJoint>& skeleton) {
  // Every segment's rotation in the model's rest pose is the identity (model.hpp),
  // so rest directions are segment-frame vectors.
  const Vec3 left_shoulder = model.joints[model.joint_index("left_shoulder")].a_head;
  const Vec3 right_shoulder = model.joints[model.joint_index("right_shoulder")].a_head;
  Vec3 lateral = left_shoulder - right_shoulder;  // toward the body's left
  lateral.z() = 0;
  lateral.normalize();
  const Vec3 forward = lateral.cross(Vec3::UnitZ());  // the way the body faces (body: −y)
  auto is_hand = [](const std::string& point) { return point == "left_wrist" || point == "right_wrist"; };
  auto target_of = [&](const std::string& point) -> Vec3 {
    const bool left = point.rfind("left_", 0) == 0, right = point.rfind("right_", 0) == 0;
    if (!left && !right) return Vec3::Zero();
    const std::string role = point.substr(left ? 5 : 6);
    if (role == "shoulder" || role == "elbow" || role == "wrist") return left ? lateral : Vec3(-lateral);
    if (role == "hip" || role == "knee") return -Vec3::UnitZ();
    return Vec3::Zero();
  };
  for (std::size_t k = 0; k < skeleton.size(); ++k) {
    BvhExportJoint& b = skeleton[k];
    if (b.end_site) continue;
    const std::string point = b.joint >= 0  ? model.joints[b.joint].name
                              : b.site >= 0 ? model.sites[b.site].name
                                            : std::string();
    const Vec3 target = target_of(point);
    if (target.isZero()) continue;
    // The bone: to the first child joint, else to the first end site.
    int child = -1;
    for (std::size_t c = k + 1; c < skeleton.size(); ++c)
      if (skeleton[c].parent == static_cast<int>(k) &&
          (child < 0 || (skeleton[child].end_site && !skeleton[c].end_site)))
        child = static_cast<int>(c);
    if (child < 0) continue;
    const Mat3 onto = Eigen::Quaterniond::FromTwoVectors(skeleton[child].offset, target).toRotationMatrix();
    b.rest = onto;
    if (!is_hand(point)) continue;
    // Hands: rolled about the bone so that the palms, forward in the model's
    // rest (anatomical position), face down (a pronated forearm; the upper
    // arm and forearm keep the elbow's hinge vertical, as in Mixamo's T-pose).
    const Vec3 palm = onto * forward, down = -Vec3::UnitZ();
    const Vec3 p = (palm - palm.dot(target) * target), d = (down - down.dot(target) * target);
    const double angle = std::atan2(target.dot(p.cross(d)), p.dot(d));
    b.rest = Eigen::AngleAxisd(angle, target).toRotationMatrix() * onto;
  }
}

}  // namespace

const char* to_string(BoneNames names) {
  switch (names) {
    case BoneNames::kcgmm:
      return "kcgmm";
    case BoneNames::mixamo:
      return "mixamo";
    case BoneNames::unity:
      return "unity";
  }
  return "?";
}

BoneNames parse_bone_names(const std::string& name) {
  if (name == "kcgmm") return BoneNames::kcgmm;
  if (name == "mixamo") return BoneNames::mixamo;
  if (name == "unity") return BoneNames::unity;
  throw OptionError("bone names: unknown '" + name + "' (expected kcgmm, mixamo or unity)");
}

RestPose parse_rest_pose(const std::string& name) {
  if (name == "auto") return RestPose::automatic;
  if (name == "tpose") return RestPose::t_pose;
  if (name == "model") return RestPose::model;
  throw OptionError("rest pose: unknown '" + name + "' (expected auto, tpose or model)");
}

bool is_humanoid(const Model& model, std::string* why) {
  auto fail = [&](const std::string& what) {
    if (why) *why = "model '" + model.name + "' is not a humanoid body: " + what;
    return false;
  };
  for (const char* site : {"pelvis", "head"}) {
    const int s = site_index(model, site);
    if (s < 0) return fail(std::string("no site '") + site + "'");
    if (std::string(site) == "pelvis" && model.sites[s].segment != model.root)
      return fail("site 'pelvis' is not on the root segment");
  }
  const int neck = model.joint_index("neck");
  if (neck < 0) return fail("no joint 'neck'");
  if (model.joints[neck].head != model.root) return fail("joint 'neck' does not start on the root segment");
  if (site_index(model, "head") >= 0 && model.sites[site_index(model, "head")].segment != model.joints[neck].tail)
    return fail("site 'head' is not on the segment the neck moves");
  for (const std::string side : {"left_", "right_"}) {
    for (const auto& [upper, lower, end] :
         {std::tuple{"shoulder", "elbow", "wrist"}, std::tuple{"hip", "knee", "ankle"}}) {
      const int u = model.joint_index(side + upper), l = model.joint_index(side + lower);
      if (u < 0) return fail("no joint '" + side + upper + "'");
      if (l < 0) return fail("no joint '" + side + lower + "'");
      if (model.joints[u].head != model.root)
        return fail("joint '" + side + upper + "' does not start on the root segment");
      if (model.joints[l].head != model.joints[u].tail)
        return fail("joint '" + side + lower + "' does not follow '" + side + upper + "'");
      const LimbEnd e = limb_end(model, side + end, model.joints[l].tail);
      if (e.joint < 0 && e.site < 0)
        return fail("no joint or site '" + side + end + "' on the segment '" + side + lower + "' moves");
    }
  }
  return true;
}

std::vector<BvhExportJoint> bvh_skeleton(const Model& model, const ExportOptions& options) {
  std::string why;
  const bool humanoid = is_humanoid(model, &why);
  if (options.bone_names != BoneNames::kcgmm && !humanoid)
    throw OptionError(std::string("bone names ") + to_string(options.bone_names) + ": " + why +
                      " (use the model's own names, kcgmm)");
  if (options.rest == RestPose::t_pose && !humanoid) throw OptionError("rest pose tpose: " + why + " (use model)");
  std::vector<BvhExportJoint> skeleton =
      options.bone_names == BoneNames::kcgmm ? model_skeleton(model) : humanoid_skeleton(model, options.bone_names);
  const bool t_pose = options.rest == RestPose::t_pose || (options.rest == RestPose::automatic && humanoid);
  if (t_pose) make_t_pose(model, skeleton);
  return skeleton;
}

namespace exporting {

Mat3 bvh_frame(const BvhExportJoint& b, const Pose& pose) { return pose.components[b.segment].R * b.rest.transpose(); }

Mat3 bvh_local_rotation(const std::vector<BvhExportJoint>& skeleton, std::size_t k, const Pose& pose) {
  const BvhExportJoint& b = skeleton[k];
  if (b.parent < 0) return bvh_frame(b, pose);
  return bvh_frame(skeleton[b.parent], pose).transpose() * bvh_frame(b, pose);
}

Vec3 bvh_root_position(const BvhExportJoint& root, const Pose& pose) {
  const ComponentState& c = pose.components[root.segment];
  return c.mu + c.R * root.anchor;
}

Vec3 bvh_rest_offset(const std::vector<BvhExportJoint>& skeleton, std::size_t k) {
  const BvhExportJoint& b = skeleton[k];
  if (b.parent < 0) return Vec3::Zero();
  Vec3 v = skeleton[b.parent].rest * b.offset;
  // A bone turned onto an axis: the other components are rounding (1e-17), written as 0.
  for (int i = 0; i < 3; ++i)
    if (std::abs(v[i]) < 1e-12 * v.norm()) v[i] = 0;
  return v;
}

}  // namespace exporting

}  // namespace kcgmm
