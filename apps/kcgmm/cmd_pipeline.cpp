// kcgmm pipeline: footage to poses in one command — silhouettes (HSI background
// subtraction) → visual hull (carve) → tracking → poses, and with --truth the
// evaluation, and with --report the HTML report. By default frame by frame in
// memory with the stages overlapped (LiveFrames, pipeline.hpp); --staged runs
// each stage over the whole sequence through files, as `kcgmm silhouettes`,
// `carve` and `track` one after the other.
#include "camera_options.hpp"
#include "commands.hpp"
#include "footage_options.hpp"
#include "prior_options.hpp"
#include "progress.hpp"
#include "silhouette_options.hpp"
#include "start_pose.hpp"
#include "stream_options.hpp"
#include "vocabulary.hpp"

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/carve/silhouette_agreement.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/initialize.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>
#include <kcgmm/pipeline/pipeline.hpp>
#include <kcgmm/report/report.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

namespace kcgmm::cli {

namespace {

namespace fs = std::filesystem;

struct PipelineArgs {
  CameraArgs cameras;
  std::string images, background, silhouettes, init, out, truth, stream, timing;
  std::string model = "body", m_step = "default", relative_to = "auto", joint_convention = "init",
              calibrate_widths = "auto", convention_sides = "pooled";
  std::size_t width_frames = WidthCalibrationOptions{}.frames, convention_frames = 1;
  double width_max_scale = WidthCalibrationOptions{}.max_scale, subject_height = 0;
  std::vector<double> bounds;
  CarveOptions carve;
  SilhouetteOptions silhouette;
  TrackOptions track;
  WidthCalibrationOptions widths;  // from calibrate_widths, in run_pipeline
  FootageArgs footage;
  LiveFramesOptions live;
  bool report = false, quiet = false, no_calibrate = false, init_as_given = false, force = false, keep_frames = false,
       staged = false;
  bool limb_silhouettes = true;  // the limb search's silhouette agreement (LimbSearchOptions)
  GivenWidthEmOptions given;
};

std::optional<Bounds> parse_bounds(const std::vector<double>& b) {
  if (b.empty()) return std::nullopt;
  if (b.size() != 6) throw OptionError("--bounds needs 6 numbers: xmin ymin zmin xmax ymax zmax");
  Bounds out{Vec3(b[0], b[1], b[2]), Vec3(b[3], b[4], b[5])};
  if (!(out.min.array() < out.max.array()).all()) throw OptionError("--bounds: every min must be below its max");
  return out;
}

// The outputs an earlier run of this folder left that this run writes again or
// not at all: OUT/frames/*.binvox, (from colour images) OUT/silhouettes/
// <camera>/*.png, OUT/report.html and OUT/eval.json. --staged carves and tracks
// whatever the folders hold, so a longer earlier run's extra frames would be
// tracked too; a stale report or evaluation would describe other poses.
// Returns how many files were removed.
std::size_t remove_earlier_outputs(const fs::path& out, bool masks) {
  std::size_t removed = 0;
  auto clear = [&](const fs::path& dir, const char* extension) {
    std::error_code error;
    if (!fs::is_directory(dir, error)) return;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, error))
      if (e.is_regular_file(error) && e.path().extension() == extension && fs::remove(e.path(), error)) ++removed;
  };
  clear(out / "frames", ".binvox");
  std::error_code error;
  for (const char* file : {"report.html", "eval.json"})
    if (fs::remove(out / file, error)) ++removed;
  if (masks && fs::is_directory(out / "silhouettes", error))
    for (const fs::directory_entry& camera : fs::directory_iterator(out / "silhouettes", error))
      if (camera.is_directory(error)) clear(camera.path(), ".png");
  return removed;
}

