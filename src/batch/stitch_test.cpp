// Stitching overlapping chunks: every frame once, in order, from one chunk; a
// chunk whose limbs are on the other sides is relabelled; the seam is the
// overlap frame where the chunks agree best.
#include "batch/stitch.hpp"

#include "io/test_scratch.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

namespace kcgmm::batch {
namespace {

using Json = nlohmann::json;

// A walker's joints at frame f (moving along x), `noise` added to every joint
// and, with `swap`, the left and right joints exchanged (a fit facing the other way).
Json record(long f, double noise = 0, bool swap = false) {
  Json joints;
  const double x = 0.05 * f;
  joints["pelvis"] = {x, 0.0, 0.9 + noise};
  joints[swap ? "right_knee" : "left_knee"] = {x + noise, 0.1, 0.5};
  joints[swap ? "left_knee" : "right_knee"] = {x, -0.1 + noise, 0.5};
  joints[swap ? "right_wrist" : "left_wrist"] = {x, 0.25, 0.8 - noise};
  joints[swap ? "left_wrist" : "right_wrist"] = {x, -0.25, 0.8};
  Json segments;
  segments[swap ? "right_thigh" : "left_thigh"] = {{"center", {x, 0.1, 0.7}}};
  segments[swap ? "left_thigh" : "right_thigh"] = {{"center", {x, -0.1, 0.7}}};
  return {{"schema", "kcgmm.pose/1"}, {"frame", f}, {"joints", joints}, {"segments", segments}};
}

std::string lines(long first, long end, const std::function<Json(long)>& make) {
  std::string text;
  for (long f = first; f < end; ++f) text += make(f).dump() + "\n";
  return text;
}

std::vector<Json> read(const std::string& path) {
  std::vector<Json> out;
  std::istringstream in(test::slurp(path));
  for (std::string line; std::getline(in, line);) out.push_back(Json::parse(line));
  return out;
}

TEST(Stitch, every_frame_once_in_order_with_the_seam_where_the_chunks_agree) {
  test::ScratchDir dir("kcgmm_stitch_test");
  // Chunk 0: frames 0-19; chunk 1: 14-33, off by 3 cm except at frame 17; chunk 2: 28-39.
  const std::string a = dir.write("a.jsonl", lines(0, 20, [](long f) { return record(f); }));
  const std::string b = dir.write("b.jsonl", lines(14, 34, [](long f) { return record(f, f == 17 ? 0.0 : 0.03); }));
  const std::string c = dir.write("c.jsonl", lines(28, 40, [](long f) { return record(f, 0.001); }));
  const std::string out = (dir.path() / "out.jsonl").string();
  const StitchReport report = stitch_chunks({{a, 0, 20}, {b, 14, 34}, {c, 28, 40}}, out);
  const std::vector<Json> stitched = read(out);
  ASSERT_EQ(stitched.size(), 40u);
  EXPECT_EQ(report.frames, 40u);
  for (std::size_t f = 0; f < stitched.size(); ++f) EXPECT_EQ(stitched[f]["frame"].get<long>(), long(f));
  ASSERT_EQ(report.seams.size(), 2u);
  EXPECT_EQ(report.seams[0].overlap, 6u);
  EXPECT_EQ(report.seams[0].seam, 17u);  // the frame where chunk 1 agrees with chunk 0
  EXPECT_NEAR(report.seams[0].seam_distance, 0, 1e-12);
  EXPECT_FALSE(report.seams[0].relabelled);
  EXPECT_EQ(report.relabelled, 0u);
  // Frames before the seam are chunk 0's (no noise), from it on chunk 1's.
  EXPECT_DOUBLE_EQ(stitched[16]["joints"]["pelvis"][2].get<double>(), 0.9);
  EXPECT_DOUBLE_EQ(stitched[18]["joints"]["pelvis"][2].get<double>(), 0.93);
  // The records a chunk wrote are copied byte for byte.
  EXPECT_EQ(test::slurp(out).substr(0, record(0).dump().size()), record(0).dump());
}

TEST(Stitch, a_chunk_with_left_and_right_exchanged_is_relabelled) {
  test::ScratchDir dir("kcgmm_stitch_swap_test");
  const std::string a = dir.write("a.jsonl", lines(0, 12, [](long f) { return record(f); }));
  const std::string b = dir.write("b.jsonl", lines(8, 20, [](long f) { return record(f, 0.01, /*swap=*/true); }));
  const std::string out = (dir.path() / "out.jsonl").string();
  const StitchReport report = stitch_chunks({{a, 0, 12}, {b, 8, 20}}, out);
  ASSERT_EQ(report.seams.size(), 1u);
  EXPECT_TRUE(report.seams[0].relabelled);
  EXPECT_GT(report.seams[0].same, 0.15);
  EXPECT_LT(report.seams[0].swapped, 0.02);
  const std::vector<Json> stitched = read(out);
  ASSERT_EQ(stitched.size(), 20u);
  for (std::size_t f = 0; f < 20; ++f) {
    EXPECT_EQ(stitched[f]["frame"].get<long>(), long(f));
    // Relabelled: the left knee is on the left (+y) again, the thigh segment too.
    EXPECT_GT(stitched[f]["joints"]["left_knee"][1].get<double>(), 0) << f;
    EXPECT_GT(stitched[f]["segments"]["left_thigh"]["center"][1].get<double>(), 0) << f;
  }
  EXPECT_NE(describe(report).find("relabelled left<->right"), std::string::npos) << describe(report);
}

TEST(Stitch, a_chunk_missing_a_frame_is_an_error_naming_its_file) {
  test::ScratchDir dir("kcgmm_stitch_bad_test");
  const std::string a = dir.write("a.jsonl", lines(0, 10, [](long f) { return record(f); }));
  const std::string b = dir.write("b.jsonl", lines(6, 15, [](long f) { return record(f == 9 ? 10 : f); }));
  const std::string out = (dir.path() / "out.jsonl").string();
  try {
    stitch_chunks({{a, 0, 10}, {b, 6, 15}}, out);
    FAIL() << "accepted a chunk with a frame missing";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), b);
    EXPECT_NE(std::string(e.what()).find("frame 10 where frame 9 was expected"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out));  // nothing half-written
}

TEST(Stitch, swap_side) {
  EXPECT_EQ(swap_side("left_knee"), "right_knee");
  EXPECT_EQ(swap_side("right_upper_arm"), "left_upper_arm");
  EXPECT_EQ(swap_side("pelvis"), "pelvis");
}

}  // namespace
}  // namespace kcgmm::batch
