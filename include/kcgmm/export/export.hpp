// Exporting a poses file (poses.hpp) to formats other tools read: BVH motion
// capture, CSV tables and glTF 2.0 scenes; for biomechanics OpenSim's TRC
// (markers) and MOT (joint angles), C3D, and the angles as CSV. Format details:
// docs/export.md.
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
//     R_local = R_headᵀ R_tail
// (with the model's rest as the BVH rest; a body's T-pose rest turns OFFSETs
// and channels, see BoneNames and BvhExportJoint below),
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
//
// Time. TRC, MOT, C3D, angles-csv and the low-pass need the capture rate: the
// records' "time" (poses.hpp), or ExportOptions::frame_rate, which overrides it.
// Rows run from the first record's frame to the last one's, one per frame at
// time t0 + (frame − frame0)/rate (t0: the first record's time, else 0); a frame
// without a record, or whose record is "empty" (no voxels: its pose is the
// previous one carried over), is a gap: empty cells in TRC and angles-csv, the
// C3D "missing" marker (residual −1), and in MOT (which cannot hold a gap) the
// gap is refused. BVH, glTF and CSV use the records' rate too and fall back to
// 60 Hz.
//
// TRC (OpenSim's TRCFileAdapter). Markers: every model joint then every site
// (the names of the poses file). Line 1 `PathFileType\t4\t(X/Y/Z)\t<file name>`,
// line 2 the keys DataRate CameraRate NumFrames NumMarkers Units OrigDataRate
// OrigDataStartFrame OrigNumFrames, line 3 their values, line 4 `Frame#\tTime`
// and each marker name followed by two empty cells, line 5 two empty cells and
// X1 Y1 Z1 X2 ..., line 6 empty, then one row per frame: Frame# (1-based), Time,
// then x y z per marker; every row 2 + 3·markers tab-separated fields. With
// y_up (default) the coordinates are OpenSim's ground axes, Y up and X the
// direction the body model faces at rest: (X, Y, Z) = (−y, z, −x) of kcgmm's
// world (kcgmm_to_opensim()); units m or mm.
//
// MOT and angles-csv: joint angles in degrees. For the body model, OpenSim
// coordinate names (pelvis_tilt ... elbow_flex_r) with ISB-style Cardan
// sequences, defined in src/export/opensim_angles.cpp and docs/export.md; for any other
// model the model's own joint angles (the CSV's <joint>_<angle> columns).
//
// C3D: see c3d.hpp. Low-pass: see lowpass.hpp.
//
// poses: the file itself (kcgmm.pose/1 JSON lines, poses.hpp), record for
// record, each with its "time" on the timeline. With the low-pass every
// reported joint and site (in the records' own convention) and every segment's
// centre and rotation are filtered over the frames: a rotation element by
// element, then taken to the nearest rotation (R = U diag(1, 1, det UVᵀ) Vᵀ from
// the SVD UΣVᵀ of the filtered matrix); each such record says so in "filter"
// (after the earlier filter's description, "A; then B", for a file filtered before).
// An "empty" record (no voxels) keeps carrying its predecessor's pose, now the
// filtered one. Everything else (weights, diagnostics, "quality", "lost") is
// the fit's, unchanged: the quality describes the pose that was fitted.
#pragma once

#include <kcgmm/core/poses.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace kcgmm {

enum class ExportFormat { bvh, csv, gltf, trc, mot, c3d, angles_csv, poses };