// The whole sequence stage by stage through files (what pipeline did before
// the stages overlapped): OUT/silhouettes, then OUT/frames, then tracking.
void run_staged(const PipelineArgs& a, const std::vector<Camera>& cameras, const std::vector<CameraFootage>& footage,
                const std::vector<Image>& backgrounds, const std::optional<Bounds>& bounds, StartingPoint& start,
                PoseStream* stream) {
  const bool from_images = !a.images.empty();
  const fs::path out(a.out);
  std::error_code error;
  fs::create_directories(out, error);
  if (error) throw InputError(a.out, "cannot create output folder: " + error.message());
  char line[512];

  // 1. Silhouettes.
  std::string silhouettes = a.silhouettes;
  if (from_images) {
    silhouettes = (out / "silhouettes").string();
    Progress progress("silhouettes", a.quiet);
    const auto r = extract_silhouettes(footage, backgrounds, silhouettes, a.silhouette,
                                       [&](std::size_t done, std::size_t total) { progress.update(done, total); });
    std::snprintf(line, sizeof line,
                  "%zu masks of %zu cameras, subject %.2f %% of a frame, %zu opened as noisy, %.2f s -> %s", r.frames,
                  r.cameras.size(), 100 * r.mean_subject_fraction, r.opened, r.seconds, silhouettes.c_str());
    progress.summary(line);
  }

  // 2. Visual hull.
  const std::string frames_dir = (out / "frames").string();
  {
    Progress progress("carve", a.quiet);
    const auto r = carve_sequence(
        cameras, silhouettes, frames_dir, bounds, a.carve,
        [&](const CarveFrameReport&, std::size_t done, std::size_t total) { progress.update(done, total); });
    for (const std::string& warning : r.warnings) std::fprintf(stderr, "warning: %s\n", warning.c_str());
    double voxels = 0;
    for (const auto& f : r.frames) voxels += static_cast<double>(f.carve.occupied_voxels);
    std::snprintf(line, sizeof line, "%zu frames, %.0f voxels per frame at %.3g m, grid %dx%dx%d%s, %.2f s -> %s",
                  r.frames.size(), r.frames.empty() ? 0.0 : voxels / r.frames.size(), a.carve.voxel_size, r.dims[0],
                  r.dims[1], r.dims[2], r.default_bounds ? " (common view)" : "", r.seconds, frames_dir.c_str());
    progress.summary(line);
  }

  // 3. Tracking, streamed frame by frame.
  const fs::path poses = out / "poses.jsonl";
  TrackSummary summary;
  {
    FrameReadOptions read;
    read.max_points = a.live.max_points;
    const auto frames = open_frames(frames_dir, read);
    if (is_auto_init(a.init))
      start = start_from_voxels(resolve_model(a.model), *frames, a.track, !a.no_calibrate, a.quiet, a.subject_height);
    TrackOptions track = a.track;
    track.joint_convention = prepare_start(start, a.widths, !a.no_calibrate, a.joint_convention, *frames, track,
                                           a.quiet, "pipeline", convention_sides(a.convention_sides));
    if (a.limb_silhouettes)
      track.image_agreement = silhouette_agreement_from_folder(start.model, cameras, silhouettes, *frames);
    Progress progress("track", a.quiet);
    FrameWarnings warnings(a.quiet);
    summary = track_to_file(
        start.model, *frames, start.pose, track, poses.string(), [&](const FrameResult& r) { warnings.print(r); },
        [&](std::size_t done, std::size_t total) { progress.update(done, total); }, false, stream);
    std::snprintf(line, sizeof line,
                  "%zu frames, mean %.1f iterations, %zu warnings, %zu empty, %.2f s (%.1f frames/s) -> %s",
                  summary.frames, summary.mean_iterations, summary.warnings, summary.empty_frames, summary.seconds,
                  summary.seconds > 0 ? summary.frames / summary.seconds : 0.0, poses.c_str());
    warnings.finish();
    progress.summary(line);
  }
}

