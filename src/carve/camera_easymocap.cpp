// EasyMocap's intri.yml + extri.yml (format: camera_files.hpp): OpenCV
// FileStorage YAML files, as EasyMocap writes them, read with yaml-cpp.
//
// OpenCV's own FileStorage reader is not used: fuzz_easymocap found it
// throwing cv::Exception and std::length_error at lookups and conversions,
// allocating whatever rows × cols a matrix declares, and looping forever on
// files with control bytes and on printable, well-formed YAML (a 56-byte
// file; fuzz/regressions/easymocap/), which only a time-limited child process
// could stop. yaml-cpp (the model files' parser, fuzzed with them) reads the
// file once; the checks here are those the fuzzer asked for: the file's size
// is bounded, it must be text, its first line may be OpenCV's "%YAML:1.0"
// header (which yaml-cpp does not know), it nests at most 64 levels (yaml-cpp
// recurses), the root must be a map, and a
// matrix (an `!!opencv-matrix` map: rows, cols, dt, data) must declare a
// one-channel shape of at most 16 × 16 and hold exactly rows × cols finite
// numbers. Any failure is an InputError naming the file.
#include "carve/camera_easymocap.hpp"
#include "io/file_util.hpp"
#include "model/yaml_nesting.hpp"

#include <kcgmm/carve/camera_files.hpp>
#include <kcgmm/core/error.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace kcgmm {
namespace {

constexpr std::uint64_t kMaxFileBytes = 16u << 20;  // a calibration is a few kB
constexpr int kMaxMatrixSide = 16;                  // K is 3x3, dist at most 1x14

// The text with OpenCV's header line "%YAML:1.0" (or "%YAML 1.0", 1.2) made a
// comment (line numbers kept), parsed by yaml-cpp; an InputError with the line
// if it is not one well-formed YAML document.
YAML::Node parse_yaml(const std::string& path, std::string text) {
  if (text.rfind("%YAML", 0) == 0) {
    const std::size_t eol = text.find('\n');
    std::string first = text.substr(0, eol);
    if (!first.empty() && first.back() == '\r') first.pop_back();
    if (first != "%YAML:1.0" && first != "%YAML 1.0" && first != "%YAML:1.2" && first != "%YAML 1.2")
      throw InputError(path,
                       "the first line must be the YAML header \"%YAML:1.0\" (OpenCV FileStorage), not \"" +
                           first.substr(0, 40) + "\"",
                       1);
    text.replace(0, eol == std::string::npos ? text.size() : eol, "#");
  }
  check_yaml_nesting(path, text, "calibration file");
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, "not well-formed YAML: " + e.msg, e.mark.line >= 0 ? e.mark.line + 1 : 0);
  }
}

// A scalar as a finite or infinite double (OpenCV writes "1.", ".5", "-2.5e-01",
// ".Inf", ".NaN"); nothing when it is not a number.
std::optional<double> number(const YAML::Node& node) {
  if (!node || !node.IsScalar()) return std::nullopt;  // absent (a zombie node) or not a scalar
  const std::string& text = node.Scalar();
  if (text == ".Inf" || text == ".inf" || text == "+.Inf" || text == "+.inf") return INFINITY;
  if (text == "-.Inf" || text == "-.inf") return -INFINITY;
  if (text == ".NaN" || text == ".nan") return NAN;
  double x = 0;
  if (io::parse_double(text, x)) return x;
  return std::nullopt;
}

struct YamlFile {
  std::string path;
  YAML::Node root;

