// kcgmm carve: visual hull of silhouette sequences, one binvox per frame.
#include "camera_options.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "vocabulary.hpp"

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/carve.hpp>
#include <kcgmm/core/error.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

namespace {

struct CarveArgs {
  kcgmm::cli::CameraArgs cameras;
  std::string silhouettes, out;
  std::vector<double> bounds;
  kcgmm::CarveOptions options;
  bool quiet = false;
};

void run_carve(const CarveArgs& args) {
  kcgmm::throw_if_invalid(args.options.validate());
  const std::vector<kcgmm::Camera> cameras = args.cameras.read();
  std::optional<kcgmm::Bounds> bounds;
  if (!args.bounds.empty()) {
    bounds = kcgmm::Bounds{kcgmm::Vec3(args.bounds[0], args.bounds[1], args.bounds[2]),
                           kcgmm::Vec3(args.bounds[3], args.bounds[4], args.bounds[5])};
  }
  kcgmm::cli::Progress progress("carve", args.quiet);
  const kcgmm::CarveSequenceReport report = kcgmm::carve_sequence(
      cameras, args.silhouettes, args.out, bounds, args.options,
      [&](const kcgmm::CarveFrameReport&, std::size_t done, std::size_t total) { progress.update(done, total); });
  for (const std::string& warning : report.warnings) std::fprintf(stderr, "warning: %s\n", warning.c_str());

  std::size_t least = SIZE_MAX, most = 0;
  double voxels = 0, read = 0, carve = 0, write = 0;
  std::vector<double> carve_times;
  for (const auto& f : report.frames) {
    carve_times.push_back(f.carve.seconds);
    least = std::min(least, f.carve.occupied_voxels);
    most = std::max(most, f.carve.occupied_voxels);
    voxels += static_cast<double>(f.carve.occupied_voxels);
    read += f.read_seconds;
    carve += f.carve.seconds;
    write += f.write_seconds;
  }
  const double n = static_cast<double>(report.frames.size());
  const double cube = args.options.voxel_size * args.options.voxel_size * args.options.voxel_size;
  std::printf("bounds %s: %.4g %.4g %.4g  %.4g %.4g %.4g m, grid %dx%dx%d at %.4g m, %zu cameras, min views %d\n",
              report.default_bounds ? "(common view of all cameras)" : "(given)", report.bounds.min.x(),
              report.bounds.min.y(), report.bounds.min.z(), report.bounds.max.x(), report.bounds.max.y(),
              report.bounds.max.z(), report.dims[0], report.dims[1], report.dims[2], args.options.voxel_size,
              cameras.size(), args.options.min_views > 0 ? args.options.min_views : int(cameras.size()));
  std::printf("%zu frames -> %s: occupied voxels min %zu, mean %.0f, max %zu (mean %.4f m^3)\n", report.frames.size(),
              args.out.c_str(), least, voxels / n, most, voxels / n * cube);
  std::sort(carve_times.begin(), carve_times.end());
  const double median = carve_times[carve_times.size() / 2];
  std::printf("carve per frame (one thread each): median %.3f ms (%.0f frames/s), min %.3f ms, mean %.3f ms\n",
              1e3 * median, 1 / median, 1e3 * carve_times.front(), 1e3 * carve / n);
  std::printf(
      "per frame also: read PNGs %.3f ms, write binvox %.3f ms; whole run %.2f s on %d threads (%.1f frames/s)\n",
      1e3 * read / n, 1e3 * write / n, report.seconds, report.threads, n / report.seconds);
}

void add_carve(CLI::App& app) {
  auto args = std::make_shared<CarveArgs>();
  CLI::App* cmd = app.add_subcommand(
      "carve",
      "Visual hull of silhouettes: keeps a voxel when every camera that sees its centre has it inside the "
      "silhouette and at least --min-views cameras see it. Reads DIR/<camera>/<frame>.png (8-bit, >= 128 = "
      "subject), writes FRAMES_DIR/<frame>.binvox. Default bounds: the box around the region every camera "
      "sees, snapped to the voxel size.");
  kcgmm::cli::add_camera_options(cmd, args->cameras);
  cmd->add_option("--silhouettes", args->silhouettes, "silhouette folder: <camera name>/<frame>.png")->required();
  cmd->add_option("--out", args->out, "output folder for <frame>.binvox")->required();
  kcgmm::cli::deprecated_alias(
      cmd, "--voxel",
      cmd->add_option("--voxel-size", args->options.voxel_size, "voxel edge (m)")->capture_default_str());
  cmd->add_option("--bounds", args->bounds, "xmin ymin zmin xmax ymax zmax (m); default: the cameras' common view")
      ->expected(6);
  cmd->add_option("--min-views", args->options.min_views, "cameras that must see a kept voxel (0: all; see docs)")
      ->capture_default_str();
  kcgmm::cli::add_grow_option(cmd, args->options);
  cmd->add_option("--near", args->options.near, "a point nearer than this to a camera (m) is not seen by it")
      ->capture_default_str();
  cmd->add_option("--threads", args->options.threads, "OpenMP threads (0: default)")->capture_default_str();
  cmd->add_flag("--quiet,-q", args->quiet, "no progress output");
  cmd->callback([args] { run_carve(*args); });
}

}  // namespace

KCGMM_COMMAND(carve, add_carve);
