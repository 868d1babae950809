// BVH motion capture: reading, forward kinematics, and the HumanEva joints.
//
// A BVH file has a HIERARCHY (a tree of joints, each with an OFFSET from its
// parent in the parent's frame and an ordered list of CHANNELS, 0..6 of
// Xposition Yposition Zposition Xrotation Yrotation Zrotation; leaves are
// "End Site" with an OFFSET only) and a MOTION section (Frames: N, Frame Time: t,
// then N lines of one value per channel, joints in file order, each joint's
// channels in its listed order). Angles in the file are degrees, lengths are in
// the file's own unit (see BvhUnit).
//
// Forward kinematics. Joint j with parent p has the local transform
//     T_j = Trans(t_j) · Rot(R_j),
//     R_j = R_c1 · R_c2 · R_c3   (rotation channels composed in the order listed,
//                                 i.e. intrinsic: "Zrotation Xrotation Yrotation"
//                                 is Rz(z) Rx(x) Ry(y)),
// and the world transform W_j = W_p · T_j, so the joint's world position is
//     x_j = x_p + R_p^world t_j,   R_j^world = R_p^world R_j.
// The translation t_j is the OFFSET when the joint has no position channels.
// When it has some, BvhPositionMode says what they mean:
//   replace: each position channel replaces that component of the OFFSET. This
//            is the usual root convention (CMU: root OFFSET 0, the channels are the
//            world position) and the Bandai-Namco convention, where every joint
//            carries position channels that equal its bone vector.
//   add:     t_j = OFFSET + channels (some exporters write the root this way).
// An end site's position is x_p + R_p^world OFFSET; its rotation is its parent's.
//
// World frame. BVH is Y-up. With z_up (the default) positions and rotations are
// turned into kcgmm's Z-up world by the proper rotation C = Rx(+90°):
//     (x, y, z)_bvh → (x, −z, y),   x_world = C x_bvh,   R_world = C R_bvh,
// which keeps the frame right-handed (det C = +1) and sends BVH up (+Y) to +Z,
// so left stays left. The rotations are the joints' frames expressed in that
// world (their local axes are still the file's). scale turns file units into
// metres (e.g. unit_scale(BvhUnit::centimetre) = 0.01); rotations do not scale.
//
// Errors: read_bvh throws kcgmm::InputError "file:line: reason" for a missing
// file or any syntax, count or value problem, and never allocates more frames
// than the bytes left in the file could hold.
#pragma once

#include <kcgmm/core/rotation.hpp>

#include <cstddef>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace kcgmm {

enum class BvhChannel { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

// "Xposition", ..., "Zrotation" as written in BVH files.
const char* channel_name(BvhChannel channel);

struct BvhJoint {
  // End sites are named "<parent>_end" (BVH gives them no name).
  std::string name;
  int parent = -1;                   // index into BvhClip::joints; −1 for a root
  Vec3 offset = Vec3::Zero();        // from the parent, in the parent's frame (file units)
  std::vector<BvhChannel> channels;  // in file order; empty for end sites
  bool end_site = false;
  int first_channel = 0;  // index of channels[0] within a frame's values
  int line = 0;           // line of the ROOT/JOINT/End Site keyword
};

struct BvhClip {
  std::string file;
  // Depth-first in file order (a parent always precedes its children); end
  // sites included, marked end_site.
  std::vector<BvhJoint> joints;
  double frame_time = 0;  // seconds per frame
  // frames[f][c]: value of channel c in frame f (degrees or file units); every
  // row has num_channels() values.
  std::vector<std::vector<double>> frames;

