// Model files: YAML text → Model. The format is documented in docs/model-format.md.
//
// Reading is strict: every map is checked for unknown and duplicate keys, every
// value for its type and range, and every error is an InputError carrying the
// file, the 1-based line of the offending YAML node and the reason. Only then is
// the tree checked (each segment one parent, no cycle, all reached from the root)
// and the Model filled: Λ from the shapes, rest centres from the joints.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>

#include "model/yaml_nesting.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

namespace kcgmm {

namespace {

namespace fs = std::filesystem;

constexpr int kFormatVersion = 1;
constexpr std::uintmax_t kMaxFileBytes = 4u << 20;  // a model is a few kB; refuse anything absurd
constexpr std::size_t kMaxItems = 10000;            // segments, joints or sites in one file
constexpr double kUnitTolerance = 1e-3;             // |‖q‖ − 1| and |q_ij·q_ji| accepted, then corrected
constexpr double kMaxAngleDeg = 180.0;

int line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

std::string in_quotes(const std::string& s) { return "'" + s + "'"; }

// The file being read; every error goes through here so it names the file.
class Source {
 public:
  explicit Source(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(int line, const std::string& reason) const { throw InputError(file_, reason, line); }
  [[noreturn]] void fail(const YAML::Node& at, const std::string& reason) const { fail(line_of(at), reason); }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

const char* kind_of(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "a scalar";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      return "nothing";
  }
  return "?";
}

// A YAML mapping whose keys are checked against the allowed ones: unknown and
// repeated keys are errors at the key's line; a missing required key is an
// error at the mapping's line.
class Fields {
 public:
  Fields(const Source& src, const YAML::Node& map, const std::string& what, std::initializer_list<const char*> allowed)
      : src_(src), map_(map), what_(what) {
    if (!map.IsMap()) src.fail(map, what + " must be a mapping (key: value), not " + kind_of(map));
    const std::set<std::string> ok(allowed.begin(), allowed.end());
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) src.fail(it->first, "a key in " + what + " must be a plain name");
      const std::string key = it->first.Scalar();
      if (!ok.count(key)) {
        std::string list;
        for (const char* k : allowed) list += std::string(list.empty() ? "" : ", ") + k;
        src.fail(it->first, "unknown key " + in_quotes(key) + " in " + what + " (allowed: " + list + ")");
      }
      if (key_lines_.count(key))
        src.fail(it->first, "duplicate key " + in_quotes(key) + " in " + what + " (first at line " +
                                std::to_string(key_lines_.at(key)) + ")");
      entries_.emplace(key, it->second);
      key_lines_.emplace(key, line_of(it->first));
    }
  }

  std::optional<YAML::Node> optional(const std::string& key) const {
    const auto it = entries_.find(key);
    if (it == entries_.end()) return std::nullopt;
    return it->second;
  }
  YAML::Node required(const std::string& key) const {
    const auto it = entries_.find(key);
    if (it == entries_.end()) src_.fail(map_, what_ + " is missing the required key " + in_quotes(key));
    return it->second;
  }
  bool has(const std::string& key) const { return entries_.count(key) > 0; }
  const YAML::Node& node() const { return map_; }

 private:
  const Source& src_;
  YAML::Node map_;
  std::string what_;
  std::map<std::string, YAML::Node> entries_;
  std::map<std::string, int> key_lines_;
};

// --- scalar values ------------------------------------------------------------

double number(const Source& src, const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) src.fail(node, what + " must be a number, not " + kind_of(node));
  const std::string& text = node.Scalar();
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value))
    src.fail(node, what + " must be a finite number, not " + in_quotes(text));
  return value;
}

double positive(const Source& src, const YAML::Node& node, const std::string& what) {
  const double value = number(src, node, what);
  if (!(value > 0)) src.fail(node, what + " must be positive (got " + node.Scalar() + ")");
  return value;
}

// A segment dimension (metres): positive and at most 100 m, so that 1e300 is
// named here rather than later as an impossible voxelisation.
double dimension(const Source& src, const YAML::Node& node, const std::string& what) {
  const double value = positive(src, node, what);
  if (value > 100)
    src.fail(node, what + " of " + node.Scalar() + " m is out of range (at most 100 m; the model is in metres)");
  return value;
}

