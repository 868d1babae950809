// BVH export: the model's joint tree as a BVH skeleton, segment rotations as
// channels (conventions in export.hpp).
#include "export/export_internal.hpp"
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>

#include <cmath>
#include <sstream>

namespace kcgmm {

namespace {

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

void put(std::ostream& out, double v) { out << io::format_double(v == 0 ? 0.0 : v); }

void put_vector(std::ostream& out, const Vec3& v) {
  put(out, v.x());
  out << ' ';
  put(out, v.y());
  out << ' ';
  put(out, v.z());
}

}  // namespace

std::string bvh_text(const PoseSequence& sequence, const ExportOptions& options) {
  throw_if_invalid(options.validate());
  const Model& model = sequence.model;
  const std::vector<BvhExportJoint> skeleton = bvh_skeleton(model, options);
  const Mat3 C = exporting::y_up_to_world(options.y_up);
  std::ostringstream out;
  out << "HIERARCHY\n";
  // Depth-first list → nested braces: close every open joint that is not an
  // ancestor of the next one.
  std::vector<int> open;
  auto indent = [&](std::size_t depth) { out << std::string(depth, '\t'); };
  for (int k = 0; k < static_cast<int>(skeleton.size()); ++k) {
    const BvhExportJoint& b = skeleton[k];
    while (!open.empty() && open.back() != b.parent) {
      open.pop_back();
      indent(open.size());
      out << "}\n";
    }
    indent(open.size());
    if (b.parent < 0) out << "ROOT " << b.name << "\n";
    else if (b.end_site) out << "End Site\n";
    else out << "JOINT " << b.name << "\n";
    indent(open.size());
    out << "{\n";
    indent(open.size() + 1);
    out << "OFFSET ";
    put_vector(out, C.transpose() * exporting::bvh_rest_offset(skeleton, k));
    out << "\n";
    if (!b.end_site) {
      indent(open.size() + 1);
      out << (b.parent < 0 ? "CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
                           : "CHANNELS 3 Zrotation Yrotation Xrotation\n");
    }
    open.push_back(k);
  }
  while (!open.empty()) {
    open.pop_back();
    indent(open.size());
    out << "}\n";
  }

  out << "MOTION\n";
  out << "Frames: " << sequence.poses.size() << "\n";
  out << "Frame Time: ";
  put(out, 1.0 / exporting::frame_rate_or_default(options));
  out << "\n";
  for (const Pose& pose : sequence.poses) {
    bool first = true;
    auto value = [&](double v) {
      if (!first) out << ' ';
      first = false;
      put(out, v);
    };
    for (std::size_t k = 0; k < skeleton.size(); ++k) {
      const BvhExportJoint& b = skeleton[k];
      if (b.end_site) continue;
      if (b.parent < 0) {
        const Vec3 t = C.transpose() * exporting::bvh_root_position(b, pose);
        value(t.x());
        value(t.y());
        value(t.z());
      }
      // Zrotation Yrotation Xrotation: R = Rz(z) Ry(y) Rx(x) = euler::to_matrix((x, y, z)).
      const Mat3 R = exporting::bvh_local_rotation(skeleton, k, pose);
      const Vec3 theta = euler::from_matrix(C.transpose() * R * C) * kDegreesPerRadian;
      value(theta.z());
      value(theta.y());
      value(theta.x());
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace kcgmm
