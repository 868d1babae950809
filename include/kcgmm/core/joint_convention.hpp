// A user's joint convention (beyond the paper; issue 11 item 6).
//
// Another lab's "pelvis" or "head" is not the model's: the capture sample's
// head is the base of the skull where the body model's `head` is the top of
// it, its pelvis sits centimetres from the midpoint of the model's hips. Such a
// difference is a fixed offset in the frame of the segment the point moves with.
// As OpenSim's scaling registers markers on a body, an init of joints gives it:
// each init joint u against the model's point p of the same name at a reference
// pose, the difference δ = u − p expressed in the frame of every segment the
// point belongs to — a joint both of its segments (joint_position() averages
// their two ends), a site its own —, d_o = R_oᵀ δ. Every reported point is then
//
//   p' = p + (1/n) Σ_o R_o d_o,
//
// which is u at the reference pose and turns with the segments afterwards.
//
// The reference pose is the first frame fitted by EM from the init (where the
// model really sits on the voxels; what `kcgmm track` uses), or the init pose
// itself (pose_from_points(): only what the kinematic fit cannot absorb).
//
// A wrong reference (the first frame fitted into a ghost volume, an arm
// swapped) must not bake in a wrong offset: an offset longer than max_fraction
// times its segment's length (a joint: the shorter of its two segments; the
// length is the shape's longest extent) is refused — that point stays in the
// model's convention — and the report says so. A wrong init that the tracker's
// first-frame recovery search corrects (turned 180 deg, limbs swapped) gives no
// offset at all (joint_convention_from_init, track.hpp), and neither does an
// init whose left and right are the fit's opposites: an init joint left_X
// nearer the fit's right_X than its own (or the other way) — a mirrored init
// fitted as given, or a fit turned about the init — is not a convention.
#pragma once

#include <kcgmm/core/pose.hpp>

#include <map>
#include <string>
#include <vector>

namespace kcgmm {

struct JointConventionOptions {
  double max_fraction = 0.75;  // of the segment's length: longer offsets are refused
  // A left_X and a right_X offset pooled as mirror images: each side's the
  // mean of its own and the other's mirrored across the model's x = 0 plane,
  // when the model is its own mirror image there (the `body` models: every
  // segment's rest rotation the identity, x the body's left-right axis). A
  // skeleton's joints are defined alike on both sides (a lab's marker set, a
  // keypoint tool's), and one frame's fit puts each side's joint a little off
  // in its own way: the mean halves the variance of that noise where it is
  // independent between the sides. A body held differently on its two sides
  // for the whole clip (a fighting stance) is fitted with a different error on
  // each, and the mean then gives each side half of the other's
  // (docs/measurements.md, "Left and right pooled"). An offset refused on either
  // side is not pooled.
  bool pool_sides = true;
  std::string validate() const;
};

// One reported point's offset.
struct JointOffset {
  std::string name;           // the joint or site (named_points())
  std::vector<int> segments;  // its segments: a joint's head and tail, a site's one
  std::vector<Vec3> local;    // d_o, the offset in each segment's frame (m)
  double length = 0;          // |δ| at the reference pose (m)
  double bound = 0;           // max_fraction × the segment's length (m)
  bool refused = false;       // length > bound: not applied
};

// The offsets of every init joint that names a model point (refused ones
// included, for the report). Empty: the model's convention.
struct JointConvention {
  std::vector<JointOffset> offsets;
  std::vector<std::string> unmatched;  // init joints that name no model point (ignored)
  // Why no offset was estimated at all: the first frame's recovery search
  // replaced the init's fit (joint_convention_from_init), or the init's left
  // and right are the fit's opposites (estimate_joint_convention). Empty otherwise.
  std::string not_estimated;
  // Frames the offsets were measured on (joint_convention_from_init with later
  // frames: each component the median over them), and the later frames left out
  // because their fit had the init's left and right the other way round.
  std::size_t frames = 1;
  std::size_t frames_left_out = 0;
  std::size_t pooled_pairs = 0;  // left/right pairs pooled (JointConventionOptions::pool_sides)
  bool empty() const;            // nothing applied
};

// δ of every init joint at `reference`. Throws OptionError on bad options.
JointConvention estimate_joint_convention(const Model& model, const Pose& reference,
                                          const std::map<std::string, Vec3>& joints,
                                          const JointConventionOptions& options = {});

// Moves `points` (named_points() of `pose`, by name) into the convention.
void apply_joint_convention(const Model& model, const Pose& pose, const JointConvention& convention,
                            std::map<std::string, Vec3>& points);

// One line for stderr: every offset in cm with its segment, the refused ones
// with their bound.
std::string describe(const Model& model, const JointConvention& convention);

}  // namespace kcgmm