std::string text(const Source& src, const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) src.fail(node, what + " must be a text, not " + kind_of(node));
  if (node.Scalar().empty()) src.fail(node, what + " must not be empty");
  return node.Scalar();
}

// Names end up in CSV headers and JSON keys: letters, digits, '_' and '-' only.
std::string name(const Source& src, const YAML::Node& node, const std::string& what) {
  const std::string s = text(src, node, what);
  for (const char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
      src.fail(node, what + " " + in_quotes(s) + " may contain only letters, digits, '_' and '-'");
  return s;
}

YAML::Node list(const Source& src, const YAML::Node& node, const std::string& what, std::size_t min_size = 0) {
  if (!node.IsSequence()) src.fail(node, what + " must be a list, not " + kind_of(node));
  if (node.size() < min_size) src.fail(node, what + " must have at least " + std::to_string(min_size) + " entries");
  if (node.size() > kMaxItems) src.fail(node, what + " has more than " + std::to_string(kMaxItems) + " entries");
  return node;
}

std::vector<double> numbers(const Source& src, const YAML::Node& node, const std::string& what, std::size_t count) {
  if (!node.IsSequence() || node.size() != count)
    src.fail(node, what + " must be a list of " + std::to_string(count) + " numbers");
  std::vector<double> v;
  for (std::size_t k = 0; k < count; ++k) v.push_back(number(src, node[k], what));
  return v;
}

Vec3 vec3(const Source& src, const YAML::Node& node, const std::string& what) {
  const auto v = numbers(src, node, what + " ([x, y, z])", 3);
  return Vec3(v[0], v[1], v[2]);
}

// A rotation axis: accepted within kUnitTolerance of unit length, then normalised.
Vec3 unit_axis(const Source& src, const YAML::Node& node, const std::string& what) {
  const Vec3 q = vec3(src, node, what);
  const double n = q.norm();
  if (std::abs(n - 1.0) > kUnitTolerance) {
    std::ostringstream s;
    s << what << " must be a unit vector (its length is " << n << ")";
    src.fail(node, s.str());
  }
  return q / n;
}

// --- shapes -------------------------------------------------------------------

int axis_index(const Source& src, const YAML::Node& node, const std::string& what) {
  const std::string a = text(src, node, what);
  if (a == "x") return 0;
  if (a == "y") return 1;
  if (a == "z") return 2;
  src.fail(node, what + " must be x, y or z, not " + in_quotes(a));
}

Shape read_shape(const Source& src, const YAML::Node& node, const std::string& where) {
  const std::string what = "shape of " + where;
  if (!node.IsMap()) src.fail(node, what + " must be a mapping with a 'type', not " + kind_of(node));
  const YAML::Node type_node = node["type"];
  if (!type_node) src.fail(node, what + " is missing the required key 'type'");
  const std::string type = text(src, type_node, "shape type");
  Shape shape;
  if (type == "cylinder") {
    const Fields f(src, node, what, {"type", "axis", "length", "radius", "radii"});
    shape.type = ShapeType::cylinder;
    shape.axis = axis_index(src, f.required("axis"), "cylinder axis");
    const double length = dimension(src, f.required("length"), "cylinder length");
    double ra = 0, rb = 0;
    if (f.has("radius") == f.has("radii"))
      src.fail(node, what + " needs exactly one of 'radius' (circular) or 'radii' (elliptic)");
    if (f.has("radius")) {
      ra = rb = dimension(src, *f.optional("radius"), "cylinder radius");
    } else {
      const YAML::Node r = *f.optional("radii");
      numbers(src, r, "cylinder radii", 2);
      ra = dimension(src, r[0], "cylinder radius");
      rb = dimension(src, r[1], "cylinder radius");
    }
    // radii are given for the two cross axes in increasing order (axis y → [r_x, r_z]).
    int k = 0;
    for (int d = 0; d < 3; ++d) shape.half_extents[d] = d == shape.axis ? length / 2 : (k++ == 0 ? ra : rb);
  } else if (type == "ellipsoid") {
    const Fields f(src, node, what, {"type", "semi_axes"});
    shape.type = ShapeType::ellipsoid;
    const YAML::Node s = f.required("semi_axes");
    numbers(src, s, "ellipsoid semi_axes", 3);
    for (int d = 0; d < 3; ++d) shape.half_extents[d] = dimension(src, s[d], "ellipsoid semi-axis");
  } else if (type == "box") {
    const Fields f(src, node, what, {"type", "size"});
    shape.type = ShapeType::box;
    const YAML::Node s = f.required("size");
    numbers(src, s, "box size", 3);
    for (int d = 0; d < 3; ++d) shape.half_extents[d] = dimension(src, s[d], "box side") / 2;
  } else {
    src.fail(type_node, "unknown shape type " + in_quotes(type) + " (use cylinder, ellipsoid or box)");
  }
  return shape;
}

// --- the document -------------------------------------------------------------

struct Defaults {
  double sigma_position = Joint().sigma_position;
  double sigma_axis = Joint().sigma_axis;
};

// Where each named thing was declared, for cross-reference errors.
struct Declared {
  std::map<std::string, int> index;
  std::vector<int> line;
};

void declare(const Source& src, Declared& d, const std::string& kind, const std::string& n, const YAML::Node& at) {
  const auto it = d.index.find(n);
  if (it != d.index.end())
    src.fail(at, "duplicate " + kind + " name " + in_quotes(n) + " (first at line " +
                     std::to_string(d.line[it->second]) + ")");
  d.index.emplace(n, static_cast<int>(d.line.size()));
  d.line.push_back(line_of(at));
}

int lookup_segment(const Source& src, const Declared& segments, const YAML::Node& node, const std::string& what) {
  const std::string n = text(src, node, what);
  const auto it = segments.index.find(n);
  if (it == segments.index.end()) src.fail(node, what + " " + in_quotes(n) + " is not a segment of this model");
  return it->second;
}

std::vector<std::array<double, 2>> read_range(const Source& src, const YAML::Node& node, JointType type,
                                              const std::string& where) {
  const int dof = degrees_of_freedom(type);
  const std::string what = "range_deg of " + where;
  if (!node.IsSequence() || static_cast<int>(node.size()) != dof)
    src.fail(node, what + " must list " + std::to_string(dof) + " [lo, hi] pair" + (dof > 1 ? "s" : "") +
                       " (one per degree of freedom of a " + to_string(type) + " joint)");
  std::vector<std::array<double, 2>> range;
  for (int k = 0; k < dof; ++k) {
    const YAML::Node pair = node[k];
    const auto v = numbers(src, pair, what + " entry", 2);
    if (v[0] > v[1])
      src.fail(pair, what + ": lower bound " + pair[0].Scalar() + " exceeds upper bound " + pair[1].Scalar());
    if (std::abs(v[0]) > kMaxAngleDeg || std::abs(v[1]) > kMaxAngleDeg)
      src.fail(pair, what + ": angles must lie in [-180, 180] degrees");
    range.push_back({v[0] * std::numbers::pi / 180.0, v[1] * std::numbers::pi / 180.0});
  }
  return range;
}

Model read_model(const Source& src, const YAML::Node& root_node) {
  if (!root_node.IsMap()) src.fail(root_node, "a model file must be a YAML mapping with 'kcgmm_model: 1' at the top");
  const Fields top(src, root_node, "the model",
                   {"kcgmm_model", "name", "description", "units", "root", "root_center", "defaults", "segments",
                    "joints", "sites"});

  const YAML::Node version = top.required("kcgmm_model");
  const double v = number(src, version, "kcgmm_model (the format version)");
  if (v != kFormatVersion)
    src.fail(version, "unsupported model format version " + version.Scalar() + " (this kcgmm reads version " +
                          std::to_string(kFormatVersion) + ")");

  Model model;
  model.name = name(src, top.required("name"), "model name");
  if (auto d = top.optional("description")) text(src, *d, "description");
  if (auto u = top.optional("units")) {
    const std::string units = text(src, *u, "units");
    if (units != "metres" && units != "meters")
      src.fail(*u, "units must be 'metres' (lengths in metres, angles in degrees), not " + in_quotes(units));
  }

  Defaults defaults;
  if (auto d = top.optional("defaults")) {
    const Fields f(src, *d, "defaults", {"sigma_position", "sigma_axis"});
    if (auto s = f.optional("sigma_position")) defaults.sigma_position = positive(src, *s, "sigma_position");
    if (auto s = f.optional("sigma_axis")) defaults.sigma_axis = positive(src, *s, "sigma_axis");
  }

  // Segments.
  Declared segment_names;
  std::vector<YAML::Node> segment_nodes;
  for (const YAML::Node& item : list(src, top.required("segments"), "segments", 1)) {
    const Fields f(src, item, "a segment", {"name", "shape"});
    Segment s;
    const YAML::Node n = f.required("name");
    s.name = name(src, n, "segment name");
    declare(src, segment_names, "segment", s.name, n);
    s.shape = read_shape(src, f.required("shape"), "segment " + in_quotes(s.name));
    s.lambda = s.shape.second_moments();
    model.segments.push_back(std::move(s));
    segment_nodes.push_back(item);
  }

  // Joints.
  Declared joint_names;
  std::vector<YAML::Node> joint_nodes;
  if (auto joints = top.optional("joints")) {
    if (!joints->IsNull()) {
      for (const YAML::Node& item : list(src, *joints, "joints")) {
        const Fields f(src, item, "a joint",
                       {"name", "type", "head", "tail", "head_anchor", "tail_anchor", "axis", "axes", "range_deg",
                        "sigma_position", "sigma_axis"});
        Joint j;
        const YAML::Node n = f.required("name");
        j.name = name(src, n, "joint name");
        declare(src, joint_names, "joint", j.name, n);
        const std::string where = "joint " + in_quotes(j.name);
        const YAML::Node type_node = f.required("type");
        const std::string type = text(src, type_node, "joint type");
        if (type == "spherical") j.type = JointType::spherical;
        else if (type == "hardy_spicer") j.type = JointType::hardy_spicer;
        else if (type == "revolute") j.type = JointType::revolute;
        else
          src.fail(type_node, "unknown joint type " + in_quotes(type) + " (use spherical, hardy_spicer or revolute)");

        j.head = lookup_segment(src, segment_names, f.required("head"), "head of " + where);
        const YAML::Node tail_node = f.required("tail");
        j.tail = lookup_segment(src, segment_names, tail_node, "tail of " + where);
        if (j.head == j.tail)
          src.fail(tail_node, where + " joins segment " + in_quotes(model.segments[j.head].name) + " to itself");
        j.a_head = vec3(src, f.required("head_anchor"), "head_anchor of " + where);
        j.a_tail = vec3(src, f.required("tail_anchor"), "tail_anchor of " + where);

        switch (j.type) {
          case JointType::spherical:
            if (f.has("axis") || f.has("axes"))
              src.fail(*f.optional(f.has("axis") ? "axis" : "axes"), "a spherical joint (" + where + ") takes no axis");
            break;
          case JointType::hardy_spicer: {
            if (f.has("axis"))
              src.fail(*f.optional("axis"),
                       "a hardy_spicer joint (" + where + ") takes 'axes: [q_head, q_tail]', not 'axis'");
            const YAML::Node axes = f.required("axes");
            if (!axes.IsSequence() || axes.size() != 2)
              src.fail(axes, "axes of " + where + " must be a list of two axes [q_head, q_tail]");
            j.q_head = unit_axis(src, axes[0], "head axis of " + where);
            j.q_tail = unit_axis(src, axes[1], "tail axis of " + where);
            const double c = j.q_head.dot(j.q_tail);
            if (std::abs(c) > kUnitTolerance) {
              std::ostringstream s;
              s << "the two axes of hardy_spicer " << where << " must be perpendicular (their dot product is " << c
                << ")";
              src.fail(axes, s.str());
            }
            j.q_tail = (j.q_tail - c * j.q_head).normalized();  // exactly ⟂, as c_h = 0 at rest requires
            break;
          }
          case JointType::revolute:
            if (f.has("axes"))
              src.fail(*f.optional("axes"), "a revolute joint (" + where + ") takes one 'axis', not 'axes'");
            j.q_head = unit_axis(src, f.required("axis"), "axis of " + where);
            j.q_tail = j.q_head;  // q_ij = q_ji: c_r = 0 in the rest pose
            break;
        }
        if (auto r = f.optional("range_deg")) j.range = read_range(src, *r, j.type, where);
        j.sigma_position = defaults.sigma_position;
        j.sigma_axis = defaults.sigma_axis;
        if (auto s = f.optional("sigma_position")) j.sigma_position = positive(src, *s, "sigma_position of " + where);
        if (auto s = f.optional("sigma_axis")) j.sigma_axis = positive(src, *s, "sigma_axis of " + where);
        model.joints.push_back(std::move(j));
        joint_nodes.push_back(item);
      }
    }
  }

  // Sites.
  Declared site_names;
  if (auto sites = top.optional("sites")) {
    if (!sites->IsNull()) {
      for (const YAML::Node& item : list(src, *sites, "sites")) {
        const Fields f(src, item, "a site", {"name", "segment", "offset"});
        Site s;
        const YAML::Node n = f.required("name");
        s.name = name(src, n, "site name");
        // Joints and sites are reported together by name (named_points), so they must not clash.
        if (const auto it = joint_names.index.find(s.name); it != joint_names.index.end())
          src.fail(n, "site name " + in_quotes(s.name) + " is already the name of a joint (line " +
                          std::to_string(joint_names.line[it->second]) +
                          "); joints and sites are reported by name together");
        declare(src, site_names, "site", s.name, n);
        s.segment = lookup_segment(src, segment_names, f.required("segment"), "segment of site " + in_quotes(s.name));
        if (auto o = f.optional("offset")) s.offset = vec3(src, *o, "offset of site " + in_quotes(s.name));
        model.sites.push_back(std::move(s));
      }
    }
  }

  // The tree: one parent per segment, the root has none, all reached from it.
  model.root = 0;
  if (auto r = top.optional("root")) model.root = lookup_segment(src, segment_names, *r, "root");
  const int K = model.num_segments();
  model.compute_tree();
  const KinematicTree& tree = model.tree();
  const std::vector<int>& parent_joint = tree.parent_joint;  // the first joint into each segment
  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& J = model.joints[j];
    const int line = line_of(joint_nodes[j]);
    if (J.tail == model.root)
      src.fail(line, "joint " + in_quotes(J.name) + " makes the root segment " +
                         in_quotes(model.segments[J.tail].name) +
                         " a tail; the root has no parent (swap head and tail, or choose another 'root')");
    if (parent_joint[J.tail] != j)
      src.fail(line,
               "segment " + in_quotes(model.segments[J.tail].name) + " has two parents: it is the tail of joint " +
                   in_quotes(model.joints[parent_joint[J.tail]].name) + " (line " +
                   std::to_string(line_of(joint_nodes[parent_joint[J.tail]])) + ") and of joint " + in_quotes(J.name));
  }
  std::vector<bool> reached(K, false);
  for (int i : tree.segment_order) reached[i] = i == model.root || (tree.parent[i] >= 0 && reached[tree.parent[i]]);
  for (int i = 0; i < K; ++i) {
    if (reached[i]) continue;
    // Walk up the parents: either a segment without one (a second tree) or a loop.
    std::vector<bool> seen(K, false);
    int s = i;
    while (parent_joint[s] >= 0 && !seen[s]) {
      seen[s] = true;
      s = model.joints[parent_joint[s]].head;
    }
    if (parent_joint[s] >= 0) {
      std::string names;
      int first_line = 0;
      int c = s;
      do {
        const int j = parent_joint[c];
        names += std::string(names.empty() ? "" : ", ") + in_quotes(model.joints[j].name);
        const int l = line_of(joint_nodes[j]);
        first_line = first_line == 0 ? l : std::min(first_line, l);
        c = model.joints[j].head;
      } while (c != s);
      src.fail(first_line, "joints " + names + " form a cycle; the joints must form a tree");
    }
    src.fail(segment_nodes[i], "segment " + in_quotes(model.segments[i].name) + " is not connected to the root " +
                                   in_quotes(model.segments[model.root].name) + " by joints");
  }

  Vec3 root_center = Vec3::Zero();
  if (auto c = top.optional("root_center")) root_center = vec3(src, *c, "root_center");
  model.compute_rest_centers(root_center);
  try {
    model.validate();
  } catch (const OptionError& e) {
    src.fail(0, e.what());  // the checks above should make this unreachable
  }
  return model;
}

