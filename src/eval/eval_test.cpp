// Tests of the evaluation: statistics against hand-computed values, errors of
// known poses, frame matching, and the JSON and table output.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/rotation.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <set>

namespace kcgmm {
namespace {

constexpr double kDeg = M_PI / 180.0;

PoseRecord joints_record(long frame, std::map<std::string, Vec3> joints) {
  PoseRecord r;
  r.frame = frame;
  r.joints = std::move(joints);
  return r;
}

// ---------------------------------------------------------------------------
// Statistics

TEST(Statistics, summarize_matches_hand_computed_values) {
  const Statistics s = summarize({5, 1, 4, 2, 3});
  EXPECT_EQ(s.count, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(55.0 / 5.0));  // (1+4+9+16+25)/5
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.p95, 4.8);  // h = 4 · 0.95 = 3.8 → 4 + 0.8 (5 − 4)
  EXPECT_DOUBLE_EQ(s.max, 5.0);
}

TEST(Statistics, percentile_interpolates_linearly_like_numpy_default) {
  // numpy.percentile([10, 0, 20, 30], q) = 7.5, 15, 28.5, 0, 30 for q = 25, 50, 95, 0, 100.
  const std::vector<double> x{10, 0, 20, 30};
  EXPECT_DOUBLE_EQ(percentile(x, 25), 7.5);
  EXPECT_DOUBLE_EQ(percentile(x, 50), 15.0);
  EXPECT_DOUBLE_EQ(percentile(x, 95), 28.5);
  EXPECT_DOUBLE_EQ(percentile(x, 0), 0.0);
  EXPECT_DOUBLE_EQ(percentile(x, 100), 30.0);
  EXPECT_DOUBLE_EQ(percentile({7}, 95), 7.0);
}

TEST(Statistics, median_of_even_count_is_mean_of_middle_pair) { EXPECT_DOUBLE_EQ(summarize({4, 1, 3, 2}).median, 2.5); }

TEST(Statistics, mean_is_mean_absolute_value) {
  const Statistics s = summarize({-3, 4});
  EXPECT_DOUBLE_EQ(s.mean, 3.5);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(12.5));
}

TEST(Statistics, empty_sample_has_zero_count) {
  const Statistics s = summarize({});
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.mean, 0.0);
  EXPECT_THROW(percentile({}, 50), Error);
  EXPECT_THROW(histogram_mode({}), Error);
}

TEST(Statistics, non_finite_value_throws) {
  EXPECT_THROW(summarize({1.0, std::nan("")}), Error);
  EXPECT_THROW(percentile({1.0, INFINITY}, 50), Error);
  EXPECT_THROW(percentile({1.0}, 101), Error);
}

TEST(Statistics, mode_of_constant_sample_is_the_value) { EXPECT_DOUBLE_EQ(histogram_mode({0.25, 0.25, 0.25}), 0.25); }

TEST(Statistics, mode_with_zero_iqr_uses_narrowest_bin) {
  // IQR = 0, so the width is clamped up to range/200 = 0.05; 3.31 falls in bin
  // ⌊3.31 / 0.05⌋ = 66, centre 66.5 · 0.05 = 3.325.
  std::vector<double> x{0.0, 10.0};
  for (int i = 0; i < 7; ++i) x.push_back(3.31);
  EXPECT_NEAR(histogram_mode(x), 3.325, 1e-12);
}

TEST(Statistics, mode_with_wide_iqr_uses_widest_bin_and_ties_go_low) {
  // 0..7: IQR = 5.25 − 1.75 = 3.5, FD width 2 · 3.5 / 8^(1/3) = 3.5 > range/10 = 0.7;
  // every value in its own bin, so the tie goes to bin 0, centre 0.35.
  EXPECT_NEAR(histogram_mode({7, 6, 5, 4, 3, 2, 1, 0}), 0.35, 1e-12);
}

