// Retargeting ManipNet finger motion capture onto the hand model.
//
// The clip (data/hand/manipnet/cup1_rightHand.bvh) has ROOT WRIST and, per
// digit, a chain of 3-channel joints whose local frames are not those of our
// segments (its rest pose, all rotations zero, is not a natural hand: the thumb
// zig-zags and the MCP frames are rolled by about 180°). So we do not copy local
// Euler angles. We match bone directions instead, which the joint positions fix
// whatever the frames are, and solve for our joint angles by inverse kinematics.
//
// 1. Wrist frame. In WRIST's local frame the fingers point along −x (wrist to
//    middle MCP is (−1.07, 0.02, 0.04)), the thumb and index lie on +y, and
//    the fingers flex toward −z. That is a mirror image of a right hand (for a
//    right hand palmar = thumb-side × finger direction = +y × −x = +z): the file
//    comes from Unity, whose axes are left-handed. Our palm frame (hand.yaml:
//    fingers +y, thumb side +x, palmar +z) is therefore
//        p_palm = M p_wrist,   M = [[0, 1, 0], [−1, 0, 0], [0, 0, −1]]   (det −1),
//    i.e. x_palm = y_wrist, y_palm = −x_wrist, z_palm = −z_wrist.
// 2. World. Unity's left-handed Y-up world becomes our right-handed Z-up world by
//    swapping y and z, S = [[1,0,0],[0,0,1],[0,1,0]] (det −1). The palm rotation
//    is R_palm = S W Mᵀ (W: WRIST's world rotation in the file; det +1), its centre
//    μ_palm = S x_WRIST·scale − R_palm·o_wrist with o_wrist the model's "wrist" site,
//    and the whole track is shifted so frame 0's palm centre is the model's rest
//    centre. scale is guess_scale(clip) (decimetres for this clip).
// 3. Bone targets, in the palm frame (M Wᵀ times the world vector):
//      our segment          ManipNet bone
//      <f>_proximal         <F>_MCP → <F>_PIP_FE        F = INDEX, MIDDLE, RING, PINKY
//      <f>_middle           <F>_PIP_FE → <F>_DIP_FE     f = index, middle, ring, little
//      <f>_distal           R(<F>_DIP_FE) · û(<F>_DIP_FE)
//      thumb_metacarpal     THUMB_CMC_AA → THUMB_MCP_FE (CMC_FE and CMC_AA are the
//                           two rotations of the carpometacarpal joint)
//      thumb_proximal       THUMB_MCP_FE → THUMB_IP_FE
//      thumb_distal         R(THUMB_IP_FE) · û(THUMB_IP_FE)
//    The clip's end sites have zero offsets, so the last bone of each digit has
//    no end point: we take its direction to be its joint's OFFSET direction û
//    (the previous bone's direction in the previous frame) turned by the last
//    joint's world rotation R, i.e. we assume a zero local rotation there means
//    a straight joint. For the fingers' PIP joints, where this can be checked, a
//    zero rotation is within 7.6° of straight; for the thumb it is unverified.
// 4. Angles. Per digit, the chain palm → proximal → middle → distal (thumb: CMC
//    spherical, MCP and IP revolute; fingers: MCP Hardy-Spicer flexion then
//    abduction, PIP and DIP revolute) is solved by bounded Levenberg-Marquardt:
//    minimise Σ |R_seg b_seg − d_seg|² over the chain's angles within each joint's
//    range (b_seg: the segment's bone axis, from its proximal joint toward its
//    centre), plus (0.2·θx)² on the thumb CMC twist, which bone directions leave
//    free when the thumb is straight. Each frame starts from the previous
//    frame's angles, so the motion stays continuous. Range limits are honoured
//    inside the solve (the other angles of the chain compensate where they can),
//    not by clamping afterwards.
#include "hand_joints.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/hand.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace kcgmm {

