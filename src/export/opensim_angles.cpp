// Joint angles for biomechanics: OpenSim coordinate names and ISB-style
// definitions for the body model (the model's own angles otherwise), written as
// OpenSim's .mot or as CSV (export.hpp, docs/export.md).
//
// The ISB frames (Wu et al. 2002, 2005): X anterior, Y superior, Z to the
// subject's right. The body model's segment frames are the world's at rest
// (x = the body's left, y = backward, z = up; models/body.yaml), so a segment's
// ISB frame is R_s M with M = [−y | z | −x] in segment axes, the same for every
// segment: at rest every angle is 0. A joint's angles are the Cardan angles of
// the distal ISB frame in the proximal one, the sequence Z-X-Y (flexion about
// the proximal Z, then the floating X, then the distal Y: the JCS of Grood &
// Suntay as the ISB recommends for hip, knee, ankle and wrist, and as OpenSim's
// Rajagopal/gait models order their coordinates). The left side is mirrored
// (x → −x) before the decomposition, so every angle has the same meaning on
// both sides (adduction, internal rotation and inversion positive, as ISB).
#include "export/export_internal.hpp"
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/kinematics.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace kcgmm {

namespace {

constexpr double kDegrees = 180.0 / 3.14159265358979323846;

// ISB axes in segment (rest-pose world) coordinates, as columns.
Mat3 isb_axes() {
  Mat3 M;
  M.col(0) = Vec3(0, -1, 0);  // X anterior
  M.col(1) = Vec3(0, 0, 1);   // Y superior
  M.col(2) = Vec3(-1, 0, 0);  // Z right
  return M;
}

// R = Rz(a) Rx(b) Ry(c): (a, b, c) with b in [−90°, 90°].
Vec3 cardan_zxy(const Mat3& R) {
  const double b = std::asin(std::clamp(R(2, 1), -1.0, 1.0));
  const double a = std::atan2(-R(0, 1), R(1, 1));
  const double c = std::atan2(-R(2, 0), R(2, 2));
  return Vec3(a, b, c);
}

struct OpenSimJoint {
  const char* proximal;  // nullptr: ground
  const char* distal;
  const char* side;  // "_r", "_l" or ""
  // Column names of the Z, X and Y angles (nullptr: not written) and their signs.
  const char* names[3];
  double signs[3];
};

// The joints in OpenSim's usual column order. Documented in docs/export.md.
std::vector<OpenSimJoint> opensim_joints() {
  std::vector<OpenSimJoint> joints{
      {nullptr, "torso", "", {"pelvis_tilt", "pelvis_list", "pelvis_rotation"}, {1, 1, 1}}};
  for (const char* side : {"_r", "_l"}) {
    const bool right = side[1] == 'r';
    const char* thigh = right ? "right_thigh" : "left_thigh";
    const char* shin = right ? "right_shin" : "left_shin";
    const char* foot = right ? "right_foot" : "left_foot";
    joints.push_back({"torso", thigh, side, {"hip_flexion", "hip_adduction", "hip_rotation"}, {1, 1, 1}});
    joints.push_back({thigh, shin, side, {"knee_angle", nullptr, nullptr}, {-1, 1, 1}});
    joints.push_back({shin, foot, side, {"ankle_angle", "subtalar_angle", "ankle_rotation"}, {1, 1, 1}});
  }
  joints.push_back({"torso", "head", "", {"neck_extension", "neck_bending", "neck_rotation"}, {1, 1, 1}});
  for (const char* side : {"_r", "_l"}) {
    const bool right = side[1] == 'r';
    const char* upper = right ? "right_upper_arm" : "left_upper_arm";
    const char* lower = right ? "right_lower_arm" : "left_lower_arm";
    const char* hand = right ? "right_hand" : "left_hand";
    joints.push_back({"torso", upper, side, {"arm_flex", "arm_add", "arm_rot"}, {1, 1, 1}});
    joints.push_back({upper, lower, side, {"elbow_flex", nullptr, nullptr}, {1, 1, 1}});
    joints.push_back({lower, hand, side, {"wrist_flex", "wrist_dev", "pro_sup"}, {1, 1, 1}});
  }
  return joints;
}

bool is_body_model(const Model& model) {
  for (const char* s : {"torso", "right_thigh", "left_thigh", "right_shin", "left_shin"})
    if (model.segment_index(s) < 0) return false;
  return true;
}

}  // namespace

AngleTable angle_table(const PoseSequence& sequence, const Timeline& timeline) {
  const Model& model = sequence.model;
  AngleTable table;
  table.timeline = timeline;
  table.opensim = is_body_model(model);
  const double nan = std::numeric_limits<double>::quiet_NaN();

  if (!table.opensim) {
    for (int j = 0; j < model.num_joints(); ++j)
      for (const std::string& angle : angle_names(model, j)) table.names.push_back(model.joints[j].name + "_" + angle);
    table.values.assign(timeline.rows(), std::vector<double>(table.names.size(), nan));
    for (std::size_t row = 0; row < timeline.rows(); ++row) {
      if (timeline.record[row] < 0) continue;
      const JointAngles q = joint_angles(model, sequence.poses[static_cast<std::size_t>(timeline.record[row])]);
      std::size_t k = 0;
      for (const auto& angles : q.angles)
        for (double a : angles) table.values[row][k++] = a * kDegrees;
    }
    return table;
  }

  struct Column {
    int proximal, distal, axis;  // axis 0: Z, 1: X, 2: Y
    double sign;
    bool left;
  };
  std::vector<Column> columns;
  for (const OpenSimJoint& j : opensim_joints()) {
    const int proximal = j.proximal ? model.segment_index(j.proximal) : -1;
    const int distal = model.segment_index(j.distal);
    if (distal < 0 || (j.proximal && proximal < 0)) continue;  // e.g. body19 has no hands or feet
    for (int axis = 0; axis < 3; ++axis) {
      if (!j.names[axis]) continue;
      table.names.push_back(std::string(j.names[axis]) + j.side);
      columns.push_back({proximal, distal, axis, j.signs[axis], std::string(j.side) == "_l"});
    }
    if (!j.proximal) {  // the pelvis's translations: axis 3 + ground axis
      const char* translations[3] = {"pelvis_tx", "pelvis_ty", "pelvis_tz"};
      for (int a = 0; a < 3; ++a) {
        table.names.push_back(translations[a]);
        columns.push_back({-1, distal, 3 + a, 1, false});
      }
    }
  }
  const Mat3 M = isb_axes();
  const Mat3 G = kcgmm_to_opensim();
  Mat3 P = Mat3::Identity();
  P(0, 0) = -1;
  const int torso = model.segment_index("torso");
  bool pelvis_site = false;
  for (const Site& site : model.sites) pelvis_site = pelvis_site || site.name == "pelvis";
  table.values.assign(timeline.rows(), std::vector<double>(table.names.size(), nan));
  for (std::size_t row = 0; row < timeline.rows(); ++row) {
    if (timeline.record[row] < 0) continue;
    const std::size_t record = static_cast<std::size_t>(timeline.record[row]);
    const Pose& pose = sequence.poses[record];
    const Vec3 pelvis = pelvis_site ? sequence.records[record].joints.at("pelvis") : pose.components[torso].mu;
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const Column& c = columns[k];
      if (c.axis >= 3) {
        table.values[row][k] = (G * pelvis)[c.axis - 3];  // metres, OpenSim ground axes
        continue;
      }
      const Mat3 proximal = c.proximal >= 0 ? pose.components[c.proximal].R : Mat3::Identity();
      Mat3 relative = proximal.transpose() * pose.components[c.distal].R;
      if (c.left) relative = P * relative * P;
      const Vec3 zxy = cardan_zxy(M.transpose() * relative * M);
      table.values[row][k] = c.sign * zxy[c.axis] * kDegrees;
    }
  }
  return table;
}

