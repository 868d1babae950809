// Initialisation: placing the model for the first frame.
//
// The paper sizes and places the model by hand over the first frame. Users with
// one annotated frame have joint positions instead (HumanEva's 15 joints, a
// motion-capture frame, clicks in a viewer): pose_from_points() finds the joint
// angles whose forward kinematics put the model's named points (joints and
// sites, named_points() in pose.hpp) closest to them — a Levenberg–Marquardt fit
// over the root rotation and translation and every joint angle, started from a
// rigid (Kabsch) alignment of the rest pose.
#pragma once

#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/poses.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

struct PointFitReport {
  double rms_error = 0;     // m, over the matched names
  std::size_t matched = 0;  // names present in both the model and the targets
  int iterations = 0;
};

// Throws OptionError when fewer than 3 target names match the model's joints
// and sites (the rigid alignment needs three).
Pose pose_from_points(const Model& model, const std::map<std::string, Vec3>& targets, PointFitReport* report = nullptr);

// The start pose an init file describes: its segments when it has every one of
// the model's segments, otherwise its joints through pose_from_points(). Throws
// InputError(file, ...) when it has neither.
Pose initial_pose(const Model& model, const PoseRecord& record, const std::string& file = "");

// Whether initial_pose() places the model from the record's joints (it lacks
// some segment and has joints).
bool needs_joint_fit(const Model& model, const PoseRecord& record);

// Segment-length calibration from one frame's joints (beyond the paper, which
// sizes the model by hand). For every segment, the two of its named points
// (joint anchors, sites) that have targets and lie farthest apart along its long
// axis give the scale s = target distance / model distance; the segment's shape
// along that axis, its anchors and sites are scaled by s (clamped), so a model
// derived from one body fits another's proportions — e.g. the capture sample's
// torso is 41 cm from pelvis to thorax where the MakeHuman-derived body model's
// is 54 cm. Segments with fewer than two such points keep their size.
struct CalibrationOptions {
  double min_scale = 0.6, max_scale = 1.5;
  double min_separation = 0.05;  // m along the axis for a usable pair
};
struct CalibrationReport {
  std::vector<double> scale;       // per segment (1: unchanged)
  std::vector<std::string> pairs;  // "segment: point-point" used
};
Model calibrate_lengths(const Model& model, const std::map<std::string, Vec3>& targets,
                        const CalibrationOptions& options = {}, CalibrationReport* report = nullptr);
// One line for a log: "segment lengths calibrated to the init joints: torso 0.791 ..." (the
// segments scaled, or "unchanged").
std::string describe(const Model& model, const CalibrationReport& report);

// The model and first-frame pose an init file gives, as `kcgmm track` uses
// them: with an init of joints only (needs_joint_fit) and `calibrate`, the
// segment lengths are first scaled to those joints (calibrate_lengths); then
// initial_pose() places the model. Throws as initial_pose().
//
// An init of joints whose left and right limbs of one pair are labelled the
// other way round (the arms' joints exchanged, a common slip of keypoint
// tools) puts each arm on the wrong side of the torso: no pose of the model
// fits it. With `check_sides`, exchanged_sides() tries every subset of the
// left/right pairs of limbs (a pair: a left_X and a right_X joint on a segment
// without a side, the shoulders, the hips) exchanged — every point of both
// limbs renamed left_ <-> right_ — and keeps the best when the joints then fit
// (pose_from_points' RMS, the lengths first calibrated to them, whatever
// `calibrate` says) at least 2 cm closer and within 0.75 of the RMS as given.
// `joints` is renamed in place. A whole body mirrored fits as well either way
// and is the recovery's (track.hpp).
struct ExchangedSides {
  std::string pair;          // X of left_X / right_X: "shoulder"
  double rms_given = 0;      // m, the joints fitted as given
  double rms_exchanged = 0;  // m, with the pair exchanged
};
std::vector<ExchangedSides> exchanged_sides(const Model& model, std::map<std::string, Vec3>& joints);
// One line for a log: "FILE: the init's limbs below left_X and right_X are exchanged: ...".
std::string describe(const ExchangedSides& exchanged, const std::string& file);

struct StartingPoint {
  Model model;
  Pose pose;
  std::optional<CalibrationReport> calibration;  // set when the lengths were calibrated
  // A joints-only init's joints (a joint convention's targets), with the pairs
  // `exchanged` renamed; empty for an init with every segment, a pose of the
  // model whose joints are the model's.
  std::map<std::string, Vec3> joints;
  std::vector<ExchangedSides> exchanged;
  // A multi-frame init's joints on the frames after the first (key k: the k-th
  // frame after it), each frame's pairs exchanged as `joints`' are found to be:
  // the joint convention is measured on them too (joint_convention_from_init).
  std::map<std::size_t, std::map<std::string, Vec3>> later_joints;
};
StartingPoint starting_point(const Model& model, const PoseRecord& init, const std::string& file = "",
                             bool calibrate = true, bool check_sides = true);

// starting_point() of an init file (a JSON pose object, or JSON lines whose
// first record starts the track), read once. With convention_frames > 1 and a
// joints-only init the file must be JSON lines, and StartingPoint::later_joints
// gets the joints of its records after the first within that many frames of it
// (records without joints, or at or before the first's frame, skipped), each
// frame's pairs exchanged where they fit the model far better so (as the
// first's) when check_sides. Throws InputError(file, ...).
StartingPoint starting_point_from_file(const Model& model, const std::string& file, bool calibrate = true,
                                       bool check_sides = true, std::size_t convention_frames = 1);

}  // namespace kcgmm
