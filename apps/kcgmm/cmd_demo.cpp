// kcgmm demo: the built-in main job. Synthesises the paper's hand sequence
// (430 frames, 0.5 cm voxels, fingers waving and closing to a fist twice while
// the palm rotates), tracks it, evaluates it and prints the result beside the
// paper's figures; writes the HTML report of the run (report.hpp: summary,
// plots, 3-D viewer with the truth and the voxels) and a rendered frame
// (render.hpp) and prints their absolute paths.
#include "commands.hpp"
#include "prior_options.hpp"
#include "progress.hpp"
#include "vocabulary.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>
#include <kcgmm/report/render.hpp>
#include <kcgmm/report/report.hpp>
#include <kcgmm/synth/hand.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

namespace kcgmm::cli {

namespace {

struct DemoArgs {
  std::string out = "demo-out";
  int frames = 430;
  std::string m_step = "default";
  TrackOptions options;
  std::size_t report_voxels = 4000;  // display cap of the report's voxels per frame
  long render_frame = -1;            // -1: the frame at a sixth of the sequence
  bool no_report = false;
  bool quiet = false;
  bool force = false;
  GivenWidthEmOptions given;  // the hand has no width calibration: unused
};

struct PaperFigure {
  const char* name;
  double paper_cm_or_deg;
};

void run_demo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  TrackOptions options = a.options;
  options.em.m_step = parse_m_step(a.m_step);
  if (const std::string why = options.validate(); !why.empty()) throw OptionError(why);  // before anything is written
  const fs::path out(a.out);
  std::error_code ec;
  if (!a.force && fs::exists(out / ("poses-" + a.m_step + ".jsonl"), ec))
    throw InputError(a.out, "holds an earlier demo's poses-" + a.m_step + ".jsonl: pass --force to overwrite it");
  fs::create_directories(out);
  const fs::path sequence = out / "hand-wave";

  SynthOptions synth;
  synth.motion = "wave";
  synth.frames = a.frames;
  synth.voxel_size = 0.005;
  Progress synth_progress("synth", a.quiet);
  const SynthReport made =
      synthesize(sequence.string(), synth,
                 [&](const SynthFrame&, std::size_t done, std::size_t total) { synth_progress.update(done, total); });
  char line[512];
  std::snprintf(line, sizeof line,
                "%zu frames of the paper's hand wave at 0.5 cm voxels (%.0f voxels per frame on average) in %s",
                made.frames.size(), made.mean_occupied, sequence.c_str());
  synth_progress.summary(line);

  const Model model = resolve_model("hand");
  const auto frames = open_frames((sequence / "frames").string());
  const Pose start = pose_from_record(model, read_pose_file((sequence / "init.json").string()));
  const fs::path poses_path = out / ("poses-" + a.m_step + ".jsonl");
  Progress progress("track", a.quiet);
  const TrackSummary summary =
      track_to_file(model, *frames, start, options, poses_path.string(), {},
                    [&](std::size_t done, std::size_t total) { progress.update(done, total); });
  std::snprintf(line, sizeof line, "%zu frames, %.1f EM iterations per frame, %.2f s (%.1f frames/s) -> %s",
                summary.frames, summary.mean_iterations, summary.seconds,
                summary.frames / std::max(summary.seconds, 1e-9), poses_path.c_str());
  progress.summary(line);

  const EvalReport report = evaluate(read_poses((sequence / "truth.jsonl").string()), read_poses(poses_path.string()));
  {
    std::ofstream json(out / ("eval-" + a.m_step + ".json"));
    json << to_json(report) << "\n";
  }
  std::printf("%s\n", format_table(report).c_str());
  std::printf(
      "Beside the paper (Cheng & Trivedi, sec. 4, synthetic hand, 430 frames, 0.5 cm voxels), mean absolute error:\n");
  std::printf("  %-28s %10s %10s\n", "", "paper", "kcgmm");
  std::printf("  %-28s %10.2f %10.3f   cm\n", "component centre error", 0.33,
              report.center_error ? report.center_error->mean * 100 : -1.0);
  std::printf("  %-28s %10.2f %10.3f   deg\n", "orientation error", 8.51,
              report.angle_error_deg ? report.angle_error_deg->mean : -1.0);
  std::printf("  %-28s %10.2f %10.3f   cm\n", "joint position error", 0.5, report.joint_error.mean * 100);
  std::printf("M-step: %s. Files: %s (frames, truth), %s, %s\n", a.m_step.c_str(), sequence.c_str(), poses_path.c_str(),
              (out / ("eval-" + a.m_step + ".json")).c_str());
  if (a.no_report) return;

