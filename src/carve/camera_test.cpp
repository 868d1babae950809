// Camera projection against OpenCV, the pixel convention, cameras.json.
#include <kcgmm/carve/camera.hpp>
#include <kcgmm/core/error.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "carve/calib3d_testing.hpp"

namespace kcgmm {
namespace {

Camera random_camera(std::mt19937& rng, bool distorted) {
  std::uniform_real_distribution<double> unit(-1, 1);
  Camera c;
  c.name = "C";
  c.width = 656;
  c.height = 490;
  const double f = 450 + 100 * unit(rng);
  c.K << f, 0, 328 + 10 * unit(rng), 0, f * (1 + 0.05 * unit(rng)), 245 + 10 * unit(rng), 0, 0, 1;
  if (distorted) c.dist = {0.2 * unit(rng), 0.05 * unit(rng), 0.005 * unit(rng), 0.005 * unit(rng), 0.02 * unit(rng)};
  c.R = so3::exp(Vec3(unit(rng), unit(rng), unit(rng)) * 2.0);
  c.t = Vec3(unit(rng), unit(rng), 4 + unit(rng));
  return c;
}

TEST(Camera, ProjectionMatchesOpenCvProjectPointsWithDistortion) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Camera camera = random_camera(rng, trial % 4 != 0);
    // Points in front of the camera, inside ±40° of its axis.
    std::vector<cv::Point3d> world;
    std::vector<Vec3> ours;
    for (int i = 0; i < 200; ++i) {
      const Vec3 in_camera(0.8 * unit(rng), 0.6 * unit(rng), 1.0);
      const Vec3 X = camera.R.transpose() * (in_camera * (1 + 4 * (unit(rng) + 1)) - camera.t);
      world.emplace_back(X.x(), X.y(), X.z());
      ours.push_back(X);
    }
    const Vec3 rotation_vector = so3::log(camera.R);
    cv::Mat rvec = (cv::Mat_<double>(3, 1) << rotation_vector.x(), rotation_vector.y(), rotation_vector.z());
    cv::Mat tvec = (cv::Mat_<double>(3, 1) << camera.t.x(), camera.t.y(), camera.t.z());
    cv::Mat K(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) K.at<double>(r, c) = camera.K(r, c);
    cv::Mat dist =
        (cv::Mat_<double>(1, 5) << camera.dist[0], camera.dist[1], camera.dist[2], camera.dist[3], camera.dist[4]);
    std::vector<cv::Point2d> pixels;
    cv::projectPoints(world, rvec, tvec, K, dist, pixels);
    ASSERT_EQ(pixels.size(), ours.size());
    for (std::size_t i = 0; i < ours.size(); ++i) {
      const Vec2 p = camera.project(ours[i]);
      worst = std::max(worst, std::max(std::abs(p.x() - pixels[i].x), std::abs(p.y() - pixels[i].y)));
    }
  }
  std::printf("max |ours - cv::projectPoints| = %.3g px\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(Camera, UndistortInvertsDistortAndRayHitsThePoint) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int trial = 0; trial < 10; ++trial) {
    const Camera camera = random_camera(rng, true);
    for (int i = 0; i < 50; ++i) {
      const Vec2 x(0.6 * unit(rng), 0.5 * unit(rng));
      EXPECT_LT((camera.undistort(camera.distort(x)) - x).norm(), 1e-12);
      const Vec3 X = camera.R.transpose() * (Vec3(x.x(), x.y(), 1) * 3.0 - camera.t);
      const Vec3 ray = camera.ray(camera.project(X));
      EXPECT_LT((ray - (X - camera.center()).normalized()).norm(), 1e-10);
    }
  }
}

TEST(Camera, PixelOfAPointFollowsOpenCvCentreConventionAndImageBorder) {
  Camera c;
  c.name = "P";
  c.width = 10;
  c.height = 8;
  c.K << 100, 0, 4.5, 0, 100, 3.5, 0, 0, 1;
  // A point at normalised (x, y) lands at u = 100 x + 4.5.
  auto world = [](double u, double v) { return Vec3((u - 4.5) / 100, (v - 3.5) / 100, 1.0); };
  int col = -1, row = -1;
  ASSERT_TRUE(c.sees(world(-0.49, 0.2), 0.01, &col, &row));
  EXPECT_EQ(col, 0);
  EXPECT_EQ(row, 0);
  ASSERT_TRUE(c.sees(world(3.51, 6.49), 0.01, &col, &row));
  EXPECT_EQ(col, 4);
  EXPECT_EQ(row, 6);
  EXPECT_FALSE(c.sees(world(-0.51, 2), 0.01));
  EXPECT_FALSE(c.sees(world(9.5, 2), 0.01));  // u = w − ½ belongs to the next (missing) pixel
  EXPECT_TRUE(c.sees(world(9.49, 7.49), 0.01));
  EXPECT_FALSE(c.sees(Vec3(0, 0, -1), 0.01));     // behind
  EXPECT_FALSE(c.sees(Vec3(0, 0, 0.005), 0.01));  // nearer than `near`
  EXPECT_TRUE((c.center() - Vec3::Zero()).norm() < 1e-15);
}

