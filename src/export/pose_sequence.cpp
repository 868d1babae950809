// Reading a poses file into a sequence the exporters share.
#include "export/export_internal.hpp"
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/pose.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace kcgmm {

namespace exporting {

Mat3 y_up_to_world(bool y_up) {
  Mat3 C = Mat3::Identity();
  if (y_up) C << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return C;
}

}  // namespace exporting

const char* to_string(ExportFormat format) {
  switch (format) {
    case ExportFormat::bvh:
      return "bvh";
    case ExportFormat::csv:
      return "csv";
    case ExportFormat::gltf:
      return "gltf";
    case ExportFormat::trc:
      return "trc";
    case ExportFormat::mot:
      return "mot";
    case ExportFormat::c3d:
      return "c3d";
    case ExportFormat::angles_csv:
      return "angles-csv";
    case ExportFormat::poses:
      return "poses";
  }
  return "?";
}

ExportFormat parse_export_format(const std::string& name) {
  if (name == "bvh") return ExportFormat::bvh;
  if (name == "csv") return ExportFormat::csv;
  if (name == "gltf") return ExportFormat::gltf;
  if (name == "trc") return ExportFormat::trc;
  if (name == "mot") return ExportFormat::mot;
  if (name == "c3d") return ExportFormat::c3d;
  if (name == "angles-csv") return ExportFormat::angles_csv;
  if (name == "poses") return ExportFormat::poses;
  throw OptionError("export format: unknown '" + name +
                    "' (expected bvh, csv, gltf, trc, mot, c3d, angles-csv or poses; a .glb --out writes binary glTF)");
}

std::string ExportOptions::validate() const {
  // Sane, not only positive: 1e-300 Hz makes every key time infinite in glTF's floats. 0: the records' "time".
  if (!std::isfinite(frame_rate) || (frame_rate != 0 && (frame_rate < 1e-3 || frame_rate > 1e6)))
    return "frame rate: must be between 0.001 and 1e6 Hz, or 0 for the records' \"time\" (got " +
           io::format_double(frame_rate) + ")";
  if (!std::isfinite(lowpass_hz) || lowpass_hz < 0)
    return "low-pass cutoff: must be finite and > 0 Hz, or 0 for none (got " + io::format_double(lowpass_hz) + ")";
  if (lowpass_order < 1 || lowpass_order > 8)
    return "low-pass order: 1 to 8 (got " + std::to_string(lowpass_order) + ")";
  if (!std::isfinite(ellipsoid_sigmas) || ellipsoid_sigmas <= 0)
    return "ellipsoid sigmas: must be finite and > 0 (got " + std::to_string(ellipsoid_sigmas) + ")";
  return {};
}

PoseSequence make_pose_sequence(const Model& model, std::vector<PoseRecord> records, const std::string& file) {
  if (records.empty()) throw InputError(file, "no poses: the file holds no pose records");
  PoseSequence s;
  s.file = file;
  s.model = model;
  s.poses.reserve(records.size());
  std::set<long> frames;
  for (const PoseRecord& r : records) {
    const std::string prefix = "frame " + std::to_string(r.frame) + ": ";
    // As eval and report: one record per frame, or the animation is ambiguous.
    if (!frames.insert(r.frame).second)
      throw InputError(file, prefix + "appears more than once (a poses file holds one record per frame)");
    for (const Joint& j : model.joints)
      if (!r.joints.count(j.name))
        throw InputError(file,
                         prefix + "joint '" + j.name + "' of model '" + model.name + "' is missing from \"joints\"");
    for (const Site& site : model.sites)
      if (!r.joints.count(site.name))
        throw InputError(file,
                         prefix + "site '" + site.name + "' of model '" + model.name + "' is missing from \"joints\"");
    for (const auto& [name, p] : r.joints)
      if (!p.allFinite()) throw InputError(file, prefix + "joint '" + name + "' is not finite");
    s.poses.push_back(pose_from_record(model, r, file));
  }
  s.records = std::move(records);
  return s;
}

PoseSequence read_pose_sequence(const std::string& poses_path, const std::string& model) {
  std::vector<PoseRecord> records = read_poses(poses_path);
  if (records.empty())
    throw InputError(poses_path, "no poses: the file is empty (expected one kcgmm.pose/1 object per line)");
  std::string name = model;
  if (name.empty()) {
    name = records.front().model;
    if (name.empty())
      throw InputError(poses_path, "frame " + std::to_string(records.front().frame) +
                                       ": no \"model\" field; name the model (--model)");
    for (const PoseRecord& r : records)
      if (r.model != name)
        throw InputError(poses_path, "frame " + std::to_string(r.frame) + ": model '" + r.model +
                                         "' differs from the first record's '" + name + "'");
  }
  return make_pose_sequence(resolve_model(name), std::move(records), poses_path);
}

Timeline make_timeline(const PoseSequence& sequence, double frame_rate) {
  const std::vector<PoseRecord>& records = sequence.records;
  const std::string& file = sequence.file;
  for (std::size_t i = 1; i < records.size(); ++i)
    if (records[i].frame <= records[i - 1].frame)
      throw InputError(file, "frame " + std::to_string(records[i].frame) + " follows frame " +
                                 std::to_string(records[i - 1].frame) + ": records must be in increasing frame order");
  const bool timed =
      std::all_of(records.begin(), records.end(), [](const PoseRecord& r) { return r.time.has_value(); });
  Timeline t;
  t.first_frame = records.front().frame;
  const long span = records.back().frame - t.first_frame;
  if (span >= 10'000'000) throw InputError(file, "frames span " + std::to_string(span) + " frames: too many rows");
  if (frame_rate > 0) {
    t.rate = frame_rate;
  } else if (!timed) {
    throw InputError(file,
                     "no capture rate: the records have no \"time\" (track/pipeline --fps writes it); "
                     "give the rate with --fps");
  } else if (records.size() < 2 || span == 0) {
    throw InputError(file, "no capture rate: one record's \"time\" gives no rate; give it with --fps");
  } else {
    const double duration = *records.back().time - *records.front().time;
    if (!(duration > 0))
      throw InputError(file, "frame " + std::to_string(records.back().frame) + ": \"time\" does not increase");
    t.rate = static_cast<double>(span) / duration;
    // Times written as decimals give 29.999999999999975 for 30 Hz: a rate
    // within 1e-9 (relative) of a multiple of 1e-6 Hz is that multiple
    // (NTSC's 30000/1001 Hz is 3e-8 away from the nearest one and stays).
    const double snapped = std::round(t.rate * 1e6) / 1e6;
    if (std::abs(snapped - t.rate) <= 1e-9 * t.rate) t.rate = snapped;
  }
  t.start = (timed && frame_rate <= 0) ? *records.front().time : 0.0;
  if (timed && frame_rate <= 0)
    for (const PoseRecord& r : records) {
      const double expected = t.start + static_cast<double>(r.frame - t.first_frame) / t.rate;
      if (std::abs(*r.time - expected) > 1e-6)
        throw InputError(file, "frame " + std::to_string(r.frame) + ": \"time\" " + std::to_string(*r.time) +
                                   " s is off the uniform rate of " + std::to_string(t.rate) + " Hz (expected " +
                                   std::to_string(expected) + " s); give the rate with --fps");
    }
  t.record.assign(static_cast<std::size_t>(span) + 1, -1);
  for (std::size_t i = 0; i < records.size(); ++i)
    if (!records[i].empty) t.record[static_cast<std::size_t>(records[i].frame - t.first_frame)] = static_cast<int>(i);
  return t;
}

MarkerTrajectories marker_trajectories(const PoseSequence& sequence, const Timeline& timeline) {
  MarkerTrajectories m;
  for (const Joint& j : sequence.model.joints) m.names.push_back(j.name);
  for (const Site& s : sequence.model.sites) m.names.push_back(s.name);
  m.timeline = timeline;
  const Vec3 gap = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  m.positions.assign(timeline.rows(), std::vector<Vec3>(m.names.size(), gap));
  for (std::size_t row = 0; row < timeline.rows(); ++row) {
    if (timeline.record[row] < 0) continue;
    const PoseRecord& r = sequence.records[static_cast<std::size_t>(timeline.record[row])];
    for (std::size_t k = 0; k < m.names.size(); ++k) m.positions[row][k] = r.joints.at(m.names[k]);
  }
  for (const Segment& s : sequence.model.segments) m.segments.push_back(s.name);
  m.segment_centers.assign(timeline.rows(), std::vector<Vec3>(m.segments.size(), gap));
  m.segment_rotations.assign(
      timeline.rows(), std::vector<Mat3>(m.segments.size(), Mat3::Constant(std::numeric_limits<double>::quiet_NaN())));
  for (std::size_t row = 0; row < timeline.rows(); ++row) {
    if (timeline.record[row] < 0) continue;
    const Pose& pose = sequence.poses[static_cast<std::size_t>(timeline.record[row])];
    for (std::size_t k = 0; k < m.segments.size(); ++k) {
      m.segment_centers[row][k] = pose.components[k].mu;
      m.segment_rotations[row][k] = pose.components[k].R;
    }
  }
  return m;
}

Mat3 kcgmm_to_opensim() {
  Mat3 G;
  G << 0, -1, 0, 0, 0, 1, -1, 0, 0;
  return G;
}

}  // namespace kcgmm