TEST(Statistics, mode_finds_peak_of_skewed_distribution) {
  // Laplace(μ = 0.03, b = 0.004) quantiles plus a uniform tail of "lost" frames
  // up to 0.5: the mode stays at the peak while mean and p95 move right.
  std::vector<double> x;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const double u = (k + 0.5) / n - 0.5;
    x.push_back(0.03 - 0.004 * (u < 0 ? -1 : 1) * std::log(1 - 2 * std::abs(u)));
  }
  for (int k = 0; k < 300; ++k) x.push_back(0.03 + 0.47 * (k + 0.5) / 300);
  const Statistics s = summarize(x);
  EXPECT_NEAR(s.mode, 0.03, 0.003);
  EXPECT_GT(s.mean, 0.05);
  EXPECT_GT(s.p95, 0.2);
}

// ---------------------------------------------------------------------------
// evaluate

TEST(Evaluate, joint_error_is_euclidean_distance) {
  std::vector<PoseRecord> truth{joints_record(0, {{"a", {0, 0, 0}}, {"b", {1, 1, 1}}})};
  std::vector<PoseRecord> est{joints_record(0, {{"a", {0.03, 0.04, 0}}, {"b", {1, 1, 1.1}}})};
  const EvalReport r = evaluate(truth, est);
  EXPECT_EQ(r.joint_error.count, 2u);
  EXPECT_NEAR(r.per_joint.at("a").mean, 0.05, 1e-12);
  EXPECT_NEAR(r.per_joint.at("b").mean, 0.1, 1e-12);
  EXPECT_NEAR(r.joint_error.mean, 0.075, 1e-12);
  EXPECT_NEAR(r.joint_error.max, 0.1, 1e-12);
  ASSERT_EQ(r.per_frame_joint_error.size(), 1u);
  EXPECT_NEAR(r.per_frame_joint_error[0], 0.075, 1e-12);
}

TEST(Evaluate, angle_error_of_30_degrees_about_z_is_30) {
  PoseRecord t = joints_record(0, {{"j", {0, 0, 0}}});
  PoseRecord e = t;
  const Mat3 base = so3::axis_angle(Vec3(1, 2, 3), 0.7);
  t.segments["palm"] = SegmentRecord{Vec3(0, 0, 0), Mat3::Identity()};
  e.segments["palm"] = SegmentRecord{Vec3(0, 0, 0.02), so3::axis_angle(Vec3::UnitZ(), 30 * kDeg)};
  t.segments["finger"] = SegmentRecord{Vec3(1, 0, 0), base};
  e.segments["finger"] = SegmentRecord{Vec3(1, 0, 0), base * so3::axis_angle(Vec3::UnitX(), 170 * kDeg)};
  const EvalReport r = evaluate({t}, {e});
  ASSERT_TRUE(r.angle_error_deg.has_value());
  EXPECT_NEAR(r.per_segment.at("palm").angle_error_deg.mean, 30.0, 1e-9);
  EXPECT_NEAR(r.per_segment.at("finger").angle_error_deg.mean, 170.0, 1e-9);
  EXPECT_NEAR(r.per_segment.at("palm").center_error.mean, 0.02, 1e-12);
  EXPECT_NEAR(r.per_segment.at("finger").center_error.mean, 0.0, 1e-12);
  EXPECT_NEAR(r.angle_error_deg->max, 170.0, 1e-9);
  EXPECT_NEAR(r.center_error->mean, 0.01, 1e-12);
  EXPECT_EQ(r.center_error->count, 2u);
}