// BVH and glTF skeletons. Bone names: kcgmm's (the model's joints, the root
// segment), or a humanoid rig's for retargeting without renaming: Mixamo's
// ("mixamorig:Hips", "mixamorig:LeftArm", ...) or Unity's HumanBodyBones
// ("Hips", "LeftUpperArm", ...); those two need a humanoid body model (body,
// body19). Rest pose (all channels zero, the glTF nodes' own transforms):
// automatic = the T-pose for a humanoid body, the model's rest for any other
// model; t_pose = arms straight out to the sides, horizontal (palms down),
// legs straight down, the body facing the file's front (+Z in Y-up files);
// model = the model's rest pose (body: arms hanging). The rest pose changes the
// OFFSETs and channels, never the joint positions they give.
enum class BoneNames { kcgmm, mixamo, unity };
enum class RestPose { automatic, t_pose, model };
const char* to_string(BoneNames names);
// "kcgmm", "mixamo", "unity"; OptionError otherwise.
BoneNames parse_bone_names(const std::string& name);
// "auto", "tpose", "model"; OptionError otherwise.
RestPose parse_rest_pose(const std::string& name);
// Whether the model is a humanoid body a rig can be built on: a root segment
// carrying the neck, shoulders and hips; elbows, knees; wrists and ankles as
// joints or sites on the forearms and shins; sites "pelvis" and "head". When
// not, `why` (if given) says what is missing.
bool is_humanoid(const Model& model, std::string* why = nullptr);

const char* to_string(ExportFormat format);
// "bvh", "csv", "gltf", "trc", "mot", "c3d", "angles-csv", "poses"; throws OptionError
// for anything else.
ExportFormat parse_export_format(const std::string& name);