namespace {

constexpr double kTwistWeight = 0.2;

const Mat3& wrist_to_palm() {
  static const Mat3 M = (Mat3() << 0, 1, 0, -1, 0, 0, 0, 0, -1).finished();
  return M;
}
const Mat3& unity_to_world() {
  static const Mat3 S = (Mat3() << 1, 0, 0, 0, 0, 1, 0, 1, 0).finished();
  return S;
}

// The direction of a segment's bone in its own frame: from the joint that
// carries it toward its centre.
Vec3 bone_axis(const Model& model, const Joint& J) {
  const Vec3 v = -J.a_tail;
  if (v.norm() > 1e-12) return v.normalized();
  Vec3 axis = Vec3::Zero();
  axis[model.segments[J.tail].shape.axis] = 1;
  return axis;
}

// One digit: joints from the palm outward, each with the target direction of
// its tail segment (palm frame).
struct Chain {
  std::vector<int> joints;
  std::vector<int> offset;  // first parameter of each joint
  std::vector<Vec3> axes;   // bone_axis of each tail
  int size = 0;
  std::vector<double> lower, upper;
  std::vector<double> params;  // warm start, then the solution
};

Chain make_chain(const Model& model, const std::vector<int>& joints,
                 const std::vector<std::vector<std::array<double, 2>>>& ranges) {
  Chain c;
  c.joints = joints;
  for (int j : joints) {
    c.offset.push_back(c.size);
    c.axes.push_back(bone_axis(model, model.joints[j]));
    for (const auto& r : ranges[j]) {
      c.lower.push_back(r[0]);
      c.upper.push_back(r[1]);
      c.params.push_back(std::clamp(0.0, r[0], r[1]));
      ++c.size;
    }
  }
  return c;
}

Eigen::VectorXd chain_residual(const Model& model, const Chain& c, const std::vector<Vec3>& targets,
                               const Eigen::VectorXd& p) {
  const int n_twist = model.joints[c.joints[0]].type == JointType::spherical ? 1 : 0;
  Eigen::VectorXd r(3 * c.joints.size() + n_twist);
  Mat3 R = Mat3::Identity();
  for (std::size_t k = 0; k < c.joints.size(); ++k) {
    const Joint& J = model.joints[c.joints[k]];
    R = R * relative_rotation(J, std::span<const double>(p.data() + c.offset[k], degrees_of_freedom(J.type)));
    r.segment<3>(3 * k) = R * c.axes[k] - targets[k];
  }
  if (n_twist) r[r.size() - 1] = kTwistWeight * p[c.offset[0]];
  return r;
}

// Bounded Levenberg-Marquardt: parameters at a bound whose gradient points out
// of the box are held fixed for the step; the step is projected onto the box.
void solve_chain(const Model& model, Chain& c, const std::vector<Vec3>& targets) {
  const int n = c.size;
  Eigen::VectorXd p = Eigen::Map<const Eigen::VectorXd>(c.params.data(), n);
  Eigen::VectorXd r = chain_residual(model, c, targets, p);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  for (int iteration = 0; iteration < 60; ++iteration) {
    Eigen::MatrixXd J(r.size(), n);
    constexpr double h = 1e-6;
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd a = p, b = p;
      a[i] += h;
      b[i] -= h;
      J.col(i) = (chain_residual(model, c, targets, a) - chain_residual(model, c, targets, b)) / (2 * h);
    }
    const Eigen::VectorXd g = J.transpose() * r;
    std::vector<int> free;
    for (int i = 0; i < n; ++i) {
      const bool at_lower = p[i] <= c.lower[i] + 1e-12 && g[i] > 0;
      const bool at_upper = p[i] >= c.upper[i] - 1e-12 && g[i] < 0;
      if (!at_lower && !at_upper) free.push_back(i);
    }
    if (free.empty()) break;
    const int m = static_cast<int>(free.size());
    Eigen::MatrixXd A(m, m);
    Eigen::VectorXd gf(m);
    for (int a = 0; a < m; ++a) {
      gf[a] = g[free[a]];
      for (int b = 0; b < m; ++b) A(a, b) = J.col(free[a]).dot(J.col(free[b]));
    }
    bool improved = false;
    double step_size = 0;
    for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
      Eigen::MatrixXd Al = A;
      Al.diagonal().array() += lambda * (1.0 + A.diagonal().array());
      const Eigen::VectorXd delta = Al.ldlt().solve(-gf);
      Eigen::VectorXd q = p;
      for (int a = 0; a < m; ++a) q[free[a]] = std::clamp(p[free[a]] + delta[a], c.lower[free[a]], c.upper[free[a]]);
      const Eigen::VectorXd rq = chain_residual(model, c, targets, q);
      const double cq = rq.squaredNorm();
      if (cq < cost) {
        step_size = (q - p).lpNorm<Eigen::Infinity>();
        p = q;
        r = rq;
        cost = cq;
        lambda = std::max(lambda / 3, 1e-9);
        improved = true;
      } else {
        lambda *= 4;
      }
    }
    if (!improved || step_size < 1e-9) break;
  }
  for (int i = 0; i < n; ++i) c.params[i] = p[i];
}

// The clip's joints, by ManipNet's names.
struct ManipNetHand {
  int wrist = -1;
  int thumb_aa = -1, thumb_mcp = -1, thumb_ip = -1;
  std::array<std::array<int, 3>, 4> fingers{};  // MCP, PIP_FE, DIP_FE
};

