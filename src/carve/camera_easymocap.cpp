// EasyMocap's intri.yml + extri.yml (format: camera_files.hpp), read with
// OpenCV's FileStorage (libopencv-core), as EasyMocap itself writes them.
//
// FileStorage throws cv::Exception (and std::length_error, std::bad_alloc) on
// malformed input, at any lookup or conversion, and allocates whatever
// rows × cols a matrix declares: fuzz_easymocap found both. So the file's size
// is bounded before parsing, the root must be a map, a matrix's declared shape
// is checked before it is read, and every OpenCV call is wrapped: any failure
// is an InputError naming the file. OpenCV's YAML parser also loops forever on
// some files with control bytes (fuzz_easymocap: a 578-byte file with NULs)
// and on some printable ones (a 447-byte file, minimal form "%YAML:1.cols: 5
// ..."): a calibration must be text, and well-formed YAML to yaml-cpp (with
// OpenCV's "%YAML:1.0" header line, which yaml-cpp does not know, checked
// apart), before OpenCV sees it.
#include "carve/camera_easymocap.hpp"
#include "io/file_util.hpp"

#include <kcgmm/carve/camera_files.hpp>
#include <kcgmm/core/error.hpp>

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>

namespace kcgmm {
namespace {

constexpr std::uint64_t kMaxFileBytes = 16u << 20;  // a calibration is a few kB
constexpr int kMaxMatrixSide = 16;                   // K is 3x3, dist at most 1x14

// Whether yaml-cpp parses the text (one document), the OpenCV header line
// "%YAML:1.0" (or "%YAML 1.0") first removed; an InputError with the line if not.
// OpenCV's FileStorage YAML parser loops forever on some files that yaml-cpp
// parses (fuzz_easymocap found two after the check_yaml gate; kept in
// fuzz/regressions/easymocap/timeout-*). So the file is first parsed by OpenCV
// in a forked child under a CPU-time limit (and an alarm, should the fork have
// caught a lock another thread held), and refused when the child does not
// finish; a calibration takes milliseconds.
constexpr unsigned kParseSeconds = 2;

void check_opencv_finishes(const std::string& path) {
  const pid_t child = ::fork();
  if (child < 0) throw InputError(path, std::string("cannot start the OpenCV FileStorage check: ") + std::strerror(errno));
  if (child == 0) {
    const rlimit cpu{kParseSeconds, kParseSeconds + 1};
    ::setrlimit(RLIMIT_CPU, &cpu);
    ::alarm(5 * kParseSeconds);
    try {
      cv::FileStorage storage(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_AUTO);
    } catch (...) {
      // Errors are the parent's to report, with their messages, when it opens the file.
    }
    ::_exit(0);
  }
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    if (sig == SIGXCPU || sig == SIGKILL || sig == SIGALRM)
      throw InputError(path, "not a valid OpenCV FileStorage file: OpenCV's parser did not finish on it within " +
                                 std::to_string(kParseSeconds) + " s (a calibration takes milliseconds)");
    throw InputError(path, std::string("not a valid OpenCV FileStorage file: OpenCV's parser crashed on it (") +
                               strsignal(sig) + ")");
  }
}

void check_yaml(const std::string& path, std::string text) {
  if (text.rfind("%YAML", 0) == 0) {
    const std::size_t eol = text.find('\n');
    std::string first = text.substr(0, eol);
    if (!first.empty() && first.back() == '\r') first.pop_back();
    if (first != "%YAML:1.0" && first != "%YAML 1.0" && first != "%YAML:1.2" && first != "%YAML 1.2")
      throw InputError(path, "the first line must be the YAML header \"%YAML:1.0\" (OpenCV FileStorage), not \"" +
                                 first.substr(0, 40) + "\"", 1);
    text.replace(0, eol == std::string::npos ? text.size() : eol, "#");  // line numbers kept
  }
  try {
    (void)YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, "not well-formed YAML: " + e.msg, e.mark.line >= 0 ? e.mark.line + 1 : 0);
  }
}

