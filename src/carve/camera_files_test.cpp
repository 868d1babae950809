// Peer calibrations (camera_files.hpp): the TOML of anipose/Pose2Sim and
// EasyMocap's intri/extri.yml projected exactly as OpenCV projects the files' own
// parameters, through cameras.json and back; units, up axis, renaming; bad input.
#include <kcgmm/carve/camera_files.hpp>
#include <kcgmm/core/error.hpp>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
// Debian's toml++ is a shared library (its pkg-config Cflags say so).
#define TOML_HEADER_ONLY 0
#define TOML_SHARED_LIB 1
#include <toml++/toml.h>

#include <unistd.h>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "carve/calib3d_testing.hpp"

namespace kcgmm {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("kcgmm_camera_files_test_" + std::to_string(::getpid()) + "_" + std::to_string(std::random_device{}()));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
};

// A camera's raw parameters as a file holds them (Rodrigues rvec, file units).
struct Raw {
  std::string name;
  int width, height;
  double K[9];
  std::vector<double> dist;
  double rvec[3], tvec[3];
};

// Points in front of a raw camera, within ±35° of its axis, 1–6 m away (in
// the file's units: `scale` per metre).
std::vector<cv::Point3d> points_in_front(const Raw& raw, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> unit(-1, 1);
  cv::Mat R(3, 3, CV_64F);
  // R from the Rodrigues vector by Rodrigues' formula (not so3::exp: independent).
  const double theta = std::sqrt(raw.rvec[0] * raw.rvec[0] + raw.rvec[1] * raw.rvec[1] + raw.rvec[2] * raw.rvec[2]);
  const double k[3] = {raw.rvec[0] / theta, raw.rvec[1] / theta, raw.rvec[2] / theta};
  const double c = std::cos(theta), s = std::sin(theta), v = 1 - c;
  const double r[9] = {c + k[0] * k[0] * v,        k[0] * k[1] * v - k[2] * s, k[0] * k[2] * v + k[1] * s,
                       k[1] * k[0] * v + k[2] * s, c + k[1] * k[1] * v,        k[1] * k[2] * v - k[0] * s,
                       k[2] * k[0] * v - k[1] * s, k[2] * k[1] * v + k[0] * s, c + k[2] * k[2] * v};
  std::vector<cv::Point3d> out;
  for (int i = 0; i < 100; ++i) {
    const double depth = scale * (3.5 + 2.5 * unit(rng));
    const double xc[3] = {0.7 * unit(rng) * depth, 0.7 * unit(rng) * depth, depth};
    // X = Rᵀ (x_c − t)
    double d[3];
    for (int a = 0; a < 3; ++a) d[a] = xc[a] - raw.tvec[a];
    out.emplace_back(r[0] * d[0] + r[3] * d[1] + r[6] * d[2], r[1] * d[0] + r[4] * d[1] + r[7] * d[2],
                     r[2] * d[0] + r[5] * d[1] + r[8] * d[2]);
  }
  return out;
}

std::vector<cv::Point2d> opencv_projection(const Raw& raw, const std::vector<cv::Point3d>& points) {
  const cv::Mat rvec = (cv::Mat_<double>(3, 1) << raw.rvec[0], raw.rvec[1], raw.rvec[2]);
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << raw.tvec[0], raw.tvec[1], raw.tvec[2]);
  const cv::Mat K(3, 3, CV_64F, const_cast<double*>(raw.K));
  const cv::Mat dist(1, static_cast<int>(raw.dist.size()), CV_64F, const_cast<double*>(raw.dist.data()));
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(points, rvec, tvec, K, dist, pixels);
  return pixels;
}

// Max pixel difference between our projection of `points` (file units, divided
// by `scale` into metres and mapped by `C` into our world) and OpenCV's.
double worst_difference(const Camera& camera, const Raw& raw, const std::vector<cv::Point3d>& points, double scale,
                        const Mat3& C = Mat3::Identity()) {
  const std::vector<cv::Point2d> expected = opencv_projection(raw, points);
  double worst = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3 X = C * Vec3(points[i].x, points[i].y, points[i].z) / scale;
    const Vec2 p = camera.project(X);
    worst = std::max({worst, std::abs(p.x() - expected[i].x), std::abs(p.y() - expected[i].y)});
  }
  return worst;
}