TEST(Evaluate, relative_error_subtracts_the_reference_joint) {
  // The estimate is the truth moved by 0.1 m, with the hand 0.05 m further off:
  // absolute errors 0.1 (pelvis), hypot(0.1, 0.05) (hand); relative 0.05 (hand),
  // the pelvis itself left out.
  std::vector<PoseRecord> truth, est;
  for (long f = 0; f < 3; ++f) {
    const Vec3 pelvis(f, 0, 1), hand(f + 0.5, 0, 1.2);
    const Vec3 shift(0.1, 0, 0);
    truth.push_back(joints_record(f, {{"pelvis", pelvis}, {"hand", hand}}));
    est.push_back(joints_record(f, {{"pelvis", pelvis + shift}, {"hand", hand + shift + Vec3(0, 0.05, 0)}}));
  }
  EvalOptions options;
  options.relative_to = "pelvis";
  const EvalReport r = evaluate(truth, est, options);
  ASSERT_TRUE(r.relative_joint_error.has_value());
  EXPECT_EQ(r.relative_joint_error->count, 3u);
  EXPECT_NEAR(r.relative_joint_error->mean, 0.05, 1e-12);
  EXPECT_NEAR(r.relative_joint_error->max, 0.05, 1e-12);
  EXPECT_NEAR(r.per_joint.at("pelvis").mean, 0.1, 1e-12);
  EXPECT_NEAR(r.per_joint.at("hand").mean, std::hypot(0.1, 0.05), 1e-12);
  EXPECT_EQ(r.joint_error.count, 6u);
  EXPECT_FALSE(evaluate(truth, est).relative_joint_error.has_value());
}

// "auto" (kcgmm eval's, pipeline's and report's default): pelvis when every
// record of both sides has it, else no relative error.
TEST(Evaluate, relative_to_auto_is_the_pelvis_when_every_record_has_one) {
  std::vector<PoseRecord> truth, est;
  for (long f = 0; f < 3; ++f) {
    truth.push_back(joints_record(f, {{"pelvis", Vec3(f, 0, 1)}, {"hand", Vec3(f + 0.5, 0, 1.2)}}));
    est.push_back(joints_record(f, {{"pelvis", Vec3(f + 0.1, 0, 1)}, {"hand", Vec3(f + 0.6, 0.05, 1.2)}}));
  }
  EvalOptions options;
  options.relative_to = "auto";
  const EvalReport r = evaluate(truth, est, options);
  EXPECT_EQ(r.relative_to, "pelvis");
  ASSERT_TRUE(r.relative_joint_error.has_value());
  EXPECT_NEAR(r.relative_joint_error->mean, 0.05, 1e-12);
  est[1].joints.erase("pelvis");  // one record without: none, and no error about the missing joint
  const EvalReport none = evaluate(truth, est, options);
  EXPECT_EQ(none.relative_to, "");
  EXPECT_FALSE(none.relative_joint_error.has_value());
  EXPECT_EQ(auto_reference_joint(truth, truth), "pelvis");
  EXPECT_EQ(auto_reference_joint(truth, est), "");
}

TEST(Evaluate, reference_joint_missing_from_a_frame_throws) {
  std::vector<PoseRecord> truth{joints_record(0, {{"pelvis", {0, 0, 0}}, {"a", {1, 0, 0}}}),
                                joints_record(1, {{"a", {1, 0, 0}}})};
  std::vector<PoseRecord> est = truth;
  EvalOptions options;
  options.relative_to = "pelvis";
  options.truth_name = "t.jsonl";
  try {
    evaluate(truth, est, options);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "t.jsonl");
    EXPECT_NE(e.reason().find("frame 1"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("pelvis"), std::string::npos) << e.what();
  }
}

TEST(Evaluate, lost_frames_are_those_above_threshold) {
  const std::vector<double> errors{0.05, 0.2, 0.1, 0.16, 0.15};
  std::vector<PoseRecord> truth, est;
  for (std::size_t f = 0; f < errors.size(); ++f) {
    truth.push_back(joints_record(static_cast<long>(f) + 10, {{"a", {0, 0, 0}}, {"b", {0, 1, 0}}}));
    est.push_back(joints_record(static_cast<long>(f) + 10, {{"a", {errors[f], 0, 0}}, {"b", {0, 1, errors[f]}}}));
  }
  EvalReport r = evaluate(truth, est);  // threshold 0.15, strictly above
  EXPECT_EQ(r.lost_frames, (std::vector<long>{11, 13}));
  ASSERT_EQ(r.per_frame_joint_error.size(), errors.size());
  for (std::size_t f = 0; f < errors.size(); ++f) EXPECT_NEAR(r.per_frame_joint_error[f], errors[f], 1e-12);
  EvalOptions options;
  options.lost_threshold = 0.08;
  r = evaluate(truth, est, options);
  EXPECT_EQ(r.lost_frames, (std::vector<long>{11, 12, 13, 14}));
}