bool plain_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; });
}

// The directories searched for built-in models, in order.
std::vector<fs::path> model_dirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("KCGMM_MODEL_DIR"); env && *env) dirs.emplace_back(env);
#ifdef KCGMM_SOURCE_DIR
  dirs.emplace_back(fs::path(KCGMM_SOURCE_DIR) / "models");
#endif
#ifdef KCGMM_INSTALL_MODEL_DIR
  dirs.emplace_back(KCGMM_INSTALL_MODEL_DIR);
#endif
  // A relocated install: <prefix>/bin/<program> → <prefix>/share/kcgmm/models.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / "share" / "kcgmm" / "models");
  return dirs;
}

bool looks_like_path(const std::string& s) {
  const std::string ext = fs::path(s).extension().string();
  return s.find('/') != std::string::npos || ext == ".yaml" || ext == ".yml";
}

}  // namespace

namespace {

// Counts a file's YAML documents and keeps the line where the second one's
// content starts. yaml-cpp 0.7's LoadAll loops forever, one more null document
// each time, on a token it does not consume at the top level (a file holding
// just "," took 9 GB in 30 s: fuzz_model); counting with the parser ourselves
// stops at the second document.
class DocumentCounter : public YAML::EventHandler {
 public:
  int documents = 0;
  int second_line = 0;  // 1-based; 0: none
  void OnDocumentStart(const YAML::Mark&) override { ++documents; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string&) override { node(m); }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(m);
  }
  void OnMapEnd() override {}

