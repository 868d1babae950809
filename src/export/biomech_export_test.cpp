// TRC, MOT and angles-csv: TRC checked line by line against the layout
// OpenSim's TRCFileAdapter reads; the MOT angles of known poses (ISB signs,
// mirrored left side); the timeline (rate from "time" or --fps, gaps).
#include "io/test_scratch.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/export/export.hpp>
#include <kcgmm/synth/hand.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

using namespace kcgmm;
using testing::HasSubstr;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) return out;
    start = tab + 1;
  }
}

// Random hand motion at 30 Hz from t = 2 s, frames 10.., with "time".
PoseSequence timed_sequence(const std::string& model_name, int frames, bool with_time = true) {
  const Model model = resolve_model(model_name);
  const std::vector<JointAngles> motion = random_motion(model, frames, 3);
  std::vector<PoseRecord> records;
  for (int f = 0; f < frames; ++f) {
    PoseRecord r = make_record(model, forward_kinematics(model, motion[f]), 10 + f);
    if (with_time) r.time = 2.0 + f / 30.0;
    records.push_back(r);
  }
  return make_pose_sequence(model, records, "timed.jsonl");
}

Mat3 rx(double degrees) { return so3::axis_angle(Vec3::UnitX(), degrees * kPi / 180); }
Mat3 ry(double degrees) { return so3::axis_angle(Vec3::UnitY(), degrees * kPi / 180); }
Mat3 rz(double degrees) { return so3::axis_angle(Vec3::UnitZ(), degrees * kPi / 180); }

}  // namespace

TEST(ExportTrc, FollowsTheTrcFileAdapterLayoutRuleByRule) {
  PoseSequence s = timed_sequence("hand", 6);
  // A gap: frame 13 is "empty" (carried-over pose), frame 14 has no record.
  s.records[3].empty = true;
  s.records.erase(s.records.begin() + 4);
  s.poses.erase(s.poses.begin() + 4);
  const Timeline t = make_timeline(s, 0);
  EXPECT_DOUBLE_EQ(t.rate, 30.0);
  ASSERT_EQ(t.rows(), 6u);
  const MarkerTrajectories m = marker_trajectories(s, t);
  const std::size_t M = s.model.joints.size() + s.model.sites.size();
  ASSERT_EQ(m.names.size(), M);
  ExportOptions options;
  options.millimetres = true;
  const std::vector<std::string> L = lines(trc_text(m, "walk.trc", options));
  ASSERT_EQ(L.size(), 6u + 6u);
  EXPECT_EQ(L[0], "PathFileType\t4\t(X/Y/Z)\twalk.trc");
  EXPECT_EQ(fields(L[1]), (std::vector<std::string>{"DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units",
                                                    "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"}));
  EXPECT_EQ(fields(L[2]), (std::vector<std::string>{"30", "30", "6", std::to_string(M), "mm", "30", "1", "6"}));
  const std::vector<std::string> names = fields(L[3]);
  ASSERT_EQ(names.size(), 2 + 3 * M);
  EXPECT_EQ(names[0], "Frame#");
  EXPECT_EQ(names[1], "Time");
  for (std::size_t k = 0; k < M; ++k) {
    EXPECT_EQ(names[2 + 3 * k], m.names[k]);
    EXPECT_EQ(names[3 + 3 * k], "");
    EXPECT_EQ(names[4 + 3 * k], "");
  }
  const std::vector<std::string> axes = fields(L[4]);
  ASSERT_EQ(axes.size(), 2 + 3 * M);
  EXPECT_EQ(axes[0], "");
  EXPECT_EQ(axes[1], "");
  for (std::size_t k = 0; k < M; ++k)
    for (int a = 0; a < 3; ++a) EXPECT_EQ(axes[2 + 3 * k + a], std::string(1, "XYZ"[a]) + std::to_string(k + 1));
  EXPECT_EQ(L[5], "");
  // OpenSim ground axes: (X, Y, Z) = (−y, z, −x), in mm.
  for (std::size_t row = 0; row < 6; ++row) {
    const std::vector<std::string> f = fields(L[6 + row]);
    ASSERT_EQ(f.size(), 2 + 3 * M) << "row " << row;
    EXPECT_EQ(f[0], std::to_string(row + 1));
    EXPECT_NEAR(std::stod(f[1]), 2.0 + row / 30.0, 1e-12);
    const bool gap = row == 3 || row == 4;
    for (std::size_t k = 0; k < M; ++k) {
      if (gap) {
        for (int a = 0; a < 3; ++a) EXPECT_EQ(f[2 + 3 * k + a], "") << "row " << row;
        continue;
      }
      const int record = t.record[row];
      const Vec3 p = s.records[static_cast<std::size_t>(record)].joints.at(m.names[k]);
      EXPECT_NEAR(std::stod(f[2 + 3 * k]), -1000 * p.y(), 1e-9);
      EXPECT_NEAR(std::stod(f[3 + 3 * k]), 1000 * p.z(), 1e-9);
      EXPECT_NEAR(std::stod(f[4 + 3 * k]), -1000 * p.x(), 1e-9);
    }
  }
  // Y up: the vertical is OpenSim's Y.
  EXPECT_EQ(kcgmm_to_opensim() * Vec3(0, 0, 1), Vec3(0, 1, 0));
  EXPECT_NEAR(kcgmm_to_opensim().determinant(), 1.0, 1e-15);
}

