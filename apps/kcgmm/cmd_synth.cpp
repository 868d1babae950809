// kcgmm synth hand: the paper's synthetic hand sequence (section 4), voxel
// images with exact ground truth.
#include "cmd_synth.hpp"

#include "commands.hpp"
#include "progress.hpp"
#include "vocabulary.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/synth/hand.hpp>

#include <cstdio>
#include <memory>
#include <string>

namespace kcgmm::cli {

CLI::App& synth_command(CLI::App& app) {
  const auto found = app.get_subcommands([](CLI::App* c) { return c->get_name() == "synth"; });
  if (!found.empty()) return *found.front();
  CLI::App* synth = app.add_subcommand(
      "synth",
      "Make synthetic voxel sequences with exact ground truth (frames/*.binvox, truth.jsonl, init.json).\n"
      "Units: metres and degrees.");
  synth->require_subcommand(1);
  return *synth;
}

namespace {

struct SynthHandArgs {
  SynthOptions options;
  std::string out;
  bool quiet = false;
};

void run_synth_hand(const SynthHandArgs& a) {
  throw_if_invalid(a.options.validate());
  Progress progress("synth hand", a.quiet);
  const SynthReport report = synthesize(
      a.out, a.options, [&](const SynthFrame&, std::size_t done, std::size_t total) { progress.update(done, total); });
  char line[512];
  std::snprintf(line, sizeof line,
                "%zu frames of model '%s', motion %s, voxel %.4g m; occupied voxels per frame min %zu, mean %.0f, max "
                "%zu; %.2f s -> %s (frames/, truth.jsonl, init.json)",
                report.frames.size(), report.model.c_str(), report.motion.c_str(), report.voxel_size,
                report.min_occupied, report.mean_occupied, report.max_occupied, report.seconds, a.out.c_str());
  progress.summary(line);
}

void add_synth_hand(CLI::App& synth) {
  auto args = std::make_shared<SynthHandArgs>();
  CLI::App* cmd = synth.add_subcommand(
      "hand",
      "The paper's synthetic hand sequence: each segment of the model a solid cylinder of voxels, posed by a motion.\n"
      "Writes OUT/frames/000000.binvox ..., OUT/truth.jsonl (one kcgmm.pose/1 line per frame, metres) and\n"
      "OUT/init.json (frame 0's truth, the start pose for kcgmm track --init). Units: metres and degrees.\n"
      "Motions: wave (fingers bend 0-90 degrees in a wave while the palm rotates +-40 degrees; fist twice),\n"
      "random (smooth random motion within each joint's range, from --seed), or a ManipNet hand BVH file\n"
      "(e.g. data/hand/manipnet/cup1_rightHand.bvh) retargeted onto the model.");
  cmd->add_option("--out", args->out, "output directory (created if needed)")->required();
  CLI::Option* count = cmd->add_option(
      "--count", args->options.frames,
      "number of frames (default: 430 for wave and random; all frames of a BVH clip, else its first N)");
  deprecated_alias(cmd, "--frames", count);
  CLI::Option* voxel_size =
      cmd->add_option("--voxel-size", args->options.voxel_size, "voxel edge length in metres (the paper: 0.005)")
          ->capture_default_str();
  deprecated_alias(cmd, "--voxel", voxel_size);
  cmd->add_option("--motion", args->options.motion, "wave, random, or the path of a .bvh file")->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "seed of the random motion")->capture_default_str();
  cmd->add_option("--model", args->options.model, "built-in model name or model file (YAML)")->capture_default_str();
  cmd->add_flag("--quiet,-q", args->quiet, "no progress or summary on stderr");
  cmd->callback([args] { run_synth_hand(*args); });
}

void add_synth(CLI::App& app) { add_synth_hand(synth_command(app)); }

}  // namespace

KCGMM_COMMAND(synth, add_synth);

}  // namespace kcgmm::cli
