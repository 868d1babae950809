// Automatic initialisation of a human body from the voxels alone (no init file).
//
// The route (src/track/auto_init.cpp):
//  1. The first non-empty frame of the range (empty ones are skipped and
//     counted). Its hull must look like one standing-size body: height
//     (world Z up) within [min_height, max_height] and horizontal extent at most
//     max_width, else InputError naming the frame and what was found.
//  2. Size: the whole model (lengths, widths, anchors, sites) is scaled by the
//     median hull height (z extent) over the first `motion_frames` non-empty
//     frames over the model's rest height (the joint-free counterpart of
//     calibrate_lengths()); after the search (3.) once more so that the best
//     fit's own pose spans the first hull's height (a bent body is shorter than
//     its rest height).
//  3. Hypotheses: the model upright, its torso over the centroid of the hull's
//     torso band (45–70 % of the height), feet on the hull's floor, turned about
//     the vertical every yaw_step_deg and to the two directions of the torso
//     band's principal axis, with every combination of arm poses (down, A-pose,
//     T-pose, forward) and leg poses (together, either leg forward, apart). Each
//     is refined by `search_iterations` EM iterations on a subsample; the
//     `refine` best are refined further on the whole frame. Score: the penalised
//     log-likelihood per point plus the share of points the fit explains
//     (within Mahalanobis distance 3 of some component).
//  4. The choice, by the motion: every refined hypothesis (and the best one
//     turned 180° when none faces more than 90° away from it) is tracked over
//     the first `motion_frames` frames; the largest summed objective wins. One
//     frame's score cannot tell an arm beside the torso from one in a ghost
//     volume behind it; the following frames can. The same track settles front
//     and back — a knee or an elbow bends one way only, feet point forward.
//
// Needs a human body model (segments torso, head and left_/right_ upper_arm,
// lower_arm, thigh, shin: `body`, `body19`); other models are refused with an
// OptionError saying so.
#pragma once

#include <kcgmm/core/fit.hpp>
#include <kcgmm/core/track.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace kcgmm {

struct AutoInitOptions {
  EmOptions em;                      // the tracking's options (max_iterations is replaced below)
  double yaw_step_deg = 30;          // yaw grid of the hypotheses
  int search_iterations = 4;         // EM iterations per hypothesis on the subsample
  std::size_t search_points = 3000;  // subsample for the search (0: every point)
  int refine = 6;                    // best hypotheses refined on the whole frame
  int refine_iterations = 40;
  int motion_frames = 10;                                      // frames tracked to settle front/back (≥ 1)
  double explained_weight = 1.0;                               // score = F/N + weight · explained share
  double min_height = 0.9, max_height = 2.5, max_width = 3.0;  // m: what a body can be
  bool scale_lengths = true;                                   // false: keep the model's segment lengths
  // The subject's standing height (m) when it is known (0: unknown): the
  // lengths are scaled to it instead of searched on the hull (the widths are
  // still searched). Within [min_height, max_height]; needs scale_lengths
  // (validate() refuses it without).
  double subject_height = 0;
  // Length scales tried from the height's up (× each factor: a posed body is
  // no taller than at rest, so the height's scale is a lower bound) and width
  // factors of the cylinders (torso, limbs), each on the `scale_candidates`
  // best hypotheses; the best score wins (both empty: the height's scale alone).
  std::vector<double> scale_factors = {1.0, 1.03, 1.06, 1.09, 1.12, 1.15};
  std::vector<double> width_factors = {1.0, 1.2, 1.4, 1.6, 1.8};
  bool keep_widths = false;  // track with the found widths (else the model's)
  int scale_candidates = 1;
  std::string validate() const;  // empty when valid, else the reason
};

struct AutoInitHypothesis {
  std::string name;       // e.g. "yaw 120 deg, arms A-pose, legs left forward"
  double yaw_deg = 0;     // the start's turn about Z (0: the model's rest, facing -y)
  double facing_deg = 0;  // after refinement: heading of the torso's front, atan2(y, x) in the world
  double score = 0;       // log_likelihood_per_point... see AutoInitOptions::explained_weight
  double objective_per_point = 0;
  double explained = 0;  // share of points within Mahalanobis distance 3
};

// A hull holding more than this many times the body's volume is mostly not
// the body: a warning says the start is a guess (AutoInitReport::warnings).
// On their first frames the rendered clips' 4-camera hulls hold 1.1 times, the
// capture sample's 1.6, a 3-camera rig's 1.5, the real footage's colour hull
// 2.7, and a 2-camera hull of the walk 6.4 (docs/auto-init.md).
inline constexpr double kFatHullRatio = 4.0;

struct AutoInitReport {
  std::size_t frame = 0;          // the frame the start pose fits (first non-empty)
  std::size_t skipped_empty = 0;  // empty frames skipped before it
  std::size_t points = 0;         // its points
  double hull_height = 0;         // m, median over the motion frames
  double model_height = 0;        // m, the model's rest height before scaling
  double scale = 1;               // segment-length scale applied
  double subject_height = 0;      // m, the given height that set it (AutoInitOptions::subject_height), else 0
  double width_scale = 1;         // the cylinders' width factor that fit best (applied if keep_widths)
  // The start frame's hull (points × voxel³; 0 when its points have no voxel
  // size) and the body's volume at the chosen lengths with the model's own
  // widths (the segments' shapes summed), m³. A hull over kFatHullRatio times
  // the body adds a warning.
  double hull_volume = 0, body_volume = 0;
  struct ScaleScore {
    double scale, width, score, objective_per_point, explained;
  };
  std::vector<ScaleScore> scale_scores;  // each scale tried and its best score
  std::size_t hypotheses = 0;            // tried
  AutoInitHypothesis chosen;             // the largest summed objective over the motion frames
  AutoInitHypothesis flipped;            // the best of those facing the other way (or the chosen turned)
  std::size_t motion_frames = 0;         // frames each candidate was tracked over
  std::size_t candidates_tracked = 0;    // candidates tracked over them
  double motion_objective_chosen = 0, motion_objective_flipped = 0;  // summed over them
  double seconds = 0;
  // What makes the start doubtful, one sentence each: the size search ended
  // at its limit (the longest segments or the widest cylinders it tries), so
  // the hull did not show the body's size (masks missing parts of the body,
  // ghost volumes). describe() prints them. Both limits at once: the lengths
  // were taken back to the hull's height (`scale`), and the sentence says so.
  std::vector<std::string> warnings;
};

struct AutoInit {
  Model model;  // the model with its lengths scaled to the hull
  Pose pose;    // the start pose for frame report.frame
  AutoInitReport report;
};

// Whether auto_initialize() supports the model (a human body); when not, `why`
// (if given) says what is missing.
bool supports_auto_init(const Model& model, std::string* why = nullptr);

// Searches frames [first, frames.size()) for the first non-empty one and
// initialises there (see above). Throws OptionError for an unsupported model or
// bad options, InputError(frame name, ...) when every frame is empty or the
// hull cannot be a body.
AutoInit auto_initialize(const Model& model, const FrameSource& frames, std::size_t first = 0,
                         const AutoInitOptions& options = {});

// One frame only (no front/back test over the following frames).
AutoInit auto_initialize(const Model& model, const PointSet& points, const AutoInitOptions& options = {});

// Two lines for stderr: the chosen hypothesis, its score and the front/back test.
std::string describe(const AutoInitReport& report);

}  // namespace kcgmm