TEST(ExportTimeline, RateFromTimeOrFpsAndClearErrors) {
  const PoseSequence timed = timed_sequence("arm", 4);
  EXPECT_DOUBLE_EQ(make_timeline(timed, 0).rate, 30.0);
  EXPECT_DOUBLE_EQ(make_timeline(timed, 0).start, 2.0);
  EXPECT_DOUBLE_EQ(make_timeline(timed, 100).rate, 100.0);  // --fps overrides
  EXPECT_DOUBLE_EQ(make_timeline(timed, 100).start, 0.0);
  const PoseSequence untimed = timed_sequence("arm", 4, false);
  try {
    make_timeline(untimed, 0);
    FAIL() << "no rate accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("timed.jsonl"));
    EXPECT_THAT(e.what(), HasSubstr("--fps"));
  }
  PoseSequence jitter = timed;
  jitter.records[2].time = *jitter.records[2].time + 0.004;
  EXPECT_THROW(make_timeline(jitter, 0), InputError);
  EXPECT_NO_THROW(make_timeline(jitter, 30));
}

TEST(ExportMot, BodyAnglesFollowIsbSignsOnBothSides) {
  const Model body = resolve_model("body");
  const Pose rest = forward_kinematics(body, zero_angles(body));
  PoseRecord r = make_record(body, rest, 0);
  r.time = 0;
  std::vector<PoseRecord> records{r};
  // Frame 1: right hip flexed 30° (thigh forward, toward −y), left hip abducted
  // 20° (knee toward +x, the left), right knee flexed 40° (shin backward),
  // left shoulder flexed 50°, right elbow flexed 60°, pelvis turned 15° to the left.
  PoseRecord moved = r;
  moved.frame = 1;
  moved.time = 0.01;
  auto set = [&](const std::string& segment, const Mat3& R) { moved.segments[segment].rotation = R; };
  // +15° about z turns the front (−y) toward +x, the body's left.
  const Mat3 torso = rz(15);
  set("torso", torso);
  set("right_thigh", torso * rx(-30));
  set("right_shin", torso * rx(-30) * rx(40));
  set("left_thigh", torso * ry(-20));
  set("left_shin", torso * ry(-20));
  set("left_upper_arm", torso * rx(-50));
  set("left_lower_arm", torso * rx(-50));
  set("right_lower_arm", torso * rx(-60));
  for (const char* s : {"head", "right_upper_arm", "left_hand", "right_hand", "left_foot", "right_foot"})
    set(s, torso * rest.components[body.segment_index(s)].R);
  set("right_hand", torso * rx(-60));
  set("right_foot", torso * rx(-30) * rx(40));
  set("left_foot", torso * ry(-20));
  records.push_back(moved);
  const PoseSequence s = make_pose_sequence(body, records, "body.jsonl");
  const AngleTable t = angle_table(s, make_timeline(s, 0));
  ASSERT_TRUE(t.opensim);
  auto value = [&](std::size_t row, const std::string& name) {
    const auto it = std::find(t.names.begin(), t.names.end(), name);
    EXPECT_NE(it, t.names.end()) << name;
    return t.values[row][static_cast<std::size_t>(it - t.names.begin())];
  };
  for (std::size_t k = 0; k < t.names.size(); ++k) {
    if (t.names[k].rfind("pelvis_t", 0) == 0 && t.names[k] != "pelvis_tilt") continue;  // translations
    EXPECT_NEAR(t.values[0][k], 0.0, 1e-9) << "rest: " << t.names[k];
  }
  EXPECT_NEAR(value(1, "hip_flexion_r"), 30, 1e-9);
  EXPECT_NEAR(value(1, "hip_adduction_r"), 0, 1e-9);
  EXPECT_NEAR(value(1, "knee_angle_r"), 40, 1e-9);
  EXPECT_NEAR(value(1, "hip_adduction_l"), -20, 1e-9);  // abduction is negative adduction, as on the right
  EXPECT_NEAR(value(1, "hip_flexion_l"), 0, 1e-9);
  EXPECT_NEAR(value(1, "arm_flex_l"), 50, 1e-9);
  EXPECT_NEAR(value(1, "elbow_flex_r"), 60, 1e-9);
  EXPECT_NEAR(value(1, "wrist_flex_r"), 0, 1e-9);
  EXPECT_NEAR(value(1, "ankle_angle_r"), 0, 1e-9);
  // Pelvis rotation about OpenSim's vertical Y: turning to the left is positive
  // (X anterior toward −Z, the left).
  EXPECT_NEAR(value(1, "pelvis_rotation"), 15, 1e-9);
  EXPECT_NEAR(value(1, "pelvis_tilt"), 0, 1e-9);
  const Vec3 pelvis = r.joints.at("pelvis");
  EXPECT_NEAR(value(0, "pelvis_ty"), pelvis.z(), 1e-12);
  EXPECT_NEAR(value(0, "pelvis_tx"), -pelvis.y(), 1e-12);

  const std::vector<std::string> L = lines(mot_text(t, "walk.mot"));
  ASSERT_GE(L.size(), 9u);
  EXPECT_EQ(L[0], "walk.mot");
  EXPECT_EQ(L[1], "version=1");
  EXPECT_EQ(L[2], "nRows=2");
  EXPECT_EQ(L[3], "nColumns=" + std::to_string(t.names.size() + 1));
  EXPECT_EQ(L[4], "inDegrees=yes");
  EXPECT_EQ(L[5], "endheader");
  EXPECT_EQ(fields(L[6]).front(), "time");
  EXPECT_EQ(fields(L[6]).size(), t.names.size() + 1);
  EXPECT_EQ(fields(L[8]).size(), t.names.size() + 1);
  EXPECT_NEAR(std::stod(fields(L[8])[0]), 0.01, 1e-15);
}

TEST(ExportMot, RefusesAGapButAnglesCsvLeavesItEmpty) {
  PoseSequence s = timed_sequence("hand", 4);
  s.records[1].empty = true;
  const AngleTable t = angle_table(s, make_timeline(s, 0));
  EXPECT_FALSE(t.opensim);
  try {
    mot_text(t, "x.mot", "hand.jsonl");
    FAIL() << "gap accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("hand.jsonl"));
    EXPECT_THAT(e.what(), HasSubstr("frame 11"));
  }
  const std::vector<std::string> L = lines(angles_csv_text(t));
  ASSERT_EQ(L.size(), 5u);
  EXPECT_EQ(L[0].substr(0, 11), "frame,time,");
  EXPECT_EQ(L[2].substr(0, 3), "11,");
  EXPECT_EQ(L[2].find_first_not_of(",", L[2].find(',', 3) + 1), std::string::npos) << L[2];
}
