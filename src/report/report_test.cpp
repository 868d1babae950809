// The HTML report: self-contained (no external URL), holding the data it was
// given (poses, statistics from evaluate(), voxels) in the encodings the page
// decodes; the numbers behind its plots agree with evaluate().
#include <kcgmm/carve/image.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/report/overlay.hpp>
#include <kcgmm/report/report.hpp>

#include "report/encoding.hpp"
#include "report/report_data.hpp"
#include "report/report_testing.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

namespace kcgmm {
namespace {

using json = nlohmann::json;

// Frames in memory, named like files.
class MemoryFrames : public FrameSource {
 public:
  std::vector<PointSet> frames;
  std::vector<std::string> names;
  std::size_t size() const override { return frames.size(); }
  std::string name(std::size_t i) const override { return names.at(i); }
  PointSet load(std::size_t i) const override { return frames.at(i); }
};

struct Sequence {
  Model model;
  std::vector<PoseRecord> truth, estimate;
  MemoryFrames frames;
};

Sequence make_sequence(const std::string& model_name, int n, double voxel) {
  Sequence s;
  s.model = resolve_model(model_name);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.03);
  for (int t = 0; t < n; ++t) {
    const JointAngles q = report::testing::motion(s.model, t * 5);
    const Pose truth = forward_kinematics(s.model, q);
    JointAngles e = q;
    for (auto& angles : e.angles)
      for (double& a : angles) a += noise(rng);
    const Pose estimate = forward_kinematics(s.model, e);
    s.truth.push_back(make_record(s.model, truth, 10 + t));
    PoseRecord r = make_record(s.model, estimate, 10 + t);
    r.iterations = 5 + t;
    r.converged = t != 3;
    if (t == 3) r.warnings.push_back("did not converge");
    r.source = "/data/frames/f" + std::to_string(t) + ".binvox";
    s.estimate.push_back(r);
    PointSet points = report::testing::voxelize(s.model, truth, voxel).to_points();
    points.voxel_size = voxel;
    s.frames.frames.push_back(points);
    s.frames.names.push_back("frames/f" + std::to_string(t) + ".binvox");
  }
  return s;
}

std::string scratch_file(const std::string& name) {
  const auto dir = std::filesystem::path(KCGMM_BINARY_DIR) / "test-scratch" / "report";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The text of the element with this id.
std::string element_text(const std::string& html, const std::string& id) {
  const std::string open = "id=\"" + id + "\">";
  const std::size_t begin = html.find(open);
  if (begin == std::string::npos) return "";
  const std::size_t from = begin + open.size();
  return html.substr(from, html.find("</script>", from) - from);
}

std::vector<float> floats(const std::string& base64) {
  const std::vector<std::uint8_t> bytes = report::base64_decode(base64);
  std::vector<float> out(bytes.size() / 4);
  std::memcpy(out.data(), bytes.data(), out.size() * 4);  // little-endian host, as the page's Float32Array
  return out;
}

struct Written {
  std::string html;
  json data;
  ReportSummary summary;
};

Written write(const Sequence& s, bool truth, bool frames, const std::string& name, ReportOptions options = {}) {
  ReportInputs inputs;
  inputs.model = &s.model;
  inputs.estimate = s.estimate;
  inputs.poses_name = "run/poses.jsonl";
  if (truth) {
    inputs.truth = s.truth;
    inputs.truth_name = "run/truth.jsonl";
  }
  if (frames) {
    inputs.frames = &s.frames;
    inputs.frames_name = "frames/";
  }
  const std::string path = scratch_file(name);
  Written w;
  w.summary = write_report(inputs, options, path);
  w.html = read_text(path);
  w.data = json::parse(element_text(w.html, "kcgmm-data"));
  return w;
}

TEST(Report, FrontEndIsEmbedded) { EXPECT_TRUE(report_frontend_available()); }

TEST(Report, PageIsSelfContainedWithNoExternalUrl) {
  const Sequence s = make_sequence("body", 6, 0.03);
  const Written w = write(s, true, true, "self_contained.html");
  EXPECT_EQ(w.summary.bytes, w.html.size());
  // No element loads anything: no src or href with a scheme or a protocol-
  // relative URL, no <link> to a style sheet, no CSS import or url() from the net.
  const std::regex external(R"re((src|href)\s*=\s*["']?\s*(https?:|//))re", std::regex::icase);
  EXPECT_FALSE(std::regex_search(w.html, external));
  EXPECT_EQ(w.html.find("<link"), std::string::npos);
  EXPECT_FALSE(std::regex_search(w.html, std::regex(R"(@import|url\(\s*["']?https?:)", std::regex::icase)));
  // The bundle is inline: one script element with the front-end, one style.
  EXPECT_NE(w.html.find("<script>\n"), std::string::npos);
  EXPECT_NE(w.html.find("<style>\n"), std::string::npos);
  EXPECT_NE(w.html.find("OrbitControls"), std::string::npos);  // three's controls, by name in the bundle
  EXPECT_GT(w.html.size(), 500000u);                           // three.js and Chart.js inlined
}

TEST(Report, TextFromTheInputsCannotBreakOutOfItsElement) {
  const Sequence s = make_sequence("body", 2, 0.05);
  ReportOptions options;
  options.title = "run </script><script>alert(1)</script> <!-- x";
  const Written w = write(s, false, false, "escaped.html", options);
  EXPECT_EQ(w.html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(w.html.find("<!-- x"), std::string::npos);
  EXPECT_EQ(w.data["title"], options.title);  // the JSON still reads back the same text
}

TEST(Report, DataHoldsEveryPoseAndTheStatisticsOfEvaluate) {
  const Sequence s = make_sequence("body", 8, 0.03);
  const Written w = write(s, true, true, "data.html");
  const json& d = w.data;
  EXPECT_EQ(d["schema"], "kcgmm.report/1");
  ASSERT_EQ(d["frames"]["count"], 8);
  EXPECT_EQ(d["frames"]["number"][0], 10);
  EXPECT_EQ(d["frames"]["warnings"][3][0], "did not converge");
  EXPECT_EQ(d["frames"]["iterations"][7], 12);

  // Segment centres and rotations (as quaternions) of every frame.
  const std::vector<float> segments = floats(d["estimate"]["segments"]);
  const std::size_t K = s.model.segments.size();
  ASSERT_EQ(segments.size(), 8 * K * 7);
  for (std::size_t f = 0; f < 8; ++f)
    for (std::size_t k = 0; k < K; ++k) {
      const SegmentRecord& r = s.estimate[f].segments.at(s.model.segments[k].name);
      const float* v = &segments[(f * K + k) * 7];
      EXPECT_NEAR(v[0], r.center.x(), 1e-6);
      EXPECT_NEAR(v[2], r.center.z(), 1e-6);
      const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
      EXPECT_LT((q.toRotationMatrix() - r.rotation).norm(), 1e-5);
    }
  const std::vector<float> points = floats(d["estimate"]["points"]);
  const auto names = d["model"]["points"].get<std::vector<std::string>>();
  ASSERT_EQ(points.size(), 8 * names.size() * 3);
  EXPECT_NEAR(points[(5 * names.size() + 2) * 3 + 1], s.estimate[5].joints.at(names[2]).y(), 1e-6);

  // The statistics are evaluate()'s, with pelvis as the reference (auto).
  EvalOptions options;
  options.relative_to = "pelvis";
  options.truth_name = "run/truth.jsonl";
  options.estimate_name = "run/poses.jsonl";
  const EvalReport expected = evaluate(s.truth, s.estimate, options);
  EXPECT_EQ(w.summary.relative_to, "pelvis");
  EXPECT_DOUBLE_EQ(d["evaluation"]["joint"]["mean"].get<double>(), expected.joint_error.mean);
  EXPECT_DOUBLE_EQ(d["evaluation"]["relative"]["p95"].get<double>(), expected.relative_joint_error->p95);
  EXPECT_DOUBLE_EQ(d["evaluation"]["angle"]["mode"].get<double>(), expected.angle_error_deg->mode);
  EXPECT_DOUBLE_EQ(d["evaluation"]["per_joint"]["left_knee"]["rms"].get<double>(),
                   expected.per_joint.at("left_knee").rms);

  // Per frame: evaluate()'s mean joint error; per point: the distance.
  const std::vector<float> per_frame = floats(d["evaluation"]["per_frame"]["joint"]);
  for (std::size_t f = 0; f < 8; ++f) EXPECT_NEAR(per_frame[f], expected.per_frame_joint_error[f], 1e-6);
  const std::vector<float> by_point = floats(d["evaluation"]["per_frame"]["joint_by_point"]);
  EXPECT_NEAR(by_point[4 * names.size() + 1],
              (s.truth[4].joints.at(names[1]) - s.estimate[4].joints.at(names[1])).norm(), 1e-6);

  // The histogram's tallest bin is centred on evaluate()'s mode.
  const json& h = d["evaluation"]["histograms"]["joint"];
  const auto counts = h["counts"].get<std::vector<std::size_t>>();
  const std::size_t tallest = std::max_element(counts.begin(), counts.end()) - counts.begin();
  EXPECT_NEAR(h["min"].get<double>() + (tallest + 0.5) * h["width"].get<double>(), 100 * expected.joint_error.mode,
              1e-9);
  std::size_t total = 0;
  for (const std::size_t c : counts) total += c;
  EXPECT_EQ(total, expected.joint_error.count);
}

TEST(Report, SummaryTableShowsTheStatisticsBesideThePapersNumbers) {
  const Sequence body = make_sequence("body", 5, 0.04);
  const Written b = write(body, true, false, "summary_body.html");
  const EvalReport& r = *b.summary.evaluation;
  char mean[32];
  std::snprintf(mean, sizeof mean, "<td>%.2f</td>", 100 * r.joint_error.mean);
  const std::size_t table = b.html.find("id=\"summary-five\"");
  ASSERT_NE(table, std::string::npos);
  EXPECT_NE(b.html.find(mean, table), std::string::npos) << mean;
  const std::size_t humaneva = b.html.find("id=\"summary-humaneva\"");
  ASSERT_NE(humaneva, std::string::npos);
  EXPECT_NE(b.html.find("<td>13.7</td>", humaneva), std::string::npos);  // table 1, S2 abs. mean
  EXPECT_NE(b.html.find("<td>17.7</td>", humaneva), std::string::npos);  // S4

  const Sequence hand = make_sequence("hand", 4, 0.005);
  const Written h = write(hand, true, false, "summary_hand.html");
  EXPECT_EQ(h.html.find("id=\"summary-humaneva\""), std::string::npos);  // the hand has no pelvis
  EXPECT_NE(h.html.find("<td>0.33</td>"), std::string::npos);
  EXPECT_NE(h.html.find("<td>8.51</td>"), std::string::npos);
  EXPECT_NE(h.html.find("<td>0.50</td>"), std::string::npos);
  EXPECT_EQ(h.data["paper"]["model"], "hand");
}

// A body clip as `kcgmm synth body` gives it: the truth holds only the 15
// HumanEva joints (no segments, no neck, another model name), the estimate
// every joint and site of the body model. The page gets the HumanEva table
// relative to the pelvis with table 1's rows, the relative mean computed here
// independently, no segment rows, and says why.
TEST(Report, BodyClipWithOnlyTheHumanEvaJointsInTheTruthGetsTheHumanEvaTable) {
  Sequence body = make_sequence("body", 6, 0.04);
  const std::vector<std::string> humaneva = {"pelvis",      "thorax",     "head",           "left_shoulder",
                                             "left_elbow",  "left_wrist", "right_shoulder", "right_elbow",
                                             "right_wrist", "left_hip",   "left_knee",      "left_ankle",
                                             "right_hip",   "right_knee", "right_ankle"};
  for (PoseRecord& t : body.truth) {
    PoseRecord only;
    only.frame = t.frame;
    only.model = "makehuman";
    for (const std::string& name : humaneva) only.joints[name] = t.joints.at(name);
    t = only;
  }
  const Written w = write(body, true, true, "body_humaneva.html");
  const EvalReport& r = *w.summary.evaluation;
  EXPECT_EQ(w.summary.relative_to, "pelvis");
  EXPECT_EQ(r.joint_error.count, humaneva.size() * body.truth.size());
  EXPECT_FALSE(r.center_error.has_value());
  EXPECT_FALSE(r.angle_error_deg.has_value());

  // Relative error: each joint's offset from the pelvis, estimate against truth.
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t f = 0; f < body.truth.size(); ++f) {
    const PoseRecord &t = body.truth[f], &e = body.estimate[f];
    for (const std::string& name : humaneva) {
      if (name == "pelvis") continue;
      sum += ((e.joints.at(name) - e.joints.at("pelvis")) - (t.joints.at(name) - t.joints.at("pelvis"))).norm();
      ++count;
    }
  }
  ASSERT_TRUE(r.relative_joint_error.has_value());
  EXPECT_EQ(r.relative_joint_error->count, count);
  EXPECT_NEAR(r.relative_joint_error->mean, sum / double(count), 1e-12);
  char cell[64];
  std::snprintf(cell, sizeof cell, "<tr class=\"this-run\"><th>This run (6 frames)</th><td>%.2f</td>",
                100 * sum / double(count));
  const std::size_t table = w.html.find("id=\"summary-humaneva\"");
  ASSERT_NE(table, std::string::npos);
  EXPECT_NE(w.html.find(cell, table), std::string::npos) << cell;
  EXPECT_NE(w.html.find("relative to pelvis", table), std::string::npos);
  EXPECT_NE(w.html.find("<td>13.7</td>", table), std::string::npos);  // table 1, S2 abs. mean
  EXPECT_NE(w.html.find("<td>17.7</td>", table), std::string::npos);  // S4

  EXPECT_EQ(w.html.find("<th>Segment centre (cm)</th>"), std::string::npos);
  EXPECT_NE(w.html.find("id=\"no-segment-error\""), std::string::npos);
  EXPECT_NE(w.html.find("<th>Joints on one side only (not compared)</th><td>lumbar, neck</td>"), std::string::npos);
  EXPECT_TRUE(w.data["truth"]["segments"].is_null());
  EXPECT_TRUE(w.data["evaluation"]["center"].is_null());
  EXPECT_TRUE(w.data["evaluation"]["histograms"]["center"].is_null());
  EXPECT_FALSE(w.data["evaluation"]["histograms"]["relative"].is_null());
  EXPECT_EQ(w.data["paper"]["model"], "body");
  EXPECT_EQ(w.summary.frames_with_voxels, body.truth.size());
}

TEST(Report, WithoutTruthThereIsNoEvaluation) {
  const Sequence s = make_sequence("body", 4, 0.04);
  const Written w = write(s, false, false, "no_truth.html");
  EXPECT_FALSE(w.data.contains("evaluation"));
  EXPECT_FALSE(w.summary.evaluation.has_value());
  EXPECT_TRUE(w.data["voxels"]["frames"].is_null());
  EXPECT_NE(w.html.find("id=\"summary-frames\""), std::string::npos);
  EXPECT_EQ(w.html.find("id=\"summary-five\""), std::string::npos);
}

TEST(Report, VoxelsAreTheSurfaceOfEachFrameInTheEncodingThePageDecodes) {
  const Sequence s = make_sequence("body", 4, 0.03);
  const Written w = write(s, false, true, "voxels.html");
  // Frames matched by the records' source file names.
  EXPECT_EQ(w.summary.frames_with_voxels, 4u);
  EXPECT_EQ(w.summary.records_without_frame, 0u);
  const std::string text = element_text(w.html, "kcgmm-voxels");
  std::vector<std::string> lines;
  std::stringstream in(text);
  std::string line;
  std::getline(in, line);  // the element's first, empty line
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);
  for (std::size_t f = 0; f < 4; ++f) {
    const json& meta = w.data["voxels"]["frames"][f];
    const std::vector<std::uint64_t> indices = report::decode_voxel_indices(lines[f]);
    EXPECT_EQ(indices.size(), meta["n"].get<std::size_t>());
    EXPECT_EQ(meta["total"].get<std::size_t>(), s.frames.frames[f].size());
    // Every decoded voxel is one of the frame's voxels.
    const report::VoxelFrame expected = report::reduce_voxels(s.frames.frames[f], ReportOptions{}.max_voxels_per_frame);
    EXPECT_EQ(indices, expected.indices);
    const std::uint64_t v = indices[indices.size() / 2];
    const auto dims = meta["dims"].get<std::vector<std::uint64_t>>();
    const auto origin = meta["origin"].get<std::vector<double>>();
    const double cell = meta["cell"].get<double>();
    const Vec3 p(origin[0] + cell * double(v / (dims[1] * dims[2])), origin[1] + cell * double((v / dims[2]) % dims[1]),
                 origin[2] + cell * double(v % dims[2]));
    double nearest = 1e9;
    const PointSet& points = s.frames.frames[f];
    for (std::size_t n = 0; n < points.size(); ++n)
      nearest = std::min(nearest, (p - Vec3(points.x[n], points.y[n], points.z[n])).norm());
    EXPECT_LT(nearest, 1e-5);
  }
  EXPECT_LT(w.summary.voxels_shown, w.summary.voxels_read);  // interiors dropped
}

TEST(Report, BadInputIsAnInputErrorNamingTheFile) {
  Sequence s = make_sequence("body", 3, 0.05);
  s.estimate[2].frame = s.estimate[1].frame;
  try {
    write(s, false, false, "bad.html");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "run/poses.jsonl");
    EXPECT_NE(e.reason().find("frame 11 appears more than once"), std::string::npos) << e.what();
  }
  s = make_sequence("body", 3, 0.05);
  s.estimate[1].segments.erase("left_shin");
  try {
    write(s, false, false, "bad.html");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("no segment \"left_shin\""), std::string::npos) << e.what();
  }
  ReportOptions options;
  options.up = "sideways";
  EXPECT_THROW(write(make_sequence("body", 2, 0.05), false, false, "bad.html", options), OptionError);
}

// Two cameras 3 m from the body (front: on −y looking along +y; side: on +x
// looking along −x), and silhouettes that are the truth's projected model: the
// noisy estimate covers them only in part.
std::vector<Camera> two_cameras() {
  Camera front;
  front.name = "front";
  front.width = 480;
  front.height = 600;
  front.K << 450, 0, 239.5, 0, 450, 299.5, 0, 0, 1;
  front.dist = {-0.05, 0.01, 0, 0, 0};
  front.R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  front.t = front.R * -Vec3(0, -3.0, 0);
  Camera side = front;
  side.name = "side";
  side.R << 0, 1, 0, 0, 0, -1, -1, 0, 0;
  side.t = side.R * -Vec3(3.0, 0, 0);
  return {front, side};
}

TEST(ReportCameras, CameraViewsHoldTheIouOfRenderAndTheirPicturesAndThePageShowsThem) {
  const Sequence s = make_sequence("body", 6, 0.04);  // frames 10–15
  const std::vector<Camera> cameras = two_cameras();
  const auto dir = std::filesystem::path(scratch_file("camera-silhouettes"));
  std::filesystem::remove_all(dir);
  for (const Camera& camera : cameras) {
    std::filesystem::create_directories(dir / camera.name);
    for (int k = 0; k < 16; ++k) {  // footage frame k; the records are frames 10–15
      const PoseRecord& truth = s.truth[std::max(0, k - 10)];
      char name[32];
      std::snprintf(name, sizeof name, "%06d.png", k);
      write_png((dir / camera.name / name).string(),
                project_model_mask(s.model, pose_from_record(s.model, truth), camera, 2.0));
    }
  }
  // What `kcgmm render --cameras --silhouettes` computes, every record.
  const OverlayReport rendered = render_camera_overlays(s.model, s.estimate, "run/poses.jsonl", cameras, {},
                                                        dir.string(), {}, {}, scratch_file("camera-render"));
  ASSERT_EQ(rendered.frames.size(), 12u);
  CameraViewOptions options;
  options.every = 2;
  const CameraViews views = camera_views(s.model, s.estimate, "run/poses.jsonl", cameras, {}, dir.string(), options);
  ASSERT_EQ(views.cameras, (std::vector<std::string>{"front", "side"}));
  ASSERT_EQ(views.frames, (std::vector<long>{10, 11, 12, 13, 14, 15}));
  EXPECT_EQ(views.picture_records, (std::vector<std::size_t>{0, 2, 4}));
  for (const OverlayFrame& f : rendered.frames) {
    const std::size_t c = f.camera == "front" ? 0 : 1, k = std::size_t(f.frame - 10);
    EXPECT_DOUBLE_EQ(views.iou[c][k], f.iou) << f.camera << " frame " << f.frame;
    EXPECT_GT(f.iou, 0.3);   // the estimate is on the body...
    EXPECT_LT(f.iou, 0.99);  // ...but not on the truth's silhouette exactly
  }
  for (std::size_t c = 0; c < 2; ++c) {
    ASSERT_EQ(views.pictures[c].size(), 3u);
    for (const auto& jpeg : views.pictures[c]) {
      ASSERT_GT(jpeg.size(), 1000u);
      EXPECT_EQ(jpeg[0], 0xFF);
      EXPECT_EQ(jpeg[1], 0xD8);  // JPEG start of image
    }
    EXPECT_EQ(views.width[c], 288);  // 480×600 scaled to the 360-pixel height
  }
  EXPECT_EQ(views.height, 360);

  ReportInputs inputs;
  inputs.model = &s.model;
  inputs.estimate = s.estimate;
  inputs.poses_name = "run/poses.jsonl";
  inputs.camera_views = &views;
  const std::string path = scratch_file("cameras.html");
  const ReportSummary summary = write_report(inputs, {}, path);
  const std::string html = read_text(path);
  const json data = json::parse(element_text(html, "kcgmm-data"));
  ASSERT_TRUE(data.contains("cameras"));
  const json& cams = data["cameras"];
  EXPECT_EQ(cams["names"], json({"front", "side"}));
  EXPECT_EQ(cams["pictures"]["records"], json({0, 2, 4}));
  for (const OverlayFrame& f : rendered.frames) {
    const std::size_t c = f.camera == "front" ? 0 : 1, k = std::size_t(f.frame - 10);
    EXPECT_DOUBLE_EQ(cams["iou"][c][k].get<double>(), f.iou);
  }
  std::size_t bytes = 0;
  for (std::size_t c = 0; c < 2; ++c)
    for (std::size_t k = 0; k < 3; ++k) {
      const std::string text = cams["pictures"]["data"][c][k].get<std::string>();
      EXPECT_EQ(report::base64_decode(text), views.pictures[c][k]);
      bytes += text.size();
    }
  EXPECT_EQ(summary.camera_bytes, bytes);
  // The summary table, readable without JavaScript: render's own mean per camera.
  ASSERT_NE(html.find("id=\"summary-cameras\""), std::string::npos);
  for (std::size_t c = 0; c < 2; ++c) {
    char cell[64];
    std::snprintf(cell, sizeof cell, "<th>%s</th><td>%.3f</td>", rendered.cameras[c].c_str(), rendered.mean_iou[c]);
    EXPECT_NE(html.find(cell), std::string::npos) << cell;
  }

  // A record beyond the footage names the poses file.
  std::vector<PoseRecord> late = s.estimate;
  late.back().frame = 16;
  EXPECT_THROW(camera_views(s.model, late, "run/poses.jsonl", cameras, {}, dir.string(), options), InputError);
}

TEST(ReportModel, RecordsNameTheirModelOrTheOverrideWins) {
  std::vector<PoseRecord> records(2);
  records[0].model = records[1].model = "hand";
  EXPECT_EQ(model_for_poses(records, "", "p.jsonl").name, "hand");
  EXPECT_EQ(model_for_poses(records, "body", "p.jsonl").name, "body");
  records[1].model = "body";
  EXPECT_THROW(model_for_poses(records, "", "p.jsonl"), InputError);
  records[0].model = records[1].model = "";
  EXPECT_THROW(model_for_poses(records, "", "p.jsonl"), InputError);
}

TEST(ReportFrames, RecordsMatchFramesBySourceNameThenByPosition) {
  MemoryFrames frames;
  frames.names = {"d/a.binvox", "d/b.binvox", "d/c.binvox"};
  frames.frames.resize(3);
  std::vector<PoseRecord> records(4);
  records[0].source = "/elsewhere/c.binvox";
  records[0].frame = 0;
  records[1].frame = 1;  // no source: by position
  records[2].source = "x/none.binvox";
  records[2].frame = 2;  // unknown source: by position
  records[3].frame = 9;  // out of range
  EXPECT_EQ(match_frame_files(records, frames), (std::vector<long>{2, 1, 2, -1}));
}

// ---------------------------------------------------------------------------
// Encodings

TEST(ReportEncoding, Base64MatchesKnownVectorsAndRoundTrips) {
  const auto enc = [](const std::string& s) {
    return report::base64(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  };
  EXPECT_EQ(enc(""), "");
  EXPECT_EQ(enc("M"), "TQ==");
  EXPECT_EQ(enc("Ma"), "TWE=");
  EXPECT_EQ(enc("Man"), "TWFu");
  EXPECT_EQ(enc("any carnal pleasure."), "YW55IGNhcm5hbCBwbGVhc3VyZS4=");
  std::vector<std::uint8_t> bytes(1000);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = std::uint8_t(i * 37 + 11);
  EXPECT_EQ(report::base64_decode(report::base64(bytes)), bytes);
  EXPECT_THROW(report::base64_decode("abc"), Error);
}

TEST(ReportEncoding, VoxelIndicesRoundTripThroughVarintsAndZlib) {
  std::vector<std::uint64_t> indices = {0, 1, 2, 200, 201, 70000, (std::uint64_t(1) << 50) + 3};
  EXPECT_EQ(report::decode_voxel_indices(report::encode_voxel_indices(indices)), indices);
  std::vector<std::uint8_t> bytes;
  report::append_varint(bytes, 300);
  EXPECT_EQ(bytes, (std::vector<std::uint8_t>{0xac, 0x02}));  // LEB128 of 300
}

PointSet solid_cube(int n, double voxel) {
  PointSet p;
  p.voxel_size = voxel;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) p.push_back(float(1 + i * voxel), float(2 + j * voxel), float(3 + k * voxel));
  return p;
}

TEST(ReportEncoding, InteriorVoxelsAreDroppedAndTheGridCoarsensToTheCap) {
  const PointSet cube = solid_cube(10, 0.01);
  const report::VoxelFrame all = report::reduce_voxels(cube, 0);
  EXPECT_EQ(all.indices.size(), 1000u - 512u);  // 10³ less the 8³ interior
  EXPECT_EQ(all.coarsening, 0);
  EXPECT_NEAR(all.cell, 0.01, 1e-12);
  EXPECT_NEAR(all.origin.x(), 1.0, 1e-6);
  EXPECT_EQ(all.dims, (std::array<std::uint32_t, 3>{10, 10, 10}));
  // Cap 100: one doubling gives 5³ cells, 125 − 27 = 98 on the surface.
  const report::VoxelFrame coarse = report::reduce_voxels(cube, 100);
  EXPECT_EQ(coarse.coarsening, 1);
  EXPECT_EQ(coarse.indices.size(), 98u);
  EXPECT_NEAR(coarse.cell, 0.02, 1e-12);
  EXPECT_NEAR(coarse.origin.x(), 1.005, 1e-6);  // centre of the first 2×2×2 block
  EXPECT_EQ(coarse.input_points, 1000u);
  EXPECT_TRUE(report::reduce_voxels(PointSet{}, 10).indices.empty());
}

TEST(ReportData, ModeHistogramsTallestBinIsEvaluatesMode) {
  std::mt19937 rng(3);
  std::gamma_distribution<double> g(2.0, 0.01);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> x(200 + 300 * trial);
    for (double& v : x) v = g(rng);
    const report::Histogram h = report::mode_histogram(x);
    const std::size_t k = std::max_element(h.counts.begin(), h.counts.end()) - h.counts.begin();
    EXPECT_NEAR(h.min + (double(k) + 0.5) * h.width, histogram_mode(x), 1e-12);
    EXPECT_GE(h.counts.size(), 10u);
    EXPECT_LE(h.counts.size(), 200u);
  }
}

TEST(ReportData, SkeletonJoinsEachSegmentsJointsThroughItsParentJoint) {
  const Model model = resolve_model("body");
  const auto names = report::point_names(model);
  const auto edges = report::skeleton_edges(model);
  const auto index = [&](const std::string& n) {
    return int(std::find(names.begin(), names.end(), n) - names.begin());
  };
  const auto has = [&](int a, int b) {
    return std::find(edges.begin(), edges.end(), std::make_pair(a, b)) != edges.end();
  };
  EXPECT_TRUE(has(index("left_hip"), index("left_knee")));
  EXPECT_TRUE(has(index("left_knee"), index("left_ankle")));
  const int torso_centre = int(names.size()) + model.segment_index("torso");
  EXPECT_TRUE(has(torso_centre, index("left_hip")));
  EXPECT_TRUE(has(torso_centre, index("pelvis")));
  // A tree: one edge less than the nodes it touches... every point has exactly one edge into it.
  for (std::size_t p = 0; p < names.size(); ++p) {
    int into = 0;
    for (const auto& e : edges) into += e.second == int(p);
    EXPECT_EQ(into, 1) << names[p];
  }
}

}  // namespace
}  // namespace kcgmm
