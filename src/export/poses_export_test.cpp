// The poses format (export.hpp, "poses"): the records come back as they were
// without the low-pass; with it, noise falls, a constant-velocity motion
// passes unchanged, rotations stay rotations, an empty frame carries the
// filtered pose and every filtered record says how. (The filter itself
// against scipy.signal: tests/export/biomech_formats_test.py.)
#include "io/test_scratch.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/rotation.hpp>
#include <kcgmm/export/export.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

using namespace kcgmm;

namespace {

// The body at rest walking along +x at 1.2 m/s, 30 Hz, frames 5..; with noise
// (metres) on every joint and segment centre, and a small random turn of every
// segment (radians).
std::vector<PoseRecord> walking_records(int frames, double noise, double turn_noise, std::uint64_t seed) {
  const Model body = resolve_model("body");
  const Pose rest = forward_kinematics(body, zero_angles(body));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<PoseRecord> records;
  for (int f = 0; f < frames; ++f) {
    PoseRecord r = make_record(body, rest, 5 + f);
    const Vec3 shift(1.2 * f / 30.0, 0, 0);
    for (auto& [name, p] : r.joints) p += shift + noise * Vec3(n(rng), n(rng), n(rng));
    for (auto& [name, s] : r.segments) {
      s.center += shift + noise * Vec3(n(rng), n(rng), n(rng));
      s.rotation = so3::exp(turn_noise * Vec3(n(rng), n(rng), n(rng))) * s.rotation;
    }
    records.push_back(r);
  }
  return records;
}

std::string write_records(const test::ScratchDir& dir, const std::string& name, const std::vector<PoseRecord>& rs) {
  std::string text;
  for (const PoseRecord& r : rs) text += to_json_line(r) + "\n";
  return dir.write(name, text);
}

double joint_error(const std::vector<PoseRecord>& a, const std::vector<PoseRecord>& b) {
  double sum = 0;
  int count = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (const auto& [name, p] : a[i].joints) {
      sum += (p - b[i].joints.at(name)).norm();
      ++count;
    }
  return sum / count;
}

ExportOptions lowpass(double hz, double fps = 30) {
  ExportOptions o;
  o.frame_rate = fps;
  o.lowpass_hz = hz;
  return o;
}

}  // namespace

TEST(ExportPosesFormat, WithoutTheLowpassTheRecordsComeBackWithTheirTime) {
  test::ScratchDir dir("kcgmm_poses_export_plain");
  const std::vector<PoseRecord> in = walking_records(12, 0.01, 0.02, 1);
  const std::string out = dir.file("out.jsonl");
  const ExportReport report =
      export_poses(write_records(dir, "in.jsonl", in), ExportFormat::poses, out, "", lowpass(0, 30));
  EXPECT_EQ(report.frames, 12u);
  const std::vector<PoseRecord> back = read_poses(out);
  ASSERT_EQ(back.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(back[i].frame, in[i].frame);
    ASSERT_TRUE(back[i].time.has_value());
    EXPECT_NEAR(*back[i].time, i / 30.0, 1e-12);
    EXPECT_TRUE(back[i].filter.empty());
    for (const auto& [name, p] : in[i].joints) EXPECT_EQ(back[i].joints.at(name), p) << name;
    for (const auto& [name, s] : in[i].segments) EXPECT_EQ(back[i].segments.at(name).rotation, s.rotation) << name;
  }
}

