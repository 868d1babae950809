// Batches: many independent sequences from one manifest, resumable, sharded
// across machines (Slurm array tasks, GNU parallel jobs), merged into one table.
//
// The manifest is a CSV file (RFC 4180 quoting; blank lines and lines starting
// with '#' are skipped), one sequence per row after the header:
//   name        unique; the output folder OUT/<name> ([A-Za-z0-9._-], not . or ..)
//   model       a built-in model name or a model file
//   frames      voxel frames (a folder, a glob or one file), or
//   cameras     cameras.json with either
//     silhouettes   DIR/<camera>/<frame>.png masks, or
//     images + background   colour frames and empty-scene images
//                   (silhouettes extracted as `kcgmm silhouettes`, then carved)
//   init        optional: start pose for the first frame (a pose object, or
//               joints only); empty, "auto" or no column: found from the voxels
//               (auto_init.hpp; human body models only)
//   truth       optional: true poses (JSON lines); the sequence is evaluated
// and, optionally, any option of `kcgmm track` or `pipeline` by its flag name
// without the dashes (m-step, max-iterations, tolerance, constraint-weight,
// joint-limit-sigma, temporal-sigma, first, count, max-points, voxel-size,
// vdb-grid, no-calibrate, init-as-given, joint-convention, voxel, min-views, bounds, relative-to); an empty cell
// keeps the default. Relative paths are relative to the manifest's folder.
// read_manifest() checks every row before anything runs: a missing column, an
// unknown column, a duplicate name, a path that does not exist, an unknown
// model or a bad option value is an InputError naming the manifest's line.
//
// Each sequence writes, in OUT/<name>/: poses.jsonl (streamed frame by frame),
// eval.json (with truth), frames/ (when carved), silhouettes/ (from images),
// log.txt (warnings), and last status.json, the completion marker
// ("kcgmm.batch-status/1": status "done" or "failed" with the error). A re-run
// skips every sequence whose marker says done for the same manifest row; a
// sequence cut off (no marker) resumes after its last complete frame when its
// records check out against the run (check_resume, as `kcgmm track --resume`;
// carving is kept when frames.done says it finished), else it starts again;
// a failed one or a changed row starts again from scratch. A failed sequence does not stop the others. A sequence
// runs under an exclusive flock on OUT/<name>/.lock; one whose lock another
// process holds is reported failed ("being run by another kcgmm batch") and
// left untouched.
//
// Chunks (BatchOptions::chunk): a voxel-frame sequence longer than `chunk`
// frames is split into overlapping chunks of `chunk` frames, consecutive ones
// sharing `overlap` frames (the last one takes the remainder, up to
// chunk + stride - 1 frames), each tracked on its own from the automatic
// initialisation (chunk 0 from the manifest's init when it has one; the later
// chunks from the voxels, with the segment lengths the init calibrated) into
// OUT/<name>/chunk-KKK/ with its own marker. Chunks are the units that shards
// and jobs share out, so one long sequence runs on many workers. The worker
// that completes a sequence's last chunk stitches them (stitch.hpp in
// src/batch: relabelled left/right where the overlap says a chunk faces the
// other way, seam at the overlap frame where the chunks agree best) into
// OUT/<name>/poses.jsonl, evaluates it and writes its status.json. Sequences
// from cameras are not split (they are carved by the worker that tracks them).
#pragma once

#include <kcgmm/carve/carve.hpp>
#include <kcgmm/core/calibrate_widths.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/track.hpp>

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

struct BatchSequence {
  std::string name;
  int line = 0;       // in the manifest file
  std::string model;  // as written (resolved when read)
  // Paths, resolved against the manifest's folder; empty when not given.
  std::string frames, cameras, silhouettes, images, background, init, truth;
  TrackOptions track;
  FrameReadOptions read;
  CarveOptions carve;
  std::optional<Bounds> bounds;
  bool calibrate = true;
  // Column init-as-given: an init's left and right kept as given, not renamed
  // where a pair of limbs fits far better exchanged (initialize.hpp).
  bool check_init_sides = true;
  // Columns outlier-weight / parameter-tolerance given: kept as written (else
  // a body whose widths are calibrated gets with_width_defaults', as in track).
  GivenWidthEmOptions given_em;
  // Joints in the init's convention (joint_convention.hpp) when the init has
  // joints: column joint-convention, "init" (default) or "model". Every chunk
  // applies the same offsets, measured on the sequence's first frame fitted
  // from the init.
  bool init_convention = true;
  // Column convention-frames: with an init of several frames' joints (JSON
  // lines), the convention measured on its records of the first N frames
  // (joint_convention_from_init's later frames), as track --convention-frames.
  std::size_t convention_frames = 1;
  // Column convention-sides: "pooled" (default, true) or "own" (false), as
  // track --convention-sides (JointConventionOptions::pool_sides).
  bool pool_convention_sides = true;
  // Column subject-height: the subject's standing height (m) when known, which
  // sizes the body found without an init (AutoInitOptions::subject_height).
  double subject_height = 0;
  // With truth: the reference joint of the relative error; "auto": pelvis
  // when every truth and estimated frame has it; "": none.
  std::string relative_to = "auto";
  // The row's cells in header order, joined: a finished sequence is skipped
  // only when this is unchanged.
  std::string fingerprint;
};