std::string mot_text(const AngleTable& angles, const std::string& file_name, const std::string& source) {
  const Timeline& t = angles.timeline;
  for (std::size_t row = 0; row < t.rows(); ++row)
    if (t.record[row] < 0)
      throw InputError(source, "frame " + std::to_string(t.first_frame + static_cast<long>(row)) +
                                   " has no measured pose (missing or empty): a .mot cannot hold a gap (export "
                                   "angles-csv, or track the frame)");
  std::ostringstream out;
  out << file_name << "\nversion=1\nnRows=" << t.rows() << "\nnColumns=" << angles.names.size() + 1
      << "\ninDegrees=yes\nendheader\ntime";
  for (const std::string& name : angles.names) out << '\t' << name;
  out << '\n';
  for (std::size_t row = 0; row < t.rows(); ++row) {
    out << io::format_double(t.time(row));
    for (double v : angles.values[row]) out << '\t' << io::format_double(v);
    out << '\n';
  }
  return out.str();
}

std::string angles_csv_text(const AngleTable& angles) {
  const Timeline& t = angles.timeline;
  std::ostringstream out;
  out << "frame,time";
  for (const std::string& name : angles.names) out << ',' << name;
  out << '\n';
  for (std::size_t row = 0; row < t.rows(); ++row) {
    out << t.first_frame + static_cast<long>(row) << ',' << io::format_double(t.time(row));
    for (double v : angles.values[row]) {
      out << ',';
      if (std::isfinite(v)) out << io::format_double(v);
    }
    out << '\n';
  }
  return out.str();
}

}  // namespace kcgmm