  std::size_t num_frames() const { return frames.size(); }
  // 1 / frame_time, as a whole number of Hz when within 1e-4 (relative) of one:
  // BVH writes Frame Time with a few digits (0.0333333 for 30 Hz).
  double frame_rate() const;
  std::size_t num_channels() const;
  // Joints that are not end sites.
  std::size_t num_joints() const;
  std::size_t num_end_sites() const { return joints.size() - num_joints(); }
  // Index of the joint (or end site) with that exact name, −1 when absent.
  int find_joint(const std::string& name) const;
  // Indices of the direct children of joint j, in file order.
  std::vector<int> children(int j) const;
};

// Reads and validates a BVH file (LF or CRLF; keywords and channel names are
// matched case-insensitively). Throws InputError naming the file and line.
BvhClip read_bvh(const std::string& path);
// The same from text in memory; `file` names it in errors.
BvhClip parse_bvh(std::string_view text, const std::string& file = "<input>");

enum class BvhPositionMode { replace, add };

struct BvhFkOptions {
  double scale = 1.0;  // metres per file unit
  bool z_up = true;    // (x, y, z)_bvh → (x, −z, y); false keeps the file's Y-up axes
  BvhPositionMode position_mode = BvhPositionMode::replace;
  // Why the options are invalid (scale not finite and positive); empty when valid.
  [[nodiscard]] std::string validate() const;
};

// World positions (metres after scale) and orientations of every joint and end
// site, indexed like BvhClip::joints.
struct BvhPose {
  std::vector<Vec3> positions;
  std::vector<Mat3> rotations;
};

// Forward kinematics of one frame. Throws OptionError for a bad frame index.
BvhPose forward_kinematics(const BvhClip& clip, std::size_t frame, const BvhFkOptions& options = {});
// The same for explicit channel values (values.size() == clip.num_channels()).
BvhPose forward_kinematics(const BvhClip& clip, std::span<const double> values, const BvhFkOptions& options = {});
// The skeleton with no channels applied: every translation is the OFFSET and
// every rotation the identity (for Bandai files this is not a standing pose:
// their bones point along local X).
BvhPose rest_pose(const BvhClip& clip, const BvhFkOptions& options = {});

// Length units found in BVH files, as metres per unit (unit_scale).
//   cmu: the CMU database's ASF length unit, inch / 0.45 = 0.056444 m.
enum class BvhUnit { metre, decimetre, centimetre, millimetre, inch, foot, cmu };
double unit_scale(BvhUnit unit);
const char* unit_name(BvhUnit unit);

// Guesses the clip's unit from the size of its skeleton, which must be a body
// with a known HumanEva naming (see humaneva_joints) or a hand whose joints are
// named WRIST ... MIDDLE_* (ManipNet). Body: the bone path from the head to an
// ankle (pose-independent, about 1.5 m for an adult); hand: the bone path from
// the wrist to the last middle-finger joint (about 0.17 m). The unit whose
// metres are nearest in ratio wins; the candidates are at least 1.77× apart
// (cmu vs dm), so a skeleton 1.33× off the typical size still gets its unit.
// Throws InputError when the skeleton is neither.
BvhUnit guess_unit(const BvhClip& clip);
double guess_scale(const BvhClip& clip);

// The 15 HumanEva joints: pelvis, thorax, head, left_/right_ shoulder, elbow,
// wrist, hip, knee, ankle. pelvis is the hips (root) joint, thorax the base of
// the neck, head the far end of the head bone (the head joint's first child: its
// end site, or its child joint). Known namings:
//   CMU "3ds Max" (131_02):    Hips, Neck, Head, LeftShoulder, LeftElbow, LeftWrist,
//                              LeftHip, LeftKnee, LeftAnkle (and Right...)
//   CMU "MotionBuilder" (01_01): Hips, Neck1, Head, LeftArm, LeftForeArm, LeftHand,
//                              LeftUpLeg, LeftLeg, LeftFoot
//   Bandai-Namco:              Hips, Neck, Head, UpperArm_L, LowerArm_L, Hand_L,
//                              UpperLeg_L, LowerLeg_L, Foot_L (and _R)
// Throws InputError when the skeleton matches none of them.
std::map<std::string, int> humaneva_joint_indices(const BvhClip& clip);
std::map<std::string, Vec3> humaneva_joints(const BvhClip& clip, const BvhPose& pose);
// Name of the matched naming ("cmu-3dsmax", "cmu-motionbuilder", "bandai"); throws like above.
std::string humaneva_naming(const BvhClip& clip);

}  // namespace kcgmm