std::string numbers(const double* v, int n) {
  std::ostringstream out;
  out.precision(17);
  out << "[";
  for (int i = 0; i < n; ++i) out << (i ? ", " : "") << v[i];
  out << "]";
  return out.str();
}

std::string toml_text(const std::vector<Raw>& cameras) {
  std::ostringstream out;
  out.precision(17);
  for (const Raw& c : cameras) {
    out << "[" << c.name << "]\nname = \"" << c.name << "\"\nsize = [ " << c.width << ".0, " << c.height << ".0]\n";
    out << "matrix = [ " << numbers(c.K, 3) << ", " << numbers(c.K + 3, 3) << ", " << numbers(c.K + 6, 3) << "]\n";
    out << "distortions = " << numbers(c.dist.data(), static_cast<int>(c.dist.size())) << "\n";
    out << "rotation = " << numbers(c.rvec, 3) << "\ntranslation = " << numbers(c.tvec, 3) << "\nfisheye = false\n\n";
  }
  out << "[metadata]\nadjusted = false\nerror = 0.0\n";
  return out.str();
}

std::vector<Raw> random_raw_cameras(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> unit(-1, 1);
  std::vector<Raw> out;
  for (int i = 0; i < 3; ++i) {
    Raw c{"cam_" + std::to_string(i + 1), 1280, 720, {}, {}, {}, {}};
    const double f = 1000 + 200 * unit(rng);
    const double K[9] = {f, 0, 640 + 20 * unit(rng), 0, f * (1 + 0.01 * unit(rng)), 360 + 20 * unit(rng), 0, 0, 1};
    std::copy(K, K + 9, c.K);
    // Every coefficient non-zero, k3 included.
    c.dist = {-0.2 + 0.05 * unit(rng), 0.08 + 0.02 * unit(rng), 0.002 * unit(rng), 0.002 * unit(rng),
              0.01 + 0.005 * unit(rng)};
    for (int a = 0; a < 3; ++a) {
      c.rvec[a] = 1.5 * unit(rng);
      c.tvec[a] = scale * (a == 2 ? 4 + unit(rng) : unit(rng));
    }
    out.push_back(c);
  }
  return out;
}

TEST(TomlCameras, RoundTripThroughCamerasJsonProjectsAsOpenCvOnTheTomlsParameters) {
  std::mt19937 rng(5);
  TempDir dir;
  const std::vector<Raw> raw = random_raw_cameras(rng, 1.0);
  const std::string toml_path = dir.write("calibration.toml", toml_text(raw));
  const std::vector<Camera> read = read_camera_files(toml_path);
  const std::string json_path = (dir.path / "cameras.json").string();
  write_cameras(json_path, read);
  const std::vector<Camera> back = read_camera_files(json_path);
  ASSERT_EQ(back.size(), raw.size());
  double worst = 0;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    EXPECT_EQ(back[i].name, raw[i].name);
    EXPECT_EQ(back[i].width, 1280);
    EXPECT_EQ(back[i].height, 720);
    EXPECT_TRUE(back[i].distorted());
    worst = std::max(worst, worst_difference(back[i], raw[i], points_in_front(raw[i], rng, 1.0), 1.0));
  }
  std::printf("TOML -> cameras.json: max |ours - cv::projectPoints| = %.3g px\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(TomlCameras, MillimetresAndAYUpWorldMapToMetresAndZUp) {
  std::mt19937 rng(9);
  TempDir dir;
  const std::vector<Raw> raw = random_raw_cameras(rng, 1000.0);
  const std::string path = dir.write("anipose.toml", toml_text(raw));
  CameraFileOptions options;
  options.units_to_metres = 0.001;
  options.up = "y";
  const std::vector<Camera> cameras = read_camera_files(path, options);
  // X_kcgmm = C X_file with C: (x, y, z) → (x, −z, y): the file's +Y is our +Z.
  Mat3 C;
  C << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  EXPECT_TRUE((C * Vec3(0, 1, 0) - Vec3(0, 0, 1)).norm() < 1e-15);
  for (std::size_t i = 0; i < raw.size(); ++i)
    EXPECT_LT(worst_difference(cameras[i], raw[i], points_in_front(raw[i], rng, 1000.0), 1000.0, C), 1e-6);
  options.up = "-y";
  Mat3 C2;
  C2 << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  const std::vector<Camera> down = read_camera_files(path, options);
  EXPECT_LT(worst_difference(down[0], raw[0], points_in_front(raw[0], rng, 1000.0), 1000.0, C2), 1e-6);
}

