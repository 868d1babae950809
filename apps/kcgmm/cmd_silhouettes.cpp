// kcgmm silhouettes: background subtraction (HSI, shadow suppression) for image sequences.
#include "commands.hpp"
#include "footage_options.hpp"
#include "progress.hpp"
#include "silhouette_options.hpp"

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/colour_segmentation.hpp>
#include <kcgmm/carve/footage.hpp>
#include <kcgmm/carve/seeded_segmentation.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/report/overlay.hpp>
#include <kcgmm/report/report.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace {

struct SilhouettesArgs {
  std::string images, background, out, cameras, seed_poses, prior, model, truth, colour_hulls;
  int median_frames = 25;
  kcgmm::SeededSegmentationOptions seeded;
  kcgmm::ColourSegmentationOptions colour;
  kcgmm::SilhouetteOptions options;
  kcgmm::cli::FootageArgs footage;
  bool quiet = false;
};

// --truth: each camera's mean and minimum IoU of the masks written with the
// masks of the same name in TRUTH/<camera>/.
void compare_with_truth(const std::string& out, const std::string& truth) {
  namespace fs = std::filesystem;
  std::printf("IoU with %s:", truth.c_str());
  for (const auto& camera : fs::directory_iterator(out)) {
    if (!camera.is_directory() || camera.path().filename() == "median-background") continue;
    double sum = 0, least = 1;
    std::size_t n = 0;
    for (const auto& mask : fs::directory_iterator(camera.path())) {
      if (mask.path().extension() != ".png") continue;
      const kcgmm::Image truth_mask =
          kcgmm::read_png((fs::path(truth) / camera.path().filename() / mask.path().filename()).string(), 1);
      const double iou = kcgmm::mask_iou(truth_mask, kcgmm::read_png(mask.path().string(), 1));
      if (!std::isfinite(iou)) continue;
      sum += iou, least = std::min(least, iou), ++n;
    }
    std::printf(" %s mean %.3f min %.3f (%zu)", camera.path().filename().c_str(), n ? sum / n : 0.0, least, n);
  }
  std::printf("\n");
}

// --seed-poses: GrabCut seeded by the tracked model projected into each view.
void run_seeded(const SilhouettesArgs& args, const kcgmm::FootageOptions& footage_options) {
  if (args.cameras.empty()) throw kcgmm::OptionError("--seed-poses needs --cameras (to project the model)");
  if (!args.background.empty()) throw kcgmm::OptionError("--seed-poses replaces --background (use --prior for a mask)");
  if (const std::string why = args.seeded.validate(); !why.empty()) throw kcgmm::OptionError(why);
  const std::vector<kcgmm::Camera> cameras = kcgmm::read_cameras(args.cameras);
  const std::vector<kcgmm::PoseRecord> poses = kcgmm::read_poses(args.seed_poses);
  const kcgmm::Model model = kcgmm::model_for_poses(poses, args.model, args.seed_poses);
  const auto footage = kcgmm::cli::footage_of(args.images, cameras, footage_options);
  kcgmm::cli::Progress progress("silhouettes", args.quiet);
  const std::vector<double> agreement =
      kcgmm::refine_silhouettes(model, poses, args.seed_poses, cameras, footage, args.prior, args.out, args.seeded,
                                [&](std::size_t done, std::size_t total) { progress.update(done, total); });
  std::printf("%zu cameras x %ld frames -> %s (model-seeded GrabCut); IoU of the masks with the seeding model:",
              cameras.size(), footage.front().frames, args.out.c_str());
  for (std::size_t c = 0; c < cameras.size(); ++c) std::printf(" %s %.3f", cameras[c].name.c_str(), agreement[c]);
  std::printf("\n");
  if (!args.truth.empty()) compare_with_truth(args.out, args.truth);
}

