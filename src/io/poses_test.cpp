#include <kcgmm/core/error.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/core/poses.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/test_scratch.hpp"
#include "model/testing.hpp"

#include <cmath>
#include <fstream>
#include <random>

namespace kcgmm {
namespace {

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return so3::exp(Vec3(n(rng), n(rng), n(rng)));
}

PoseRecord full_record() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2, 2);
  PoseRecord r;
  r.frame = 123456789012;
  r.time = 1.0 / 30.0;
  r.model = "hand";
  r.joints = {{"wrist", Vec3(u(rng), u(rng), u(rng))}, {"index_mcp", Vec3(1.0 / 3.0, -1e-17, 6.02e23)}};
  r.segments["palm"] = {Vec3(u(rng), u(rng), u(rng)), random_rotation(rng)};
  r.segments["index_1"] = {Vec3(0.1, 0.2, 0.3), random_rotation(rng)};
  r.weights = {{"palm", 0.7}, {"index_1", 0.3}};
  r.iterations = 17;
  r.converged = false;
  r.objective = -12345.678901234567;
  r.seconds = 0.0041;
  r.residuals["wrist"] = {1.5e-4, 0.0};
  r.residuals["index_mcp"] = {2e-3, 0.031};
  r.warnings = {"step \"halved\" 3×", "second\nline"};
  r.empty = true;
  r.points = 5123;
  r.source = "frames/000001.binvox";
  QualityRecord q;
  q.explained = 0.987654321;
  q.log_likelihood_per_point = 3.25;
  q.outlier_weight = 0.0123;
  q.outlier_share = 0.0099;
  q.support["palm"] = {812, 790.5};
  q.support["index_1"] = {3, 41.25};
  q.lost = true;
  q.lost_reason = "segment 'index_1' holds 3 points";
  r.quality = q;
  return r;
}

void expect_equal(const PoseRecord& a, const PoseRecord& b) {
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.model, b.model);
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (const auto& [name, p] : a.joints) EXPECT_EQ(p, b.joints.at(name)) << name;  // bit-exact
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (const auto& [name, s] : a.segments) {
    EXPECT_EQ(s.center, b.segments.at(name).center) << name;
    EXPECT_EQ(s.rotation, b.segments.at(name).rotation) << name;
  }
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.objective, b.objective);
  EXPECT_EQ(a.seconds, b.seconds);
  ASSERT_EQ(a.residuals.size(), b.residuals.size());
  for (const auto& [name, res] : a.residuals) {
    EXPECT_EQ(res.position, b.residuals.at(name).position);
    EXPECT_EQ(res.axis, b.residuals.at(name).axis);
  }
  EXPECT_EQ(a.warnings, b.warnings);
  EXPECT_EQ(a.empty, b.empty);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.source, b.source);
  ASSERT_EQ(a.quality.has_value(), b.quality.has_value());
  if (a.quality) {
    const QualityRecord &p = *a.quality, &q = *b.quality;
    EXPECT_EQ(p.explained, q.explained);
    EXPECT_EQ(p.explained_within, q.explained_within);
    EXPECT_EQ(p.log_likelihood_per_point, q.log_likelihood_per_point);
    EXPECT_EQ(p.outlier_weight, q.outlier_weight);
    EXPECT_EQ(p.outlier_share, q.outlier_share);
    ASSERT_EQ(p.support.size(), q.support.size());
    for (const auto& [name, sup] : p.support) {
      EXPECT_EQ(sup.points, q.support.at(name).points) << name;
      EXPECT_EQ(sup.expected, q.support.at(name).expected) << name;
    }
    EXPECT_EQ(p.lost, q.lost);
    EXPECT_EQ(p.lost_reason, q.lost_reason);
  }
}

TEST(Poses, JsonLineRoundTripsEveryFieldBitExactly) {
  const PoseRecord r = full_record();
  const std::string line = to_json_line(r);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_EQ(
      line.rfind("{\"schema\":\"kcgmm.pose/1\",\"frame\":123456789012,\"time\":0.03333333333333333,\"model\":\"hand\"",
                 0),
      0u)
      << line;
  expect_equal(r, parse_pose_json(line));
}

TEST(Poses, TruthRecordHasNoDiagnostics) {
  PoseRecord r;
  r.frame = 3;
  r.joints["a"] = Vec3(1, 2, 3);
  const std::string line = to_json_line(r);
  for (const char* key : {"iterations", "converged", "objective", "seconds", "residuals", "warnings", "empty", "points",
                          "source", "weights", "model", "quality"})
    EXPECT_EQ(line.find(key), std::string::npos) << key << " in " << line;
  const PoseRecord back = parse_pose_json(line);
  expect_equal(r, back);
  EXPECT_FALSE(back.iterations.has_value());
}

