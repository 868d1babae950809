// Segment widths from the hull (calibrate_widths.hpp): on a perfect carving of a
// body wider than the model, the calibration finds how much wider.
#include <kcgmm/core/calibrate_widths.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/synth/hand.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

using namespace kcgmm;

namespace {

// The same carving in every frame.
class StillFrames : public FrameSource {
 public:
  StillFrames(PointSet points, std::size_t count) : points_(std::move(points)), count_(count) {}
  std::size_t size() const override { return count_; }
  std::string name(std::size_t i) const override { return "frame " + std::to_string(i); }
  PointSet load(std::size_t) const override { return points_; }

 private:
  PointSet points_;
  std::size_t count_;
};

int segment(const Model& m, const std::string& name) {
  const int i = m.segment_index(name);
  if (i < 0) ADD_FAILURE() << name;
  return std::max(i, 0);
}

// The body with the named segments' cross half extents scaled (x, y of a z-axis cylinder).
Model widened(const Model& body, const std::map<std::string, Vec3>& factors) {
  Model m = body;
  for (const auto& [name, f] : factors) {
    Segment& s = m.segments[segment(m, name)];
    s.shape.half_extents = s.shape.half_extents.cwiseProduct(f);
    s.lambda = s.shape.second_moments();
  }
  return m;
}

int joint(const Model& m, const std::string& name) {
  const int j = m.joint_index(name);
  if (j < 0) ADD_FAILURE() << name;
  return std::max(j, 0);
}

// Arms raised out to the sides (about the torso's front-back axis, each to the
// side that takes its hand away from the torso) and the legs a little apart,
// so that every segment's carving is its own.
Pose apart(const Model& body) {
  JointAngles q = zero_angles(body);
  const int torso = segment(body, "torso");
  const auto spread = [&](const std::string& j, const std::string& end, double angle) {
    double best = -1, best_angle = 0;
    for (const double a : {angle, -angle}) {
      q.angles[joint(body, j)][1] = a;
      const Pose p = forward_kinematics(body, q);
      const Vec3 d = p.components[segment(body, end)].mu - p.components[torso].mu;
      if (d.head<2>().norm() > best) best = d.head<2>().norm(), best_angle = a;
    }
    q.angles[joint(body, j)][1] = best_angle;
  };
  spread("left_shoulder", "left_lower_arm", 1.2);
  spread("right_shoulder", "right_lower_arm", 1.2);
  spread("left_hip", "left_shin", 0.2);
  spread("right_hip", "right_shin", 0.2);
  return forward_kinematics(body, q);
}

struct Calibrated {
  Model model;
  WidthCalibrationReport report;
};

Calibrated calibrate(const Model& body, const Model& hull_body, const WidthCalibrationOptions& widths) {
  const Pose pose = apart(body);
  StillFrames frames(voxelize(hull_body, apart(hull_body), 0.01).to_points(), 8);
  Calibrated c;
  c.model = calibrate_widths(body, frames, pose, TrackOptions{}, widths, &c.report);
  return c;
}

}  // namespace

TEST(CalibrateWidths, DefaultSegmentsAreTheTorsoAndTheLegsOfABody) {
  EXPECT_EQ(default_width_segments(resolve_model("body")),
            (std::vector<std::string>{"torso", "left_thigh", "right_thigh", "left_shin", "right_shin"}));
  EXPECT_TRUE(default_width_segments(resolve_model("hand")).empty());
}

