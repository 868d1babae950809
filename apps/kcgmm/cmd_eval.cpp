// kcgmm eval: error of estimated poses against ground truth (paper, section 4).
#include "commands.hpp"
#include "vocabulary.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/poses.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace {

struct EvalArgs {
  std::string truth, poses, relative_to = "auto", out;
  bool json = false;
  long skip = 0, first = 0, count = 0, last = 0;
  double lost_threshold = kcgmm::EvalOptions{}.lost_threshold;
  CLI::Option* first_option = nullptr;
  CLI::Option* count_option = nullptr;
  CLI::Option* last_option = nullptr;
};

std::vector<kcgmm::PoseRecord> read_existing(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw kcgmm::InputError(path, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw kcgmm::InputError(path, "not a regular file");
  return kcgmm::read_poses(path);
}

void run_eval(const EvalArgs& args) {
  kcgmm::EvalOptions options;
  options.relative_to = args.relative_to;
  options.lost_threshold = args.lost_threshold;
  options.skip = args.skip;
  if (args.first_option->count()) options.first_frame = args.first;
  if (args.count_option->count()) {
    if (args.count < 1) throw kcgmm::OptionError("--count must be at least 1, got " + std::to_string(args.count));
    options.last_frame = args.first + args.count - 1;
  }
  if (args.last_option->count()) options.last_frame = args.last;
  options.truth_name = args.truth;
  options.estimate_name = args.poses;
  kcgmm::throw_if_invalid(options.validate());

  const std::vector<kcgmm::PoseRecord> truth = read_existing(args.truth);
  const std::vector<kcgmm::PoseRecord> poses = read_existing(args.poses);
  const kcgmm::EvalReport report = kcgmm::evaluate(truth, poses, options);
  const std::string text = args.json ? kcgmm::to_json(report) + "\n" : kcgmm::format_table(report);

  if (args.out.empty()) {
    std::cout << text << std::flush;
    return;
  }
  std::ofstream out(args.out, std::ios::binary | std::ios::trunc);
  if (!out) throw kcgmm::InputError(args.out, "cannot open for writing");
  out << text;
  out.close();
  if (!out) throw kcgmm::InputError(args.out, "write failed");
}

void add_eval(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Error of estimated poses against ground truth, frames matched by number: joint position error, "
      "segment centre and angle error (mean, RMS, median, mode, 95th percentile, max), lost frames, and "
      "with --relative-to the HumanEva relative error. Table in cm and degrees; --json in metres and degrees.");
  cmd->add_option("--truth", args->truth, "ground-truth poses (JSON lines, kcgmm.pose/1)")->required();
  cmd->add_option("--poses", args->poses, "estimated poses (JSON lines, kcgmm.pose/1), e.g. from kcgmm track")
      ->required();
  cmd->add_flag("--json", args->json, "print the report as JSON (metres, degrees) instead of the table");
  cmd->add_option("--relative-to", args->relative_to, kcgmm::cli::kRelativeToHelp)->capture_default_str();
  cmd->add_option("--skip", args->skip, "leave out the first N frames in common (e.g. the initialisation frame)");
  args->first_option = cmd->add_option("--first", args->first, "first frame number to evaluate (default: the first)");
  args->count_option = cmd->add_option("--count", args->count,
                                       "evaluate the N frame numbers from --first (0 without it) on (default: all)");
  // The range's end as a frame number: the old spelling, kept working.
  args->last_option = cmd->add_option("--last", args->last)->group("")->each([cmd](const std::string&) {
    kcgmm::cli::warn_deprecated(cmd, "--last", "--count N (frame numbers --first .. --first + N - 1)");
  });
  args->last_option->excludes(args->count_option);
  cmd->add_option("--lost-threshold", args->lost_threshold, "a frame whose mean joint error exceeds this is lost (m)")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "write the report to FILE instead of standard output");
  cmd->callback([args] { run_eval(*args); });
}

}  // namespace

KCGMM_COMMAND(eval, add_eval);