struct YamlFile {
  std::string path;
  cv::FileStorage storage;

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
        throw InputError(path, "control byte " + std::to_string(byte) + " is not text (a calibration file is YAML text)", line);
    }
    check_yaml(path, text);
    check_opencv_finishes(path);
    try {
      if (!storage.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_AUTO))
        throw InputError(path, "cannot open (expected an OpenCV FileStorage YAML file)");
      if (!storage.root().isMap()) throw InputError(path, "expected a map of keys (names, K_<camera>, ...) at the top");
    } catch (const cv::Exception& e) {
      throw InputError(path, "not a valid OpenCV FileStorage file: " + e.msg);
    } catch (const std::length_error& e) {
      throw InputError(path, std::string("not a valid OpenCV FileStorage file: ") + e.what());
    }
  }
  // The opencv-matrix `node` (named `key`), its declared rows × cols checked
  // before OpenCV allocates them.
  cv::Mat read_matrix(const cv::FileNode& node, const std::string& camera, const std::string& key) const {
    if (!node.isMap()) fail(camera, "\"" + key + "\" is not an opencv-matrix");
    try {
      const cv::FileNode rows = node["rows"], cols = node["cols"];
      if (!rows.isInt() || !cols.isInt() || int(rows) < 1 || int(cols) < 1 || int(rows) > kMaxMatrixSide ||
          int(cols) > kMaxMatrixSide)
        fail(camera, "\"" + key + "\" must be an opencv-matrix with rows and cols in 1.." + std::to_string(kMaxMatrixSide));
      cv::Mat m;
      node >> m;
      return m;
    } catch (const cv::Exception& e) {
      fail(camera, "\"" + key + "\" is not an opencv-matrix: " + e.msg);
    }
  }
  [[noreturn]] void fail(const std::string& camera, const std::string& what) const {
    throw InputError(path, "camera \"" + camera + "\": " + what);
  }
  bool has(const std::string& key) const { return !storage[key].empty() && !storage[key].isNone(); }

  std::vector<std::string> names() const {
    const cv::FileNode node = storage["names"];
    if (node.empty() || node.isNone()) throw InputError(path, "missing key \"names\" (the list of cameras)");
    if (!node.isSeq()) throw InputError(path, "\"names\" must be a list of camera names");
    std::vector<std::string> out;
    std::set<std::string> seen;
    for (const cv::FileNode& item : node) {
      // EasyMocap writes names as strings, but numbers ("1") read back as ints.
      std::string name;
      if (item.isString()) name = item.string();
      else if (item.isInt()) name = std::to_string(static_cast<int>(item));
      else throw InputError(path, "\"names\" must be a list of camera names");
      if (!seen.insert(name).second) throw InputError(path, "camera \"" + name + "\": listed twice in \"names\"");
      out.push_back(name);
    }
    if (out.empty()) throw InputError(path, "\"names\" is empty");
    return out;
  }

  // The matrix `key` as doubles, rows × cols; any layout with that many
  // elements when `any_shape`.
  cv::Mat matrix(const std::string& camera, const std::string& key, int rows, int cols, bool any_shape = false) const {
    const cv::FileNode node = storage[key];
    if (node.empty() || node.isNone()) fail(camera, "missing key \"" + key + "\"");
    const cv::Mat m = read_matrix(node, camera, key);
    if (m.empty()) fail(camera, "\"" + key + "\" is not an opencv-matrix");
    if (m.channels() != 1) fail(camera, "\"" + key + "\" must have one channel");
    cv::Mat d;
    m.convertTo(d, CV_64F);
    const bool shape_ok = any_shape ? (d.rows == 1 || d.cols == 1) && static_cast<int>(d.total()) == rows * cols
                                    : d.rows == rows && d.cols == cols;
    if (!shape_ok)
      fail(camera, "\"" + key + "\" is " + std::to_string(d.rows) + "x" + std::to_string(d.cols) + ", expected " +
                       std::to_string(rows) + "x" + std::to_string(cols));
    for (int i = 0; i < d.rows; ++i)
      for (int j = 0; j < d.cols; ++j)
        if (!std::isfinite(d.at<double>(i, j))) fail(camera, "\"" + key + "\" has a non-finite entry");
    return d;
  }
  int integer(const std::string& camera, const std::string& key) const {
    const cv::FileNode node = storage[key];
    if (!node.isInt() && !node.isReal()) fail(camera, "\"" + key + "\" must be a number of pixels");
    const double x = node.real();
    if (x != std::floor(x) || x <= 0 || x > 65536) fail(camera, "\"" + key + "\" = " + std::to_string(x) + " is not a pixel count in 1..65536");
    return static_cast<int>(x);
  }
};

