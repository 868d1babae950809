// The TOML calibration of anipose / aniposelib / Pose2Sim / FreeMoCap / caliscope
// (format: camera_files.hpp), parsed with toml++ (libtomlplusplus-dev).
#include <kcgmm/carve/camera_files.hpp>
#include <kcgmm/core/error.hpp>

// Debian's toml++ is a shared library (its pkg-config Cflags say so).
#define TOML_HEADER_ONLY 0
#define TOML_SHARED_LIB 1
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace kcgmm {
namespace {

// One camera table: every error names the camera and, where toml++ knows it,
// the line of the offending value.
struct TomlCamera {
  const std::string& source;
  std::string name;
  const toml::table& table;

  [[noreturn]] void fail(const std::string& what, const toml::node* at = nullptr) const {
    const int line = at ? static_cast<int>(at->source().begin.line) : static_cast<int>(table.source().begin.line);
    throw InputError(source, "camera \"" + name + "\": " + what, line);
  }
  const toml::node& key(const char* k) const {
    const toml::node* node = table.get(k);
    if (!node) fail(std::string("missing key \"") + k + "\"");
    return *node;
  }
  double number(const toml::node& node, const std::string& what) const {
    if (!node.is_number()) fail(what + " must be a number", &node);
    const double x = *node.value<double>();
    if (!std::isfinite(x)) fail(what + " is not finite", &node);
    return x;
  }
  std::vector<double> numbers(const toml::node& node, const std::string& what) const {
    const toml::array* array = node.as_array();
    if (!array) fail(what + " must be an array of numbers", &node);
    std::vector<double> out;
    for (std::size_t i = 0; i < array->size(); ++i) {
      const toml::node& element = *array->get(i);
      if (element.is_array())
        fail(what + " must be a flat array of numbers, element " + std::to_string(i) + " is an array", &element);
      out.push_back(number(element, what + "[" + std::to_string(i) + "]"));
    }
    return out;
  }
  Mat3 matrix(const char* k) const {
    const toml::node& node = key(k);
    const std::string what = std::string("\"") + k + "\"";
    const toml::array* rows = node.as_array();
    if (!rows || rows->size() != 3) fail(what + " must be a 3x3 array of numbers (3 rows)", &node);
    Mat3 m;
    for (int i = 0; i < 3; ++i) {
      const std::vector<double> row = numbers(*rows->get(i), what + " row " + std::to_string(i));
      if (row.size() != 3) fail(what + " row " + std::to_string(i) + " must have 3 numbers", rows->get(i));
      for (int j = 0; j < 3; ++j) m(i, j) = row[j];
    }
    return m;
  }
  int side(const toml::node& node, const std::string& what) const {
    const double x = number(node, what);
    if (x != std::floor(x)) fail(what + " = " + std::to_string(x) + " is not a whole number of pixels", &node);
    if (x <= 0 || x > 65536) fail(what + " = " + std::to_string(x) + " is out of range (1..65536)", &node);
    return static_cast<int>(x);
  }
};

Camera camera_from_table(const std::string& source, const std::string& key, const toml::table& table) {
  TomlCamera read{source, key, table};
  Camera camera;
  if (const toml::node* name = table.get("name")) {
    if (!name->is_string()) read.fail("\"name\" must be a string", name);
    camera.name = name->as_string()->get();
    read.name = camera.name;
  } else {
    camera.name = key;
  }
  if (const toml::node* fisheye = table.get("fisheye")) {
    if (!fisheye->is_boolean()) read.fail("\"fisheye\" must be true or false", fisheye);
    if (fisheye->as_boolean()->get())
      read.fail(
          "fisheye = true: fisheye (Kannala-Brandt) cameras are not supported; kcgmm models the pinhole "
          "camera with OpenCV's radial-tangential distortion (recalibrate without the fisheye model)",
          fisheye);
  }
  const toml::node& size_node = read.key("size");
  const toml::array* size = size_node.as_array();
  if (!size || size->size() != 2) read.fail("\"size\" must be [width, height]", &size_node);
  camera.width = read.side(*size->get(0), "\"size\" width");
  camera.height = read.side(*size->get(1), "\"size\" height");
  camera.K = read.matrix("matrix");
  const toml::node& dist_node = read.key("distortions");
  const std::vector<double> dist = read.numbers(dist_node, "\"distortions\"");
  if (dist.size() != 4 && dist.size() != 5)
    read.fail("\"distortions\" must have 4 values [k1, k2, p1, p2] or 5 [k1, k2, p1, p2, k3], got " +
                  std::to_string(dist.size()),
              &dist_node);
  for (std::size_t i = 0; i < dist.size(); ++i) camera.dist[i] = dist[i];
  const toml::node& rotation_node = read.key("rotation");
  if (const toml::array* rows = rotation_node.as_array(); rows && rows->size() == 3 && rows->get(0)->is_array())
    read.fail("\"rotation\" is a 3x3 matrix; expected a Rodrigues vector [rx, ry, rz] (world -> camera)",
              &rotation_node);
  const std::vector<double> rotation = read.numbers(rotation_node, "\"rotation\"");
  if (rotation.size() != 3)
    read.fail("\"rotation\" must be a Rodrigues vector [rx, ry, rz] (world -> camera), got " +
                  std::to_string(rotation.size()) + " values",
              &rotation_node);
  camera.R = so3::exp(Vec3(rotation[0], rotation[1], rotation[2]));
  const toml::node& translation_node = read.key("translation");
  const std::vector<double> translation = read.numbers(translation_node, "\"translation\"");
  if (translation.size() != 3)
    read.fail("\"translation\" must be [tx, ty, tz], got " + std::to_string(translation.size()) + " values",
              &translation_node);
  camera.t = Vec3(translation[0], translation[1], translation[2]);
  return camera;
}

}  // namespace

std::vector<Camera> parse_toml_cameras(const std::string& text, const std::string& source) {
  toml::table document;
  try {
    document = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(source, "not valid TOML: " + std::string(e.description()),
                     static_cast<int>(e.source().begin.line));
  }
  // toml++ iterates keys in sorted order; the cameras keep the file's order.
  std::vector<std::pair<std::string, const toml::node*>> entries;
  for (const auto& [key, node] : document) entries.emplace_back(std::string(key.str()), &node);
  std::stable_sort(entries.begin(), entries.end(),
                   [](const auto& a, const auto& b) { return a.second->source().begin < b.second->source().begin; });
  std::vector<Camera> cameras;
  std::set<std::string> names;
  for (const auto& [name, node_pointer] : entries) {
    const toml::node& node = *node_pointer;
    if (name == "metadata") continue;
    const toml::table* table = node.as_table();
    if (!table)
      throw InputError(source, "top-level key \"" + name + "\" is not a camera table ([" + name + "])",
                       static_cast<int>(node.source().begin.line));
    Camera camera = camera_from_table(source, name, *table);
    if (!names.insert(camera.name).second)
      throw InputError(source, "camera \"" + camera.name + "\": duplicate camera name",
                       static_cast<int>(table->source().begin.line));
    validate_camera(camera, source, static_cast<int>(cameras.size()));
    cameras.push_back(std::move(camera));
  }
  if (cameras.empty()) throw InputError(source, "no camera tables (expected [<camera>] tables besides [metadata])");
  return cameras;
}

std::vector<Camera> read_toml_cameras(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open calibration file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return parse_toml_cameras(text.str(), path);
}

}  // namespace kcgmm
