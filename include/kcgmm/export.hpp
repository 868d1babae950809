// Exporting a poses file (poses.hpp) to formats other tools read: BVH motion
// capture, CSV tables and glTF 2.0 scenes. Format details: docs/export.md.
//
// BVH. The skeleton is the model's joint tree rooted at the root segment. The
// ROOT sits at the root segment's centre and carries 6 channels (Xposition
// Yposition Zposition Zrotation Yrotation Xrotation); every other BVH joint sits
// at a model joint j and is named after it, its parent being the BVH joint that
// starts j's head segment. So a BVH joint "is" the segment it starts (j's tail):
// its OFFSET is the vector from the parent's point to j in the head's frame,
//     OFFSET_j = a_head(j) − anchor(parent),
// anchor = 0 for the root (its centre) and a_tail of the parent's own joint
// otherwise; its local rotation is the relative rotation of the two segments,
//     R_local = R_headᵀ R_tail,
// written as "Zrotation Yrotation Xrotation" (R = Rz Ry Rx, the convention of
// euler::to_matrix, so the conversion is exact, gimbal lock included). The
// BVH joint's 3 channels hold that rotation whatever the joint type: an
// estimate that violates its joint's constraints keeps its segment rotations.
// End Sites are the model's sites (OFFSET = site offset − anchor), plus one at
// the far end (−2·anchor) of a segment that has neither child joints nor sites.
// Lengths are metres. With y_up (the default) the file is in BVH's usual Y-up
// axes: every vector is written as Cᵀ v and every rotation as Cᵀ R C, with
// C = Rx(+90°) the map read_bvh's z_up applies, so read_bvh + forward_kinematics
// (bvh.hpp) give back kcgmm's Z-up positions. Frame Time = 1 / frame_rate.
//
// CSV. One header line, then one row per record: frame, then
// <point>_x,<point>_y,<point>_z (m) for every model joint then every site (the
// poses file's values), then <joint>_<angle> in degrees for every joint's
// joint_angles() (names from angle_names(): flexion, abduction, twist), then
// iterations and objective when any record has them (empty cells where a record
// lacks them). Numbers are written shortest-round-trip (std::to_chars).
//
// glTF. A scene whose top node "kcgmm" turns kcgmm's Z-up world into glTF's
// Y-up (rotation Cᵀ; identity without y_up). Its children, in kcgmm's world
// coordinates (m):
//   "segment-<name>"    per segment: translation μ_i, rotation R_i, animated;
//                       child "ellipsoid-<name>": a unit-sphere mesh scaled by
//                       ellipsoid_sigmas·sqrt(Λ_i) along the segment's axes;
//   "joint-<root>"      the skeleton, the BVH hierarchy above as nodes: the root
//                       at the root centre (translation and rotation animated),
//                       "joint-<name>" per model joint (translation OFFSET,
//                       rotation R_local animated), "site-<name>" per site
//                       (static); joint and site nodes show a small marker sphere.
// (Names use "-", not ":", which three.js strips from node names.)
// One animation "motion": key k of every sampler at time k / frame_rate (record
// k of the file), LINEAR, translation and rotation channels. A path ending in
// .glb is written as binary glTF, anything else as .gltf with the buffer
// embedded (base64).
#pragma once

#include <kcgmm/poses.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace kcgmm {

enum class ExportFormat { bvh, csv, gltf };

const char* to_string(ExportFormat format);
// "bvh", "csv", "gltf"; throws OptionError for anything else.
ExportFormat parse_export_format(const std::string& name);

struct ExportOptions {
  double frame_rate = 60.0;       // Hz: BVH Frame Time and glTF key times
  double ellipsoid_sigmas = 2.0;  // glTF: ellipsoid semi-axes = this · sqrt(Λ)
  bool y_up = true;               // BVH and glTF: write in the formats' Y-up axes
  // Throws OptionError naming the field (frame rate or sigmas not finite and
  // positive).
  void validate() const;
};

// The records of a poses file with their model and poses.
struct PoseSequence {
  std::string file;  // for messages
  Model model;
  std::vector<PoseRecord> records;  // in file order
  std::vector<Pose> poses;          // pose_from_record of each record
};

// Checks the records against the model (every joint, site and segment present,
// finite, rotations) and builds the poses. Throws InputError(file, ...) naming
// the frame and what is wrong, also for no records at all.
PoseSequence make_pose_sequence(const Model& model, std::vector<PoseRecord> records, const std::string& file = "");
// Reads a poses file. The model is `model` (a built-in name or a model file)
// when given, else the records' "model" field (which must be present and the
// same in every record). Throws InputError naming the file for an empty,
// malformed or inconsistent file.
PoseSequence read_pose_sequence(const std::string& poses_path, const std::string& model = "");

// The BVH skeleton's joints as written: depth-first, end sites included.
struct BvhExportJoint {
  std::string name;            // model joint, root segment, site, or "<segment>_end"
  int parent = -1;             // index in the list, −1 for the root
  Vec3 offset = Vec3::Zero();  // from the parent, in the parent segment's frame (m, model axes)
  int segment = -1;            // the segment this joint starts (for end sites: the parent's)
  int joint = -1;              // the model joint (−1 for the root and end sites)
  int site = -1;               // the model site (end sites made from sites)
  bool end_site = false;
};
std::vector<BvhExportJoint> bvh_skeleton(const Model& model);

std::string bvh_text(const PoseSequence& sequence, const ExportOptions& options = {});
std::string csv_text(const PoseSequence& sequence);
// Writes the glTF scene (.glb: binary). Throws InputError(path, ...) when it
// cannot be written.
void write_gltf(const std::string& path, const PoseSequence& sequence, const ExportOptions& options = {});

struct ExportReport {
  std::string out;
  ExportFormat format = ExportFormat::bvh;
  std::string model;
  std::size_t frames = 0;
};

// Reads `poses_path` (see read_pose_sequence) and writes `out` in `format`.
// Throws InputError naming the file at fault, OptionError for bad options.
ExportReport export_poses(const std::string& poses_path, ExportFormat format, const std::string& out,
                          const std::string& model = "", const ExportOptions& options = {});

}  // namespace kcgmm