Mat3 to_mat3(const cv::Mat& m) {
  Mat3 out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = m.at<double>(i, j);
  return out;
}

Vec3 to_vec3(const cv::Mat& m) {
  return Vec3(m.at<double>(0), m.at<double>(1), m.at<double>(2));
}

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
    camera.K = to_mat3(intri.matrix(name, "K_" + name, 3, 3));
    const cv::FileNode dist_node = intri.storage["dist_" + name];
    if (dist_node.empty() || dist_node.isNone()) intri.fail(name, "missing key \"dist_" + name + "\"");
    const cv::Mat dist_raw = intri.read_matrix(dist_node, name, "dist_" + name);
    const int n = static_cast<int>(dist_raw.total());
    if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
      intri.fail(name, "\"dist_" + name + "\" has " + std::to_string(n) + " values (expected 4 or 5: k1 k2 p1 p2 [k3])");
    const cv::Mat dist = intri.matrix(name, "dist_" + name, 1, n, true);
    for (int i = 0; i < n; ++i) {
      const double d = dist.at<double>(i);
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
    if (!has_rvec && !has_rot) extri.fail(name, "missing key \"R_" + name + "\" (Rodrigues vector) or \"Rot_" + name + "\" (3x3)");
    if (has_rvec) {
      const cv::Mat raw = extri.read_matrix(extri.storage["R_" + name], name, "R_" + name);
      if (raw.total() != 3)
        extri.fail(name, "\"R_" + name + "\" is not a Rodrigues vector (3 values), it has " + std::to_string(raw.total()) +
                             (raw.total() == 9 ? " (a 3x3 matrix belongs in \"Rot_" + name + "\")" : std::string()));
      camera.R = so3::exp(to_vec3(extri.matrix(name, "R_" + name, 3, 1, true)));
    }
    if (has_rot) {
      const Mat3 rot = to_mat3(extri.matrix(name, "Rot_" + name, 3, 3));
      if (!has_rvec) camera.R = rot;
      else if ((rot - camera.R).cwiseAbs().maxCoeff() > 1e-6)
        extri.fail(name, "\"Rot_" + name + "\" and \"R_" + name + "\" disagree (max difference " +
                             std::to_string((rot - camera.R).cwiseAbs().maxCoeff()) + ")");
    }
    camera.t = to_vec3(extri.matrix(name, "T_" + name, 3, 1, true));
    validate_camera(camera, intri_path + " + " + extri_path, static_cast<int>(cameras.size()));
    cameras.push_back(std::move(camera));
  }
  return cameras;
}

}  // namespace

std::vector<Camera> read_easymocap_cameras(const std::string& intri_path, const std::string& extri_path,
                                           const std::optional<std::array<int, 2>>& image_size) {
  // The net under the checks above: an OpenCV failure they did not foresee.
  try {
    return read_cameras(intri_path, extri_path, image_size);
  } catch (const cv::Exception& e) {
    throw InputError(intri_path + " + " + extri_path, "not a valid EasyMocap calibration: OpenCV: " + e.msg);
  } catch (const std::length_error& e) {
    throw InputError(intri_path + " + " + extri_path, std::string("not a valid EasyMocap calibration: ") + e.what());
  }
}

namespace detail {

bool easymocap_holds_intrinsics(const std::string& path) {
  const YamlFile file(path);
  try {
    for (const std::string& key : file.storage.root().keys())
      if (key.rfind("K_", 0) == 0) return true;
  } catch (const cv::Exception& e) {
    throw InputError(path, "not a valid OpenCV FileStorage file: " + e.msg);
  }
  return false;
}

}  // namespace detail

}  // namespace kcgmm
