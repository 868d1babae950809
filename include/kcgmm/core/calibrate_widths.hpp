// Segment widths from the hull (beyond the paper; issue 11 item 7).
//
// A carved visual hull is wider than the body it was carved from: a voxel on
// every side, and the ghost volumes the cameras cannot cut away in front of and
// behind the torso. A model whose segments have the body's widths then fits a
// hull whose points overflow them; on the MakeHuman clips the torso's points
// spread 1.1–1.5 times as far across its axis as the model's torso predicts, the
// legs' 1.0–1.5 times, and the arms take the excess. Measured on the five shared
// clips, four starts each (docs/measurements.md "Segment widths from the hull"), giving the
// torso and the legs the hull's widths lowers the mean joint error from 4.28 to
// 3.26 cm from the joints and from 4.71 to 4.25 cm without an init; on the walk
// from colour images (PNG) it is worse (docs/measurements.md).
//
// The estimate: the first `frames` fitted frames are tracked with the model as
// it is (track(), from `start`, the run's own options); at each fitted pose one
// E-step gives every calibrated segment's responsibility-weighted scatter about
// its centre, in the segment's own frame, summed over the frames. Per axis
// across the segment's long axis, ratio = √(scatter / N / λ), with λ the
// model's second moment; a left_X / right_X pair is pooled (a body is left-right
// symmetric: the pooled estimate halves the noise of one side's, and keeps the
// two sides alike), and a segment whose two cross radii are equal (a round
// cylinder) gets their mean. Each cross half extent is scaled by its ratio,
// clamped to [min_scale, max_scale] (a hull is never narrower than the body; a
// ratio beyond the clamp is a ghost volume or a wrong fit), and Λ recomputed.
// Lengths, anchors and sites are untouched. Then the run tracks again with the
// widened model from the measuring run's fit of its first frame (first_fit):
// from `start` itself, a wrong start (arms swapped) made the first frame's
// recovery search choose between look-alikes again, and with wider segments it
// chose the body turned 180° (the walk, docs/measurements.md).
//
// Only the torso and the legs by default: widening the arms as well costs the
// kick its left arm (thin segments beside the torso take its points), and
// widening the torso alone or the legs alone gains less (docs/measurements.md).
#pragma once

#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/core/track.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

struct WidthCalibrationOptions {
  std::vector<std::string> segments;  // the segments to widen (names); empty: none
  std::size_t frames = 5;             // frames measured from options.first_frame (at most options.max_frames)
  double min_scale = 1.0, max_scale = 1.6;
  bool symmetric = true;  // pool each left_X / right_X pair
  // The EM options of a run whose widths are calibrated (with_width_defaults),
  // measured together with the widths (docs/measurements.md "The outlier component and the
  // parameter test with the widths"); 0: left as the run's options have it.
  //  * outlier_weight (EmOptions::outlier_weight): the widths take the hull's
  //    steady excess, the outlier component the passing ghosts (a frame's hull
  //    25 % fatter, silhouette noise);
  //  * parameter_tolerance (EmOptions::parameter_tolerance, voxels): stops the
  //    crawl of a frame's last EM iterations, 4× fewer at the same accuracy
  //    with the outlier (without it, the walk without --init lost 1.1 cm).
  double outlier_weight = 0.02;
  double parameter_tolerance = 0.05;
  std::string validate(const Model& model) const;  // empty when valid for `model`, else the reason
};

struct WidthCalibrationReport {
  std::size_t frames = 0;   // fitted (non-empty) frames measured
  std::vector<Vec3> ratio;  // per segment, hull / model standard deviation per axis (0: not measured)
  std::vector<Vec3> scale;  // per segment, factor applied to each half extent (1: unchanged)
  double seconds = 0;       // the measurement's cost (tracking the frames and their E-steps)
  // The pose the measuring run fitted on options.first_frame (set when that
  // frame has voxels): where the widened run starts, so that it keeps what the
  // first fit settled (a recovery search's choice between look-alikes).
  std::optional<Pose> first_fit;
};

// The segments widened by default: a human body model's torso, thighs and
// shins (the segments present of torso, left_/right_thigh, left_/right_shin);
// none for any other model.
std::vector<std::string> default_width_segments(const Model& model);

// Which of the EM options that go with calibrated widths the user set (a
// command-line flag, a manifest cell), 0 included: with_width_defaults keeps them.
struct GivenWidthEmOptions {
  bool outlier_weight = false, parameter_tolerance = false;
};

// `em` with the options that go with calibrated widths, when `widths` lists
// segments: the outlier component at widths.outlier_weight and the parameter
// test at widths.parameter_tolerance, each where `em` has it off and `given`
// does not name it.
EmOptions with_width_defaults(EmOptions em, const WidthCalibrationOptions& widths,
                              const GivenWidthEmOptions& given = {});

// The model with the listed segments' widths measured on the hull (above).
// Throws OptionError for a name that is not a segment of the model or bad
// options, and as track() does for a frame that cannot be read. With no
// segments, or no fitted frame, the model is returned unchanged.
Model calibrate_widths(const Model& model, const FrameSource& frames, const Pose& start, const TrackOptions& options,
                       const WidthCalibrationOptions& widths, WidthCalibrationReport* report = nullptr);

// One line for stderr: the frames measured and each widened segment's factors.
std::string describe(const Model& model, const WidthCalibrationReport& report);

}  // namespace kcgmm