// The shared real footage's calibration (Pose2Sim, 4 portrait cameras, 4
// distortion coefficients), read by toml++ directly and projected by OpenCV.
TEST(TomlCameras, TheRealFootageCalibrationProjectsAsOpenCv) {
  const std::string path = "data/real-footage/Calib_scene.toml";
  CameraFileOptions options;
  options.camera_map =
      parse_camera_map("int_cam01_img=cam01,int_cam02_img=cam02,int_cam03_img=cam03,int_cam04_img=cam04");
  const std::vector<Camera> cameras = read_camera_files(path, options);
  ASSERT_EQ(cameras.size(), 4u);
  const toml::table file = toml::parse_file(path);
  std::mt19937 rng(1);
  for (int i = 0; i < 4; ++i) {
    const std::string key = "int_cam0" + std::to_string(i + 1) + "_img";
    EXPECT_EQ(cameras[i].name, "cam0" + std::to_string(i + 1));
    const toml::table& t = *file[key].as_table();
    Raw raw{key, 0, 0, {}, {}, {}, {}};
    raw.width = static_cast<int>(*t["size"][0].value<double>());
    raw.height = static_cast<int>(*t["size"][1].value<double>());
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) raw.K[3 * r + c] = *t["matrix"][r][c].value<double>();
    for (int k = 0; k < 4; ++k) raw.dist.push_back(*t["distortions"][k].value<double>());
    for (int a = 0; a < 3; ++a) {
      raw.rvec[a] = *t["rotation"][a].value<double>();
      raw.tvec[a] = *t["translation"][a].value<double>();
    }
    EXPECT_EQ(cameras[i].width, 1088);
    EXPECT_EQ(cameras[i].height, 1920);
    EXPECT_NE(raw.dist[0], 0.0);
    EXPECT_LT(worst_difference(cameras[i], raw, points_in_front(raw, rng, 1.0), 1.0), 1e-6) << key;
    // A portrait camera: the field of view is taller than wide.
    const CameraSummary s = summarize_camera(cameras[i]);
    EXPECT_GT(s.vertical_fov_deg, s.horizontal_fov_deg);
    EXPECT_NEAR(s.horizontal_fov_deg, 2 * std::atan(544.0 / raw.K[0]) * 180 / M_PI, 1.0);
    EXPECT_NEAR(s.direction.norm(), 1.0, 1e-12);
  }
}

TEST(CameraSummary, CentreDirectionAndFieldOfViewOfAKnownCamera) {
  Camera c;
  c.name = "c";
  c.width = 1000;
  c.height = 500;
  c.K << 500, 0, 499.5, 0, 500, 249.5, 0, 0, 1;
  // Looking along world +x from (0, 0, 2): camera z = world x, camera x = −y, camera y = −z.
  c.R << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  c.t = -c.R * Vec3(0, 0, 2);
  const CameraSummary s = summarize_camera(c);
  EXPECT_LT((s.center - Vec3(0, 0, 2)).norm(), 1e-12);
  EXPECT_LT((s.direction - Vec3(1, 0, 0)).norm(), 1e-12);
  EXPECT_NEAR(s.horizontal_fov_deg, 2 * std::atan(500.0 / 500) * 180 / M_PI, 1e-9);  // 90°
  EXPECT_NEAR(s.vertical_fov_deg, 2 * std::atan(250.0 / 500) * 180 / M_PI, 1e-9);
}