ManipNetHand find_manipnet_joints(const BvhClip& clip) {
  auto find = [&](const std::string& name) {
    const int j = clip.find_joint(name);
    if (j < 0 || clip.joints[j].end_site)
      throw InputError(clip.file,
                       "not a ManipNet hand clip: no joint " + name +
                           " (expected WRIST, THUMB_CMC_FE/_CMC_AA/_MCP_FE/_IP_FE, INDEX..PINKY_MCP/_PIP_FE/_DIP_FE)");
    return j;
  };
  ManipNetHand h;
  h.wrist = find("WRIST");
  find("THUMB_CMC_FE");
  h.thumb_aa = find("THUMB_CMC_AA");
  h.thumb_mcp = find("THUMB_MCP_FE");
  h.thumb_ip = find("THUMB_IP_FE");
  constexpr std::array<const char*, 4> kDigits = {"INDEX", "MIDDLE", "RING", "PINKY"};
  for (int f = 0; f < 4; ++f) {
    const std::string d = kDigits[f];
    h.fingers[f] = {find(d + "_MCP"), find(d + "_PIP_FE"), find(d + "_DIP_FE")};
  }
  for (int j : {h.thumb_ip, h.fingers[0][2], h.fingers[1][2], h.fingers[2][2], h.fingers[3][2]})
    if (clip.joints[j].offset.norm() < 1e-12)
      throw InputError(clip.file, "joint " + clip.joints[j].name + " has a zero OFFSET: its bone has no direction",
                       clip.joints[j].line);
  return h;
}

}  // namespace

std::vector<JointAngles> bvh_hand_motion(const Model& model, const BvhClip& clip, int frames) {
  const synth::HandJoints hand = synth::find_hand_joints(model, "BVH hand motion");
  int wrist_site = -1;
  for (int s = 0; s < int(model.sites.size()); ++s)
    if (model.sites[s].name == "wrist" && model.sites[s].segment == model.root) wrist_site = s;
  if (wrist_site < 0)
    throw OptionError("BVH hand motion needs a site 'wrist' on the root segment of model '" + model.name + "'");
  const ManipNetHand data = find_manipnet_joints(clip);
  if (frames < 0) throw OptionError("BVH hand motion: frames must be >= 0 (0: all), got " + std::to_string(frames));
  if (clip.num_frames() == 0) throw InputError(clip.file, "the clip has no frames");
  if (std::size_t(frames) > clip.num_frames())
    throw InputError(clip.file, "the clip has " + std::to_string(clip.num_frames()) + " frames, " +
                                    std::to_string(frames) + " were asked for");
  const std::size_t count = frames == 0 ? clip.num_frames() : std::size_t(frames);

  BvhFkOptions fk;
  fk.scale = guess_scale(clip);
  fk.z_up = false;  // the axes are mapped here (S), not by the reader's Rx(90°)

  const auto ranges = joint_ranges(model);
  std::vector<Chain> chains;
  chains.push_back(make_chain(model, {hand.thumb_cmc, hand.thumb_mcp, hand.thumb_ip}, ranges));
  for (const auto& F : hand.fingers) chains.push_back(make_chain(model, {F.mcp, F.pip, F.dip}, ranges));

  const Mat3& M = wrist_to_palm();
  const Mat3& S = unity_to_world();
  const Vec3 wrist_offset = model.sites[wrist_site].offset;
  std::vector<JointAngles> motion;
  motion.reserve(count);
  for (std::size_t f = 0; f < count; ++f) {
    const BvhPose pose = forward_kinematics(clip, f, fk);
    const Mat3& W = pose.rotations[data.wrist];
    auto to_palm = [&](const Vec3& world, const char* what) {
      const Vec3 v = M * (W.transpose() * world);
      if (!(v.norm() > 1e-12) || !v.allFinite())
        throw InputError(clip.file, "frame " + std::to_string(f) + ": " + what + " has no direction");
      return Vec3(v.normalized());
    };
    auto bone = [&](int from, int to) { return to_palm(pose.positions[to] - pose.positions[from], "a bone"); };
    auto last_bone = [&](int joint) {
      return to_palm(pose.rotations[joint] * clip.joints[joint].offset.normalized(), "a last bone");
    };

    JointAngles q = zero_angles(model);
    const std::vector<Vec3> thumb = {bone(data.thumb_aa, data.thumb_mcp), bone(data.thumb_mcp, data.thumb_ip),
                                     last_bone(data.thumb_ip)};
    solve_chain(model, chains[0], thumb);
    for (int d = 0; d < 4; ++d) {
      const auto& F = data.fingers[d];
      solve_chain(model, chains[1 + d], {bone(F[0], F[1]), bone(F[1], F[2]), last_bone(F[2])});
    }
    for (const Chain& c : chains)
      for (std::size_t k = 0; k < c.joints.size(); ++k) {
        auto& a = q.angles[c.joints[k]];
        for (std::size_t i = 0; i < a.size(); ++i) a[i] = c.params[c.offset[k] + i];
      }
    q.root_rotation = so3::project(S * W * M.transpose());
    q.root_center = S * pose.positions[data.wrist] - q.root_rotation * wrist_offset;
    if (!q.root_center.allFinite()) throw InputError(clip.file, "frame " + std::to_string(f) + ": wrist not finite");
    motion.push_back(clamp_to_ranges(model, std::move(q)));
  }
  const Vec3 shift = model.rest_centers[model.root] - motion.front().root_center;
  for (JointAngles& q : motion) q.root_center += shift;
  return motion;
}

std::vector<JointAngles> bvh_hand_motion(const Model& model, const std::string& bvh_path, int frames) {
  return bvh_hand_motion(model, read_bvh(bvh_path), frames);
}

}  // namespace kcgmm
