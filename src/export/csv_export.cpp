// CSV export: one row per record, joint and site positions (m), joint angles
// (degrees), the fit's diagnostics (columns in export.hpp).
#include "export/export_internal.hpp"
#include "io/file_util.hpp"

#include <kcgmm/core/kinematics.hpp>

#include <sstream>

namespace kcgmm {

namespace {

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

}  // namespace

std::string csv_text(const PoseSequence& sequence) {
  const Model& model = sequence.model;
  std::vector<std::string> points;
  for (const Joint& j : model.joints) points.push_back(j.name);
  for (const Site& s : model.sites) points.push_back(s.name);
  bool iterations = false, objective = false;
  for (const PoseRecord& r : sequence.records) {
    iterations = iterations || r.iterations.has_value();
    objective = objective || r.objective.has_value();
  }

  std::ostringstream out;
  out << "frame";
  for (const std::string& p : points) out << ',' << p << "_x," << p << "_y," << p << "_z";
  for (int j = 0; j < model.num_joints(); ++j)
    for (const std::string& angle : angle_names(model, j)) out << ',' << model.joints[j].name << '_' << angle;
  if (iterations) out << ",iterations";
  if (objective) out << ",objective";
  out << '\n';

  for (std::size_t f = 0; f < sequence.records.size(); ++f) {
    const PoseRecord& r = sequence.records[f];
    out << r.frame;
    for (const std::string& p : points) {
      const Vec3& x = r.joints.at(p);  // present: make_pose_sequence checked
      for (int k = 0; k < 3; ++k) out << ',' << io::format_double(x[k]);
    }
    const JointAngles q = joint_angles(model, sequence.poses[f]);
    for (const auto& angles : q.angles)
      for (double a : angles) out << ',' << io::format_double(a * kDegreesPerRadian);
    if (iterations) {
      out << ',';
      if (r.iterations) out << *r.iterations;
    }
    if (objective) {
      out << ',';
      if (r.objective) out << io::format_double(*r.objective);
    }
    out << '\n';
  }
  return out.str();
}

}  // namespace kcgmm