// --colour-hulls: each pixel classified by the subject's colours, learnt from
// the --prior masks (what moved against the median), and the room's.
void run_colour(const SilhouettesArgs& args, const kcgmm::FootageOptions& footage_options) {
  if (args.cameras.empty()) throw kcgmm::OptionError("--colour-hulls needs --cameras (to project the hulls)");
  if (args.prior.empty())
    throw kcgmm::OptionError("--colour-hulls needs --prior MASKS: the masks the hulls were carved from");
  if (!args.background.empty() || !args.seed_poses.empty())
    throw kcgmm::OptionError("--colour-hulls replaces --background and --seed-poses");
  if (const std::string why = args.colour.validate(); !why.empty()) throw kcgmm::OptionError(why);
  const std::vector<kcgmm::Camera> cameras = kcgmm::read_cameras(args.cameras);
  const auto footage = kcgmm::cli::footage_of(args.images, cameras, footage_options);
  kcgmm::cli::Progress progress("silhouettes", args.quiet);
  const kcgmm::ColourSegmentationReport report =
      kcgmm::colour_silhouettes(cameras, footage, args.prior, args.colour_hulls, args.out, args.colour,
                                [&](std::size_t done, std::size_t total) { progress.update(done, total); });
  std::printf(
      "%zu cameras x %zu frames -> %s (colours of what moved, seeded by %s); per camera the subject's "
      "pixels learnt, the room's, and the share of the region marked subject:\n",
      cameras.size(), report.frames, args.out.c_str(), args.colour_hulls.c_str());
  for (std::size_t c = 0; c < cameras.size(); ++c)
    std::printf("  %-16s %7zu %7zu  %.3f\n", report.cameras[c].c_str(), report.subject_samples[c],
                report.room_samples[c], report.subject_fraction[c]);
  if (!args.truth.empty()) compare_with_truth(args.out, args.truth);
}

void run_silhouettes(const SilhouettesArgs& args) {
  kcgmm::throw_if_invalid(args.options.validate());
  const kcgmm::FootageOptions footage_options = args.footage.parse();
  if (!args.colour_hulls.empty()) return run_colour(args, footage_options);
  if (!args.seed_poses.empty()) return run_seeded(args, footage_options);
  if (args.background.empty()) throw kcgmm::OptionError("give --background DIR, --background median, or --seed-poses");
  std::vector<std::string> names;
  if (!args.cameras.empty())
    for (const auto& c : kcgmm::read_cameras(args.cameras)) names.push_back(c.name);
  const auto footage = kcgmm::find_footage(args.images, names, footage_options);
  std::vector<kcgmm::Image> backgrounds;
  if (args.background == "median") {
    // No plate: each camera's temporal median (median_background).
    for (const auto& f : footage) backgrounds.push_back(kcgmm::median_background(f, args.median_frames));
    std::error_code error;
    std::filesystem::create_directories(std::filesystem::path(args.out) / "median-background", error);
    for (std::size_t c = 0; c < footage.size(); ++c)
      kcgmm::write_png((std::filesystem::path(args.out) / "median-background" / (footage[c].camera + ".png")).string(),
                       backgrounds[c]);
  } else {
    backgrounds = kcgmm::read_backgrounds(args.background, footage);
  }
  kcgmm::cli::Progress progress("silhouettes", args.quiet);
  const auto report =
      kcgmm::extract_silhouettes(footage, backgrounds, args.out, args.options,
                                 [&](std::size_t done, std::size_t total) { progress.update(done, total); });
  std::printf("%zu cameras, %zu masks -> %s, subject covers %.2f %% of a frame on average, %.1f ms per image\n",
              report.cameras.size(), report.frames, args.out.c_str(), 100 * report.mean_subject_fraction,
              report.frames ? 1e3 * report.seconds / static_cast<double>(report.frames) : 0.0);
  if (args.options.open_radius == kcgmm::SilhouetteOptions::kOpenAuto)
    std::printf("mask opening (--open-radius auto): %zu of %zu images noisy, opened with radius 1\n", report.opened,
                report.frames);
  if (args.options.close_radius == kcgmm::SilhouetteOptions::kCloseAuto && report.frames)
    std::printf("mask closing (--close-radius auto): radius %d to %d px\n", report.close_min, report.close_max);
  if (!args.truth.empty()) compare_with_truth(args.out, args.truth);
}

