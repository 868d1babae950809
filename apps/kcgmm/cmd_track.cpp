// kcgmm track: fit the model to every frame of a sequence, streaming poses.
#include "camera_options.hpp"
#include "commands.hpp"
#include "prior_options.hpp"
#include "progress.hpp"
#include "read_options.hpp"
#include "start_pose.hpp"
#include "stream_options.hpp"
#include "vocabulary.hpp"

#include <kcgmm/carve/silhouette_agreement.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/resume.hpp>
#include <kcgmm/core/track.hpp>

#include <cstdio>
#include <memory>

namespace kcgmm::cli {

namespace {

struct TrackArgs {
  std::string model = "hand", frames, init, out, m_step = "default", stream, joint_convention = "init",
              calibrate_widths = "auto", convention_sides = "pooled";
  std::size_t width_frames = WidthCalibrationOptions{}.frames;
  std::size_t convention_frames = 1;
  double width_max_scale = WidthCalibrationOptions{}.max_scale;
  TrackOptions options;
  FrameReadOptions read;
  std::vector<double> origin;
  bool quiet = false, no_calibrate = false, init_as_given = false, force = false, resume = false;
  GivenWidthEmOptions given;
  double max_memory_mb = 0, subject_height = 0;
  CameraArgs cameras;       // with silhouettes: the limb search's silhouette agreement
  std::string silhouettes;  // DIR/<camera>/<frame>.png, frame = the voxel frame's stem
};

void run_track(const TrackArgs& a) {
  const Model model = resolve_model(a.model);
  TrackOptions options = a.options;
  options.em.m_step = parse_m_step(a.m_step);
  if (const std::string why = options.validate(); !why.empty()) throw OptionError(why);
  FrameReadOptions read = a.read;
  if (a.origin.size() == 3) read.origin = Vec3(a.origin[0], a.origin[1], a.origin[2]);
  apply_max_memory(a.max_memory_mb, read);
  if (const std::string why = read.validate(); !why.empty()) throw OptionError(why);
  const WidthCalibrationOptions widths =
      width_calibration(a.calibrate_widths, a.width_frames, a.width_max_scale, model);
  if (!a.no_calibrate) options.em = with_width_defaults(options.em, widths, a.given);
  if (a.force && a.resume) throw OptionError("--force and --resume exclude each other");
  check_subject_height(a.subject_height, is_auto_init(a.init), a.no_calibrate);
  check_convention_frames(a.convention_frames, a.init, a.joint_convention);
  const std::unique_ptr<PoseStream> stream = open_stream(a.stream);
  const auto frames = open_frames(a.frames, read);
  if (is_auto_init(a.init)) refuse_output_over_input(a.out, a.frames, *frames);
  else refuse_output_over_input(a.out, a.init, *frames);
  StartingPoint start =
      is_auto_init(a.init)
          ? start_from_voxels(model, *frames, options, !a.no_calibrate, a.quiet, a.subject_height)
          : start_from_file(model, a.init, !a.no_calibrate, !a.init_as_given, a.quiet, "track", a.convention_frames);
  options.joint_convention = prepare_start(start, widths, !a.no_calibrate, a.joint_convention, *frames, options,
                                           a.quiet, "track", convention_sides(a.convention_sides));
  if (!a.silhouettes.empty()) {
    std::vector<std::string> warnings;
    options.image_agreement =
        silhouette_agreement_from_folder(start.model, a.cameras.read(), a.silhouettes, *frames, &warnings);
    for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  }
  std::vector<PoseRecord> done;  // the records a resumed run continues after
  if (a.resume) {
    // Checked (model, options, frame sources: resume.hpp), torn tail cut, appended.
    done = cut_torn_tail(a.out);
    const ResumePoint point = check_resume(start.model, *frames, start.pose, options, done, a.out);
    const std::size_t end =
        options.max_frames > 0 ? std::min(frames->size(), options.first_frame + options.max_frames) : frames->size();
    if (point.next_frame >= end) {
      if (!a.quiet)
        std::fprintf(stderr, "track: %s already holds every frame (%zu); nothing to resume\n", a.out.c_str(),
                     point.done);
      return;
    }
    options.first_frame = point.next_frame;
    options.max_frames = end - point.next_frame;
    if (!a.quiet)
      std::fprintf(stderr, "track: resuming %s after %zu frames, at frame %zu\n", a.out.c_str(), point.done,
                   point.next_frame);
  } else if (!a.force) {
    PoseWriter refuse_existing(a.out, PoseWriter::Mode::create);  // an existing poses file: refused
  }
  Progress progress("track", a.quiet);
  FrameWarnings warnings(a.quiet);
  std::size_t empty = 0;
  const TrackSummary summary = track_to_file(
      start.model, *frames, TrackStart(start.pose, done, a.out), options, a.out,
      [&](const FrameResult& r) {
        if (r.empty) ++empty;
        warnings.print(r);
      },
      [&](std::size_t done, std::size_t total) { progress.update(done, total); }, /*append=*/a.resume, stream.get());
  char line[256];
  std::snprintf(line, sizeof line,
                "%zu frames, mean objective %.6g, mean %.1f iterations (%.1f E-steps), %zu warnings, %zu empty, %zu "
                "flagged lost, %.2f s (%.1f frames/s) -> %s",
                summary.frames, summary.mean_objective, summary.mean_iterations, summary.mean_e_steps, summary.warnings,
                empty, summary.lost_frames, summary.seconds,
                summary.seconds > 0 ? summary.frames / summary.seconds : 0.0, a.out.c_str());
  std::string text = line;
  if (options.recovery.enabled || summary.searches > 0)
    text += " (" + std::to_string(summary.searches) + " searches, " + std::to_string(summary.recovered_frames) +
            " frames recovered)";
  warnings.finish();
  progress.summary(text);
  stream_summary(stream.get(), a.quiet);
}

void add_track(CLI::App& app) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* cmd =
      app.add_subcommand("track",
                         "Track a sequence of frames: each frame's EM starts from the previous estimate.\n"
                         "Writes one JSON line per frame (schema kcgmm.pose/1, metres) as soon as it is done.");
  cmd->add_option("--model", args->model, "built-in model name (hand, body, ...) or a model file (YAML)")
      ->capture_default_str();
  cmd->add_option("--frames", args->frames, "directory of frame files (sorted by name) or a glob")->required();
  cmd->add_option("--init", args->init, kInitHelp);
  cmd->add_option("--out", args->out,
                  "output poses, JSON lines (an existing file is refused unless --force or --resume)")
      ->required();
  cmd->add_flag("--force", args->force, "overwrite an existing --out file");
  add_stream_option(cmd, args->stream);
  cmd->add_flag("--resume", args->resume,
                "continue an interrupted run in --out: checks that its records are of this model, options and frames "
                "(the last one is tracked again), cuts a torn last line, then appends the frames after it");
  add_em_options(cmd, args->options, args->m_step, args->given);
  cmd->add_option("--threads", args->options.em.threads, "threads for the E-step (0: all)")->capture_default_str();
  cmd->add_option("--first", args->options.first_frame, "index of the first frame to track")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--count", args->options.max_frames, "number of frames to track (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-points", args->read.max_points,
                  "subsample each frame to at most this many points (0: all; see docs/input-formats.md)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  add_max_memory_option(cmd, args->max_memory_mb);
  cmd->add_option("--voxel-size", args->read.voxel_size,
                  "voxel size (m) of .npy occupancy grids, overriding their sidecar JSON");
  cmd->add_option("--origin", args->origin, "origin x y z (m) of .npy occupancy grids, overriding their sidecar JSON")
      ->expected(3);
  cmd->add_option("--vdb-grid", args->read.vdb_grid,
                  "name of the grid to read from .vdb frames (default: the first float/bool grid)");
  cmd->add_option("--fps", args->options.frame_rate,
                  "capture rate (Hz): each record gets \"time\" = frame index / fps (0: unknown, no time; the "
                  "TRC/MOT/C3D exports then need their own --fps)")
      ->capture_default_str();
  cmd->add_flag("--no-calibrate", args->no_calibrate, kNoCalibrateHelp);
  cmd->add_option("--subject-height", args->subject_height, kSubjectHeightHelp);
  cmd->add_flag("--init-as-given", args->init_as_given, kInitAsGivenHelp);
  cmd->add_option("--calibrate-widths", args->calibrate_widths, kCalibrateWidthsHelp)->capture_default_str();
  cmd->add_option("--width-frames", args->width_frames, kWidthFramesHelp)
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--width-max-scale", args->width_max_scale, kWidthMaxScaleHelp)
      ->capture_default_str()
      ->check(CLI::Range(1.0, 10.0));
  cmd->add_option("--joint-convention", args->joint_convention, kJointConventionHelp)
      ->check(CLI::IsMember({"model", "init", "init-pose"}));
  cmd->add_option("--convention-frames", args->convention_frames, kConventionFramesHelp)
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--convention-sides", args->convention_sides, kConventionSidesHelp)
      ->capture_default_str()
      ->check(CLI::IsMember({"pooled", "own"}));
  add_recovery_options(cmd, args->options.recovery);
  add_limb_search_options(cmd, args->options.limb_search);
  CLI::Option* cameras =
      cmd->add_option("--cameras", args->cameras.files, std::string(kCamerasHelp) + " (with --silhouettes)")
          ->expected(1);
  add_camera_file_options(cmd, args->cameras);
  cmd->add_option("--silhouettes", args->silhouettes,
                  "the masks the voxel frames were carved from, DIR/<camera>/<frame stem>.png: a limb start better "
                  "by only --limb-min-gain-silhouettes is kept when they agree better with it (docs/measurements.md)")
      ->needs(cameras);
  cameras->needs(cmd->get_option("--silhouettes"));
  cmd->add_flag("--quiet,-q", args->quiet, "no progress or summary on stderr");
  cmd->callback([args] { run_track(*args); });
}

}  // namespace

KCGMM_COMMAND(track, add_track);

}  // namespace kcgmm::cli