TEST(Evaluate, tracker_lost_flags_are_scored_against_truth_lost) {
  // Errors per frame and the tracker's flags: frames 11 and 13 are truth-lost.
  const std::vector<double> errors{0.05, 0.2, 0.1, 0.16, 0.15, 0.02};
  const std::vector<int> flags{0, 1, 1, 0, 0, -1};  // -1: no quality block
  std::vector<PoseRecord> truth, est;
  for (std::size_t f = 0; f < errors.size(); ++f) {
    truth.push_back(joints_record(static_cast<long>(f) + 10, {{"a", {0, 0, 0}}}));
    est.push_back(joints_record(static_cast<long>(f) + 10, {{"a", {errors[f], 0, 0}}}));
    if (flags[f] >= 0) {
      est.back().quality = QualityRecord{};
      est.back().quality->lost = flags[f] == 1;
    }
  }
  const EvalReport r = evaluate(truth, est);
  ASSERT_TRUE(r.lost_flags.has_value());
  const auto& g = *r.lost_flags;
  EXPECT_EQ(g.frames, 5u);
  EXPECT_EQ(g.true_positive, 1u);   // 11
  EXPECT_EQ(g.false_positive, 1u);  // 12
  EXPECT_EQ(g.false_negative, 1u);  // 13
  EXPECT_EQ(g.true_negative, 2u);   // 10, 14
  EXPECT_EQ(g.flagged, (std::vector<long>{11, 12}));
  EXPECT_DOUBLE_EQ(*g.precision(), 0.5);
  EXPECT_DOUBLE_EQ(*g.recall(), 0.5);
  EXPECT_NE(format_table(r).find("precision 0.500, recall 0.500"), std::string::npos) << format_table(r);
  const auto j = nlohmann::json::parse(to_json(r));
  EXPECT_EQ(j.at("lost_flags").at("false_negative").get<int>(), 1);
  // Without quality blocks there is nothing to score.
  for (auto& e : est) e.quality.reset();
  EXPECT_FALSE(evaluate(truth, est).lost_flags.has_value());
}

TEST(Evaluate, frames_are_matched_by_number_not_position) {
  // Error of frame f is f / 100 on both sides' matching records; the estimate
  // is in another order and has a frame the truth lacks.
  std::vector<PoseRecord> truth, est;
  for (long f : {0, 1, 2, 3}) truth.push_back(joints_record(f, {{"a", {0, 0, 0}}}));
  for (long f : {3, 0, 7, 2}) est.push_back(joints_record(f, {{"a", {f / 100.0, 0, 0}}}));
  const EvalReport r = evaluate(truth, est);
  EXPECT_EQ(r.frames.evaluated, (std::vector<long>{0, 2, 3}));
  EXPECT_EQ(r.frames.truth_only, (std::vector<long>{1}));
  EXPECT_EQ(r.frames.estimate_only, (std::vector<long>{7}));
  EXPECT_EQ(r.frames.common, 3u);
  EXPECT_EQ(r.frames.truth, 4u);
  EXPECT_EQ(r.frames.estimate, 4u);
  ASSERT_EQ(r.per_frame_joint_error.size(), 3u);
  EXPECT_NEAR(r.per_frame_joint_error[0], 0.00, 1e-12);
  EXPECT_NEAR(r.per_frame_joint_error[1], 0.02, 1e-12);
  EXPECT_NEAR(r.per_frame_joint_error[2], 0.03, 1e-12);
}

