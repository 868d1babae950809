// The EM and tracking options (M-step, iterations, convergence, constraint
// weight, joint limits, temporal prior, outlier component, motion prediction,
// lost rule), shared by every command that tracks (track, pipeline, demo): one
// definition of their flags, help and defaults (TrackOptions'). docs/cli.md.
#pragma once

#include "vocabulary.hpp"

#include <kcgmm/core/calibrate_widths.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/track.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>

namespace kcgmm::cli {

// "--outlier-weight": a number W (fixed w; 0 off), "auto" (estimated by EM from
// 0.05) or "auto:W" (estimated from W).
inline void parse_outlier_weight(const std::string& text, EmOptions& em) {
  const auto number = [&](const std::string& s) {
    std::size_t used = 0;
    double v = -1;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || !(v >= 0 && v < 1))
      throw OptionError("--outlier-weight: expected a number in [0, 1), 'auto' or 'auto:W', got '" + text + "'");
    return v;
  };
  if (text == "auto") {
    em.estimate_outlier_weight = true;
    em.outlier_weight = 0.05;
  } else if (text.rfind("auto:", 0) == 0) {
    em.estimate_outlier_weight = true;
    em.outlier_weight = number(text.substr(5));
    if (em.outlier_weight == 0) throw OptionError("--outlier-weight auto:W needs W > 0");
  } else {
    em.estimate_outlier_weight = false;
    em.outlier_weight = number(text);
  }
  em.outlier_with_paper_m_step = true;  // asked explicitly: also with --m-step paper
}

// `m_step` is parsed into track.em.m_step by the command (parse_m_step) once
// the options are read; `given` records the options given whose default a body
// run with calibrated widths changes (with_width_defaults, calibrate_widths.hpp).
inline void add_em_options(CLI::App* cmd, TrackOptions& track, std::string& m_step, GivenWidthEmOptions& given) {
  EmOptions& em = track.em;
  add_m_step_option(cmd, m_step);
  cmd->add_option("--max-iterations", em.max_iterations, "EM iterations per frame at most")->capture_default_str();
  cmd->add_option("--tolerance", em.tolerance,
                  "converged when one EM step changes the penalised log-likelihood by less than this times its value")
      ->capture_default_str();
  char width_tolerance[32];
  std::snprintf(width_tolerance, sizeof width_tolerance, "%g", WidthCalibrationOptions{}.parameter_tolerance);
  cmd->add_option("--parameter-tolerance", em.parameter_tolerance,
                  std::string("also converged when one EM step moves every segment (centre and axis ends) by less "
                              "than this many voxels (0: off; default: ") +
                      width_tolerance + " for a body whose widths are calibrated (--calibrate-widths), else 0)")
      ->each([&given](const std::string&) { given.parameter_tolerance = true; });
  cmd->add_option("--constraint-weight", em.constraint_weight,
                  "multiplies every joint constraint's precision (0: plain GMM)")
      ->capture_default_str();
  cmd->add_option_function<std::string>(
      "--acceleration", [&em](const std::string& v) { em.acceleration = parse_acceleration(v); },
      std::string("EM acceleration: 'squarem' (extrapolates every two EM steps, kept only when the objective "
                  "does not fall) or 'none' (plain EM); default M-step only (default: ") +
          to_string(em.acceleration) + ")");
  cmd->add_option("--joint-limit-sigma", em.joint_limit_sigma,
                  "soft joint range-of-motion limits from the model's range_deg: std. dev. (radians) of the Gaussian "
                  "tail outside a range (0: off; default M-step only)")
      ->capture_default_str();
  cmd->add_option("--temporal-sigma", em.temporal_sigma,
                  "temporal prior: std. dev. (m) of each segment centre's move from the previous frame's estimate "
                  "(0: off; default M-step only)")
      ->capture_default_str();
  char width_outlier[32];
  std::snprintf(width_outlier, sizeof width_outlier, "%g", WidthCalibrationOptions{}.outlier_weight);
  cmd->add_option_function<std::string>(
      "--outlier-weight",
      [&em, &given](const std::string& v) {
        parse_outlier_weight(v, em);
        given.outlier_weight = true;
      },
      std::string("outlier component: a uniform density over the frame's occupied box with weight W (fixed), 'auto' "
                  "(W estimated by EM from 0.05) or 'auto:W' (from W); 0: off. Off with --m-step paper unless given "
                  "(default: ") +
          width_outlier + " for a body whose widths are calibrated (--calibrate-widths), else 0)");
  cmd->add_option("--motion-prediction", track.motion_prediction,
                  "warm start moved on by this times each segment's motion between the last two frames "
                  "(1: constant velocity, 0: off, the paper's start)")
      ->capture_default_str();
  cmd->add_flag("--full-fit-when-lost,!--no-full-fit-when-lost", track.full_fit_when_lost,
                "a frame the parameter test stopped and the lost rule flags is fitted on by the objective test "
                "alone (default: on)");
  cmd->add_option("--lost-min-explained", track.lost_rule.min_explained,
                  "lost rule: a frame is lost when fewer than this share of its points lie within 3 sigma "
                  "(Mahalanobis) of some segment")
      ->capture_default_str();
  cmd->add_option("--lost-max-limit", track.lost_rule.max_limit_displacement,
                  "lost rule: ... or when a joint is bent so far beyond its range of motion that its segment's "
                  "end moves more than this (m; 0: not judged)")
      ->capture_default_str();
  cmd->add_option("--lost-min-support", track.lost_rule.min_support,
                  "lost rule: ... or when a segment holds fewer than this share of the points its volume predicts")
      ->capture_default_str();
}

