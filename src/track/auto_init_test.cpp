// Automatic initialisation (auto_init.hpp): a body found from the voxels alone.
//  * a short MakeHuman walk in the synthetic 4-camera rig, carved at 2 cm,
//    initialised without joints and tracked, scored against the true joints —
//    also with its hulls turned about the vertical by arbitrary angles and moved
//    across the capture volume (truth moved alike), so nothing relies on the
//    clip's own heading or place;
//  * a runner whose bent knees make the hull short: sized by the fit, not the height;
//  * the shared capture sample (another tool's capsule body), without its init;
//  * bad input: empty frames skipped, all empty, hulls too small and too large,
//    a model that is not a body.
#include "io/test_scratch.hpp"
#include "track/walk_testing.hpp"

#include <kcgmm/carve/carve.hpp>
#include <kcgmm/core/auto_init.hpp>
#include <kcgmm/core/calibrate_widths.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>
#include <kcgmm/synth/body.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

using namespace kcgmm;

namespace {

// Frames held in memory, optionally moved rigidly: x' = R x + t.
class MovedFrames : public FrameSource {
 public:
  MovedFrames(std::vector<PointSet> frames, const Mat3& R = Mat3::Identity(), const Vec3& t = Vec3::Zero())
      : frames_(std::move(frames)), R_(R), t_(t) {}
  std::size_t size() const override { return frames_.size(); }
  std::string name(std::size_t i) const override { return "frame" + std::to_string(i); }
  PointSet load(std::size_t i) const override {
    PointSet p = frames_.at(i);
    for (std::size_t n = 0; n < p.size(); ++n) {
      const Vec3 v = R_ * Vec3(p.x[n], p.y[n], p.z[n]) + t_;
      p.x[n] = static_cast<float>(v.x());
      p.y[n] = static_cast<float>(v.y());
      p.z[n] = static_cast<float>(v.z());
    }
    return p;
  }

 private:
  std::vector<PointSet> frames_;
  Mat3 R_;
  Vec3 t_;
};

std::vector<PointSet> load_all(const FrameSource& f) {
  std::vector<PointSet> out;
  for (std::size_t i = 0; i < f.size(); ++i) out.push_back(f.load(i));
  return out;
}

std::vector<PoseRecord> moved(std::vector<PoseRecord> truth, const Mat3& R, const Vec3& t) {
  for (auto& r : truth)
    for (auto& [name, p] : r.joints) p = R * p + t;
  return truth;
}

// Auto-init, then track every frame; the HumanEva error against `truth`.
EvalReport auto_track_eval(const FrameSource& frames, const std::vector<PoseRecord>& truth,
                           AutoInitReport* report = nullptr, const AutoInitOptions& options = {}) {
  const AutoInit init = auto_initialize(resolve_model("body"), frames, 0, options);
  std::fprintf(stderr, "%s\n", describe(init.report).c_str());
  if (report) *report = init.report;
  std::vector<PoseRecord> estimate;
  track(init.model, frames, init.pose, {},
        [&](const FrameResult& r) { estimate.push_back(make_record(init.model, r, static_cast<long>(r.index))); });
  EvalOptions eval;
  eval.relative_to = "pelvis";
  return evaluate(truth, estimate, eval);
}

// The command line's route (`kcgmm track` without --init, at its defaults,
// start_pose.hpp): the search and the tracking with the widths' EM options
// (outlier component, parameter test), the torso's and legs' widths measured on
// the hull, the run started from the measuring run's first fit.
EvalReport default_route_eval(const FrameSource& frames, const std::vector<PoseRecord>& truth,
                              AutoInitReport* report = nullptr) {
  const Model body = resolve_model("body");
  WidthCalibrationOptions widths;
  widths.segments = default_width_segments(body);
  TrackOptions options;
  options.em = with_width_defaults(options.em, widths);
  AutoInitOptions search;
  search.em = options.em;
  const AutoInit init = auto_initialize(body, frames, 0, search);
  std::fprintf(stderr, "%s\n", describe(init.report).c_str());
  if (report) *report = init.report;
  WidthCalibrationReport measured;
  const Model model = calibrate_widths(init.model, frames, init.pose, options, widths, &measured);
  std::vector<PoseRecord> estimate;
  track(model, frames, measured.first_fit.value_or(init.pose), options,
        [&](const FrameResult& r) { estimate.push_back(make_record(model, r, static_cast<long>(r.index))); });
  EvalOptions eval;
  eval.relative_to = "pelvis";
  return evaluate(truth, estimate, eval);
}

void print(const std::string& what, const EvalReport& r) {
  std::printf(
      "%s: %zu frames, mean joint error %.2f cm (relative %.2f cm), first frame %.2f cm, max %.2f cm, %zu lost\n",
      what.c_str(), r.frames.evaluated.size(), 100 * r.joint_error.mean, 100 * r.relative_joint_error->mean,
      r.per_frame_joint_error.empty() ? 0.0 : 100 * r.per_frame_joint_error.front(), 100 * r.joint_error.max,
      r.lost_frames.size());
}

// A short walk, made and carved once for the suite.
class AutoInitWalk : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::ScratchDir("kcgmm_auto_init_walk");
    test::make_carved_clip(*dir_, 15);
    frames_ = new std::vector<PointSet>(load_all(*open_frames(dir_->file("frames"))));
    truth_ = new std::vector<PoseRecord>(read_poses(dir_->file("capture/truth.jsonl")));
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete truth_;
    delete dir_;
  }
  static test::ScratchDir* dir_;
  static std::vector<PointSet>* frames_;
  static std::vector<PoseRecord>* truth_;
};
test::ScratchDir* AutoInitWalk::dir_ = nullptr;
std::vector<PointSet>* AutoInitWalk::frames_ = nullptr;
std::vector<PoseRecord>* AutoInitWalk::truth_ = nullptr;

