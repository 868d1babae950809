// BVH export: the model's joint tree as a BVH skeleton, segment rotations as
// channels (conventions in export.hpp).
#include "export/export_internal.hpp"
#include "io/file_util.hpp"

#include <kcgmm/error.hpp>

#include <cmath>
#include <sstream>

namespace kcgmm {

namespace {

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

// The far end of a segment without children: opposite its parent joint, or
// along its longest semi-axis for a lone root.
Vec3 far_end(const Segment& segment, const Vec3& anchor) {
  if (anchor.norm() > 0) return -2.0 * anchor;
  int k = 0;
  segment.shape.half_extents.maxCoeff(&k);
  Vec3 e = Vec3::Zero();
  e[k] = segment.shape.half_extents[k];
  return e;
}

void add_segment(const Model& model, int node, const Vec3& anchor, std::vector<BvhExportJoint>& out) {
  const int segment = out[node].segment;
  bool has_child = false;
  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& J = model.joints[j];
    if (J.head != segment) continue;
    BvhExportJoint b;
    b.name = J.name;
    b.parent = node;
    b.offset = J.a_head - anchor;
    b.segment = J.tail;
    b.joint = j;
    out.push_back(b);
    has_child = true;
    add_segment(model, static_cast<int>(out.size()) - 1, J.a_tail, out);
  }
  for (int s = 0; s < static_cast<int>(model.sites.size()); ++s) {
    const Site& site = model.sites[s];
    if (site.segment != segment) continue;
    BvhExportJoint b;
    b.name = site.name;
    b.parent = node;
    b.offset = site.offset - anchor;
    b.segment = segment;
    b.site = s;
    b.end_site = true;
    out.push_back(b);
    has_child = true;
  }
  if (!has_child) {
    BvhExportJoint b;
    b.name = model.segments[segment].name + "_end";
    b.parent = node;
    b.offset = far_end(model.segments[segment], anchor);
    b.segment = segment;
    b.end_site = true;
    out.push_back(b);
  }
}

void put(std::ostream& out, double v) { out << io::format_double(v == 0 ? 0.0 : v); }

void put_vector(std::ostream& out, const Vec3& v) {
  put(out, v.x());
  out << ' ';
  put(out, v.y());
  out << ' ';
  put(out, v.z());
}

}  // namespace

std::vector<BvhExportJoint> bvh_skeleton(const Model& model) {
  std::vector<BvhExportJoint> out;
  BvhExportJoint root;
  root.name = model.segments[model.root].name;
  // BVH names share one namespace: a joint named like the root segment keeps
  // its name and the root becomes "<root>_root".
  if (model.joint_index(root.name) >= 0) root.name += "_root";
  root.segment = model.root;
  out.push_back(root);
  add_segment(model, 0, Vec3::Zero(), out);
  return out;
}

std::string bvh_text(const PoseSequence& sequence, const ExportOptions& options) {
  options.validate();
  const Model& model = sequence.model;
  const std::vector<BvhExportJoint> skeleton = bvh_skeleton(model);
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
    if (b.parent < 0)
      out << "ROOT " << b.name << "\n";
    else if (b.end_site)
      out << "End Site\n";
    else
      out << "JOINT " << b.name << "\n";
    indent(open.size());
    out << "{\n";
    indent(open.size() + 1);
    out << "OFFSET ";
    put_vector(out, C.transpose() * b.offset);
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
    for (const BvhExportJoint& b : skeleton) {
      if (b.end_site) continue;
      const ComponentState& s = pose.components[b.segment];
      Mat3 R = s.R;
      if (b.parent < 0) {
        const Vec3 t = C.transpose() * s.mu;
        value(t.x());
        value(t.y());
        value(t.z());
      } else {
        R = pose.components[model.joints[b.joint].head].R.transpose() * s.R;  // R_headᵀ R_tail
      }
      // Zrotation Yrotation Xrotation: R = Rz(z) Ry(y) Rx(x) = euler::to_matrix((x, y, z)).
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
