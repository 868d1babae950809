// kcgmm batch: every sequence of a manifest (or this shard's), resumable, and
// --merge: one summary table of all shards.
#include "commands.hpp"

#include <kcgmm/batch/batch.hpp>
#include <kcgmm/core/error.hpp>

#include <cstdio>
#include <memory>

namespace kcgmm::cli {

namespace {

struct BatchArgs {
  std::string manifest, out, shard = "0/1";
  BatchOptions options;
  bool merge = false, check = false, quiet = false;
};

// "I/N", 0 <= I < N.
void parse_shard(const std::string& text, BatchOptions& options) {
  const OptionError bad("--shard '" + text + "': expected I/N with 0 <= I < N (0-based, e.g. 0/4 .. 3/4)");
  const auto slash = text.find('/');
  if (slash == std::string::npos) throw bad;
  const std::string i = text.substr(0, slash), n = text.substr(slash + 1);
  std::size_t used_i = 0, used_n = 0;
  long index = -1, count = 0;
  try {
    index = std::stol(i, &used_i), count = std::stol(n, &used_n);
  } catch (const std::logic_error&) {  // std::stol: not a number, or out of range
    throw bad;
  }
  if (used_i != i.size() || used_n != n.size() || index < 0 || count < 1) throw bad;
  options.shard_index = static_cast<std::size_t>(index);
  options.shard_count = static_cast<std::size_t>(count);
  BatchOptions shard_only;  // the other options are checked with their own names
  shard_only.shard_index = options.shard_index;
  shard_only.shard_count = options.shard_count;
  if (const std::string why = shard_only.validate(); !why.empty()) throw OptionError("--shard '" + text + "': " + why);
}

void run(BatchArgs& a) {
  parse_shard(a.shard, a.options);
  if (const std::string why = a.options.validate(); !why.empty()) throw OptionError("batch: " + why);
  Manifest manifest;
  try {
    manifest = read_manifest(a.manifest);
  } catch (const Error& e) {
    // Nothing has run: exit 2, apart from 1 (some sequences failed).
    std::fprintf(stderr, "kcgmm: error: %s\n", e.what());
    throw CLI::RuntimeError(2);
  }
  if ((a.check || a.merge) && a.options.force)
    throw OptionError("--force goes with tracking, not with --check or --merge");
  const std::vector<std::string> units = batch_units(manifest, a.options);
  if (a.check) {
    std::printf("%s: %zu sequences, valid; shard %zu/%zu takes:", a.manifest.c_str(), manifest.sequences.size(),
                a.options.shard_index, a.options.shard_count);
    for (const std::string& name : units) std::printf(" %s", name.c_str());
    std::printf("\n");
    return;
  }
  if (a.merge) {
    const MergeReport m = merge_batch(manifest, a.out);
    if (!a.quiet)
      std::fprintf(stderr, "batch: merged %zu sequences: %zu done, %zu failed, %zu incomplete, %zu missing -> %s, %s\n",
                   m.rows.size(), m.done, m.failed, m.incomplete, m.missing, m.csv_path.c_str(), m.html_path.c_str());
    if (m.done != m.rows.size()) throw CLI::RuntimeError(1);
    return;
  }
  std::size_t finished = 0;
  const std::size_t mine = units.size();
  const BatchReport report =
      run_batch(manifest, a.out, a.options, [&](const BatchSequence& s, const SequenceOutcome* o) {
        if (a.quiet) return;
        if (!o) {
          std::fprintf(stderr, "batch: %s (line %d) started\n", s.name.c_str(), s.line);
          return;
        }
        char accuracy[64] = "";
        if (o->joint_mean)
          std::snprintf(accuracy, sizeof accuracy, ", mean joint error %.2f cm, %zu lost", 100 * *o->joint_mean,
                        o->lost_frames);
        if (o->chunks > 0) {
          // A sequence stitched from its chunks.
          if (o->status == SequenceStatus::failed)
            std::fprintf(stderr, "batch: %s stitch FAILED: %s\n", s.name.c_str(), o->error.c_str());
          else
            std::fprintf(stderr, "batch: %s stitched from %zu chunks (%zu relabelled left/right): %zu frames%s\n",
                         s.name.c_str(), o->chunks, o->relabelled, o->frames, accuracy);
          std::fflush(stderr);
          return;
        }
        ++finished;
        if (o->status == SequenceStatus::failed)
          std::fprintf(stderr, "batch: [%zu/%zu] %s FAILED: %s\n", finished, mine, s.name.c_str(), o->error.c_str());
        else
          std::fprintf(stderr, "batch: [%zu/%zu] %s %s: %zu frames, %.1f frames/s%s, %.2f s\n", finished, mine,
                       s.name.c_str(), o->status == SequenceStatus::skipped ? "skipped (done before)" : "done",
                       o->frames, o->track_seconds > 0 ? (o->frames - o->resumed_frames) / o->track_seconds : 0.0,
                       accuracy, o->seconds);
        if (o->status == SequenceStatus::done && o->resumed_frames > 0)
          std::fprintf(stderr, "batch: %s resumed after %zu frames kept from the cut-off run\n", s.name.c_str(),
                       o->resumed_frames);
        std::fflush(stderr);
      });
  if (!a.quiet)
    std::fprintf(
        stderr,
        "batch: shard %zu/%zu: %zu %s, %zu done, %zu skipped, %zu failed; %zu jobs x %d threads, %.2f s -> %s\n",
        a.options.shard_index, a.options.shard_count, report.sequences.size(),
        a.options.chunk > 0 ? "chunks and sequences" : "sequences", report.done, report.skipped, report.failed,
        std::min(a.options.jobs, std::max<std::size_t>(1, mine)), report.threads_per_job, report.seconds,
        a.out.c_str());
  if (report.failed > 0) throw CLI::RuntimeError(1);
}

void add_batch(CLI::App& app) {
  auto a = std::make_shared<BatchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "Track every sequence of a manifest (CSV: name, model, frames or cameras + silhouettes or images + background,\n"
      "optional init (else found from the voxels) and truth, track options; docs/batch.md) into OUT/<name>/\n"
      "(poses.jsonl, eval.json with truth, status.json written last). A re-run skips finished sequences and resumes\n"
      "cut-off ones; a failed sequence is recorded and the others go on. --shard I/N runs every N-th sequence (or\n"
      "chunk, with --chunk) from I (0-based: one Slurm array task).\n"
      "--merge writes OUT/summary.csv and OUT/summary.html over all shards.\n"
      "Exit: 0 all done, 1 some sequence failed (with --merge: not all done), 2 bad manifest (nothing run).");
  cmd->add_option("--manifest", a->manifest, "manifest CSV (relative paths are relative to its folder)")->required();
  cmd->add_option("--out", a->out, "output folder")->required();
  cmd->add_option("--shard", a->shard, "I/N: this run takes sequences I, I+N, I+2N, ... (0-based)")
      ->capture_default_str();
  cmd->add_option("--jobs", a->options.jobs, "sequences tracked side by side")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", a->options.threads, "threads in all, split between the jobs (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--force", a->options.force,
                "track every sequence of this shard again from its first frame, finished ones too (their earlier "
                "outputs in OUT/<name>/ are removed first); without it a re-run skips and resumes");
  cmd->add_option("--chunk", a->options.chunk,
                  "split each voxel-frame sequence longer than this into overlapping chunks tracked on their own (each "
                  "from the automatic initialisation; chunk 0 from the init) and stitched at the overlaps; the chunks "
                  "are what --shard and --jobs share out (0: whole sequences)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--overlap", a->options.overlap, "frames that consecutive chunks share (below --chunk)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--merge", a->merge, "only merge: write OUT/summary.csv and OUT/summary.html");
  cmd->add_flag("--check", a->check, "only check the manifest and list this shard's sequences (nothing is written)");
  cmd->add_flag("--quiet,-q", a->quiet, "no progress lines on stderr");
  cmd->callback([a] { run(*a); });
}

}  // namespace

KCGMM_COMMAND(batch, add_batch);

}  // namespace kcgmm::cli
