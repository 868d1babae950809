// kcgmm render: PNG pictures of the fitted model over the voxels (like the
// paper's fig. 9–10), by a software renderer; works headless.
#include "commands.hpp"
#include "read_options.hpp"

#include <kcgmm/error.hpp>
#include <kcgmm/frames.hpp>
#include <kcgmm/poses.hpp>
#include <kcgmm/render.hpp>
#include <kcgmm/report.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace {

struct RenderArgs {
  std::string poses, truth, frames, model, out, view = "front", size = "640x800";
  long frame = 0, every = 0;
  CLI::Option* frame_option = nullptr;
  kcgmm::RenderOptions options;
  bool no_voxels = false, no_ellipsoids = false, no_skeleton = false, quiet = false;
  double max_memory_mb = 0;
};

std::vector<kcgmm::PoseRecord> read_existing(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw kcgmm::InputError(path, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw kcgmm::InputError(path, "not a regular file");
  return kcgmm::read_poses(path);
}

void run_render(RenderArgs& args) {
  kcgmm::RenderOptions options = args.options;
  options.view = kcgmm::parse_view(args.view);
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(args.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2)
    throw kcgmm::OptionError("--size \"" + args.size + "\" is not WIDTHxHEIGHT (e.g. 640x800)");
  options.width = w;
  options.height = h;
  options.voxels = !args.no_voxels;
  options.ellipsoids = !args.no_ellipsoids;
  options.skeleton = !args.no_skeleton;
  if (const std::string why = options.validate(); !why.empty()) throw kcgmm::OptionError(why);
  if (args.frame_option->count() && args.every > 0) throw kcgmm::OptionError("give --frame or --every, not both");

  const std::vector<kcgmm::PoseRecord> estimate = read_existing(args.poses);
  const kcgmm::Model model = kcgmm::model_for_poses(estimate, args.model, args.poses);
  std::vector<kcgmm::PoseRecord> truth;
  if (!args.truth.empty()) truth = read_existing(args.truth);
  std::unique_ptr<kcgmm::FrameSource> frames;
  if (!args.frames.empty()) {
    kcgmm::FrameReadOptions read;
    kcgmm::cli::apply_max_memory(args.max_memory_mb, read);
    frames = kcgmm::open_frames(args.frames, read);
  }
  kcgmm::RenderSelection selection;
  if (args.frame_option->count()) selection.frame = args.frame;
  selection.every = args.every;
  const auto rendered = kcgmm::render_poses(model, estimate, args.poses, args.truth.empty() ? nullptr : &truth,
                                            frames.get(), selection, options, args.out,
                                            [&](std::size_t done, std::size_t total) {
                                              if (!args.quiet && total > 1)
                                                std::fprintf(stderr, "\rkcgmm render: %zu/%zu", done, total);
                                            });
  if (!args.quiet && rendered.size() > 1) std::fprintf(stderr, "\n");
  if (args.quiet) return;
  if (rendered.size() == 1)
    std::printf("wrote %s\n", rendered.front().path.c_str());
  else
    std::printf("wrote %zu images to %s (frames %ld–%ld)\n", rendered.size(), args.out.c_str(), rendered.front().frame,
                rendered.back().frame);
}

void add_render(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "PNG images of the fitted model over the voxels (as the paper's fig. 9-10): shaded voxels, the fitted "
      "Gaussians as ellipsoids, the skeleton (and the truth's in green). Software rendering, no display needed. "
      "Writes DIR/frame_NNNNNN.png. See docs/report.md.");
  cmd->add_option("--poses", args->poses, "estimated poses (JSON lines, kcgmm.pose/1)")->required();
  cmd->add_option("--frames", args->frames, "the voxel frames: a directory, a glob or one file");
  kcgmm::cli::add_max_memory_option(cmd, args->max_memory_mb);
  cmd->add_option("--truth", args->truth, "ground-truth poses: their skeleton drawn in green");
  cmd->add_option("--model", args->model, "model name or file (default: the poses' \"model\" field)");
  args->frame_option = cmd->add_option("--frame", args->frame, "render the record with this frame number");
  cmd->add_option("--every", args->every, "render every K-th record (default: every record)")->check(CLI::PositiveNumber);
  cmd->add_option("--out", args->out, "output directory")->required();
  cmd->add_option("--view", args->view, "front, back, side (= left), right, top, bottom, or AZIMUTH,ELEVATION in degrees")
      ->capture_default_str();
  cmd->add_option("--up", args->options.up, "the world's up axis (x, y, z, -x, -y, -z)")->capture_default_str();
  cmd->add_option("--size", args->size, "image size WIDTHxHEIGHT in pixels")->capture_default_str();
  cmd->add_option("--sigma", args->options.sigma, "ellipsoids at this many standard deviations (1 or 2)")
      ->capture_default_str();
  cmd->add_flag("--no-voxels", args->no_voxels, "do not draw the voxels");
  cmd->add_flag("--no-ellipsoids", args->no_ellipsoids, "do not draw the ellipsoids");
  cmd->add_flag("--no-skeleton", args->no_skeleton, "do not draw the skeleton");
  cmd->add_flag("--quiet,-q", args->quiet, "print nothing");
  cmd->callback([args] { run_render(*args); });
}

}  // namespace

KCGMM_COMMAND(render, add_render);