// Frame by frame in memory, the stages overlapped (LiveFrames); the files of
// the staged route only with --keep-frames.
void run_live(const PipelineArgs& a, const std::vector<Camera>& cameras, const std::vector<CameraFootage>& footage,
              const std::vector<Image>& backgrounds, const std::optional<Bounds>& bounds, StartingPoint& start,
              PoseStream* stream) {
  const fs::path out(a.out);
  MaskInput input;
  if (a.images.empty()) input.silhouettes_dir = a.silhouettes;
  else input.footage = footage, input.backgrounds = backgrounds;
  LiveFramesOptions options = a.live;
  options.frames_dir = (out / "frames").string();
  options.silhouettes_out = (out / "silhouettes").string();
  options.keep_frames = a.keep_frames;
  options.keep_masks = a.limb_silhouettes;
  if (a.track.limb_search.enabled || a.track.recovery.enabled)
    options.lookahead = static_cast<std::size_t>(std::max(0, a.track.recovery.lookahead));
  LiveFrames frames(cameras, std::move(input), bounds, a.carve, a.silhouette, options);  // checks, then reads
  for (const std::string& warning : frames.warnings()) std::fprintf(stderr, "warning: %s\n", warning.c_str());
  std::error_code error;
  fs::create_directories(out, error);
  if (error) throw InputError(a.out, "cannot create output folder: " + error.message());
  std::ofstream timing;
  if (!a.timing.empty()) {
    timing.open(a.timing);
    if (!timing) throw InputError(a.timing, "cannot write the timing file");
  }
  if (is_auto_init(a.init))
    start = start_from_voxels(resolve_model(a.model), frames, a.track, !a.no_calibrate, a.quiet, a.subject_height);
  TrackOptions track = a.track;
  track.joint_convention = prepare_start(start, a.widths, !a.no_calibrate, a.joint_convention, frames, track, a.quiet,
                                         "pipeline", convention_sides(a.convention_sides));
  if (a.limb_silhouettes)
    track.image_agreement = silhouette_agreement(
        start.model, frames.cameras(), last_frame_cached([&frames](std::size_t index) { return frames.masks(index); }));
  const fs::path poses = out / "poses.jsonl";
  Progress progress("pipeline", a.quiet);
  FrameWarnings warnings(a.quiet);
  FrameTiming sum;
  double latency_sum = 0, track_sum = 0;
  const TrackSummary summary = track_to_file(
      start.model, frames, start.pose, track, poses.string(),
      [&](const FrameResult& r) {
        const double written = frames.seconds();
        const FrameTiming t = frames.timing(r.index);
        frames.release_through(r.index);
        sum.decode += t.decode, sum.segment += t.segment, sum.carve += t.carve, sum.write += t.write;
        sum.opened += t.opened;
        latency_sum += written - t.read_start;
        track_sum += written - t.loaded;
        if (timing.is_open()) {
          timing << timing_json_line(r.index, r.name, t, written) << '\n';
          if (!timing.flush()) throw InputError(a.timing, "write failed (disk full?)");
        }
        warnings.print(r);
      },
      [&](std::size_t done, std::size_t total) { progress.update(done, total); }, false, stream);
  const double n = summary.frames > 0 ? static_cast<double>(summary.frames) : 1.0, ms = 1e3 / n;
  char line[640];
  std::snprintf(
      line, sizeof line,
      "%zu frames, grid %dx%dx%d%s, %s; per frame: decode %.2f ms, silhouettes %.2f ms, carve %.2f ms%s, track "
      "%.2f ms (mean %.1f iterations), latency %.1f ms; %zu warnings, %zu empty; %.2f s of tracking (%.1f frames/s) -> "
      "%s",
      summary.frames, frames.layout().dims[0], frames.layout().dims[1], frames.layout().dims[2],
      frames.default_bounds() ? " (common view)" : "",
      frames.workers() ? (std::to_string(frames.workers()) + " worker" + (frames.workers() > 1 ? "s" : "")).c_str()
                       : "serial",
      sum.decode * ms, sum.segment * ms, sum.carve * ms,
      a.keep_frames ? (", writing " + std::to_string(sum.write * ms).substr(0, 5) + " ms").c_str() : "", track_sum * ms,
      summary.mean_iterations, latency_sum * ms, summary.warnings, summary.empty_frames, summary.seconds,
      summary.seconds > 0 ? summary.frames / summary.seconds : 0.0, poses.c_str());
  warnings.finish();
  progress.summary(line);
  if (!a.images.empty() && a.silhouette.open_radius == SilhouetteOptions::kOpenAuto && sum.opened > 0 && !a.quiet)
    std::fprintf(stderr, "mask opening (--open-radius auto): %d of %zu images noisy, opened with radius 1\n",
                 sum.opened, summary.frames * cameras.size());
}