// EasyMocap's files as OpenCV writes them (cv::FileStorage WRITE, which is what
// EasyMocap's own writer reproduces).
void write_easymocap(const fs::path& dir, const std::vector<Raw>& cameras, bool rot_matrix, bool size,
                     const std::vector<std::string>& extri_names = {}) {
  cv::FileStorage intri((dir / "intri.yml").string(), cv::FileStorage::WRITE);
  cv::FileStorage extri((dir / "extri.yml").string(), cv::FileStorage::WRITE);
  std::vector<std::string> names;
  for (const Raw& c : cameras) names.push_back(c.name);
  intri << "names" << names;
  extri << "names" << (extri_names.empty() ? names : extri_names);
  for (const Raw& c : cameras) {
    intri << "K_" + c.name << cv::Mat(3, 3, CV_64F, const_cast<double*>(c.K));
    intri << "dist_" + c.name
          << cv::Mat(1, static_cast<int>(c.dist.size()), CV_64F, const_cast<double*>(c.dist.data()));
    if (size) {
      intri << "H_" + c.name << c.height;
      intri << "W_" + c.name << c.width;
    }
    const cv::Mat rvec = (cv::Mat_<double>(3, 1) << c.rvec[0], c.rvec[1], c.rvec[2]);
    extri << "R_" + c.name << rvec;
    if (rot_matrix) {
      const Mat3 R = so3::exp(Vec3(c.rvec[0], c.rvec[1], c.rvec[2]));
      cv::Mat m(3, 3, CV_64F);
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) m.at<double>(r, k) = R(r, k);
      extri << "Rot_" + c.name << m;
    }
    extri << "T_" + c.name << (cv::Mat_<double>(3, 1) << c.tvec[0], c.tvec[1], c.tvec[2]);
  }
}

TEST(EasyMocapCameras, FolderAndTwoFilesProjectAsOpenCv) {
  std::mt19937 rng(13);
  TempDir dir;
  std::vector<Raw> raw = random_raw_cameras(rng, 1.0);
  for (Raw& c : raw) c.name = "0" + c.name.substr(4);  // EasyMocap names cameras 01, 02, ...
  write_easymocap(dir.path, raw, true, true);
  EXPECT_EQ(camera_file_format({dir.path.string()}), CameraFileFormat::easymocap);
  const std::vector<Camera> cameras = read_camera_files(dir.path.string());
  // The two files, in either order.
  const std::vector<Camera> swapped =
      read_camera_files(std::vector<std::string>{(dir.path / "extri.yml").string(), (dir.path / "intri.yml").string()});
  ASSERT_EQ(cameras.size(), 3u);
  ASSERT_EQ(swapped.size(), 3u);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    EXPECT_EQ(cameras[i].name, raw[i].name);
    EXPECT_LT(worst_difference(cameras[i], raw[i], points_in_front(raw[i], rng, 1.0), 1.0), 1e-6);
    EXPECT_EQ(swapped[i].R, cameras[i].R);
  }
}

void expect_error(const std::function<void()>& read, const std::string& file, const std::vector<std::string>& parts) {
  try {
    read();
    ADD_FAILURE() << "accepted; expected an error about " << parts.front();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file), std::string::npos) << what << " does not name " << file;
    for (const std::string& part : parts) EXPECT_NE(what.find(part), std::string::npos) << what << " lacks " << part;
  }
}