TEST(Camera, StrongBarrelDistortionLimitsTheSeenRadius) {
  Camera c;
  c.name = "B";
  c.width = 656;
  c.height = 490;
  c.K << 300, 0, 328, 0, 300, 245, 0, 0, 1;
  c.dist = {-0.3, 0, 0, 0, 0};
  // d/dr r(1 − 0.3 r²) = 1 − 0.9 r² = 0 at r² = 1/0.9.
  EXPECT_NEAR(c.max_radius2(), 1 / 0.9, 1e-9);
  // r = 1.5 folds back to x_d = 1.5 (1 − 0.675) = 0.4875, inside the image,
  // but is not seen.
  EXPECT_NEAR(c.project(Vec3(1.5, 0, 1)).x(), 300 * 0.4875 + 328, 1e-9);
  EXPECT_FALSE(c.sees(Vec3(1.5, 0, 1), 0.01));
  EXPECT_TRUE(c.sees(Vec3(0.5, 0, 1), 0.01));
  Camera plain = c;
  plain.dist = {};
  EXPECT_TRUE(std::isinf(plain.max_radius2()));
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("kcgmm_camera_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(CamerasJson, RoundTripIsExact) {
  std::mt19937 rng(3);
  std::vector<Camera> cameras;
  for (int i = 0; i < 3; ++i) {
    cameras.push_back(random_camera(rng, true));
    cameras.back().name = "cam" + std::to_string(i);
  }
  cameras[1].width = 1280;
  cameras[1].height = 720;
  const std::string path = temp_path("roundtrip.json");
  write_cameras(path, cameras);
  const std::vector<Camera> back = read_cameras(path);
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), cameras.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    EXPECT_EQ(back[i].name, cameras[i].name);
    EXPECT_EQ(back[i].width, cameras[i].width);
    EXPECT_EQ(back[i].height, cameras[i].height);
    EXPECT_EQ(back[i].K, cameras[i].K);
    EXPECT_EQ(back[i].dist, cameras[i].dist);
    EXPECT_EQ(back[i].R, cameras[i].R);
    EXPECT_EQ(back[i].t, cameras[i].t);
  }
}

TEST(CamerasJson, ReadsTheCaptureSample) {
  const auto cameras = read_cameras("data/capture-sample/cameras.json");
  ASSERT_EQ(cameras.size(), 4u);
  EXPECT_EQ(cameras[0].name, "C1");
  EXPECT_EQ(cameras[3].name, "C4");
  for (const Camera& c : cameras) {
    EXPECT_EQ(c.width, 656);
    EXPECT_EQ(c.height, 490);
    EXPECT_FALSE(c.distorted());
    // data/README.md: the cameras sit 1.3 m above the aim point, world Z up.
    EXPECT_NEAR(c.center().z(), 2.3, 0.01);
  }
}

const char* kGood = R"({"cameras": [{"name": "C1", "width": 656, "height": 490,
  "K": [[500, 0, 328], [0, 500, 245], [0, 0, 1]], "dist": [0, 0, 0, 0, 0],
  "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 5]}]})";

// Parses kGood after `edit` and expects an InputError whose message contains `expected`.
void expect_rejected(const std::function<void(nlohmann::json&)>& edit, const std::string& expected) {
  nlohmann::json j = nlohmann::json::parse(kGood);
  edit(j);
  try {
    parse_cameras(j.dump(), "cams.json");
    ADD_FAILURE() << "accepted: " << j.dump() << " (expected: " << expected << ")";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what() << " lacks " << expected;
    EXPECT_EQ(e.file(), "cams.json");
  }
}

TEST(CamerasJson, AcceptsTheMinimalValidFile) { EXPECT_EQ(parse_cameras(kGood, "cams.json").size(), 1u); }