  explicit YamlFile(const std::string& p) : path(p) {
    const std::uint64_t size = io::file_size_or_throw(path);
    if (size > kMaxFileBytes)
      throw InputError(path, "calibration file is " + std::to_string(size) + " bytes; at most " +
                                 std::to_string(kMaxFileBytes) + " (a calibration is a few kB)");
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.eof() && !in) throw InputError(path, "cannot read the file");
    int line = 1;
    for (const char c : text) {
      const auto byte = static_cast<unsigned char>(c);
      if (byte == '\n') ++line;
      else if ((byte < 0x20 && byte != '\t' && byte != '\r') || byte == 0x7f)
        throw InputError(
            path, "control byte " + std::to_string(byte) + " is not text (a calibration file is YAML text)", line);
    }
    root = parse_yaml(path, text);
    if (!root.IsMap()) throw InputError(path, "expected a map of keys (names, K_<camera>, ...) at the top");
  }
  [[noreturn]] void fail(const std::string& camera, const std::string& what) const {
    throw InputError(path, "camera \"" + camera + "\": " + what);
  }
  YAML::Node get(const std::string& key) const { return root[key]; }
  bool has(const std::string& key) const {
    const YAML::Node node = get(key);
    return node && !node.IsNull();
  }

  // The opencv-matrix `key`: a map with rows and cols in 1..16, a one-channel
  // dt, and data holding rows × cols numbers, as a rows × cols matrix.
  Eigen::MatrixXd read_matrix(const std::string& camera, const std::string& key) const {
    const YAML::Node node = get(key);
    if (!node || node.IsNull()) fail(camera, "missing key \"" + key + "\"");
    if (!node.IsMap()) fail(camera, "\"" + key + "\" is not an opencv-matrix");
    const std::optional<double> rows = number(node["rows"]), cols = number(node["cols"]);
    if (!rows || !cols || *rows != std::floor(*rows) || *cols != std::floor(*cols) || *rows < 1 || *cols < 1 ||
        *rows > kMaxMatrixSide || *cols > kMaxMatrixSide)
      fail(camera,
           "\"" + key + "\" must be an opencv-matrix with rows and cols in 1.." + std::to_string(kMaxMatrixSide));
    const YAML::Node dt = node["dt"], data = node["data"];
    if (!dt || !dt.IsScalar() || dt.Scalar().empty())
      fail(camera, "\"" + key + "\" is not an opencv-matrix: no element type (dt)");
    const std::string type = dt.Scalar();
    const char last = type.back();
    if (std::string("ucwsifdh").find(last) == std::string::npos ||
        (type.size() > 1 && type.substr(0, type.size() - 1) != "1"))
      fail(camera, "\"" + key + "\" must have one channel of numbers (dt \"" + type.substr(0, 40) + "\")");
    const int r = static_cast<int>(*rows), c = static_cast<int>(*cols);
    if (!data || !data.IsSequence() || static_cast<int>(data.size()) != r * c)
      fail(camera, "\"" + key + "\" is not an opencv-matrix: data must hold rows x cols = " + std::to_string(r * c) +
                       " numbers");
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r * c; ++i) {
      const std::optional<double> x = number(data[i]);
      if (!x)
        fail(camera, "\"" + key + "\" is not an opencv-matrix: data entry " + std::to_string(i) + " is not a number");
      m(i / c, i % c) = *x;  // row-major, as OpenCV writes it
    }
    return m;
  }

  std::vector<std::string> names() const {
    const YAML::Node node = get("names");
    if (!node || node.IsNull()) throw InputError(path, "missing key \"names\" (the list of cameras)");
    if (!node.IsSequence()) throw InputError(path, "\"names\" must be a list of camera names");
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (const YAML::Node& item : node) {
      // EasyMocap writes names as strings; numbers ("1") are taken as written.
      if (!item.IsScalar() || item.Scalar().empty()) throw InputError(path, "\"names\" must be a list of camera names");
      const std::string name = item.Scalar();
      if (!seen.insert(name).second) throw InputError(path, "camera \"" + name + "\": listed twice in \"names\"");
      out.push_back(name);
    }
    if (out.empty()) throw InputError(path, "\"names\" is empty");
    return out;
  }

  // The matrix `key`, rows × cols; any row or column with that many elements
  // when `any_shape`; every entry finite.
  Eigen::MatrixXd matrix(const std::string& camera, const std::string& key, int rows, int cols,
                         bool any_shape = false) const {
    return shaped(camera, key, read_matrix(camera, key), rows, cols, any_shape);
  }
  // `d` (the matrix `key` as read_matrix gave it) checked to that shape.
  Eigen::MatrixXd shaped(const std::string& camera, const std::string& key, Eigen::MatrixXd d, int rows, int cols,
                         bool any_shape) const {
    const bool shape_ok =
        any_shape ? (d.rows() == 1 || d.cols() == 1) && d.size() == rows * cols : d.rows() == rows && d.cols() == cols;
    if (!shape_ok)
      fail(camera, "\"" + key + "\" is " + std::to_string(d.rows()) + "x" + std::to_string(d.cols()) + ", expected " +
                       std::to_string(rows) + "x" + std::to_string(cols));
    if (!d.allFinite()) fail(camera, "\"" + key + "\" has a non-finite entry");
    if (any_shape) d.resize(rows, cols);  // a row or a column: the same order
    return d;
  }
  int integer(const std::string& camera, const std::string& key) const {
    const std::optional<double> x = number(get(key));
    if (!x) fail(camera, "\"" + key + "\" must be a number of pixels");
    if (*x != std::floor(*x) || *x <= 0 || *x > 65536)
      fail(camera, "\"" + key + "\" = " + io::format_double(*x) + " is not a pixel count in 1..65536");
    return static_cast<int>(*x);
  }
};