TEST(CalibrateWidths, FindsHowMuchWiderTheHullIs) {
  const Model body = resolve_model("body");
  // Torso 1.3 × 1.2 across, thighs 1.25, shins 1.15; the left upper arm 1.4 (not calibrated).
  const Model hull_body = widened(body, {{"torso", {1.3, 1.2, 1}},
                                         {"left_thigh", {1.25, 1.25, 1}},
                                         {"right_thigh", {1.25, 1.25, 1}},
                                         {"left_shin", {1.15, 1.15, 1}},
                                         {"right_shin", {1.15, 1.15, 1}},
                                         {"left_upper_arm", {1.4, 1.4, 1}}});
  WidthCalibrationOptions widths;
  widths.segments = default_width_segments(body);
  const Calibrated c = calibrate(body, hull_body, widths);
  EXPECT_EQ(c.report.frames, widths.frames);
  const auto expect_scale = [&](const std::string& name, double x, double y) {
    const int i = segment(body, name);
    EXPECT_NEAR(c.report.scale[i].x(), x, 0.06) << name;
    EXPECT_NEAR(c.report.scale[i].y(), y, 0.06) << name;
    EXPECT_EQ(c.report.scale[i].z(), 1.0) << name;  // the length is left alone
    EXPECT_NEAR(c.model.segments[i].shape.half_extents.x(),
                body.segments[i].shape.half_extents.x() * c.report.scale[i].x(), 1e-12);
    EXPECT_EQ(c.model.segments[i].shape.half_extents.z(), body.segments[i].shape.half_extents.z()) << name;
    EXPECT_EQ(c.model.segments[i].lambda, c.model.segments[i].shape.second_moments()) << name;
  };
  expect_scale("torso", 1.3, 1.2);
  expect_scale("left_thigh", 1.25, 1.25);
  expect_scale("right_shin", 1.15, 1.15);
  // The widened run starts from the measuring run's fit of the first frame.
  ASSERT_TRUE(c.report.first_fit.has_value());
  {
    StillFrames frames(voxelize(hull_body, apart(hull_body), 0.01).to_points(), 8);
    TrackOptions one;
    one.max_frames = 1;
    Pose first;
    track(body, frames, apart(body), one, [&](const FrameResult& r) { first = r.pose; });
    for (int i = 0; i < body.num_segments(); ++i)
      EXPECT_EQ(c.report.first_fit->components[i].mu, first.components[i].mu) << body.segments[i].name;
  }
  const int arm = segment(body, "left_upper_arm");
  EXPECT_EQ(c.report.scale[arm], Vec3::Ones());
  EXPECT_EQ(c.model.segments[arm].shape.half_extents, body.segments[arm].shape.half_extents);
  for (std::size_t j = 0; j < body.joints.size(); ++j) {
    EXPECT_EQ(c.model.joints[j].a_head, body.joints[j].a_head);
    EXPECT_EQ(c.model.joints[j].a_tail, body.joints[j].a_tail);
  }
}

TEST(CalibrateWidths, ALeftRightPairGetsOneScaleAndTheClampHolds) {
  const Model body = resolve_model("body");
  // Thighs 1.4 and 1.2: pooled, both near 1.3. Shins narrower than the model:
  // kept (a hull is never narrower than the body). Torso 1.3: clamped to 1.2.
  const Model hull_body = widened(body, {{"torso", {1.3, 1.3, 1}},
                                         {"left_thigh", {1.4, 1.4, 1}},
                                         {"right_thigh", {1.2, 1.2, 1}},
                                         {"left_shin", {0.8, 0.8, 1}},
                                         {"right_shin", {0.8, 0.8, 1}}});
  WidthCalibrationOptions widths;
  widths.segments = default_width_segments(body);
  widths.max_scale = 1.35;
  const Calibrated c = calibrate(body, hull_body, widths);
  const int left = segment(body, "left_thigh"), right = segment(body, "right_thigh");
  EXPECT_EQ(c.report.scale[left], c.report.scale[right]);
  EXPECT_NEAR(c.report.scale[left].x(), 1.3, 0.06);
  EXPECT_NEAR(c.report.ratio[segment(body, "left_shin")].x(), 0.8, 0.06);
  EXPECT_EQ(c.report.scale[segment(body, "left_shin")].x(), 1.0);

  widths.symmetric = false;
  const Calibrated sides = calibrate(body, hull_body, widths);
  // A round section takes the mean of its two ratios.
  const Vec3 r = sides.report.ratio[left];
  EXPECT_NEAR((r.x() + r.y()) / 2, 1.4, 0.08);
  EXPECT_EQ(sides.report.scale[left].x(), std::min(1.35, (r.x() + r.y()) / 2));
  EXPECT_NEAR(sides.report.scale[right].x(), 1.2, 0.06);

  widths.max_scale = 1.2;
  const Calibrated clamped = calibrate(body, hull_body, widths);
  EXPECT_EQ(clamped.report.scale[segment(body, "torso")].x(), 1.2);
  EXPECT_NEAR(clamped.report.ratio[segment(body, "torso")].x(), 1.3, 0.06);
}

