// kcgmm cameras: convert a peer tool's calibration to cameras.json, or show
// where each camera is and what it sees (docs/input-formats.md).
#include "camera_options.hpp"
#include "commands.hpp"

#include <kcgmm/carve/camera_files.hpp>

#include <cstdio>
#include <memory>

namespace kcgmm::cli {

namespace {

void run_convert(const CameraArgs& from, const std::string& out, bool quiet) {
  const std::vector<Camera> cameras = from.read();
  write_cameras(out, cameras);
  if (!quiet)
    std::fprintf(stderr, "%zu cameras (%s) -> %s\n", cameras.size(), to_string(camera_file_format(from.files)),
                 out.c_str());
}

void run_show(const CameraArgs& from) {
  const std::vector<Camera> cameras = from.read();
  std::printf("%zu cameras (%s, world Z up, metres)\n", cameras.size(), to_string(camera_file_format(from.files)));
  std::printf("%-16s %11s %28s %26s %15s %s\n", "camera", "image", "centre (m)", "viewing direction", "FoV h x v (deg)",
              "distortion");
  for (const Camera& camera : cameras) {
    const CameraSummary s = summarize_camera(camera);
    char image[32];
    std::snprintf(image, sizeof image, "%dx%d", s.width, s.height);
    std::printf("%-16s %11s %9.3f %8.3f %8.3f  %7.3f %7.3f %7.3f  %6.1f x %6.1f  %s\n", s.name.c_str(), image,
                s.center.x(), s.center.y(), s.center.z(), s.direction.x(), s.direction.y(), s.direction.z(),
                s.horizontal_fov_deg, s.vertical_fov_deg, camera.distorted() ? "yes" : "no");
  }
}

void add_cameras(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "cameras",
      "Calibrations of other tools: anipose/aniposelib/Pose2Sim/FreeMoCap/caliscope TOML, EasyMocap's intri.yml +\n"
      "extri.yml (a folder or the two files), or cameras.json. Every command's --cameras reads them directly;\n"
      "`convert` writes kcgmm's cameras.json, `show` prints each camera. See docs/input-formats.md.");
  cmd->require_subcommand(1);

  auto convert = std::make_shared<CameraArgs>();
  auto out = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* c = cmd->add_subcommand("convert", "Write a calibration as cameras.json (metres, Z up, renamed)");
  c->add_option("--from", convert->files, "calibration file or folder; twice for EasyMocap's intri.yml and extri.yml")
      ->required()
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  c->add_option("--out", *out, "cameras.json to write")->required();
  add_camera_file_options(c, *convert);
  c->add_flag("--quiet,-q", *quiet, "no summary on stderr");
  c->callback([convert, out, quiet] { run_convert(*convert, *out, *quiet); });

  auto show = std::make_shared<CameraArgs>();
  CLI::App* s = cmd->add_subcommand("show", "Print each camera's centre, viewing direction and field of view");
  s->add_option("file", show->files, "calibration file or folder (or intri.yml extri.yml)")->required()->expected(1, 2);
  add_camera_file_options(s, *show);
  s->callback([show] { run_show(*show); });
}

}  // namespace

KCGMM_COMMAND(cameras, add_cameras);

}  // namespace kcgmm::cli
