// Poses on disk: JSON lines, one object per frame (schema "kcgmm.pose/1").
//
//   {"schema": "kcgmm.pose/1", "frame": 0, "time": 0.0, "model": "hand",
//    "joints":   {"name": [x, y, z], ...},                      (metres)
//    "segments": {"name": {"center": [x, y, z], "rotation": [r00, r01, ..., r22]}, ...},
//    // estimates only:
//    "weights": {"name": π, ...},
//    "iterations": 12, "converged": true, "objective": -1234.5, "seconds": 0.004,
//    "residuals": {"joint": {"position": m, "axis": x}, ...},
//    "warnings": ["..."], "empty": false, "points": 5123, "source": "frames/000000.binvox",
//    "quality": {"explained": 0.99, "explained_within": 3, "log_likelihood_per_point": 4.2,
//                "outlier_weight": 0.01, "outlier_share": 0.008,          (outlier on only)
//                "support": {"name": {"points": 812, "expected": 790}, ...},
//                "limit": {"joint": "left_knee", "angle": "flexion", "excess_deg": 12.5,
//                          "displacement": 0.083},          (a joint beyond its range only)
//                "lost": false, "lost_reason": "..."}}                    (quality.hpp)
//
// Older files without "quality" read as before (PoseRecord::quality empty).
//    "warnings": ["..."], "empty": false, "recovered": false, "points": 5123, "source": "frames/000000.binvox"}
//    (a recovered frame adds "recovery": "last good pose turned 180 deg" or the like;
//    a frame a search ran on, recovered or not, "searched": true)
//    A record whose joints and segments were low-passed after tracking (`kcgmm
//    export --to poses --lowpass HZ`) says how: "filter": "zero-lag Butterworth
//    low-pass, 6 Hz, order 4"; its diagnostics and "quality" stay the fit's.
//
// "time" (seconds from the first frame of the capture, optional) is written when
// the capture rate is known: synth from the BVH clip's frame time, track and
// pipeline from --fps. The exports that need a rate (TRC, MOT, C3D, the
// low-pass) read it from there or from their own --fps.
// rotation is row-major 3×3, world from segment frame. Truth files use the same
// schema without the diagnostics. An init file is one such object (or its first
// line).
#pragma once

#include <kcgmm/core/pose.hpp>

#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

inline constexpr const char* kPoseSchema = "kcgmm.pose/1";

// A joint's constraint residuals at a pose (fit.hpp's joint_residuals, EmReport).
struct JointResidual {
  double position = 0;  // ‖c_s‖ (m)
  double axis = 0;      // |c_h| or ‖c_r‖ (dimensionless); 0 for spherical
};

// The Mahalanobis distance within which a point counts as explained (quality.hpp).
inline constexpr double kExplainedMahalanobis = 3.0;

// A segment's support in a frame (quality.hpp): points it is the most likely
// component of, against the count its volume predicts.
struct SegmentSupport {
  double points = 0;    // points whose most likely component is this segment
  double expected = 0;  // from its volume and the voxel size / point density
};

struct SegmentRecord {
  Vec3 center = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
};

// A frame's FitQuality by segment name (quality.hpp for the meaning).
struct QualityRecord {
  double explained = 0;
  double explained_within = kExplainedMahalanobis;  // the Mahalanobis distance used
  double log_likelihood_per_point = 0;
  std::optional<double> outlier_weight, outlier_share;
  std::map<std::string, SegmentSupport> support;
  // The joint angle furthest beyond its range (empty joint: none beyond).
  std::string limit_joint, limit_angle;
  double limit_excess_deg = 0, limit_displacement = 0;
  bool lost = false;
  std::string lost_reason;
};

struct PoseRecord {
  long frame = 0;
  std::optional<double> time;  // seconds, when the capture rate is known
  std::string model;
  std::map<std::string, Vec3> joints;
  std::map<std::string, SegmentRecord> segments;
  std::map<std::string, double> weights;
  // Diagnostics (estimates only).
  std::optional<int> iterations;
  std::optional<bool> converged;
  std::optional<double> objective;
  std::optional<double> seconds;
  std::map<std::string, JointResidual> residuals;
  std::vector<std::string> warnings;
  bool empty = false;
  bool recovered = false;  // the tracker's recovery search gave this pose
  bool searched = false;   // a recovery or limb search ran on this frame (written when true)
  std::string recovery;    // from which start (when recovered)
  std::optional<long> points;
  std::string source;
  std::optional<QualityRecord> quality;
  std::string filter;  // how joints and segments were filtered after the fit (empty: as fitted)
};

// The record of a pose: joints and sites from named_points(), every segment.
PoseRecord make_record(const Model& model, const Pose& pose, long frame);
// (The record of a tracked frame, with its diagnostics: track.hpp.)

// Pose from a record's segments (weights when present, else by volume).
// Throws InputError(file, ...) naming a missing segment or a non-rotation.
Pose pose_from_record(const Model& model, const PoseRecord& record, const std::string& file = "");

std::string to_json_line(const PoseRecord& record);
// Throws InputError(file, reason, line).
PoseRecord parse_pose_json(const std::string& text, const std::string& file = "", int line = 0);

// All records of a JSON-lines file. A torn last line (no newline and not valid
// JSON: a disk filled up or the writer was killed mid-record) is left out with
// a warning on stderr; anything else malformed is an InputError.
std::vector<PoseRecord> read_poses(const std::string& path);

// For `track --resume`: the complete records of `path`, after cutting a torn
// last line off the file itself (truncating it to its last newline), so that
// appending continues a well-formed file. Throws InputError as read_poses.
std::vector<PoseRecord> cut_torn_tail(const std::string& path);
// The first record of a file holding a JSON object or JSON lines.
PoseRecord read_pose_file(const std::string& path);
void write_pose_file(const std::string& path, const PoseRecord& record);

// Appends one line per record and flushes it, so an interrupted run keeps every
// finished frame. Throws InputError when the file cannot be written.
class PoseWriter {
 public:
  // overwrite: truncate; create: refuse (InputError) an existing regular file,
  // so finished frames are never lost by accident; append: add to its end.
  enum class Mode { overwrite, create, append };
  explicit PoseWriter(const std::string& path, Mode mode = Mode::overwrite);
  // Returns the line written (without its newline).
  std::string write(const PoseRecord& record);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
};

}  // namespace kcgmm