TEST(CalibrateWidths, NothingToCalibrateLeavesTheModelAndBadNamesAreRefused) {
  const Model body = resolve_model("body");
  StillFrames frames(voxelize(body, apart(body), 0.02).to_points(), 3);
  WidthCalibrationReport report;
  const Model same = calibrate_widths(body, frames, apart(body), TrackOptions{}, {}, &report);
  EXPECT_EQ(report.frames, 0u);
  for (int i = 0; i < body.num_segments(); ++i)
    EXPECT_EQ(same.segments[i].shape.half_extents, body.segments[i].shape.half_extents);
  WidthCalibrationOptions widths;
  widths.segments = {"torso", "tail"};
  try {
    calibrate_widths(body, frames, apart(body), TrackOptions{}, widths);
    FAIL() << "an unknown segment was accepted";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("'tail'"), std::string::npos) << e.what();
  }
  // Within the run's range: --count 2 measures 2 frames, not 5.
  widths.segments = {"torso"};
  TrackOptions two;
  two.max_frames = 2;
  calibrate_widths(body, frames, apart(body), two, widths, &report);
  EXPECT_EQ(report.frames, 2u);
  widths.frames = 0;
  EXPECT_THROW(calibrate_widths(body, frames, apart(body), TrackOptions{}, widths), OptionError);
}

TEST(CalibrateWidths, TheOutlierAndTheParameterTestGoWithCalibratedWidthsUnlessSet) {
  WidthCalibrationOptions widths;
  widths.segments = {"torso"};
  ASSERT_GT(widths.outlier_weight, 0.0);
  ASSERT_GT(widths.parameter_tolerance, 0.0);
  const EmOptions on = with_width_defaults(EmOptions{}, widths);
  EXPECT_EQ(on.outlier_weight, widths.outlier_weight);
  EXPECT_FALSE(on.estimate_outlier_weight);
  EXPECT_EQ(on.parameter_tolerance, widths.parameter_tolerance);
  // Values already set are kept, an estimated outlier weight too.
  EmOptions set;
  set.outlier_weight = 0.07;
  set.estimate_outlier_weight = true;
  set.parameter_tolerance = 0.3;
  const EmOptions kept = with_width_defaults(set, widths);
  EXPECT_EQ(kept.outlier_weight, 0.07);
  EXPECT_TRUE(kept.estimate_outlier_weight);
  EXPECT_EQ(kept.parameter_tolerance, 0.3);
  // No segments calibrated (the hand, --calibrate-widths none): nothing added.
  const EmOptions none = with_width_defaults(EmOptions{}, WidthCalibrationOptions{});
  EXPECT_EQ(none.outlier_weight, 0.0);
  EXPECT_EQ(none.parameter_tolerance, 0.0);
  // What the user gave (0 included) is kept.
  GivenWidthEmOptions given;
  given.outlier_weight = true;
  EXPECT_EQ(with_width_defaults(EmOptions{}, widths, given).outlier_weight, 0.0);
  EXPECT_EQ(with_width_defaults(EmOptions{}, widths, given).parameter_tolerance, widths.parameter_tolerance);
  given.parameter_tolerance = true;
  EXPECT_EQ(with_width_defaults(EmOptions{}, widths, given).parameter_tolerance, 0.0);
  // A zeroed field adds nothing.
  widths.outlier_weight = 0;
  EXPECT_EQ(with_width_defaults(EmOptions{}, widths).outlier_weight, 0.0);
  EXPECT_EQ(with_width_defaults(EmOptions{}, widths).parameter_tolerance, 0.05);
  widths.outlier_weight = 1;
  EXPECT_NE(widths.validate(resolve_model("body")), "");
  widths.outlier_weight = 0;
  widths.parameter_tolerance = -1;
  EXPECT_NE(widths.validate(resolve_model("body")), "");
}
