// kcgmm demo: the built-in main job. Synthesises the paper's hand sequence
// (430 frames, 0.5 cm voxels, fingers waving and closing to a fist twice while
// the palm rotates), tracks it, evaluates it and prints the result beside the
// paper's figures.
#include "commands.hpp"
#include "progress.hpp"

#include <kcgmm/eval.hpp>
#include <kcgmm/frames.hpp>
#include <kcgmm/model_file.hpp>
#include <kcgmm/poses.hpp>
#include <kcgmm/synth.hpp>
#include <kcgmm/track.hpp>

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
  bool quiet = false;
};

struct PaperFigure {
  const char* name;
  double paper_cm_or_deg;
};

void run_demo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  const fs::path out(a.out);
  fs::create_directories(out);
  const fs::path sequence = out / "hand-wave";

  SynthOptions synth;
  synth.motion = "wave";
  synth.frames = a.frames;
  synth.voxel_size = 0.005;
  Progress synth_progress("synth", a.quiet);
  const SynthReport made = synthesize(sequence.string(), synth, [&](const SynthFrame&, std::size_t done, std::size_t total) {
    synth_progress.update(done, total);
  });
  char line[512];
  std::snprintf(line, sizeof line, "%zu frames of the paper's hand wave at 0.5 cm voxels (%.0f voxels per frame on average) in %s",
                made.frames.size(), made.mean_occupied, sequence.c_str());
  synth_progress.summary(line);

  const Model model = resolve_model("hand");
  TrackOptions options;
  options.em.m_step = parse_m_step(a.m_step);
  const auto frames = open_frames((sequence / "frames").string());
  const Pose start = pose_from_record(model, read_pose_file((sequence / "init.json").string()));
  const fs::path poses_path = out / ("poses-" + a.m_step + ".jsonl");
  PoseWriter writer(poses_path.string());
  Progress progress("track", a.quiet);
  const TrackSummary summary = track(
      model, *frames, start, options,
      [&](const FrameResult& r) { writer.write(make_record(model, r, static_cast<long>(r.index))); },
      [&](std::size_t done, std::size_t total) { progress.update(done, total); });
  std::snprintf(line, sizeof line, "%zu frames, %.1f EM iterations per frame, %.2f s (%.1f frames/s) -> %s", summary.frames,
                summary.mean_iterations, summary.seconds, summary.frames / std::max(summary.seconds, 1e-9),
                poses_path.c_str());
  progress.summary(line);

  const EvalReport report = evaluate(read_poses((sequence / "truth.jsonl").string()), read_poses(poses_path.string()));
  {
    std::ofstream json(out / ("eval-" + a.m_step + ".json"));
    json << to_json(report) << "\n";
  }
  std::printf("%s\n", format_table(report).c_str());
  std::printf("Beside the paper (Cheng & Trivedi, sec. 4, synthetic hand, 430 frames, 0.5 cm voxels), mean absolute error:\n");
  std::printf("  %-28s %10s %10s\n", "", "paper", "kcgmm");
  std::printf("  %-28s %10.2f %10.3f   cm\n", "component centre error", 0.33, report.center_error ? report.center_error->mean * 100 : -1.0);
  std::printf("  %-28s %10.2f %10.3f   deg\n", "orientation error", 8.51, report.angle_error_deg ? report.angle_error_deg->mean : -1.0);
  std::printf("  %-28s %10.2f %10.3f   cm\n", "joint position error", 0.5, report.joint_error.mean * 100);
  std::printf("M-step: %s. Files: %s (frames, truth), %s, %s\n", a.m_step.c_str(), sequence.c_str(), poses_path.c_str(),
              (out / ("eval-" + a.m_step + ".json")).c_str());
}

void add_demo(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand("demo", "The built-in demo: synthesise the paper's hand sequence (430 frames, 0.5 cm voxels),\n"
                                             "track it, evaluate it and print the errors beside the paper's figures (cm, degrees).");
  cmd->add_option("--out", args->out, "Output directory")->capture_default_str();
  cmd->add_option("--frames", args->frames, "Frames of the wave sequence")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--m-step", args->m_step, "M-step: default or paper")->capture_default_str()->check(CLI::IsMember({"default", "paper"}));
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args] { run_demo(*args); });
}

}  // namespace

KCGMM_COMMAND(demo, add_demo);

}  // namespace kcgmm::cli