TEST_F(AutoInitWalk, WalkIsFoundAndTrackedWithoutAnyInit) {
  ASSERT_EQ(frames_->size(), 15u);
  AutoInitReport report;
  const EvalReport r = auto_track_eval(MovedFrames(*frames_), *truth_, &report);
  print("MakeHuman walk, auto-init", r);
  ASSERT_EQ(r.frames.evaluated.size(), 15u);
  EXPECT_EQ(report.frame, 0u);
  EXPECT_NEAR(report.scale, 1.0, 0.04);  // the model was derived from this body
  EXPECT_LT(r.joint_error.mean, 0.07);
  EXPECT_EQ(r.lost_frames.size(), 0u);
}

// A runner's first hulls are 1.54 m tall, for the knees are bent: the height
// alone sizes the model to 0.92 of the body it was derived from, and that small
// model lost the legs (12.7 cm mean, 23 of 68 frames lost over the clip). The
// size found by the fit (lengths and widths searched apart) is the body's.
TEST(AutoInit, BentRunnerIsSizedByTheFitNotByTheHullHeight) {
  test::ScratchDir dir("kcgmm_auto_init_run");
  test::make_carved_clip(dir, 10, test::kRunMotion);
  const std::vector<PointSet> frames = load_all(*open_frames(dir.file("frames")));
  const std::vector<PoseRecord> truth = read_poses(dir.file("capture/truth.jsonl"));
  AutoInitReport report;
  const EvalReport r = auto_track_eval(MovedFrames(frames), truth, &report);
  print("MakeHuman run, auto-init", r);
  EXPECT_LT(report.hull_height / report.model_height, 0.95);  // the case is real: the height alone is short
  EXPECT_NEAR(report.scale, 1.0, 0.04);
  EXPECT_FALSE(report.scale_scores.empty());
  EXPECT_LT(r.joint_error.mean, 0.06);
  EXPECT_EQ(r.lost_frames.size(), 0u);
}

// A hull fatter than the widest cylinders of the size search's grid was filled
// with longer segments instead: the Bandai walk's masks grown by 2 pixels (a
// hull 2.4 times its own) sized the body x1.18 at the grid's widest, x1.8,
// where the body is x1.02 (docs/measurements.md, "Fat hulls with truth"). A width best at the
// grid's top is followed on up while the score rises. Here a grid cut at x1.2
// must find the width the full grid finds on a fat hull (masks grown by 4
// pixels), and so the same lengths.
TEST(AutoInit, AWidthBestAtTheGridsTopIsFollowedOnUp) {
  test::ScratchDir dir("kcgmm_auto_init_fat");
  test::make_carved_clip(dir, 10, test::kWalkMotion, /*grow_px=*/4);
  const MovedFrames frames(load_all(*open_frames(dir.file("frames"))));
  const Model body = resolve_model("body");
  const AutoInit full = auto_initialize(body, frames);
  AutoInitOptions cut;
  cut.width_factors = {1.0, 1.2};
  const AutoInit small = auto_initialize(body, frames, 0, cut);
  std::printf("full grid: lengths x%.3f, widths x%.2f; grid cut at x1.2: lengths x%.3f, widths x%.2f\n",
              full.report.scale, full.report.width_scale, small.report.scale, small.report.width_scale);
  EXPECT_GE(full.report.width_scale, 1.6);  // the case is real: a fat hull
  EXPECT_NEAR(small.report.width_scale, full.report.width_scale, 0.2 + 1e-9);
  EXPECT_NEAR(small.report.scale, full.report.scale, 0.035);
}