TEST(Poses, ReadsTheCaptureSampleTruthWrittenByAnotherTool) {
  const auto records = read_poses("data/capture-sample/truth.jsonl");
  ASSERT_EQ(records.size(), 40u);
  for (std::size_t i = 0; i < records.size(); ++i) EXPECT_EQ(records[i].frame, long(i));
  EXPECT_EQ(records[0].joints.size(), 15u);
  EXPECT_EQ(records[0].joints.at("pelvis"), Vec3(0.01121, 5.43347, 0.93149));
  EXPECT_TRUE(records[0].segments.empty());
  const PoseRecord init = read_pose_file("data/capture-sample/init_joints.json");
  EXPECT_EQ(init.frame, 0);
  EXPECT_EQ(init.joints.at("right_ankle"), Vec3(-0.02667, 5.52424, 0.11965));
}

struct BadLine {
  std::string text;
  std::string reason;
};

TEST(Poses, MalformedRecordsAreRejectedWithFileLineAndField) {
  const std::vector<BadLine> cases = {
      {"{\"frame\": 1,", "invalid JSON"},
      {"{\"frame\": NaN}", "invalid JSON"},
      {"{\"frame\": 0, \"joints\": {\"a\": [1, 1e999, 3]}}", "invalid JSON: number overflow"},
      {"[1, 2]", "must be a JSON object"},
      {"{\"joints\": {}}", "missing \"frame\""},
      {"{\"frame\": \"3\"}", "\"frame\" must be an integer"},
      {"{\"frame\": 1.5}", "\"frame\" must be an integer"},
      {"{\"frame\": 0, \"schema\": \"other/2\"}", "unsupported schema \"other/2\""},
      {"{\"frame\": 0, \"model\": 5}", "\"model\" must be a string"},
      {"{\"frame\": 0, \"time\": \"0.5\"}", "\"time\" must be a number"},
      {"{\"frame\": 0, \"joints\": [1, 2, 3]}", "\"joints\" must be an object"},
      {"{\"frame\": 0, \"joints\": {\"a\": [1, 2]}}", "joints.a must be [x, y, z]"},
      {"{\"frame\": 0, \"joints\": {\"a\": [1, \"x\", 3]}}", "joints.a[1] must be a number"},
      {"{\"frame\": 0, \"segments\": {\"s\": {\"center\": [0, 0, 0], \"rotation\": [1, 0, 0, 0, 1, 0, 0, 0]}}}",
       "segments.s.rotation must be 9 numbers"},
      {"{\"frame\": 0, \"segments\": {\"s\": {\"center\": [0, 0, 0]}}}", "segments.s has no \"rotation\""},
      {"{\"frame\": 0, \"segments\": {\"s\": {\"rotation\": [1, 0, 0, 0, 1, 0, 0, 0, 1]}}}",
       "segments.s has no \"center\""},
      {"{\"frame\": 0, \"weights\": {\"s\": -0.5}}", "weights.s is negative"},
      {"{\"frame\": 0, \"iterations\": -1}", "\"iterations\" is out of range"},
      {"{\"frame\": 0, \"converged\": \"yes\"}", "\"converged\" must be true or false"},
      {"{\"frame\": 0, \"residuals\": {\"j\": {\"position\": \"big\"}}}", "residuals.j.position must be a number"},
      {"{\"frame\": 0, \"warnings\": [1]}", "\"warnings\" must be an array of strings"},
      {"{\"frame\": 0, \"points\": -3}", "\"points\" is out of range"},
  };
  for (const BadLine& c : cases) {
    try {
      parse_pose_json(c.text, "poses.jsonl", 7);
      ADD_FAILURE() << c.text << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "poses.jsonl");
      EXPECT_EQ(e.line(), 7) << c.text;
      EXPECT_NE(e.reason().find(c.reason), std::string::npos) << c.text << " -> " << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("poses.jsonl:7: ", 0), 0u) << e.what();
    }
  }
}