TEST(Evaluate, skip_and_range_select_frames) {
  std::vector<PoseRecord> truth, est;
  for (long f = 0; f < 10; ++f) {
    truth.push_back(joints_record(f, {{"a", {0, 0, 0}}}));
    est.push_back(joints_record(f, {{"a", {f / 100.0, 0, 0}}}));
  }
  EvalOptions options;
  options.first_frame = 2;
  options.last_frame = 7;
  options.skip = 2;
  const EvalReport r = evaluate(truth, est, options);
  EXPECT_EQ(r.frames.evaluated, (std::vector<long>{4, 5, 6, 7}));
  EXPECT_EQ(r.frames.skipped, 2u);
  EXPECT_EQ(r.frames.outside_range, 8u);  // 0, 1, 8, 9 on each side
  EXPECT_TRUE(r.frames.truth_only.empty());
  EXPECT_NEAR(r.joint_error.mean, 0.055, 1e-12);
  options.skip = 6;
  EXPECT_THROW(evaluate(truth, est, options), InputError);
}

TEST(Evaluate, joints_on_one_side_only_are_reported_not_compared) {
  std::vector<PoseRecord> truth{joints_record(0, {{"a", {0, 0, 0}}, {"neck", {0, 0, 1}}})};
  std::vector<PoseRecord> est{joints_record(0, {{"a", {0, 0, 0.01}}, {"tip", {5, 5, 5}}})};
  const EvalReport r = evaluate(truth, est);
  EXPECT_EQ(r.per_joint.size(), 1u);
  EXPECT_NEAR(r.joint_error.max, 0.01, 1e-12);
  EXPECT_EQ(r.truth_only_joints, (std::vector<std::string>{"neck"}));
  EXPECT_EQ(r.estimate_only_joints, (std::vector<std::string>{"tip"}));
}

TEST(Evaluate, frame_without_common_joint_is_listed_not_evaluated) {
  std::vector<PoseRecord> truth{joints_record(0, {{"a", {0, 0, 0}}}), joints_record(1, {})};
  std::vector<PoseRecord> est{joints_record(0, {{"a", {0, 0, 0.02}}}), joints_record(1, {{"a", {0, 0, 0}}})};
  const EvalReport r = evaluate(truth, est);
  EXPECT_EQ(r.frames.no_common_joints, (std::vector<long>{1}));
  EXPECT_EQ(r.frames.evaluated, (std::vector<long>{0}));
}

TEST(Evaluate, no_common_joint_throws_naming_the_joints) {
  std::vector<PoseRecord> truth{joints_record(0, {{"pelvis", {0, 0, 0}}})};
  std::vector<PoseRecord> est{joints_record(0, {{"Hips", {0, 0, 0}}})};
  try {
    evaluate(truth, est);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no joint in common"), std::string::npos) << what;
    EXPECT_NE(what.find("pelvis"), std::string::npos) << what;
    EXPECT_NE(what.find("Hips"), std::string::npos) << what;
  }
}

TEST(Evaluate, no_common_frame_throws) {
  std::vector<PoseRecord> truth{joints_record(0, {{"a", {0, 0, 0}}})};
  std::vector<PoseRecord> est{joints_record(5, {{"a", {0, 0, 0}}})};
  try {
    evaluate(truth, est);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no frame in common"), std::string::npos) << e.what();
  }
  EXPECT_THROW(evaluate(truth, {}), InputError);
}

TEST(Evaluate, bad_input_throws_input_error) {
  const PoseRecord good = joints_record(0, {{"a", {0, 0, 0}}});
  // The same frame twice on one side.
  EXPECT_THROW(evaluate({good, good}, {good}), InputError);
  // A non-finite joint.
  EXPECT_THROW(evaluate({good}, {joints_record(0, {{"a", {0, std::nan(""), 0}}})}), InputError);
  // A segment rotation that is not a rotation.
  PoseRecord t = good, e = good;
  t.segments["s"] = SegmentRecord{};
  e.segments["s"] = SegmentRecord{Vec3::Zero(), 2.0 * Mat3::Identity()};
  EXPECT_THROW(evaluate({t}, {e}), InputError);
}