  // The report of the run (estimate, truth, voxels) and one rendered frame.
  ReportInputs inputs;
  inputs.model = &model;
  inputs.estimate = read_poses(poses_path.string());
  inputs.truth = read_poses((sequence / "truth.jsonl").string());
  inputs.frames = frames.get();
  inputs.poses_name = poses_path.string();
  inputs.truth_name = (sequence / "truth.jsonl").string();
  inputs.frames_name = (sequence / "frames").string();
  ReportOptions report_options;
  report_options.title =
      "kcgmm demo: the paper's hand wave (" + std::to_string(summary.frames) + " frames, " + a.m_step + " M-step)";
  report_options.up = "y";  // the hand model's up axis
  report_options.max_voxels_per_frame = a.report_voxels;
  const fs::path report_path = fs::absolute(out / ("report-" + a.m_step + ".html"));
  Progress report_progress("report", a.quiet);
  const ReportSummary written =
      write_report(inputs, report_options, report_path.string(),
                   [&](std::size_t done, std::size_t total) { report_progress.update(done, total); });
  std::snprintf(line, sizeof line, "%.1f MB, %zu frames, %zu of %zu voxels shown", double(written.bytes) / 1e6,
                written.frames, written.voxels_shown, written.voxels_read);
  report_progress.summary(line);

  RenderSelection selection;
  // A sixth into the wave the fingers are half closed: the picture shows the
  // fitted phalanges bent over the voxels (the middle frame is seen edge-on).
  selection.frame = a.render_frame >= 0 ? a.render_frame : inputs.estimate[inputs.estimate.size() / 6].frame;
  RenderOptions render_options;
  render_options.up = "y";
  render_options.view = View{20, 20};
  render_options.width = 480;
  render_options.height = 480;
  const fs::path render_dir = fs::absolute(out / ("render-" + a.m_step));
  const auto rendered = render_poses(model, inputs.estimate, inputs.poses_name, &*inputs.truth, frames.get(), selection,
                                     render_options, render_dir.string());
  std::printf("Report: %s\n", report_path.c_str());
  for (const RenderedFrame& r : rendered) std::printf("Rendered frame %ld: %s\n", r.frame, r.path.c_str());
}

void add_demo(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd =
      app.add_subcommand("demo",
                         "The built-in demo: synthesise the paper's hand sequence (430 frames, 0.5 cm voxels),\n"
                         "track it, evaluate it and print the errors beside the paper's figures (cm, degrees);\n"
                         "write its HTML report (OUT/report-MSTEP.html) and a rendered frame (OUT/render-MSTEP/).");
  cmd->add_option("--out", args->out, "output directory (an earlier demo's poses there are refused unless --force)")
      ->capture_default_str();
  cmd->add_flag("--force", args->force, "overwrite an earlier demo's results in --out");
  deprecated_alias(cmd, "--frames",
                   cmd->add_option("--count", args->frames, "frames of the wave sequence")
                       ->capture_default_str()
                       ->check(CLI::PositiveNumber));
  add_em_options(cmd, args->options, args->m_step, args->given);
  deprecated_alias(cmd, "--report-voxels",
                   cmd->add_option("--max-voxels", args->report_voxels,
                                   "display cap of voxels per frame in the report (surface voxels; coarser above it; "
                                   "0: no cap)")
                       ->capture_default_str());
  cmd->add_option("--render-frame", args->render_frame,
                  "frame number of the rendered PNG (default: the frame a sixth into the sequence)");
  cmd->add_flag("--no-report", args->no_report, "write no HTML report and no rendered frame");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress on stderr");
  cmd->callback([args] { run_demo(*args); });
}

}  // namespace

KCGMM_COMMAND(demo, add_demo);

}  // namespace kcgmm::cli