TEST(TomlCameras, BadInputNamesTheFileTheCameraAndTheKey) {
  std::mt19937 rng(2);
  TempDir dir;
  const std::string good = toml_text(random_raw_cameras(rng, 1.0));
  int edits = 0;
  auto edited = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const std::size_t at = text.find(from, text.find("[cam_2]"));
    EXPECT_NE(at, std::string::npos);
    text.replace(at, from.size(), to);
    return dir.write("bad" + std::to_string(++edits) + ".toml", text);
  };
  const std::string no_matrix = edited("matrix", "matrixx");
  expect_error([&] { read_toml_cameras(no_matrix); }, no_matrix, {"camera \"cam_2\"", "missing key \"matrix\""});
  const std::string rotation = edited("rotation = [", "rotation = [0.5, ");
  expect_error([&] { read_toml_cameras(rotation); }, rotation, {"camera \"cam_2\"", "Rodrigues", "4 values"});
  const std::string matrix_rotation =
      edited("rotation = [", "rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\nold_rotation = [");
  expect_error([&] { read_toml_cameras(matrix_rotation); }, matrix_rotation, {"camera \"cam_2\"", "3x3", "Rodrigues"});
  const std::string fisheye = edited("fisheye = false", "fisheye = true");
  expect_error([&] { read_toml_cameras(fisheye); }, fisheye, {"camera \"cam_2\"", "fisheye"});
  const std::string dist = edited("distortions = [", "distortions = [0.1, 0.2, ");
  expect_error([&] { read_toml_cameras(dist); }, dist, {"camera \"cam_2\"", "\"distortions\"", "got 7"});
  const std::string size = edited("size = [ 1280.0", "size = [ 1280.5");
  expect_error([&] { read_toml_cameras(size); }, size, {"camera \"cam_2\"", "whole number"});
  const std::string syntax = dir.write("syntax.toml", "[cam_1]\nname = \"cam_1\nsize = [1, 2]\n");
  expect_error([&] { read_toml_cameras(syntax); }, syntax, {"not valid TOML"});
  // The line of the bad value: cam_2's table starts after cam_1's 9 lines.
  try {
    read_toml_cameras(rotation);
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 15) << e.what();
  }
  // --camera-map naming a camera the file lacks.
  CameraFileOptions options;
  options.camera_map = {{"cam_9", "x"}};
  const std::string fine = dir.write("fine.toml", good);
  expect_error([&] { read_camera_files(fine, options); }, fine, {"cam_9", "cam_1, cam_2, cam_3"});
}

TEST(EasyMocapCameras, BadInputNamesTheFileAndTheCamera) {
  std::mt19937 rng(4);
  std::vector<Raw> raw = random_raw_cameras(rng, 1.0);
  {
    TempDir dir;
    write_easymocap(dir.path, raw, false, true, {"cam_1", "cam_2", "cam_7"});
    const std::string extri = (dir.path / "extri.yml").string();
    expect_error([&] { read_camera_files(dir.path.string()); }, extri, {"camera \"cam_3\"", "not in this file's"});
  }
  {
    TempDir dir;
    write_easymocap(dir.path, raw, false, false);
    const std::string intri = (dir.path / "intri.yml").string();
    expect_error([&] { read_camera_files(dir.path.string()); }, intri, {"camera \"cam_1\"", "--image-size"});
    CameraFileOptions options;
    options.image_size = std::array<int, 2>{1280, 720};
    EXPECT_EQ(read_camera_files(dir.path.string(), options).size(), 3u);
  }
  {
    TempDir dir;
    write_easymocap(dir.path, raw, false, true);
    // R_cam_2 as 4 values: not a Rodrigues vector.
    cv::FileStorage extri((dir.path / "extri.yml").string(), cv::FileStorage::WRITE);
    extri << "names" << std::vector<std::string>{"cam_1", "cam_2", "cam_3"};
    for (const Raw& c : raw) {
      const std::vector<double> rvec =
          c.name == "cam_2" ? std::vector<double>{1, 2, 3, 4} : std::vector<double>{c.rvec[0], c.rvec[1], c.rvec[2]};
      extri << "R_" + c.name << cv::Mat(rvec, true);
      extri << "T_" + c.name << (cv::Mat_<double>(3, 1) << c.tvec[0], c.tvec[1], c.tvec[2]);
    }
    extri.release();
    expect_error([&] { read_camera_files(dir.path.string()); }, (dir.path / "extri.yml").string(),
                 {"camera \"cam_2\"", "not a Rodrigues vector"});
    // T_ missing for cam_3.
    cv::FileStorage again((dir.path / "extri.yml").string(), cv::FileStorage::WRITE);
    for (const Raw& c : raw) {
      again << "R_" + c.name << (cv::Mat_<double>(3, 1) << c.rvec[0], c.rvec[1], c.rvec[2]);
      if (c.name != "cam_3") again << "T_" + c.name << (cv::Mat_<double>(3, 1) << c.tvec[0], c.tvec[1], c.tvec[2]);
    }
    again.release();
    expect_error([&] { read_camera_files(dir.path.string()); }, (dir.path / "extri.yml").string(),
                 {"camera \"cam_3\"", "missing key \"T_cam_3\""});
  }
  {
    TempDir dir;
    fs::create_directories(dir.path / "calib");
    std::ofstream(dir.path / "calib" / "intri.yml") << "%YAML:1.0\n";
    expect_error([&] { read_camera_files((dir.path / "calib").string()); }, (dir.path / "calib").string(),
                 {"extri.yml is missing"});
  }
}