TEST(Evaluate, invalid_options_throw_option_error) {
  const PoseRecord good = joints_record(0, {{"a", {0, 0, 0}}});
  EvalOptions options;
  options.lost_threshold = -1;
  EXPECT_THROW(evaluate({good}, {good}, options), OptionError);
  options = {};
  options.skip = -1;
  EXPECT_THROW(evaluate({good}, {good}, options), OptionError);
  options = {};
  options.first_frame = 5;
  options.last_frame = 4;
  EXPECT_THROW(evaluate({good}, {good}, options), OptionError);
}

TEST(Evaluate, truth_without_segments_gives_no_segment_statistics) {
  PoseRecord t = joints_record(0, {{"a", {0, 0, 0}}});
  PoseRecord e = joints_record(0, {{"a", {0, 0, 0.01}}});
  e.segments["torso"] = SegmentRecord{};
  const EvalReport r = evaluate({t}, {e});
  EXPECT_FALSE(r.center_error.has_value());
  EXPECT_FALSE(r.angle_error_deg.has_value());
  EXPECT_TRUE(r.per_segment.empty());
  const nlohmann::json j = nlohmann::json::parse(to_json(r));
  EXPECT_TRUE(j.at("center_error").is_null());
  EXPECT_TRUE(j.at("angle_error_deg").is_null());
  EXPECT_TRUE(j.at("per_segment").empty());
  EXPECT_EQ(format_table(r).find("centre error (cm)"), std::string::npos);
}

TEST(Evaluate, capture_sample_truth_against_shifted_copy_read_from_disk) {
  // Real truth file (15 body joints, frames 0–39, made outside the project).
  // Estimate: frame 5 dropped, frames ≥ 10 moved by (3, 4, 0) cm → 5 cm per joint.
  const std::vector<PoseRecord> truth = read_poses("data/capture-sample/truth.jsonl");
  ASSERT_EQ(truth.size(), 40u);
  std::vector<PoseRecord> est;
  for (PoseRecord r : truth) {
    if (r.frame == 5) continue;
    if (r.frame >= 10)
      for (auto& [name, p] : r.joints) p += Vec3(0.03, 0.04, 0);
    est.push_back(r);
  }
  EvalOptions options;
  options.relative_to = "pelvis";
  options.lost_threshold = 0.04;
  const EvalReport r = evaluate(truth, est, options);
  EXPECT_EQ(r.frames.truth_only, (std::vector<long>{5}));
  EXPECT_EQ(r.frames.evaluated.size(), 39u);
  EXPECT_EQ(r.per_joint.size(), 15u);
  EXPECT_EQ(r.joint_error.count, 39u * 15u);
  EXPECT_NEAR(r.joint_error.mean, 0.05 * 30 / 39, 1e-9);
  EXPECT_NEAR(r.joint_error.max, 0.05, 1e-9);
  EXPECT_NEAR(r.joint_error.median, 0.05, 1e-9);
  EXPECT_NEAR(r.relative_joint_error->max, 0.0, 1e-9);  // a translation has no relative error
  EXPECT_EQ(r.lost_frames.size(), 30u);
  EXPECT_EQ(r.lost_frames.front(), 10);
  EXPECT_FALSE(r.center_error.has_value());
}

// ---------------------------------------------------------------------------
// Output