TEST(CamerasJson, RejectsMalformedCamerasWithAClearReason) {
  using J = nlohmann::json;
  for (const char* field : {"name", "width", "height", "K", "dist", "R", "t"})
    expect_rejected([&](J& j) { j["cameras"][0].erase(field); }, std::string("missing field \"") + field + "\"");
  expect_rejected([](J& j) { j["cameras"][0]["width"] = 0; }, "\"width\" = 0 is not positive");
  expect_rejected([](J& j) { j["cameras"][0]["height"] = -5; }, "\"height\" = -5 is not positive");
  expect_rejected([](J& j) { j["cameras"][0]["width"] = 656.5; }, "\"width\" must be an integer");
  expect_rejected([](J& j) { j["cameras"][0]["width"] = 1 << 20; }, "exceeds");
  expect_rejected([](J& j) { j["cameras"][0]["K"][0][0] = -500; }, "fx and fy must be positive");
  expect_rejected([](J& j) { j["cameras"][0]["K"][0][1] = 0.5; }, "skew");
  expect_rejected([](J& j) { j["cameras"][0]["K"][2] = {0, 0, 2}; }, "last row must be [0, 0, 1]");
  expect_rejected([](J& j) { j["cameras"][0]["K"] = {{500, 0, 328}, {0, 500, 245}}; }, "3x3");
  expect_rejected([](J& j) { j["cameras"][0]["K"][1] = {0, 500}; }, "row 1 must be an array of 3 numbers");
  expect_rejected([](J& j) { j["cameras"][0]["K"][1][2] = "245"; }, "\"K\"[1][2] must be a number");
  expect_rejected([](J& j) { j["cameras"][0]["R"][0][0] = 2; }, "R is not a rotation");
  expect_rejected(
      [](J& j) {
        j["cameras"][0]["R"] = {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      },
      "R is not a rotation");  // det −1
  expect_rejected(
      [](J& j) {
        j["cameras"][0]["dist"] = {0, 0, 0, 0};
      },
      "\"dist\" [k1, k2, p1, p2, k3] must be an array of 5");
  expect_rejected([](J& j) { j["cameras"][0]["t"] = {0, 0}; }, "\"t\" must be an array of 3");
  expect_rejected([](J& j) { j["cameras"][0]["name"] = ""; }, "empty name");
  expect_rejected([](J& j) { j["cameras"][0]["name"] = "a/b"; }, "must not contain '/'");
  expect_rejected([](J& j) { j["cameras"].push_back(j["cameras"][0]); }, "camera 1 (\"C1\"): duplicate camera name");
  expect_rejected([](J& j) { j["cameras"] = J::array(); }, "\"cameras\" is empty");
  expect_rejected([](J& j) { j.erase("cameras"); }, "missing field \"cameras\"");
  expect_rejected([](J& j) { j["cameras"][0] = 3; }, "must be a JSON object");
}

TEST(CamerasJson, BadJsonReportsTheLine) {
  try {
    parse_cameras("{\"cameras\": [\n  {\"name\": \"C1\",\n   \"width\": 656,,\n", "bad.json");
    FAIL() << "accepted bad JSON";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos);
  }
  EXPECT_THROW(read_cameras("/nonexistent/cameras.json"), InputError);
}

}  // namespace
}  // namespace kcgmm

namespace kcgmm {
namespace {

TEST(CameraImageSize, AFewPixelsOffWithThePrincipalPointInsideIsAWarning) {
  Camera c;
  c.name = "cam01";
  c.width = 1088;
  c.height = 1920;
  c.K << 1671, 0, 564.6, 0, 1671, 933.0, 0, 0, 1;
  Camera fitted = c;
  const std::string warning = fit_camera_to_image(fitted, 1080, 1920, "cam01.mp4");
  EXPECT_NE(warning.find("1080x1920 but camera cam01 is calibrated for 1088x1920"), std::string::npos) << warning;
  EXPECT_EQ(fitted.width, 1080);
  EXPECT_EQ(fitted.cx(), c.cx());  // pixels stay where they were
  EXPECT_EQ(fit_camera_to_image(fitted, 1080, 1920, "cam01.mp4"), "");
  // Far off: another camera or a resized video.
  Camera far = c;
  EXPECT_THROW(fit_camera_to_image(far, 540, 960, "small.mp4"), InputError);
  // The principal point outside the frame.
  Camera outside = c;
  outside.K(0, 2) = 1085;
  try {
    fit_camera_to_image(outside, 1080, 1920, "cam01.mp4");
    FAIL() << "accepted a principal point outside the image";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "cam01.mp4");
    EXPECT_NE(std::string(e.what()).find("principal point"), std::string::npos);
  }
}

}  // namespace
}  // namespace kcgmm