struct ExportOptions {
  // Hz. 0: the records' "time" (required by TRC, MOT, C3D, angles-csv, poses and the
  // low-pass; BVH, glTF and CSV fall back to 60 Hz). BVH Frame Time, glTF key
  // times, TRC/MOT/C3D rates.
  double frame_rate = 0.0;
  double ellipsoid_sigmas = 2.0;  // glTF: ellipsoid semi-axes = this · sqrt(Λ)
  bool y_up = true;               // BVH, glTF, TRC: write in the formats' Y-up axes
  bool millimetres = false;       // TRC and C3D: lengths in mm instead of m
  // Zero-lag Butterworth low-pass of the TRC/C3D trajectories, MOT/angles-csv
  // angles and the poses' joints and segments (lowpass.hpp): cutoff Hz (0: off)
  // and order.
  double lowpass_hz = 0.0;
  int lowpass_order = 4;
  BoneNames bone_names = BoneNames::kcgmm;  // BVH and glTF skeletons
  RestPose rest = RestPose::automatic;      // BVH and glTF skeletons
  // The reason the options are invalid, naming the field (frame rate negative or
  // not finite, sigmas not finite and positive, a low-pass order outside 1..8);
  // empty when valid.
  [[nodiscard]] std::string validate() const;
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
// A BVH joint k moves with its segment s: its frame is F_k = R_s · restᵀ, so
// at the skeleton's rest pose (every F = I) the segment is turned by `rest`
// from the model's rest, and the written OFFSET is rest(parent) · offset. The
// root's channels hold F_root, every other joint's F_parentᵀ F_k (with
// rest = I: R_headᵀ R_tail), so the positions are the model's in every pose.
struct BvhExportJoint {
  std::string name;            // as written: model joint, root segment, site, "<segment>_end", or a rig's bone
  int parent = -1;             // index in the list, −1 for the root
  Vec3 offset = Vec3::Zero();  // from the parent's point, in the parent segment's frame (m, model axes)
  Vec3 anchor = Vec3::Zero();  // this joint's point in its segment's frame (the root: μ_root + R·anchor)
  int segment = -1;            // the segment this joint moves with (for end sites: the parent's)
  int joint = -1;              // the model joint at this point (−1: none)
  int site = -1;               // the model site at this point (−1: none)
  bool end_site = false;
  Mat3 rest = Mat3::Identity();  // the segment's rotation in the skeleton's rest pose (model axes)
};
// The skeleton for options.bone_names and options.rest (OptionError naming
// what is missing when a rig or the T-pose is asked of a model that is not
// humanoid). kcgmm names: the model's joint tree as described above, the root
// at the root segment's centre. Mixamo/Unity: Hips at the "pelvis" site (root),
// a rigid Spine at the torso's centre, Neck at the neck joint and a rigid Head
// halfway from it to the head's centre, the arms under the Spine and the legs
// under the Hips; wrists and ankles that are sites (body19) become rigid
// Hand/Foot bones with a short end stub. docs/export.md lists every name.
std::vector<BvhExportJoint> bvh_skeleton(const Model& model, const ExportOptions& options = {});

std::string bvh_text(const PoseSequence& sequence, const ExportOptions& options = {});
std::string csv_text(const PoseSequence& sequence);
// Writes the glTF scene (.glb: binary). Throws InputError(path, ...) when it
// cannot be written.
void write_gltf(const std::string& path, const PoseSequence& sequence, const ExportOptions& options = {});

// The frames of a sequence on a uniform time axis (see "Time" above).
struct Timeline {
  double rate = 0;          // Hz
  double start = 0;         // s, time of the first row
  long first_frame = 0;     // frame number of the first row
  std::vector<int> record;  // per row (frame): index into records, −1 for a gap
  std::size_t rows() const { return record.size(); }
  double time(std::size_t row) const { return start + static_cast<double>(row) / rate; }
};
// Throws InputError(file, ...) when no rate is known (no "time" and
// frame_rate == 0), when records are out of frame order or repeated, or when
// their times are not t0 + (frame − frame0)/rate within 1e-6 s.
Timeline make_timeline(const PoseSequence& sequence, double frame_rate);

// Every joint then every site of the model, per row of the timeline, in kcgmm's
// world (m); NaN in every coordinate for a gap. And every segment's pose (C3D's
// ROTATION group): centre and rotation (world from segment), NaN for a gap.
struct MarkerTrajectories {
  std::vector<std::string> names;
  Timeline timeline;
  std::vector<std::vector<Vec3>> positions;  // [row][marker]
  std::vector<std::string> segments;
  std::vector<std::vector<Vec3>> segment_centers;    // [row][segment]
  std::vector<std::vector<Mat3>> segment_rotations;  // [row][segment]
};
MarkerTrajectories marker_trajectories(const PoseSequence& sequence, const Timeline& timeline);

// (X, Y, Z) = (−y, z, −x): kcgmm's world into OpenSim's ground (Y up, X the
// body model's rest facing direction −y, Z its right −x).
Mat3 kcgmm_to_opensim();

std::string trc_text(const MarkerTrajectories& markers, const std::string& file_name,
                     const ExportOptions& options = {});

// Joint-angle columns per row (degrees, NaN for a gap).
struct AngleTable {
  std::vector<std::string> names;
  Timeline timeline;
  std::vector<std::vector<double>> values;  // [row][column]
  bool opensim = false;                     // OpenSim coordinate names (body model)
};
AngleTable angle_table(const PoseSequence& sequence, const Timeline& timeline);
// OpenSim's .mot (version=1, inDegrees=yes, endheader, a "time" column);
// InputError(file) for a table with gaps.
std::string mot_text(const AngleTable& angles, const std::string& file_name, const std::string& source = "");
// frame,time then the angle columns; empty cells for a gap.
std::string angles_csv_text(const AngleTable& angles);

struct ExportReport {
  std::string out;
  ExportFormat format = ExportFormat::bvh;
  std::string model;
  std::size_t frames = 0;
  double frame_rate = 0;  // the rate used (Hz)
  std::size_t gaps = 0;   // rows without a measured pose (TRC, MOT, C3D, angles-csv)
};

// Reads `poses_path` (see read_pose_sequence) and writes `out` in `format`.
// Throws InputError naming the file at fault, OptionError for bad options.
ExportReport export_poses(const std::string& poses_path, ExportFormat format, const std::string& out,
                          const std::string& model = "", const ExportOptions& options = {});
// The same for a sequence already read (make_pose_sequence: e.g. with a model
// object of one's own); messages and MOT's header name sequence.file.
ExportReport export_sequence(const PoseSequence& sequence, ExportFormat format, const std::string& out,
                             const ExportOptions& options = {});

}  // namespace kcgmm