// --recovery and its trigger, shared by track and pipeline.
inline void add_recovery_options(CLI::App* cmd, RecoveryOptions& recovery) {
  cmd->add_flag("--recovery,!--no-recovery", recovery.enabled,
                "when a frame goes bad (objective per point drops), and on the first frame, refit from the last good "
                "pose turned 180 deg and with the limbs swapped; keep the best over the next frames (marked "
                "\"recovered\"); on by default, --no-recovery turns it off");
  cmd->add_flag("--recovery-on-lost,!--no-recovery-on-lost", recovery.on_lost,
                "with --recovery: also search where the lost rule starts flagging frames (default: off; measured "
                "worse on well-tracked clips, docs/measurements.md)");
  cmd->add_option("--recovery-every", recovery.check_every,
                  "with --recovery: also search every this many frames (0: only on a drop and the first frame)")
      ->capture_default_str();
  cmd->add_flag("--recovery-first,!--no-recovery-first", recovery.check_first,
                "with --recovery: search on the first fitted frame too (default: on)");
  cmd->add_option("--recovery-lost-every", recovery.lost_every,
                  "with --recovery: while the lost rule flags frames, search every this many frames (0: off)")
      ->capture_default_str();
  cmd->add_option("--recovery-turns", recovery.turns_deg,
                  "with --recovery: also refit the current estimate turned about the vertical by each of these angles "
                  "(degrees, e.g. -40 40) at every search");
  cmd->add_option("--recovery-min-gain", recovery.min_gain_per_point,
                  "with --recovery: a start replaces the current estimate only when it fits the frame and the "
                  "look-ahead better by this many nats per point")
      ->capture_default_str();
  cmd->add_flag("--recovery-look-alikes,!--no-recovery-look-alikes", recovery.look_alikes,
                "with --recovery: search the 180 deg turned and mirrored look-alikes (default: on)");
  cmd->add_option("--recovery-hull-every", recovery.hull_every,
                  "with --recovery: while the lost rule flags frames, search the body on the hull as without --init "
                  "(the model's size kept) on the Nth flagged frame in a row and every N flagged frames after "
                  "(0: never)")
      ->capture_default_str();
  cmd->add_flag("--recovery-hull-search,!--no-recovery-hull-search", recovery.hull_search,
                "with --recovery: when the first frame's search rejects the init, also search the body as without "
                "--init, and start from its choice when it fits the first 10 frames better by the --recovery-min-gain "
                "margin (default: on)");
}

// The limb search (LimbSearchOptions), shared by track and pipeline.
inline void add_limb_search_options(CLI::App* cmd, LimbSearchOptions& limb) {
  cmd->add_flag("--limb-search,!--no-limb-search", limb.enabled,
                "when a forearm or shin holds too few of the points its volume predicts, refit that limb twisted "
                "about its upper arm's or thigh's axis and with its elbow or knee straightened, and keep the better "
                "fit; also re-aim limbs at unexplained "
                "voxels, and bring a joint bent beyond its range by more than --lost-max-limit back into it on the "
                "frame it happens (default: on; docs/measurements.md, Limb search)");
  cmd->add_option("--limb-twists", limb.twists_deg, "limb search: the twists tried (degrees)")->capture_default_str();
  cmd->add_option("--limb-min-support", limb.min_support,
                  "limb search: searched when the forearm or shin holds fewer than this share of its expected points")
      ->capture_default_str();
  cmd->add_option("--limb-min-unexplained", limb.min_unexplained,
                  "limb search: also searched (twisted and re-aimed) when a cluster of unexplained voxels within the "
                  "limb's reach holds this share of the points its forearm/shin and hand/foot predict (0: off)")
      ->capture_default_str();
  cmd->add_option("--limb-every", limb.every, "limb search: at most one search every this many frames")
      ->capture_default_str();
  cmd->add_flag("--limb-search-at-loss,!--no-limb-search-at-loss", limb.at_loss,
                "limb search: a limb that had its support on the frame before is searched on the frame it loses "
                "it, --limb-every or not (default: on)");
  cmd->add_option("--limb-min-gain", limb.min_gain_per_point,
                  "limb search: a twist is kept when it fits the frame and the look-ahead better by this many nats "
                  "per point")
      ->capture_default_str();
  cmd->add_option("--limb-min-gain-silhouettes", limb.min_gain_with_images,
                  "limb search with silhouettes (pipeline; track with --cameras and --silhouettes): a start better "
                  "by only this many nats per point is kept when the silhouettes agree better with it (the "
                  "projected model's mean IoU rises; docs/measurements.md)")
      ->capture_default_str();
}

}  // namespace kcgmm::cli