void run_pipeline(PipelineArgs& a) {
  const bool from_images = !a.images.empty();
  if (from_images == !a.silhouettes.empty())
    throw OptionError("give either --images with --background (silhouettes are extracted) or --silhouettes");
  if (from_images && a.background.empty()) throw OptionError("--images needs --background");
  a.track.em.m_step = parse_m_step(a.m_step);
  if (const std::string why = a.track.validate(); !why.empty()) throw OptionError(why);
  check_subject_height(a.subject_height, is_auto_init(a.init), a.no_calibrate);
  throw_if_invalid(a.carve.validate());
  throw_if_invalid(a.silhouette.validate());
  const std::optional<Bounds> bounds = parse_bounds(a.bounds);
  // Everything that can fail on the inputs is read before any output is made.
  const std::vector<Camera> cameras = a.cameras.read();
  std::string why;
  if (is_auto_init(a.init) && !supports_auto_init(resolve_model(a.model), &why)) throw OptionError(why);
  a.widths = width_calibration(a.calibrate_widths, a.width_frames, a.width_max_scale, resolve_model(a.model));
  if (!a.no_calibrate) a.track.em = with_width_defaults(a.track.em, a.widths, a.given);
  // From the init file now, or from the voxels once they are carved.
  check_convention_frames(a.convention_frames, a.init, a.joint_convention);
  StartingPoint start;
  if (!is_auto_init(a.init))
    start = start_from_file(resolve_model(a.model), a.init, !a.no_calibrate, !a.init_as_given, a.quiet, "pipeline",
                            a.convention_frames);
  std::optional<std::vector<PoseRecord>> truth;
  if (!a.truth.empty()) truth = read_poses(a.truth);
  if (!from_images) list_silhouette_frames(a.silhouettes, cameras);  // every camera has every frame
  if (a.report) a.keep_frames = true;                                // the report shows the voxels
  if (a.staged && !a.timing.empty()) throw OptionError("--timing needs the frame-by-frame pipeline (not --staged)");
  std::vector<CameraFootage> footage;
  std::vector<Image> backgrounds;
  if (from_images) {
    footage = footage_of(a.images, cameras, a.footage.parse());  // opens every video, checks frame counts
    if (a.track.frame_rate == 0) a.track.frame_rate = footage_frame_rate(footage);  // videos: "time" from their fps
    if (a.background == "median")  // no plate: each camera's temporal median
      for (const CameraFootage& f : footage) backgrounds.push_back(median_background(f));
    else backgrounds = read_backgrounds(a.background, footage);
  }

  const fs::path out(a.out);
  const std::string frames_dir = (out / "frames").string();
  const fs::path poses = out / "poses.jsonl";
  std::error_code error;
  // A finished run's folder is not overwritten by accident.
  if (!a.force && fs::exists(poses, error))
    throw InputError(a.out, "holds the results of an earlier run (poses.jsonl): pass --force to overwrite them");
  const std::unique_ptr<PoseStream> stream = open_stream(a.stream);
  // Always: a run that keeps no frames still names OUT/frames/<frame>.binvox
  // in its records, and an earlier run's file there would be taken for it.
  if (const std::size_t n = remove_earlier_outputs(out, !a.images.empty()); n > 0 && !a.quiet)
    std::fprintf(stderr,
                 "removed %zu file%s of an earlier run from %s (frames/, silhouettes/, report.html, eval.json)\n", n,
                 n == 1 ? "" : "s", a.out.c_str());
  if (a.staged) {
    run_staged(a, cameras, footage, backgrounds, bounds, start, stream.get());
  } else {
    // With --threads 0 the overlapped stages share the cores instead of each
    // taking all of them: every worker carves on one thread and EM gets the
    // cores the workers leave. OpenMP threads spin-wait on oversubscribed cores
    // (2 cores, 1 worker: 14.9 frames/s with 2 EM and carve threads, 22.8 with 1;
    // scripts/pipeline-speed.sh). Poses and hulls are the same at any thread count.
    if (a.track.em.threads == 0 && !a.live.serial) {
      const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
      const int workers = a.live.workers > 0 ? a.live.workers : std::max(1, cores - 1);
      a.track.em.threads = std::max(1, cores - workers);
      a.carve.threads = 1;
    }
    run_live(a, cameras, footage, backgrounds, bounds, start, stream.get());
  }
  stream_summary(stream.get(), a.quiet);
  const Model& model = start.model;

  // 4. Evaluation and report.
  const std::vector<PoseRecord> estimate = read_poses(poses.string());
  if (truth) {
    EvalOptions options;
    options.relative_to = a.relative_to;
    options.truth_name = a.truth;
    options.estimate_name = poses.string();
    const EvalReport report = evaluate(*truth, estimate, options);
    std::ofstream json(out / "eval.json");
    json << to_json(report) << "\n";
    if (!json) throw InputError((out / "eval.json").string(), "write failed");
    std::printf("%s", format_table(report).c_str());
  }
  if (a.report) {
    const auto frames = open_frames(frames_dir);
    ReportInputs inputs;
    inputs.model = &model;
    inputs.estimate = estimate;
    inputs.truth = truth;
    inputs.frames = frames.get();
    inputs.poses_name = poses.string();
    inputs.truth_name = a.truth;
    inputs.frames_name = frames_dir;
    ReportOptions options;
    const fs::path html = out / "report.html";
    write_report(inputs, options, html.string());
    std::printf("report: %s\n", fs::absolute(html).c_str());
  }
}