TEST(Poses, ReadPosesSkipsBlankLinesAndReportsTheBadLineNumber) {
  test::ScratchDir dir("kcgmm_poses_lines");
  PoseRecord a;
  a.frame = 0;
  PoseRecord b = full_record();
  const std::string good = to_json_line(a) + "\n\n  \n" + to_json_line(b) + "\r\n";
  const auto records = read_poses(dir.write("good.jsonl", good));
  ASSERT_EQ(records.size(), 2u);
  expect_equal(b, records[1]);

  const std::string path = dir.write("bad.jsonl", good + "\n{\"frame\": 2, \"joints\": {\"x\": [0, 0]}}\n");
  try {
    read_poses(path);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 6);
    EXPECT_NE(e.reason().find("frame 2: joints.x"), std::string::npos) << e.what();
  }
  // A pretty-printed object is not JSON lines: the message says so.
  const std::string pretty = dir.write("pretty.jsonl", nlohmann::json::parse(to_json_line(a)).dump(2));
  try {
    read_poses(pretty);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(e.reason().find("one JSON object per line"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_poses(dir.file("missing.jsonl")), InputError);
  EXPECT_TRUE(read_poses(dir.write("empty.jsonl", "")).empty());
}

TEST(Poses, ReadPoseFileReadsPrettyJsonOrTheFirstJsonLine) {
  test::ScratchDir dir("kcgmm_poses_file");
  const PoseRecord r = full_record();
  const std::string pretty = nlohmann::json::parse(to_json_line(r)).dump(4);
  ASSERT_GT(std::count(pretty.begin(), pretty.end(), '\n'), 20);
  expect_equal(r, read_pose_file(dir.write("init.json", pretty)));

  PoseRecord second = r;
  second.frame = 99;
  expect_equal(r,
               read_pose_file(dir.write("poses.jsonl", "\n" + to_json_line(r) + "\n" + to_json_line(second) + "\n")));

  // An error inside a pretty-printed file gives its line.
  const std::string broken = dir.write("broken.json", "{\n  \"frame\": 0,\n  \"joints\": x\n}\n");
  try {
    read_pose_file(broken);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), broken);
    EXPECT_EQ(e.line(), 3) << e.what();
  }
  EXPECT_THROW(read_pose_file(dir.write("blank.json", "\n \n")), InputError);
}

TEST(Poses, WritePoseFileIsAtomicAndReadsBack) {
  test::ScratchDir dir("kcgmm_poses_write");
  const std::string path = dir.file("pose.json");
  write_pose_file(path, full_record());
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  expect_equal(full_record(), read_pose_file(path));
  EXPECT_THROW(write_pose_file(dir.file("no/such/dir/pose.json"), full_record()), InputError);
}

TEST(Poses, PoseWriterStreamsOneFlushedLinePerRecord) {
  test::ScratchDir dir("kcgmm_poses_writer");
  const std::string path = dir.write("track.jsonl", "old content that must go\n");
  PoseWriter writer(path);
  EXPECT_EQ(writer.path(), path);
  for (int k = 1; k <= 3; ++k) {
    PoseRecord r = full_record();
    r.frame = k;
    writer.write(r);
    // Read while the writer is alive: every finished record is on disk.
    std::ifstream in(path);
    int lines = 0;
    for (std::string s; std::getline(in, s);) ++lines;
    EXPECT_EQ(lines, k);
    const auto records = read_poses(path);
    ASSERT_EQ(records.size(), std::size_t(k));
    EXPECT_EQ(records.back().frame, k);
  }
  EXPECT_THROW(PoseWriter(dir.file("no/such/dir/x.jsonl")), InputError);
}

// Independent expectation: joint = midpoint of μ_i + R_i a_ij and μ_m + R_m a_ji.
TEST(Poses, MakeRecordHoldsJointsSitesSegmentsAndWeights) {
  const Model model = test_models::chain_model();
  std::mt19937 rng(3);
  Pose pose = rest_pose(model);
  for (auto& c : pose.components) {
    c.R = random_rotation(rng);
    c.mu += Vec3(0.01, -0.02, 0.005);
  }
  const PoseRecord r = make_record(model, pose, 42);
  EXPECT_EQ(r.frame, 42);
  EXPECT_EQ(r.model, "chain");
  ASSERT_EQ(r.joints.size(), model.joints.size() + model.sites.size());
  for (const Joint& j : model.joints) {
    const auto& h = pose.components[j.head];
    const auto& t = pose.components[j.tail];
    const Vec3 expected = 0.5 * (h.mu + h.R * j.a_head + t.mu + t.R * j.a_tail);
    EXPECT_LT((r.joints.at(j.name) - expected).norm(), 1e-12) << j.name;
  }
  const auto& tip = pose.components[3];
  EXPECT_LT((r.joints.at("tip") - (tip.mu + tip.R * Vec3(0, 0, 0.025))).norm(), 1e-12);
  for (int i = 0; i < model.num_segments(); ++i) {
    EXPECT_EQ(r.segments.at(model.segments[i].name).center, pose.components[i].mu);
    EXPECT_EQ(r.segments.at(model.segments[i].name).rotation, pose.components[i].R);
    EXPECT_EQ(r.weights.at(model.segments[i].name), pose.components[i].pi);
  }
  // A tracked frame's record, with its diagnostics: track/frame_record_test.cpp.
}

