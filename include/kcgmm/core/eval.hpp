// Evaluation of estimated poses against ground truth (paper, section 4).
//
// The paper measures accuracy by
//   - joint position error: the Euclidean distance between a true and an
//     estimated joint, per joint per frame (the HumanEva standard [17]);
//   - for the hand, segment (component) centre error, the distance between true
//     and estimated segment centres, and angular error, the geodesic angle
//     between true and estimated segment rotations, angle(R_trueᵀ R_est);
// each summarised by the mean absolute error, RMS, median, mode and
// 95th percentile (fig. 4–6), overall and per component. For HumanEva (table 1)
// the joint error is also given relative to a reference joint (the torso
// point): the reference is subtracted from truth and estimate in every frame
// before the distance is taken.
//
// Frames are matched by their "frame" number, never by position in the file.
// Frames present on one side only are counted and listed in the report.
// Units: metres and degrees in EvalReport and to_json(); format_table() prints
// centimetres and degrees.
#pragma once

#include <kcgmm/core/poses.hpp>

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

// ---------------------------------------------------------------------------
// Statistics of a sample of errors.
//
// For a sample x_1..x_n (errors, so normally ≥ 0):
//   mean   = (1/n) Σ |x_k|                      (mean absolute error)
//   rms    = sqrt((1/n) Σ x_k²)
//   median = percentile(x, 50)
//   p95    = percentile(x, 95)
//   max    = max x_k
//   mode   = histogram_mode(x)
//   count  = n
// An empty sample gives count = 0 and every other field 0. A non-finite value
// throws kcgmm::Error.
struct Statistics {
  double mean = 0;
  double rms = 0;
  double median = 0;
  double mode = 0;
  double p95 = 0;
  double max = 0;
  std::size_t count = 0;
};

// The q-th percentile (q in [0, 100]) with linear interpolation between closest
// ranks, as numpy.percentile's default ("linear"): with x sorted ascending and
// h = (n − 1) q / 100, the result is x[⌊h⌋] + (h − ⌊h⌋)(x[⌊h⌋+1] − x[⌊h⌋]).
// Throws kcgmm::Error for an empty sample or q outside [0, 100].
double percentile(std::vector<double> values, double q);

// The mode of a continuous sample, from a histogram:
//   range = max − min; if range = 0 the mode is that single value.
//   bin width w = Freedman–Diaconis, 2 · IQR · n^(−1/3) (IQR = p75 − p25, as
//     percentile() above), clamped to [range/200, range/10], so there are
//     between 10 and 200 bins;
//   bins [min + k w, min + (k+1) w), k = 0 .. ⌈range/w⌉ − 1, the maximum going
//     into the last bin;
//   mode = centre of the tallest bin, min + (k + ½) w; ties go to the lowest k.
// Throws kcgmm::Error for an empty sample.
double histogram_mode(const std::vector<double>& values);

Statistics summarize(std::vector<double> values);

// ---------------------------------------------------------------------------
// evaluate()

struct EvalOptions {
  // Joint subtracted from truth and estimate in every frame for the relative
  // joint error (e.g. "pelvis"; table 1's torso point). Empty: absolute only.
  // When set, the joint must be present on both sides of every evaluated frame.
  // The reference joint itself (error identically 0) is left out of the
  // relative statistics. "auto": auto_reference_joint(truth, estimate).
  std::string relative_to;
  // A frame whose mean joint error exceeds this (m) is lost (absolute error).
  double lost_threshold = 0.15;
  // Frame selection, applied in this order: only frames with
  // first_frame ≤ frame ≤ last_frame (inclusive; unset = unbounded) on either
  // side are considered; then the first `skip` frames in common (ascending
  // frame number) are left out, e.g. an initialisation frame.
  std::optional<long> first_frame;
  std::optional<long> last_frame;
  long skip = 0;
  // Names of the two inputs in error messages (usually their file names).
  std::string truth_name = "truth";
  std::string estimate_name = "estimate";

  // The reason the options are invalid, naming the field; empty when valid.
  [[nodiscard]] std::string validate() const;
};

struct SegmentErrors {
  Statistics center_error;     // m
  Statistics angle_error_deg;  // degrees
};