TEST(ExportPosesFormat, TheLowpassRemovesNoiseAndKeepsAConstantVelocity) {
  test::ScratchDir dir("kcgmm_poses_export_lowpass");
  const std::vector<PoseRecord> truth = walking_records(90, 0, 0, 2);
  const std::vector<PoseRecord> noisy = walking_records(90, 0.01, 0.05, 2);
  // A constant velocity passes the zero-lag filter all but unchanged: the odd
  // extension continues a ramp, and only the start state (lfilter_zi, a
  // constant's steady state) leaves a transient of microns.
  const std::string smooth = dir.file("smooth.jsonl");
  export_poses(write_records(dir, "truth.jsonl", truth), ExportFormat::poses, smooth, "", lowpass(6));
  const std::vector<PoseRecord> ramp = read_poses(smooth);
  EXPECT_LT(joint_error(ramp, truth), 1e-5);
  // Noise: white, so the 6 Hz low-pass at 30 Hz keeps about 40 % of its power.
  const std::string out = dir.file("out.jsonl");
  export_poses(write_records(dir, "noisy.jsonl", noisy), ExportFormat::poses, out, "", lowpass(6));
  const std::vector<PoseRecord> filtered = read_poses(out);
  ASSERT_EQ(filtered.size(), noisy.size());
  const double before = joint_error(noisy, truth), after = joint_error(filtered, truth);
  EXPECT_LT(after, 0.75 * before) << before << " -> " << after;
  double turn_before = 0, turn_after = 0;
  for (std::size_t i = 0; i < filtered.size(); ++i) {
    EXPECT_EQ(filtered[i].filter, "zero-lag Butterworth low-pass, 6 Hz, order 4");
    for (const auto& [name, s] : filtered[i].segments) {
      const Mat3& R = s.rotation;
      EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-12) << name;
      EXPECT_NEAR(R.determinant(), 1.0, 1e-12) << name;
      const Mat3& T = truth[i].segments.at(name).rotation;
      turn_before += so3::log(noisy[i].segments.at(name).rotation * T.transpose()).norm();
      turn_after += so3::log(R * T.transpose()).norm();
    }
  }
  EXPECT_LT(turn_after, 0.75 * turn_before) << turn_before << " -> " << turn_after;
  // The diagnostics are the fit's.
  EXPECT_EQ(filtered[3].weights, noisy[3].weights);
  // Filtered again, a record says both.
  const std::string twice = dir.file("twice.jsonl");
  export_poses(out, ExportFormat::poses, twice, "", lowpass(8));
  EXPECT_EQ(read_poses(twice)[0].filter,
            "zero-lag Butterworth low-pass, 6 Hz, order 4; then zero-lag Butterworth low-pass, 8 Hz, order 4");
}

TEST(ExportPosesFormat, AnEmptyFrameCarriesTheFilteredPoseBeforeIt) {
  test::ScratchDir dir("kcgmm_poses_export_empty");
  std::vector<PoseRecord> in = walking_records(40, 0.01, 0.02, 3);
  in[20].empty = true;
  in[20].joints = in[19].joints;
  in[20].segments = in[19].segments;
  const std::string out = dir.file("out.jsonl");
  export_poses(write_records(dir, "in.jsonl", in), ExportFormat::poses, out, "", lowpass(6));
  const std::vector<PoseRecord> back = read_poses(out);
  ASSERT_EQ(back.size(), in.size());
  EXPECT_TRUE(back[20].empty);
  EXPECT_NE(back[19].joints.at("left_knee"), in[19].joints.at("left_knee"));
  for (const auto& [name, p] : back[19].joints) EXPECT_EQ(back[20].joints.at(name), p) << name;
  EXPECT_EQ(back[20].filter, back[19].filter);
}

TEST(ExportPosesFormat, TheFilterFieldRoundTrips) {
  PoseRecord r = walking_records(1, 0, 0, 4).front();
  r.filter = "zero-lag Butterworth low-pass, 6 Hz, order 4";
  EXPECT_EQ(parse_pose_json(to_json_line(r)).filter, r.filter);
  r.filter.clear();
  EXPECT_EQ(to_json_line(r).find("\"filter\""), std::string::npos);
  EXPECT_THROW(parse_pose_json(R"({"schema":"kcgmm.pose/1","frame":0,"joints":{},"filter":3})"), InputError);
}

TEST(ExportPosesFormat, WithoutACaptureRateItIsRefusedNamingTheFile) {
  test::ScratchDir dir("kcgmm_poses_export_rate");
  const std::string in = write_records(dir, "untimed.jsonl", walking_records(5, 0, 0, 5));
  try {
    export_poses(in, ExportFormat::poses, dir.file("out.jsonl"), "", lowpass(6, 0));
    FAIL() << "no rate: expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("untimed.jsonl"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--fps"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.jsonl")));
}