TEST_F(AutoInitWalk, ASizeInsideTheSearchIsNotWarned) {
  const AutoInit found = auto_initialize(resolve_model("body"), MovedFrames(*frames_));
  EXPECT_TRUE(found.report.warnings.empty()) << describe(found.report);
  EXPECT_EQ(describe(found.report).find("warning"), std::string::npos);
}

// A known standing height (`--subject-height`) sets the lengths: no length is
// searched on the hull (only the widths, for the search's scores), and the
// user's figure is taken as given, even a wrong one.
TEST_F(AutoInitWalk, AGivenHeightSetsTheLengths) {
  const Model body = resolve_model("body");
  const double rest = auto_initialize(body, MovedFrames(*frames_)).report.model_height;
  AutoInitOptions given;
  given.subject_height = rest;  // the body the model was derived from: the walk's
  AutoInitReport report;
  const EvalReport r = auto_track_eval(MovedFrames(*frames_), *truth_, &report, given);
  print("walk, auto-init at the given height", r);
  EXPECT_DOUBLE_EQ(report.scale, 1.0);
  EXPECT_EQ(report.subject_height, rest);
  ASSERT_FALSE(report.scale_scores.empty());
  for (const auto& s : report.scale_scores) EXPECT_EQ(s.scale, report.scale);  // widths only
  EXPECT_NE(describe(report).find("(the subject's height given, "), std::string::npos) << describe(report);
  EXPECT_LT(r.joint_error.mean, 0.07);
  EXPECT_EQ(r.lost_frames.size(), 0u);

  given.subject_height = 1.9;
  const AutoInitReport tall = auto_initialize(body, MovedFrames(*frames_), 0, given).report;
  EXPECT_NEAR(tall.scale, 1.9 / rest, 1e-12);
  EXPECT_TRUE(tall.warnings.empty()) << describe(tall);

  given.subject_height = 0.5;
  try {
    auto_initialize(body, MovedFrames(*frames_), 0, given);
    FAIL() << "no error for a 0.5 m subject";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("subject_height must be 0 (unknown) or a body's height, 0.9-2.5 m (got 0.5)"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(AutoInitWalk, HullsTurnedAndMovedAcrossTheVolumeAreFoundAlike) {
  const struct {
    double yaw_deg;
    Vec3 t;
  } moves[] = {
      {37, Vec3(1.3, -0.7, 0)}, {131, Vec3(-1.6, 1.2, 0)}, {204, Vec3(0.4, 2.1, 0)}, {293, Vec3(-2.2, -1.9, 0)}};
  for (const auto& m : moves) {
    const Mat3 R = so3::axis_angle(Vec3::UnitZ(), m.yaw_deg * 3.14159265358979 / 180);
    const EvalReport r = auto_track_eval(MovedFrames(*frames_, R, m.t), moved(*truth_, R, m.t));
    char what[96];
    std::snprintf(what, sizeof what, "walk turned %.0f deg, moved (%.1f, %.1f)", m.yaw_deg, m.t.x(), m.t.y());
    print(what, r);
    EXPECT_LT(r.joint_error.mean, 0.07) << what;
    EXPECT_EQ(r.lost_frames.size(), 0u) << what;
  }
}

// The search scores each hypothesis by a few EM iterations: with SQUAREM's
// jumps over so short a run it ranked them differently and picked worse starts
// (docs/measurements.md: kick 7.14 against 4.84 cm), so it scores with plain EM whatever the
// tracking's acceleration: every score it computed is the same as without it.
TEST_F(AutoInitWalk, SearchScoresWithPlainEmWhateverTheTrackingAccelerates) {
  const MovedFrames frames(*frames_);
  const Model body = resolve_model("body");
  AutoInitOptions squarem;
  squarem.em.acceleration = Acceleration::squarem;
  const AutoInitReport plain = auto_initialize(body, frames).report;
  const AutoInitReport accelerated = auto_initialize(body, frames, 0, squarem).report;
  ASSERT_EQ(plain.scale_scores.size(), accelerated.scale_scores.size());
  ASSERT_FALSE(plain.scale_scores.empty());
  for (std::size_t i = 0; i < plain.scale_scores.size(); ++i) {
    EXPECT_EQ(plain.scale_scores[i].score, accelerated.scale_scores[i].score) << i;
    EXPECT_EQ(plain.scale_scores[i].scale, accelerated.scale_scores[i].scale) << i;
  }
  EXPECT_EQ(plain.scale, accelerated.scale);
  EXPECT_EQ(plain.chosen.name, accelerated.chosen.name);
  EXPECT_EQ(plain.chosen.score, accelerated.chosen.score);
  EXPECT_EQ(plain.flipped.score, accelerated.flipped.score);
}

TEST_F(AutoInitWalk, EmptyFirstFramesAreSkippedAndNamed) {
  std::vector<PointSet> frames(3);  // three empty frames, then the walk
  for (const auto& p : *frames_) frames.push_back(p);
  const AutoInit init = auto_initialize(resolve_model("body"), MovedFrames(frames));
  EXPECT_EQ(init.report.frame, 3u);
  EXPECT_EQ(init.report.skipped_empty, 3u);

  try {
    auto_initialize(resolve_model("body"), MovedFrames(std::vector<PointSet>(4)));
    FAIL() << "no error for frames without voxels";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "frame0");
    EXPECT_NE(std::string(e.what()).find("no voxels in any of the 4 frames"), std::string::npos) << e.what();
  }
}

PointSet box_of_points(const Vec3& lo, const Vec3& hi, double step) {
  PointSet p;
  p.voxel_size = step;
  p.source = "box.xyz";
  for (double x = lo.x(); x <= hi.x(); x += step)
    for (double y = lo.y(); y <= hi.y(); y += step)
      for (double z = lo.z(); z <= hi.z(); z += step) p.push_back(float(x), float(y), float(z));
  return p;
}

// A size the search chose at its edge was not measured, and the user is told
// (AutoInitReport::warnings, printed by describe()); the real footage's median
// masks end at both edges. Here each edge is reached on purpose: a fat hull
// (the walk's masks grown by 6 pixels, whose full grid chooses lengths x1.03 of
// the height's) with a grid of lengths that stops at the height's, and a
// pillar of voxels as wide as two bodies, which the cylinders cannot fill.
TEST(AutoInit, ASizeAtTheSearchsLimitIsWarned) {
  test::ScratchDir dir("kcgmm_auto_init_limit");
  test::make_carved_clip(dir, 10, test::kWalkMotion, /*grow_px=*/6);
  AutoInitOptions short_grid;
  short_grid.scale_factors = {0.94, 0.97, 1.0};
  const AutoInit fat =
      auto_initialize(resolve_model("body"), MovedFrames(load_all(*open_frames(dir.file("frames")))), 0, short_grid);
  ASSERT_EQ(fat.report.warnings.size(), 1u) << describe(fat.report);  // a fat hull, but under kFatHullRatio
  EXPECT_LT(fat.report.hull_volume, kFatHullRatio * fat.report.body_volume) << describe(fat.report);
  EXPECT_GT(fat.report.hull_volume, fat.report.body_volume) << describe(fat.report);
  EXPECT_NE(fat.report.warnings[0].find("the size search ended at its limit, the longest segments it tries"),
            std::string::npos)
      << fat.report.warnings[0];
  EXPECT_NE(describe(fat.report).find("\nauto-init: warning: the size search"), std::string::npos);
  EXPECT_EQ(fat.report.warnings[0].find("instead"), std::string::npos)  // x1.0 is the height's: nothing to fall to
      << fat.report.warnings[0];

  // A pillar of voxels ends at the widest cylinders; with a grid of lengths
  // that stops just above the height's it ends at the longest lengths too.
  // Both at once say the hull is no body's shape: the lengths fall back to
  // the hull's height, and the warning says so.
  AutoInitOptions low_grid;
  low_grid.scale_factors = {1.0, 1.005, 1.01};
  const AutoInit fallen =
      auto_initialize(resolve_model("body"), box_of_points(Vec3(0, 0, 0), Vec3(0.7, 0.5, 1.74), 0.02), low_grid);
  // A pillar holds nearly 9 times a body's volume: a second warning says so.
  ASSERT_EQ(fallen.report.warnings.size(), 2u) << describe(fallen.report);
  EXPECT_NEAR(fallen.report.hull_volume, 0.7 * 0.5 * 1.74, 0.05);
  EXPECT_GT(fallen.report.hull_volume, kFatHullRatio * fallen.report.body_volume);
  EXPECT_NE(fallen.report.warnings[1].find("the hull holds 0.609 m^3, 8.9 times the 0.069 m^3 of a 1.74 m body"),
            std::string::npos)
      << fallen.report.warnings[1];
  EXPECT_NE(fallen.report.warnings[1].find("the start is a guess"), std::string::npos) << fallen.report.warnings[1];
  EXPECT_NE(fallen.report.warnings[0].find("the longest segments it tries"), std::string::npos)
      << fallen.report.warnings[0];
  EXPECT_NE(fallen.report.warnings[0].find("the widest cylinders it tries (x3.00)"), std::string::npos)
      << fallen.report.warnings[0];
  EXPECT_NE(fallen.report.warnings[0].find("so the segment lengths are the hull height's instead"), std::string::npos)
      << fallen.report.warnings[0];
  const double height_scale = fallen.report.hull_height / fallen.report.model_height;
  EXPECT_NEAR(fallen.report.scale, height_scale, 1e-12);
  bool longest_scored = false;
  for (const auto& s : fallen.report.scale_scores) longest_scored |= std::abs(s.scale - 1.01 * height_scale) < 1e-9;
  EXPECT_TRUE(longest_scored) << describe(fallen.report);
  int chosen = 0;  // each size is listed once, so one entry is the chosen one
  for (const auto& s : fallen.report.scale_scores)
    chosen += s.scale == fallen.report.scale && s.width == fallen.report.width_scale;
  EXPECT_EQ(chosen, 1) << describe(fallen.report);

  const AutoInit pillar =
      auto_initialize(resolve_model("body"), box_of_points(Vec3(0, 0, 0), Vec3(0.7, 0.5, 1.74), 0.02));
  ASSERT_EQ(pillar.report.warnings.size(), 2u) << describe(pillar.report);
  EXPECT_NE(pillar.report.warnings[0].find("the widest cylinders it tries (x3.00)"), std::string::npos)
      << pillar.report.warnings[0];
}

TEST(AutoInit, HullsNoBodyCanBeAreRefusedWithWhatWasFound) {
  const Model body = resolve_model("body");
  try {
    auto_initialize(body, box_of_points(Vec3(0, 0, 0), Vec3(0.3, 0.2, 0.4), 0.02));
    FAIL() << "no error for a 0.4 m hull";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "box.xyz");
    EXPECT_NE(e.reason().find("far too small"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("0.40 m tall"), std::string::npos) << e.what();
  }
  try {
    auto_initialize(body, box_of_points(Vec3(0, 0, 0), Vec3(4, 0.4, 1.6), 0.1));
    FAIL() << "no error for a 4 m wide hull";
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("far too large"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("4.00 x 0.50 m across"), std::string::npos) << e.what();
  }
  try {
    auto_initialize(body, box_of_points(Vec3(0, 0, 0), Vec3(0.4, 0.4, 3.2), 0.1));
    FAIL() << "no error for a 3.3 m tall hull";
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("far too large"), std::string::npos) << e.what();
  }
}

TEST(AutoInit, ModelsThatAreNotABodyAreRefused) {
  std::string why;
  EXPECT_TRUE(supports_auto_init(resolve_model("body"), &why));
  EXPECT_TRUE(supports_auto_init(resolve_model("body19"), &why));
  EXPECT_FALSE(supports_auto_init(resolve_model("hand"), &why));
  EXPECT_NE(why.find("model 'hand'"), std::string::npos) << why;
  EXPECT_NE(why.find("--init"), std::string::npos) << why;
  EXPECT_THROW(auto_initialize(resolve_model("hand"), box_of_points(Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.1), 0.01)),
               OptionError);
}