// How the frames of the two inputs were matched. Every considered frame is in
// exactly one of: truth_only, estimate_only, skipped, no_common_joints,
// evaluated (the last three are frames in common).
struct FrameMatch {
  std::size_t truth = 0;          // truth records in the frame range
  std::size_t estimate = 0;       // estimate records in the frame range
  std::size_t outside_range = 0;  // records (both sides) outside [first_frame, last_frame]
  std::size_t common = 0;         // frame numbers on both sides
  std::size_t skipped = 0;        // common frames left out by `skip`
  std::vector<long> truth_only;
  std::vector<long> estimate_only;
  // Common frames with no joint name on both sides (e.g. an empty truth frame).
  std::vector<long> no_common_joints;
  std::vector<long> evaluated;  // ascending
};

struct EvalReport {
  // Over every joint of every evaluated frame (m).
  Statistics joint_error;
  // Over every segment of every evaluated frame; absent when no segment name is
  // on both sides (e.g. a truth file with joints only).
  std::optional<Statistics> center_error;     // m
  std::optional<Statistics> angle_error_deg;  // degrees
  // Present when EvalOptions::relative_to is set (m).
  std::optional<Statistics> relative_joint_error;
  std::string relative_to;

  FrameMatch frames;
  std::map<std::string, Statistics> per_joint;
  std::map<std::string, SegmentErrors> per_segment;  // segments on both sides only
  // Names seen on one side only in the evaluated frames (never matched), so that
  // a naming mismatch between truth and estimate is visible.
  std::vector<std::string> truth_only_joints, estimate_only_joints;

  // Mean joint error of each evaluated frame (m), aligned with frames.evaluated.
  std::vector<double> per_frame_joint_error;
  double lost_threshold = 0.15;
  // Evaluated frames with per-frame mean joint error > lost_threshold.
  std::vector<long> lost_frames;

  // The tracker's own "lost" flags (the estimate's quality.lost, quality.hpp)
  // against truth-lost (lost_frames), over the evaluated frames whose estimate
  // has a quality block; absent when none has. A flagged frame that is
  // truth-lost is a true positive.
  struct FlagAgreement {
    std::size_t frames = 0;  // evaluated frames with a flag
    std::size_t true_positive = 0, false_positive = 0, false_negative = 0, true_negative = 0;
    std::vector<long> flagged;  // frames flagged lost
    // TP / (TP + FP) and TP / (TP + FN); absent when the denominator is 0.
    std::optional<double> precision() const;
    std::optional<double> recall() const;
  };
  std::optional<FlagAgreement> lost_flags;
};

// The reference joint EvalOptions::relative_to "auto" stands for: "pelvis" when
// every record of both sides has that joint (the human body models), else ""
// (none; e.g. the hand).
std::string auto_reference_joint(const std::vector<PoseRecord>& truth, const std::vector<PoseRecord>& estimate);

// Throws OptionError for invalid options and InputError (naming truth_name or
// estimate_name) when: a frame number appears twice on one side; no frame is in
// common; no joint is in common in any common frame; a coordinate is not
// finite; a segment rotation is not a rotation (tolerance 1e-3); relative_to is
// missing from an evaluated frame.
EvalReport evaluate(const std::vector<PoseRecord>& truth, const std::vector<PoseRecord>& estimate,
                    const EvalOptions& options = {});

// A readable report in centimetres and degrees: the overall joint, centre and
// angle statistics (mean, RMS, median, mode, 95th, max, count), frame counts,
// lost frames, per-joint and per-segment rows, and, when relative_to is set, a
// HumanEva-style table (mean, RMS, 95th; relative and absolute) as table 1.
std::string format_table(const EvalReport& report);

// The report as one JSON object (metres and degrees; "kcgmm eval --json"):
//   joint_error, center_error, angle_error_deg: {mean, rms, median, mode, p95,
//     max, count} (center/angle null when no segment is in common);
//   frames: {truth, estimate, outside_range, common, skipped, evaluated,
//     truth_only, estimate_only, no_common_joints (counts), truth_only_list,
//     estimate_only_list, no_common_joints_list, evaluated_list (frame numbers)};
//   per_joint: {name: stats}; per_segment: {name: {center_error, angle_error_deg}};
//   lost_frames (count), lost_frame_list, per_frame_joint_error (array of m,
//     aligned with frames.evaluated_list);
//   relative_joint_error: stats, only when relative_to is set;
//   lost_flags: {frames, true_positive, false_positive, false_negative,
//     true_negative, precision, recall (null when undefined), flagged_list},
//     only when the estimate has quality blocks.
std::string to_json(const EvalReport& report);

}  // namespace kcgmm