void add_silhouettes(CLI::App& app) {
  auto args = std::make_shared<SilhouettesArgs>();
  kcgmm::SilhouetteOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "silhouettes",
      "Silhouettes by background subtraction in HSI colour space. Reads IMAGES/<camera>/<frame>.png or one video "
      "per camera IMAGES/<camera>.mp4 (.avi, .mkv, .mov), and BACKGROUND/<camera>.png, writes OUT/<camera>/<frame>.png "
      "(video frames: 000000.png, ...). Without a plate: --background median, then --colour-hulls (the colours of what "
      "moved) or --seed-poses (model-seeded GrabCut); see docs/footage.md. Masks are 8-bit, 255 = subject. With chroma "
      "c = S (cos H, sin H): a pixel with shadow-min-ratio <= I/I_bg <= shadow-max-ratio and |c - c_bg| <= "
      "shadow-chroma is shadow; otherwise |c - c_bg| > chroma-threshold or |I - I_bg| > intensity-threshold "
      "(I in [0,1]) is subject. Then an opening (--open-radius; by default only of a noisy image), a closing, and the "
      "largest connected components.");
  cmd->add_option("--images", args->images, "footage folder: <camera>/<frame>.png (RGB or grey) or <camera>.mp4/.avi")
      ->required();
  cmd->add_option("--background", args->background,
                  "background folder: <camera>.png; or 'median': each camera's temporal median (no plate; written to "
                  "OUT/median-background/)");
  cmd->add_option("--median-frames", args->median_frames, "frames in the temporal median (spread over the footage)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--cameras", args->cameras,
                  "cameras.json: the cameras to read (their names; --camera-map maps them to files); needed by "
                  "--seed-poses");
  cmd->add_option("--seed-poses", args->seed_poses,
                  "instead of background subtraction: GrabCut seeded by these poses' model projected into each view "
                  "(record k seeds frame k)");
  cmd->add_option("--colour-hulls", args->colour_hulls,
                  "instead of background subtraction: every pixel classified by the subject's colours, learnt from "
                  "the --prior masks (e.g. against --background median: what moved), and the room's, learnt outside "
                  "a body-sized cylinder around this frame folder's hulls (kcgmm carve of the --prior masks); see "
                  "docs/footage.md");
  cmd->add_option("--colour-radius", args->colour.radius,
                  "with --colour-hulls: the cylinder's radius (m) about the hull's footprint")
      ->capture_default_str();
  cmd->add_option("--colour-hull-margin", args->colour.hull_margin,
                  "with --colour-hulls: each hull voxel drawn as a disc of this radius (m) in the region")
      ->capture_default_str();
  cmd->add_option("--colour-min-log-ratio", args->colour.min_log_ratio,
                  "with --colour-hulls: ln p(subject) - ln p(room) at which a pixel is the subject's")
      ->capture_default_str();
  cmd->add_option("--prior", args->prior,
                  "with --seed-poses: masks <camera>/<frame>.png marked probable subject; with --colour-hulls: the "
                  "masks whose pixels are the subject's colours");
  cmd->add_option("--model", args->model, "with --seed-poses: model name or file (default: the poses' \"model\")");
  cmd->add_option("--grabcut-iterations", args->seeded.iterations, "with --seed-poses: GrabCut iterations")
      ->capture_default_str();
  cmd->add_option("--box-padding", args->seeded.box_padding,
                  "with --seed-poses: the model's box padded by this fraction on every side (outside: background)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "output folder for <camera>/<frame>.png masks")->required();
  kcgmm::cli::add_silhouette_options(cmd, o);
  cmd->add_option("--truth", args->truth, "true masks <camera>/<frame>.png: print each camera's IoU with them");
  kcgmm::cli::add_footage_options(cmd, args->footage);
  cmd->add_flag("--quiet,-q", args->quiet, "no progress output");
  cmd->callback([args] { run_silhouettes(*args); });
}

}  // namespace

KCGMM_COMMAND(silhouettes, add_silhouettes);