 private:
  void node(const YAML::Mark& m) {
    if (documents == 2 && second_line == 0) second_line = m.is_null() ? 0 : m.line + 1;
  }
};

}  // namespace

Model parse_model(const std::string& yaml_text, const std::string& name) {
  const Source src(name);
  check_yaml_nesting(src.file(), yaml_text, "model file");
  YAML::Node doc;
  try {
    std::istringstream in(yaml_text);
    YAML::Parser parser(in);
    DocumentCounter counter;
    while (counter.documents < 2 && parser.HandleNextDocument(counter)) {
    }
    // A real second document starts after a "---" or "..." line; without one,
    // the parser is stuck on a token it cannot place.
    const bool marker = yaml_text.rfind("---", 0) == 0 || yaml_text.rfind("...", 0) == 0 ||
                        yaml_text.find("\n---") != std::string::npos || yaml_text.find("\n...") != std::string::npos;
    if (counter.documents > 1 && marker)
      src.fail(counter.second_line, "a model file holds one YAML document, this one has more (another starts here)");
    if (counter.documents > 1)
      src.fail(counter.second_line, "YAML syntax error: a token yaml-cpp cannot place (a stray ',', ']' or '}'?)");
    doc = YAML::Load(yaml_text);  // the first document only: one pass of the parser, no loop
  } catch (const YAML::Exception& e) {
    src.fail(e.mark.is_null() ? 0 : e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
  if (!doc || doc.IsNull()) src.fail(0, "empty model file");
  try {
    return read_model(src, doc);
  } catch (const YAML::Exception& e) {
    // A conversion yaml-cpp refused that the checks above did not foresee.
    src.fail(e.mark.is_null() ? 0 : e.mark.line + 1, e.msg);
  }
}

Model load_model(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "no such model file");
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path, "cannot read the model file: " + ec.message());
  if (size > kMaxFileBytes)
    throw InputError(path, "model file is " + std::to_string(size) + " bytes; at most " +
                               std::to_string(kMaxFileBytes) + " are accepted");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot open the model file: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "error while reading the model file");
  return parse_model(text.str(), path);
}

std::vector<std::string> builtin_model_names() {
  std::set<std::string> names;
  for (const fs::path& dir : model_dirs()) {
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path p = it->path();
      if (p.extension() == ".yaml" && plain_name(p.stem().string()) && it->is_regular_file(ec))
        names.insert(p.stem().string());
    }
  }
  return {names.begin(), names.end()};
}

std::string builtin_model_path(const std::string& name) {
  if (!plain_name(name)) return {};
  for (const fs::path& dir : model_dirs()) {
    const fs::path p = dir / (name + ".yaml");
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return {};
}

Model resolve_model(const std::string& name_or_path) {
  if (!looks_like_path(name_or_path)) {
    const std::string path = builtin_model_path(name_or_path);
    if (!path.empty()) return load_model(path);
    std::error_code ec;
    if (!fs::is_regular_file(name_or_path, ec)) {
      std::string known;
      for (const auto& n : builtin_model_names()) known += std::string(known.empty() ? "" : ", ") + n;
      throw InputError(name_or_path, "neither a built-in model (" +
                                         (known.empty() ? std::string("none found") : known) +
                                         "; set KCGMM_MODEL_DIR to add a folder) nor a model file");
    }
  }
  return load_model(name_or_path);
}

}  // namespace kcgmm