// Files fuzz_easymocap found (fuzz/regressions/easymocap holds them all): OpenCV
// threw its own exceptions, allocated what a matrix declared, or looped forever.
TEST(EasyMocapCameras, HostileFilesAreInputErrorsNamingTheFile) {
  const std::string extri_text =
      "%YAML:1.0\nnames: [a]\nR_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n"
      "  data: [0, 0, 0]\nT_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [0, 0, 2]\n";
  const std::string head = "%YAML:1.0\nnames: [a]\nH_a: 480\nW_a: 640\n";
  const std::string dist = "dist_a: !!opencv-matrix\n  rows: 1\n  cols: 5\n  dt: d\n  data: [0, 0, 0, 0, 0]\n";
  TempDir dir;
  const std::string extri = dir.write("extri.yml", extri_text);
  auto intri_error = [&](const std::string& text, const std::vector<std::string>& parts) {
    const std::string intri = dir.write("intri.yml", text);
    expect_error([&] { read_easymocap_cameras(intri, extri); }, intri, parts);
  };
  // The good file first, so each case below fails for its own reason only.
  const std::string good_k =
      "K_a: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n";
  EXPECT_EQ(read_easymocap_cameras(dir.write("intri.yml", head + good_k + dist), extri).size(), 1u);
  // A matrix declaring 100000 x 100000 doubles (80 GB).
  intri_error(head + "K_a: !!opencv-matrix\n  rows: 100000\n  cols: 100000\n  dt: d\n  data: [1]\n" + dist,
              {"camera \"a\"", "\"K_a\" must be an opencv-matrix with rows and cols in 1..16"});
  // Data shorter than rows x cols (OpenCV asserted: a cv::Exception escaped).
  intri_error(head + "K_a: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [1, 2]\n" + dist,
              {"camera \"a\"", "\"K_a\" is not an opencv-matrix"});
  // No dt (another OpenCV assertion).
  intri_error(head + "K_a: !!opencv-matrix\n  rows: 3\n  cols: 3\n  data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n" + dist,
              {"\"K_a\" is not an opencv-matrix"});
  // A list at the top instead of a map (operator[] asserted).
  intri_error("%YAML:1.0\n- 1\n- 2\n", {"expected a map of keys"});
  // NUL bytes: OpenCV's parser looped forever on the file fuzz_easymocap found.
  intri_error(head + std::string("K_a: \0\0\0\n", 9) + dist, {":5:", "control byte 0 is not text"});
  // Deep nesting: yaml-cpp recurses once per bracket.
  intri_error(head + "K_a: " + std::string(100000, '[') + "\n" + dist, {":5:", "nested deeper than 64 levels"});
  // Three channels per element: not a camera matrix.
  intri_error(head + "K_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: 3d\n  data: [1, 2, 3]\n" + dist,
              {"\"K_a\" must have one channel"});
  // A data entry that is not a number.
  intri_error(
      head + "K_a: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [500, 0, 320, 0, x, 240, 0, 0, 1]\n" + dist,
      {"\"K_a\"", "data entry 4 is not a number"});
  // The two files on which OpenCV's FileStorage parser looped for ever
  // (fuzz/regressions/easymocap/timeout-*): read in milliseconds now, and refused.
  for (const auto& entry : fs::directory_iterator(KCGMM_SOURCE_DIR "/fuzz/regressions/easymocap")) {
    if (entry.path().filename().string().rfind("timeout-", 0) != 0) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string intri = dir.write("intri.yml", text);
    const auto start = std::chrono::steady_clock::now();
    EXPECT_THROW(read_easymocap_cameras(intri, extri), InputError) << entry.path();
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0) << entry.path();
  }
}

}  // namespace
}  // namespace kcgmm