TEST(Poses, QualityBlockIsOptionalAndCheckedWhenPresent) {
  // An old record (no "quality") reads with none.
  const PoseRecord old = parse_pose_json(R"({"schema":"kcgmm.pose/1","frame":0,"joints":{},"iterations":3})");
  EXPECT_FALSE(old.quality.has_value());
  const PoseRecord q = parse_pose_json(
      R"({"frame":1,"quality":{"explained":0.5,"log_likelihood_per_point":-2,"support":{"a":{"points":4,"expected":40}},"lost":true,"lost_reason":"r"}})");
  ASSERT_TRUE(q.quality.has_value());
  EXPECT_EQ(q.quality->explained, 0.5);
  EXPECT_EQ(q.quality->support.at("a").expected, 40);
  EXPECT_TRUE(q.quality->lost);
  try {
    parse_pose_json(R"({"frame":1,"quality":{"lost":"yes"}})", "p.jsonl", 4);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("quality.lost"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("p.jsonl"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_pose_json(R"({"frame":1,"quality":{"explained":"x"}})"), InputError);
  EXPECT_THROW(parse_pose_json(R"({"frame":1,"quality":[1]})"), InputError);
}

TEST(Poses, PoseFromRecordRoundTripsAndDefaultsWeightsToVolume) {
  const Model model = test_models::chain_model();
  std::mt19937 rng(5);
  Pose pose = rest_pose(model);
  for (auto& c : pose.components) c.R = random_rotation(rng);
  pose.components[0].pi = 0.4;
  pose.components[1].pi = 0.3;
  pose.components[2].pi = 0.2;
  pose.components[3].pi = 0.1;
  const PoseRecord r = parse_pose_json(to_json_line(make_record(model, pose, 0)));
  const Pose back = pose_from_record(model, r);
  for (int i = 0; i < model.num_segments(); ++i) {
    EXPECT_EQ(back.components[i].mu, pose.components[i].mu);
    EXPECT_LT((back.components[i].R - pose.components[i].R).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(back.components[i].pi, pose.components[i].pi, 1e-15);
  }

  // No weights: proportional to volume, π r_x r_y L for these cylinders.
  PoseRecord no_weights = r;
  no_weights.weights.clear();
  const Pose by_volume = pose_from_record(model, no_weights);
  double total = 0;
  std::vector<double> volume;
  for (const Segment& s : model.segments) {
    volume.push_back(M_PI * s.shape.half_extents.x() * s.shape.half_extents.y() * 2 * s.shape.half_extents.z());
    total += volume.back();
  }
  for (int i = 0; i < model.num_segments(); ++i) EXPECT_NEAR(by_volume.components[i].pi, volume[i] / total, 1e-12);

  // Unnormalised weights are normalised.
  PoseRecord scaled = r;
  for (auto& [name, w] : scaled.weights) w *= 10;
  EXPECT_NEAR(pose_from_record(model, scaled).components[0].pi, 0.4, 1e-15);
}

TEST(Poses, PoseFromRecordProjectsNearRotationsAndRejectsOthers) {
  const Model model = test_models::chain_model();
  const PoseRecord r = make_record(model, rest_pose(model), 4);

  PoseRecord near = r;
  near.segments.at("b").rotation(0, 1) += 3e-5;  // e.g. rounded to 5 decimals by another tool
  const Mat3 R = pose_from_record(model, near).components[2].R;
  EXPECT_LT((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-14);

  PoseRecord far = r;
  far.segments.at("b").rotation(0, 1) += 1e-2;
  try {
    pose_from_record(model, far, "init.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "init.json");
    EXPECT_NE(e.reason().find("segment 'b': rotation is not a rotation"), std::string::npos) << e.what();
  }
  PoseRecord reflection = r;
  reflection.segments.at("c").rotation = Vec3(1, 1, -1).asDiagonal();
  EXPECT_THROW(pose_from_record(model, reflection), InputError);

  PoseRecord missing = r;
  missing.segments.erase("a");
  try {
    pose_from_record(model, missing, "init.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("segment 'a' of model 'chain' is missing"), std::string::npos) << e.what();
  }
  PoseRecord partial_weights = r;
  partial_weights.weights.erase("c");
  EXPECT_THROW(pose_from_record(model, partial_weights), InputError);
}

}  // namespace
}  // namespace kcgmm