struct Manifest {
  std::string path;
  std::vector<BatchSequence> sequences;
};

// Throws InputError(path, reason, line) for every problem named above.
Manifest read_manifest(const std::string& path);

struct BatchOptions {
  // This run takes sequences shard_index, shard_index + shard_count, ... (0-based,
  // in manifest order; Slurm's array index).
  std::size_t shard_index = 0, shard_count = 1;
  std::size_t jobs = 1;  // sequences tracked side by side
  int threads = 0;       // in all (0: OpenMP's default), split between the jobs
  // Run every sequence of the shard again from its first frame, finished ones
  // too: their earlier outputs are removed first (kcgmm batch --force).
  bool force = false;
  // Split each voxel-frame sequence longer than `chunk` frames into chunks
  // overlapping by `overlap` frames (0: whole sequences; see above).
  std::size_t chunk = 0, overlap = 10;
  std::string validate() const;
};

enum class SequenceStatus { done, skipped, failed };
const char* to_string(SequenceStatus s);

struct SequenceOutcome {
  std::string name;
  int line = 0;
  SequenceStatus status = SequenceStatus::failed;
  std::string error;                 // when failed
  std::size_t frames = 0;            // in poses.jsonl
  std::size_t resumed_frames = 0;    // of which kept from a cut-off earlier run
  double track_seconds = 0;          // tracking only
  double seconds = 0;                // the whole sequence (silhouettes, carving, tracking, evaluation)
  std::optional<double> joint_mean;  // m, with truth
  std::size_t lost_frames = 0;       // with truth
  std::size_t chunks = 0;            // a stitched sequence: its chunks (0: tracked whole)
  std::size_t relabelled = 0;        // of which relabelled left <-> right at the stitch
};

struct BatchReport {
  // This shard's units in manifest order (a chunk is named <name>/chunk-KKK),
  // then the sequences this run stitched.
  std::vector<SequenceOutcome> sequences;
  std::size_t done = 0, skipped = 0, failed = 0;
  int threads_per_job = 1;
  double seconds = 0;
};

// Called when a sequence starts running (outcome == nullptr; not for one skipped
// as done) and when it ends (done, skipped or failed).
using BatchCallback = std::function<void(const BatchSequence& sequence, const SequenceOutcome* outcome)>;

// The names of this shard's units, in order: its sequences, a chunked one's
// chunks as <name>/chunk-KKK (what --check lists).
std::vector<std::string> batch_units(const Manifest& manifest, const BatchOptions& options);

// Runs this shard's sequences of `manifest` into out_dir (created), `jobs` at a
// time. Callbacks come from the worker threads, one at a time.
BatchReport run_batch(const Manifest& manifest, const std::string& out_dir, const BatchOptions& options,
                      const BatchCallback& on_sequence = {});

// ---------------------------------------------------------------------------
// Merging: one row per manifest sequence, from the files of every shard.
//
// summary.csv columns (metres; empty when not applicable):
//   name, status (done; failed; incomplete: started, no marker; stale: done
//   for another manifest row; missing: never started), frames, joint_mean_m, joint_rms_m, joint_p95_m,
//   relative_mean_m, relative_rms_m, relative_p95_m, lost_frames, fps (tracking),
//   seconds (whole sequence), error.
// summary.html: the same table (centimetres) and, per sequence, a plot of the
// mean joint error per frame (with truth) or of the EM iterations per frame;
// self-contained (inline CSS and SVG, no script, no network).
struct SummaryRow {
  std::string name, status, error;
  std::size_t frames = 0;
  std::optional<double> joint_mean, joint_rms, joint_p95, relative_mean, relative_rms, relative_p95;
  std::optional<std::size_t> lost_frames;
  std::optional<double> fps, seconds;
  // The plotted series: per-frame mean joint error (m) or EM iterations.
  std::vector<long> plot_frames;
  std::vector<double> plot_values;
  bool plot_is_error = false;
};

struct MergeReport {
  std::vector<SummaryRow> rows;
  std::size_t done = 0, failed = 0, incomplete = 0, missing = 0;  // incomplete counts stale too
  std::string csv_path, html_path;
};

// Writes out_dir/summary.csv and out_dir/summary.html (each atomically).
MergeReport merge_batch(const Manifest& manifest, const std::string& out_dir);

}  // namespace kcgmm