EvalReport sample_report(bool relative) {
  std::vector<PoseRecord> truth, est;
  for (long f = 0; f < 4; ++f) {
    PoseRecord t = joints_record(f, {{"pelvis", {0, 0, 1}}, {"head", {0, 0, 1.7}}});
    PoseRecord e = joints_record(f, {{"pelvis", {0.1, 0, 1}}, {"head", {0.1, 0, 1.7 + (f == 3 ? 0.4 : 0.0)}}});
    t.segments["torso"] = SegmentRecord{Vec3(0, 0, 1.3), Mat3::Identity()};
    e.segments["torso"] = SegmentRecord{Vec3(0, 0, 1.32), so3::axis_angle(Vec3::UnitY(), 10 * kDeg)};
    truth.push_back(t);
    est.push_back(e);
  }
  est.push_back(joints_record(9, {{"pelvis", {0, 0, 0}}}));
  EvalOptions options;
  if (relative) options.relative_to = "pelvis";
  return evaluate(truth, est, options);
}

TEST(Output, json_has_the_documented_keys_in_metres_and_degrees) {
  const nlohmann::json j = nlohmann::json::parse(to_json(sample_report(true)));
  std::set<std::string> keys;
  for (const auto& [key, value] : j.items()) keys.insert(key);
  EXPECT_EQ(keys, (std::set<std::string>{"joint_error", "center_error", "angle_error_deg", "frames", "per_joint",
                                         "per_segment", "lost_frames", "lost_frame_list", "per_frame_joint_error",
                                         "relative_joint_error"}));
  std::set<std::string> stats_keys;
  for (const auto& [key, value] : j.at("joint_error").items()) stats_keys.insert(key);
  EXPECT_EQ(stats_keys, (std::set<std::string>{"mean", "rms", "median", "mode", "p95", "max", "count"}));
  EXPECT_NEAR(j.at("per_joint").at("pelvis").at("mean").get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(j.at("per_segment").at("torso").at("center_error").at("mean").get<double>(), 0.02, 1e-12);
  EXPECT_NEAR(j.at("per_segment").at("torso").at("angle_error_deg").at("max").get<double>(), 10.0, 1e-9);
  EXPECT_NEAR(j.at("relative_joint_error").at("max").get<double>(), 0.4, 1e-12);
  EXPECT_EQ(j.at("lost_frames").get<int>(), 1);  // frame 3: (0.1 + hypot(0.1, 0.4)) / 2 > 0.15
  EXPECT_EQ(j.at("lost_frame_list"), nlohmann::json::array({3}));
  EXPECT_EQ(j.at("per_frame_joint_error").size(), 4u);
  EXPECT_EQ(j.at("frames").at("estimate_only_list"), nlohmann::json::array({9}));
  EXPECT_EQ(j.at("frames").at("evaluated").get<int>(), 4);
  EXPECT_FALSE(nlohmann::json::parse(to_json(sample_report(false))).contains("relative_joint_error"));
}

TEST(Output, table_is_in_centimetres_and_has_humaneva_rows_when_relative) {
  const std::string table = format_table(sample_report(true));
  // Per joint: pelvis 0.1 m in every frame → "10.00" cm; torso angle 10 degrees.
  const auto row = [](const std::string& label, const std::string& values) {
    return label + std::string(28 - label.size(), ' ') + values;  // labels are 28 wide
  };
  EXPECT_NE(table.find(row("  pelvis", "    10.00    10.00")), std::string::npos) << table;
  EXPECT_NE(table.find(row("  torso", "     2.00     2.00")), std::string::npos) << table;
  EXPECT_NE(table.find(row("angle error (deg)", "    10.00    10.00")), std::string::npos) << table;
  EXPECT_NE(table.find("HumanEva-style"), std::string::npos) << table;
  EXPECT_NE(table.find("in estimate only (1): 9"), std::string::npos) << table;
  EXPECT_NE(table.find("lost frames (mean joint error > 15.0 cm): 1 of 4: 3"), std::string::npos) << table;
  EXPECT_EQ(format_table(sample_report(false)).find("HumanEva-style"), std::string::npos);
}

}  // namespace
}  // namespace kcgmm