TEST(AutoInit, SharedCaptureSampleIsTrackedWithoutItsInit) {
  const std::string root = "data/capture-sample/";
  test::ScratchDir dir("kcgmm_auto_init_sample");
  CarveOptions carve;
  carve.voxel_size = 0.02;
  carve_sequence(read_cameras(root + "cameras.json"), root + "silhouettes", dir.file("frames"), std::nullopt, carve);
  const auto frames = open_frames(dir.file("frames"));
  // As `kcgmm track` without --init: measured 5.72 cm (issue 11's < 6 cm; 8.55
  // when one frame's score chose the start, with the right arm in the ghost
  // volume behind the back: docs/measurements.md, "The start chosen by the motion").
  AutoInitReport report;
  const EvalReport r = default_route_eval(*frames, read_poses(root + "truth.jsonl"), &report);
  print("capture sample, auto-init at the command line's defaults", r);
  ASSERT_EQ(r.frames.evaluated.size(), 40u);
  EXPECT_GE(report.candidates_tracked, 2u);
  EXPECT_LT(r.joint_error.mean, 0.06);
  EXPECT_EQ(r.lost_frames.size(), 0u);
  // The arm is where the truth has it from the first frame on.
  const std::vector<double>& per_frame = r.per_frame_joint_error;
  ASSERT_FALSE(per_frame.empty());
  EXPECT_LT(per_frame.front(), 0.07);
}

}  // namespace
