// The start pose of the commands that track (track, pipeline): from an init
// file (joints only: segment lengths calibrated to them first), or, without
// one, found from the voxels by auto_initialize(). One definition of both.
#pragma once

#include <kcgmm/core/auto_init.hpp>
#include <kcgmm/core/calibrate_widths.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/initialize.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

namespace kcgmm::cli {

inline constexpr const char* kInitHelp =
    "start pose for the first frame: a pose JSON object with every segment (e.g. init.json from synth), or with only "
    "\"joints\" (the model is placed on them); 'auto' or left out: found from the voxels (human body models; "
    "docs/auto-init.md)";
inline constexpr const char* kInitAsGivenHelp =
    "keep the init's left and right as given (default: a pair of limbs whose joints fit the model far better "
    "with left and right exchanged, e.g. the arms of a keypoint tool's slip, is taken exchanged, and said so)";
inline constexpr const char* kSubjectHeightHelp =
    "the subject's standing height (m), when it is known: the body found without --init gets its segment lengths "
    "scaled to it instead of searched on the hull (which masks that miss parts of the body, or ghost volumes, "
    "mislead: docs/auto-init.md); 0.9-2.5 m, 0: unknown";

// --subject-height sizes the body auto-init finds; with --init the joints size it.
inline void check_subject_height(double height, bool auto_init, bool no_calibrate) {
  if (height == 0) return;
  if (!auto_init)
    throw OptionError("--subject-height sizes the body found without --init; with --init the init's joints size it");
  if (no_calibrate) throw OptionError("--subject-height and --no-calibrate exclude each other (it scales the model)");
  AutoInitOptions o;
  o.subject_height = height;
  if (const std::string why = o.validate(); !why.empty()) throw OptionError("--subject-height: " + why);
}

inline constexpr const char* kNoCalibrateHelp =
    "keep the model's segment sizes (default: lengths scaled to the init joints, or to the hull's height without "
    "--init, and widths measured on the hull: --calibrate-widths)";
inline constexpr const char* kCalibrateWidthsHelp =
    "segments widened to the hull's spread across their axis, measured on the first fitted frames (--width-frames); "
    "the run then tracks again from the first frame's fit (docs/auto-init.md): 'auto': a human body's torso, thighs "
    "and shins, none for other models; 'none'; or segment names separated by commas. Off with --no-calibrate";
inline constexpr const char* kWidthFramesHelp = "fitted frames the --calibrate-widths spread is measured on";
inline constexpr const char* kWidthMaxScaleHelp =
    "the widest a --calibrate-widths segment is made, as a factor of the model's width (a ratio beyond it is taken "
    "for a ghost volume or a wrong fit)";

inline constexpr const char* kJointConventionHelp =
    "convention of the reported joints: 'init' (default when --init has joints only, no segments): each joint is moved "
    "by its offset "
    "from the init's joint of that name, measured in its segment's frame on the first frame fitted from the init and "
    "printed (offsets longer than 0.75 of the segment are refused; with --recovery, none when the first frame's search "
    "replaces the init's fit); 'init-pose': the same offsets measured on the init "
    "pose itself; 'model': the model's own joints. Without --init, always the model's";

inline constexpr const char* kConventionFramesHelp =
    "with --init of joints as JSON lines (one record per frame, its \"frame\"): the joint convention is measured on "
    "the init's records of the first N frames from its first one, each offset's components the median over them (as "
    "OpenSim's scaling averages its markers over a time range); 1: the first record alone";

inline constexpr const char* kConventionSidesHelp =
    "with --init of joints: 'pooled' (default): a left and a right joint's offsets (left_knee, right_knee) are "
    "averaged as mirror images across the body's mid-plane when the model is symmetric (the body models), averaging "
    "one frame's fit noise over the two sides of a skeleton defined alike on both; 'own': each side's offset as "
    "measured (a body held "
    "differently on its two sides throughout, e.g. a fighting stance)";

// --convention-sides: the JointConventionOptions it names.
inline JointConventionOptions convention_sides(const std::string& choice) {
  if (choice != "pooled" && choice != "own")
    throw OptionError("--convention-sides: expected pooled or own, got '" + choice + "'");
  JointConventionOptions o;
  o.pool_sides = choice == "pooled";
  return o;
}

inline bool is_auto_init(const std::string& init) { return init.empty() || init == "auto"; }

// --convention-frames needs an init file of joints and the init's convention.
inline void check_convention_frames(std::size_t n, const std::string& init, const std::string& choice) {
  if (n <= 1) return;
  if (is_auto_init(init)) throw OptionError("--convention-frames: needs --init FILE with joints (JSON lines)");
  if (choice == "model" || choice == "init-pose")
    throw OptionError("--convention-frames: measured on frames fitted from the init, so not with --joint-convention " +
                      choice);
}

inline StartingPoint start_from_file(const Model& model, const std::string& init_file, bool calibrate, bool check_sides,
                                     bool quiet, const char* who, std::size_t convention_frames = 1) {
  StartingPoint start = starting_point_from_file(model, init_file, calibrate, check_sides, convention_frames);
  if (convention_frames > 1 && !quiet)
    std::fprintf(stderr, "%s: %s: %zu later records within %zu frames of the first for the joint convention\n", who,
                 init_file.c_str(), start.later_joints.size(), convention_frames);
  if (!quiet)
    for (const ExchangedSides& e : start.exchanged)
      std::fprintf(stderr, "%s: %s (--init-as-given keeps them)\n", who, describe(e, init_file).c_str());
  if (start.calibration && !quiet)
    std::fprintf(stderr, "%s: %s\n", who, describe(start.model, *start.calibration).c_str());
  return start;
}

// From the voxels (auto_initialize): the model scaled to the hull.
inline StartingPoint start_from_voxels(const Model& model, const FrameSource& frames, const TrackOptions& options,
                                       bool calibrate, bool quiet, double subject_height = 0) {
  AutoInitOptions auto_options;
  auto_options.em = options.em;
  auto_options.scale_lengths = calibrate;
  auto_options.subject_height = subject_height;
  AutoInit found = auto_initialize(model, frames, options.first_frame, auto_options);
  if (!quiet) std::fprintf(stderr, "%s\n", describe(found.report).c_str());
  return StartingPoint{std::move(found.model), std::move(found.pose), std::nullopt, {}, {}, {}};
}

// What --calibrate-widths, --width-frames and --width-max-scale ask of `model`
// (checked before anything is read).
inline WidthCalibrationOptions width_calibration(const std::string& choice, std::size_t frames, double max_scale,
                                                 const Model& model) {
  WidthCalibrationOptions widths;
  widths.frames = frames;
  widths.max_scale = max_scale;
  if (choice == "auto") return widths.segments = default_width_segments(model), widths;
  if (choice == "none") return widths;
  for (std::size_t from = 0; from <= choice.size();) {
    const std::size_t comma = std::min(choice.find(',', from), choice.size());
    if (comma > from) widths.segments.push_back(choice.substr(from, comma - from));
    from = comma + 1;
  }
  if (widths.segments.empty()) throw OptionError("--calibrate-widths: expected auto, none or segment names");
  if (const std::string why = widths.validate(model); !why.empty()) throw OptionError("--calibrate-widths: " + why);
  return widths;
}

// The start's model with the widths measured on the hull (calibrate_widths.hpp),
// printed unless quiet; unchanged without `calibrate` (--no-calibrate). Returns
// the measuring run's fit of the first frame, where the widened run starts.
inline std::optional<Pose> calibrate_start_widths(StartingPoint& start, const WidthCalibrationOptions& widths,
                                                  bool calibrate, const FrameSource& frames,
                                                  const TrackOptions& options, bool quiet, const char* who) {
  if (!calibrate || widths.segments.empty()) return std::nullopt;
  WidthCalibrationReport report;
  start.model = calibrate_widths(start.model, frames, start.pose, options, widths, &report);
  if (!quiet) {
    std::fprintf(stderr, "%s: %s\n", who, describe(start.model, report).c_str());
    if (const double w = options.em.effective_outlier_weight(); w > 0)
      std::fprintf(stderr, "%s: outlier component on, weight %g%s\n", who, w,
                   options.em.estimate_outlier_weight ? " (estimated from there)" : "");
  }
  return report.first_fit;
}

// The reported joints' convention (joint_convention.hpp): `choice` "init" or
// "init-pose" with an init of joints only, else the model's (an init with every
// segment is a pose of the model). The offsets are
// printed unless quiet.
inline JointConvention joint_convention(const std::string& choice, const StartingPoint& start,
                                        const FrameSource& frames, const TrackOptions& options, bool quiet,
                                        const char* who, const JointConventionOptions& sides = {}) {
  if (choice != "model" && choice != "init" && choice != "init-pose")
    throw OptionError("--joint-convention: expected model, init or init-pose, got '" + choice + "'");
  if (choice == "model" || start.joints.empty()) return {};
  JointConvention convention = choice == "init-pose"
                                   ? estimate_joint_convention(start.model, start.pose, start.joints, sides)
                                   : joint_convention_from_init(start.model, frames, start.pose, options, start.joints,
                                                                sides, start.later_joints);
  if (!quiet) std::fprintf(stderr, "%s: %s\n", who, describe(start.model, convention).c_str());
  return convention;
}

// The start made ready to track, in this order: the widths measured on the
// hull; the reported joints' convention, measured from the init's own pose with
// the widened model (from the first fit instead, a wrong init — turned, limbs
// swapped — that the first frame's recovery search corrects would give offsets
// as long as a thigh); then the start moved to the first fit. Returns the
// convention for TrackOptions::joint_convention.
inline JointConvention prepare_start(StartingPoint& start, const WidthCalibrationOptions& widths, bool calibrate,
                                     const std::string& convention_choice, const FrameSource& frames,
                                     const TrackOptions& options, bool quiet, const char* who,
                                     const JointConventionOptions& sides = {}) {
  const std::optional<Pose> first_fit = calibrate_start_widths(start, widths, calibrate, frames, options, quiet, who);
  JointConvention convention = joint_convention(convention_choice, start, frames, options, quiet, who, sides);
  if (first_fit) start.pose = *first_fit;
  return convention;
}

}  // namespace kcgmm::cli
