// kcgmm synth body: a synthetic multi-camera capture of a body driven by a mocap
// clip (silhouettes, colour images, cameras, true joints).
#include "cmd_synth.hpp"

#include "commands.hpp"
#include "progress.hpp"
#include "vocabulary.hpp"

#include <kcgmm/carve/video.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/body.hpp>

#include <filesystem>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace kcgmm::cli {

namespace {

struct SynthBodyArgs {
  BodySynthOptions options;
  std::string out, body = "mesh", calibration = "auto";
  std::vector<double> distortion;
  bool no_images = false, video = false, quiet = false;
  int video_crf = 23;
};

void run_synth_body(SynthBodyArgs& a) {
  a.options.body = a.body == "model" ? SynthBodyKind::model : SynthBodyKind::mesh;
  a.options.retarget.calibration = a.calibration == "rest"      ? RetargetCalibration::rest
                                   : a.calibration == "average" ? RetargetCalibration::average
                                                                : RetargetCalibration::automatic;
  for (std::size_t k = 0; k < a.distortion.size() && k < 5; ++k) a.options.rig.distortion[k] = a.distortion[k];
  a.options.images = !a.no_images;
  if (a.video && a.no_images) throw OptionError("--video encodes the colour images: not with --no-images");
  throw_if_invalid(a.options.validate());
  Progress progress("synth body", a.quiet);
  const BodySynthReport r =
      synthesize_body(a.out, a.options, [&](std::size_t done, std::size_t total) { progress.update(done, total); });
  const Camera& c = r.cameras.front();
  char line[1024];
  std::snprintf(
      line, sizeof line,
      "%zu frames (clip %s, %s naming, frames %d.. every %d: %.0f Hz -> %.0f Hz) of the %s body, scale %.3f%s, "
      "lifted %.3f m (lowest point per frame %+.3f..%+.3f m); %zu cameras %dx%d f=%.1f px around x [%.2f, %.2f] y "
      "[%.2f, %.2f] m; subject %.2f%% of "
      "the image; %.2f s, %.2f frames/s -> %s",
      r.frames, r.motion.c_str(), r.naming.c_str(), r.first, r.every, r.clip_rate, r.output_rate, r.body.c_str(),
      r.scale,
      r.body == "mesh" ? (r.rest_calibrated ? ", twist from the rest pose" : ", twist from the clip average") : "",
      r.ground_shift, r.lowest_range[0], r.lowest_range[1], r.cameras.size(), c.width, c.height, c.fx(),
      r.subject.min.x(), r.subject.max.x(), r.subject.min.y(), r.subject.max.y(), 100 * r.mean_subject_fraction,
      r.seconds, r.seconds > 0 ? r.frames / r.seconds : 0.0, r.directory.c_str());
  progress.summary(line);
  if (a.video) {
    // Each camera's colour frames as OUT/video/<camera>.mp4, H.264 yuv420p (lossy, as a phone records).
    namespace fs = std::filesystem;
    VideoWriterOptions video;
    video.fps = r.output_rate > 0 ? r.output_rate : 30;
    video.crf = a.video_crf;
    fs::create_directories(fs::path(a.out) / "video");
    for (const Camera& camera : r.cameras)
      encode_png_folder((fs::path(a.out) / "images" / camera.name).string(),
                        (fs::path(a.out) / "video" / (camera.name + ".mp4")).string(), video);
    if (!a.quiet)
      std::fprintf(stderr, "%zu videos (H.264, crf %d) -> %s/video\n", r.cameras.size(), video.crf, a.out.c_str());
  }
  if (!a.quiet)
    for (const std::string& w : r.warnings) std::fprintf(stderr, "kcgmm: warning: %s\n", w.c_str());
}

void add_synth_body(CLI::App& app) {
  auto args = std::make_shared<SynthBodyArgs>();
  CLI::App* cmd = synth_command(app).add_subcommand(
      "body",
      "A synthetic multi-camera capture of a body moved by a mocap clip (BVH: CMU 3ds Max or MotionBuilder naming,\n"
      "Bandai-Namco), like HumanEva-II: N calibrated cameras (656x490) evenly around the region the subject covers,\n"
      "at the corners of its bounding square for 4, 1.3 m above the aim point. Writes OUT/cameras.json (x_cam = R x +\n"
      "t, metres, Z up), OUT/images/<camera>/000000.png (colour over a textured room, with the subject's shadow),\n"
      "OUT/background/<camera>.png, OUT/silhouettes/<camera>/000000.png (exact masks, 255 = subject),\n"
      "OUT/truth.jsonl (the 15 HumanEva joints per frame, metres) and OUT/init.json (frame 0's joints only).\n"
      "Bodies: mesh (MakeHuman, the clip retargeted onto its skeleton and skinned; truth = the posed MakeHuman\n"
      "skeleton) or model (the body model's own cylinders posed from the clip's joints; truth = the model's).\n"
      "Frame numbers are output indices. CMU 01_01's frame 0 is the converter's T-pose: use --first 1.");
  cmd->add_option("--motion", args->options.motion, "BVH clip")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output directory (created if needed)")->required();
  CLI::Option* camera_count =
      cmd->add_option("--camera-count", args->options.rig.cameras, "number of cameras, evenly around")
          ->capture_default_str()
          ->check(CLI::Range(1, 64));
  deprecated_alias(cmd, "--cameras", camera_count);
  cmd->add_option("--body", args->body, "mesh (MakeHuman) or model (the body model's shapes)")
      ->capture_default_str()
      ->check(CLI::IsMember({"mesh", "model"}));
  cmd->add_option("--every", args->options.every,
                  "keep every N-th clip frame (default: clip rate / 60 Hz rounded, i.e. 2 for 120 Hz CMU, 1 for 30 Hz "
                  "Bandai)")
      ->check(CLI::NonNegativeNumber);
  CLI::Option* count = cmd->add_option("--count", args->options.frames, "number of output frames (default: all)")
                           ->check(CLI::NonNegativeNumber);
  deprecated_alias(cmd, "--frames", count);
  cmd->add_option("--first", args->options.first, "first clip frame")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--makehuman", args->options.makehuman,
                  "MakeHuman folder (base.obj, default.mhskel, default_weights.mhw)")
      ->capture_default_str();
  cmd->add_option("--model", args->options.model, "body model for --body model (built-in name or YAML file)")
      ->capture_default_str();
  cmd->add_option(
         "--calibration", args->calibration,
         "how segment twist is calibrated: auto (rest pose when it stands, else the clip's average), rest, average")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "rest", "average"}));
  cmd->add_option("--clip-scale", args->options.retarget.clip_scale, "metres per clip unit (default: guessed)");
  cmd->add_option("--distortion", args->distortion, "k1 k2 p1 p2 k3 for every camera (default: none)")->expected(5);
  cmd->add_option("--noise", args->options.scene.image_noise, "uniform noise on the colour frames (+- grey levels)")
      ->capture_default_str();
  cmd->add_option("--threads", args->options.threads, "threads over frames (default: all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--no-images", args->no_images, "silhouettes, cameras and truth only (no colour images)");
  cmd->add_flag("--video", args->video,
                "also encode each camera's colour images as OUT/video/<camera>.mp4 (H.264 yuv420p)");
  cmd->add_option("--video-crf", args->video_crf,
                  "x264 constant rate factor of --video (0 lossless ... 51; 23 default)")
      ->capture_default_str()
      ->check(CLI::Range(0, 51));
  cmd->add_flag("--quiet,-q", args->quiet, "no progress or summary on stderr");
  cmd->callback([args] { run_synth_body(*args); });
}

}  // namespace

KCGMM_COMMAND(synth_body, add_synth_body);

}  // namespace kcgmm::cli