void add_pipeline(CLI::App& app) {
  auto a = std::make_shared<PipelineArgs>();
  CLI::App* cmd = app.add_subcommand(
      "pipeline",
      "Footage to poses: silhouettes from IMAGES/<camera>/<frame>.png or IMAGES/<camera>.mp4 (.avi) against\n"
      "BACKGROUND/<camera>.png (as `kcgmm silhouettes`; or given masks with --silhouettes), the visual hull of every "
      "frame (as `kcgmm carve`), then\n"
      "tracking from --init or, without it, from the voxels (as `kcgmm track`). Frame by frame in memory, the stages "
      "of\n"
      "successive frames overlapped on threads (the slowest sets the rate); writes OUT/poses.jsonl (streamed frame by\n"
      "frame, also over UDP with --stream), with --keep-frames (or --report) also OUT/silhouettes/ and\n"
      "OUT/frames/<frame>.binvox; with --truth OUT/eval.json and the table (absolute and relative to --relative-to);\n"
      "with --report OUT/report.html (docs/pipeline.md).");
  add_camera_options(cmd, a->cameras);
  cmd->add_option("--images", a->images,
                  "colour frames: <camera>/<frame>.png, or one video <camera>.mp4/.avi per camera");
  // --camera-map comes with the camera options (it renames the calibration's cameras to the footage's names).
  add_footage_options(cmd, a->footage, true, false);
  cmd->add_option("--background", a->background,
                  "empty-scene images: <camera>.png; or 'median': each camera's temporal median (no plate)");
  cmd->add_option("--silhouettes", a->silhouettes, "ready masks <camera>/<frame>.png instead of --images");
  // The background subtraction's options, as `kcgmm silhouettes` (with --images only).
  const std::vector<CLI::Option*> silhouette_options = add_silhouette_options(cmd, a->silhouette);
  cmd->add_option("--init", a->init, kInitHelp);
  cmd->add_option("--out", a->out, "output folder (one holding an earlier run's poses.jsonl is refused unless --force)")
      ->required();
  cmd->add_flag("--force", a->force, "overwrite the results of an earlier run in --out");
  cmd->add_option("--model", a->model, "built-in model name or model file (YAML)")->capture_default_str();
  deprecated_alias(cmd, "--voxel",
                   cmd->add_option("--voxel-size", a->carve.voxel_size, "voxel edge (m)")->capture_default_str());
  cmd->add_option("--bounds", a->bounds, "xmin ymin zmin xmax ymax zmax (m); default: the cameras' common view")
      ->expected(6);
  cmd->add_option("--min-views", a->carve.min_views, "cameras that must see a kept voxel (0: all)")
      ->capture_default_str();
  kcgmm::cli::add_grow_option(cmd, a->carve);
  add_em_options(cmd, a->track, a->m_step, a->given);
  cmd->add_option("--max-points", a->live.max_points,
                  "subsample each carved frame to at most this many points before tracking (0: all; see "
                  "docs/input-formats.md)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", a->track.em.threads, "threads (0: all)")->capture_default_str();
  cmd->add_option("--truth", a->truth, "true joints per frame (JSON lines): evaluate");
  cmd->add_option("--relative-to", a->relative_to, kRelativeToHelp)->capture_default_str();
  cmd->add_option("--fps", a->track.frame_rate,
                  "capture rate (Hz): each pose record gets \"time\" = frame index / fps (0: the videos' frame rate, "
                  "none for PNG folders)")
      ->capture_default_str();
  cmd->add_flag("--no-calibrate", a->no_calibrate, kNoCalibrateHelp);
  cmd->add_option("--subject-height", a->subject_height, kSubjectHeightHelp);
  cmd->add_flag("--init-as-given", a->init_as_given, kInitAsGivenHelp);
  cmd->add_option("--calibrate-widths", a->calibrate_widths, kCalibrateWidthsHelp)->capture_default_str();
  cmd->add_option("--width-frames", a->width_frames, kWidthFramesHelp)
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--width-max-scale", a->width_max_scale, kWidthMaxScaleHelp)
      ->capture_default_str()
      ->check(CLI::Range(1.0, 10.0));
  cmd->add_option("--joint-convention", a->joint_convention, kJointConventionHelp)
      ->check(CLI::IsMember({"model", "init", "init-pose"}));
  cmd->add_option("--convention-frames", a->convention_frames, kConventionFramesHelp)
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--convention-sides", a->convention_sides, kConventionSidesHelp)
      ->capture_default_str()
      ->check(CLI::IsMember({"pooled", "own"}));
  add_recovery_options(cmd, a->track.recovery);
  add_limb_search_options(cmd, a->track.limb_search);
  cmd->add_flag("--limb-silhouettes,!--no-limb-silhouettes", a->limb_silhouettes,
                "limb search: a start better by only --limb-min-gain-silhouettes is kept when the frame's "
                "silhouettes agree better with it (default: on)");
  cmd->add_flag("--report", a->report,
                "also write OUT/report.html (implies --keep-frames: the report reads OUT/frames)");
  cmd->add_flag("--keep-frames", a->keep_frames,
                "also write the masks OUT/silhouettes/<camera>/<frame>.png (from --images) and the hulls "
                "OUT/frames/<frame>.binvox (default: kept in memory only; implied by --report, which reads them)");
  cmd->add_flag("--staged", a->staged,
                "each stage over the whole sequence through files, one after the other (silhouettes, carve, track: "
                "the pipeline before the stages overlapped; writes the frames; same poses)");
  cmd->add_flag("--serial", a->live.serial,
                "frame by frame in memory but without overlap: each frame read, segmented, "
                "carved and tracked before the next (the baseline of the overlap)");
  cmd->add_option("--workers", a->live.workers,
                  "threads that segment and carve frames beside the reader and the tracker (0: hardware threads - 1)")
      ->capture_default_str();
  cmd->add_option("--depth", a->live.depth,
                  "frames made ahead of the tracker at most (0: workers + 2 + the limb and recovery searches' "
                  "look-ahead of 5 frames; more smooths the rate, adds latency)")
      ->capture_default_str();
  add_stream_option(cmd, a->stream);
  cmd->add_option("--timing", a->timing,
                  "write one JSON line per frame: when its images were read, each stage's ms, when its pose was "
                  "written, latency (docs/pipeline.md)");
  cmd->add_flag("--quiet,-q", a->quiet, "no progress or summaries on stderr");
  cmd->callback([a, silhouette_options] {
    if (const CLI::Option* given = first_given(silhouette_options); given && a->images.empty())
      throw OptionError(given->get_name() + " is an option of the background subtraction: it needs --images");
    a->carve.threads = a->track.em.threads;
    run_pipeline(*a);
  });
}

}  // namespace

KCGMM_COMMAND(pipeline, add_pipeline);

}  // namespace kcgmm::cli