std::vector<Camera> read_cameras(const std::string& intri_path, const std::string& extri_path,
                                 const std::optional<std::array<int, 2>>& image_size) {
  const YamlFile intri(intri_path), extri(extri_path);
  const std::vector<std::string> names = intri.names();
  if (extri.has("names")) {
    const std::vector<std::string> extri_names = extri.names();
    const std::set<std::string> a(names.begin(), names.end()), b(extri_names.begin(), extri_names.end());
    for (const std::string& name : names)
      if (!b.count(name)) extri.fail(name, "listed in " + intri_path + " but not in this file's \"names\"");
    for (const std::string& name : extri_names)
      if (!a.count(name)) extri.fail(name, "listed in this file's \"names\" but not in " + intri_path);
  }
  std::vector<Camera> cameras;
  for (const std::string& name : names) {
    Camera camera;
    camera.name = name;
    camera.K = intri.matrix(name, "K_" + name, 3, 3);
    const Eigen::MatrixXd dist_raw = intri.read_matrix(name, "dist_" + name);
    const int n = static_cast<int>(dist_raw.size());
    if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
      intri.fail(name,
                 "\"dist_" + name + "\" has " + std::to_string(n) + " values (expected 4 or 5: k1 k2 p1 p2 [k3])");
    const Eigen::MatrixXd dist = intri.shaped(name, "dist_" + name, dist_raw, 1, n, true);
    for (int i = 0; i < n; ++i) {
      const double d = dist(0, i);
      if (i < 5) camera.dist[i] = d;
      else if (d != 0)
        intri.fail(name, "\"dist_" + name + "\" uses OpenCV's rational/thin-prism terms (value " + std::to_string(i) +
                             " is not 0); kcgmm models k1 k2 p1 p2 k3 only");
    }
    if (intri.has("H_" + name) || intri.has("W_" + name)) {
      camera.width = intri.integer(name, "W_" + name);
      camera.height = intri.integer(name, "H_" + name);
    } else if (image_size) {
      camera.width = (*image_size)[0];
      camera.height = (*image_size)[1];
    } else {
      intri.fail(name, "no image size (\"H_" + name + "\", \"W_" + name + "\"); give it with --image-size W H");
    }
    const bool has_rvec = extri.has("R_" + name), has_rot = extri.has("Rot_" + name);
    if (!has_rvec && !has_rot)
      extri.fail(name, "missing key \"R_" + name + "\" (Rodrigues vector) or \"Rot_" + name + "\" (3x3)");
    if (has_rvec) {
      const Eigen::MatrixXd rvec = extri.read_matrix(name, "R_" + name);
      const Eigen::Index values = rvec.size();
      if (values != 3)
        extri.fail(name, "\"R_" + name + "\" is not a Rodrigues vector (3 values), it has " + std::to_string(values) +
                             (values == 9 ? " (a 3x3 matrix belongs in \"Rot_" + name + "\")" : std::string()));
      camera.R = so3::exp(Vec3(extri.shaped(name, "R_" + name, rvec, 3, 1, true)));
    }
    if (has_rot) {
      const Mat3 rot = extri.matrix(name, "Rot_" + name, 3, 3);
      if (!has_rvec) camera.R = rot;
      else if ((rot - camera.R).cwiseAbs().maxCoeff() > 1e-6)
        extri.fail(name, "\"Rot_" + name + "\" and \"R_" + name + "\" disagree (max difference " +
                             std::to_string((rot - camera.R).cwiseAbs().maxCoeff()) + ")");
    }
    camera.t = Vec3(extri.matrix(name, "T_" + name, 3, 1, true));
    validate_camera(camera, intri_path + " + " + extri_path, static_cast<int>(cameras.size()));
    cameras.push_back(std::move(camera));
  }
  return cameras;
}

}  // namespace

std::vector<Camera> read_easymocap_cameras(const std::string& intri_path, const std::string& extri_path,
                                           const std::optional<std::array<int, 2>>& image_size) {
  // The net under the checks above: a yaml-cpp failure they did not foresee.
  try {
    return read_cameras(intri_path, extri_path, image_size);
  } catch (const YAML::Exception& e) {
    throw InputError(intri_path + " + " + extri_path, "not a valid EasyMocap calibration: " + e.msg);
  }
}

namespace detail {

bool easymocap_holds_intrinsics(const std::string& path) {
  const YamlFile file(path);
  for (const auto& entry : file.root)
    if (entry.first.IsScalar() && entry.first.Scalar().rfind("K_", 0) == 0) return true;
  return false;
}

}  // namespace detail

}  // namespace kcgmm
