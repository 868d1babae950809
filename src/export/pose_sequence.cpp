// Reading a poses file into a sequence the exporters share.
#include "export/export_internal.hpp"
#include "io/file_util.hpp"

#include <kcgmm/error.hpp>
#include <kcgmm/model_file.hpp>
#include <kcgmm/pose.hpp>

#include <cmath>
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
    case ExportFormat::bvh: return "bvh";
    case ExportFormat::csv: return "csv";
    case ExportFormat::gltf: return "gltf";
  }
  return "?";
}

ExportFormat parse_export_format(const std::string& name) {
  if (name == "bvh") return ExportFormat::bvh;
  if (name == "csv") return ExportFormat::csv;
  if (name == "gltf") return ExportFormat::gltf;
  throw OptionError("export format: unknown '" + name +
                    "' (expected bvh, csv or gltf; a .glb --out writes binary glTF)");
}

void ExportOptions::validate() const {
  // Sane, not only positive: 1e-300 Hz makes every key time infinite in glTF's floats.
  if (!std::isfinite(frame_rate) || frame_rate < 1e-3 || frame_rate > 1e6)
    throw OptionError("frame rate: must be between 0.001 and 1e6 Hz (got " + io::format_double(frame_rate) + ")");
  if (!std::isfinite(ellipsoid_sigmas) || ellipsoid_sigmas <= 0)
    throw OptionError("ellipsoid sigmas: must be finite and > 0 (got " + std::to_string(ellipsoid_sigmas) + ")");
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

}  // namespace kcgmm
