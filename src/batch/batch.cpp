// The batch runner (batch.hpp): this shard's units (sequences, or chunks of
// long ones), `jobs` at a time, each tracked by track_to_file() like `kcgmm
// track`, its marker written last; chunks stitched by whoever completes the last.
#include "batch/status.hpp"
#include "batch/stitch.hpp"
#include "io/file_util.hpp"

#include <kcgmm/batch/batch.hpp>
#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/camera_files.hpp>
#include <kcgmm/carve/silhouette.hpp>
#include <kcgmm/carve/silhouette_agreement.hpp>
#include <kcgmm/core/auto_init.hpp>
#include <kcgmm/core/calibrate_widths.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/initialize.hpp>
#include <kcgmm/core/model_file.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/resume.hpp>

#include <fcntl.h>
#include <omp.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

namespace kcgmm {

namespace fs = std::filesystem;

std::string BatchOptions::validate() const {
  if (shard_count < 1) return "shard count must be at least 1";
  if (shard_index >= shard_count)
    return "shard index " + std::to_string(shard_index) + " is not below the shard count " +
           std::to_string(shard_count) + " (0-based: 0.." + std::to_string(shard_count - 1) + ")";
  if (jobs < 1) return "jobs must be at least 1";
  if (threads < 0) return "threads must be >= 0";
  if (chunk > 0 && chunk < 2) return "chunk must be at least 2 frames";
  if (chunk > 0 && overlap >= chunk)
    return "overlap (" + std::to_string(overlap) + ") must be below the chunk (" + std::to_string(chunk) + " frames)";
  return "";
}

const char* to_string(SequenceStatus s) {
  switch (s) {
    case SequenceStatus::done:
      return "done";
    case SequenceStatus::skipped:
      return "skipped";
    case SequenceStatus::failed:
      return "failed";
  }
  return "?";
}

namespace {

std::string choose_relative_to(const std::string& option, const std::vector<PoseRecord>& truth,
                               const std::vector<PoseRecord>& estimate) {
  if (option != "auto") return option;
  auto all_have = [](const std::vector<PoseRecord>& records) {
    return std::all_of(records.begin(), records.end(),
                       [](const PoseRecord& r) { return r.joints.count("pelvis") > 0; });
  };
  return all_have(truth) && all_have(estimate) ? "pelvis" : "";
}

// With truth: DIR/eval.json of the poses, the accuracy into `outcome`.
void evaluate_into(const BatchSequence& s, const fs::path& dir, SequenceOutcome& outcome) {
  if (s.truth.empty()) return;
  const std::vector<PoseRecord> truth = read_poses(s.truth);
  const fs::path poses = dir / "poses.jsonl";
  const std::vector<PoseRecord> estimate = read_poses(poses.string());
  EvalOptions eval;
  eval.relative_to = choose_relative_to(s.relative_to, truth, estimate);
  eval.truth_name = s.truth;
  eval.estimate_name = poses.string();
  const EvalReport report = evaluate(truth, estimate, eval);
  io::write_atomically((dir / "eval.json").string(), [&](std::ostream& out) { out << to_json(report) << "\n"; });
  outcome.joint_mean = report.joint_error.mean;
  outcome.lost_frames = report.lost_frames.size();
}

// Runs one sequence (or chunk) into `dir`; throws on any failure (recorded by
// the caller). Without an init the start is found from the voxels of its first
// frame; `size_from` (chunks after the first) is the init whose calibrated
// segment lengths that search keeps and whose joint convention, measured on
// the sequence's frame `first_of_sequence`, every chunk reports.
void track_sequence(const BatchSequence& s, const std::string& size_from, std::size_t first_of_sequence,
                    const fs::path& dir, int threads, SequenceOutcome& outcome) {
  const auto t0 = std::chrono::steady_clock::now();
  // Inputs first: a bad init or truth fails before anything is written.
  const Model base = resolve_model(s.model);
  std::optional<StartingPoint> given;
  if (!s.init.empty())
    given = starting_point_from_file(base, s.init, s.calibrate, s.check_init_sides, s.convention_frames);
  std::optional<StartingPoint> sized;
  if (!size_from.empty())
    sized = starting_point_from_file(base, size_from, s.calibrate, s.check_init_sides, s.convention_frames);
  if (!s.truth.empty()) read_poses(s.truth);

  // Carving (and silhouettes) are redone unless an earlier run finished them:
  // frames.done is written after the last frame.
  std::string frames = s.frames;
  // The masks the frames are carved from: the limb search's silhouette
  // agreement, as `kcgmm pipeline` uses them (LimbSearchOptions).
  const std::string masks = s.images.empty() ? s.silhouettes : (dir / "silhouettes").string();
  if (!s.cameras.empty()) {
    frames = (dir / "frames").string();
    const fs::path carved = dir / "frames.done";
    if (!fs::exists(carved)) {
      std::error_code ignored;
      fs::remove(dir / "poses.jsonl", ignored);  // tracked on frames about to be replaced
      fs::remove_all(dir / "frames", ignored);
      fs::remove_all(dir / "silhouettes", ignored);
      const std::vector<Camera> cameras = read_camera_files(s.cameras);  // cameras.json, TOML or EasyMocap
      std::string silhouettes = s.silhouettes;
      if (!s.images.empty()) {
        silhouettes = (dir / "silhouettes").string();
        extract_silhouettes(s.images, s.background, silhouettes, SilhouetteOptions{});
      }
      CarveOptions carve = s.carve;
      carve.threads = threads;
      carve_sequence(cameras, silhouettes, frames, s.bounds, carve);
      io::write_atomically(carved.string(), [](std::ostream& out) { out << "carved\n"; });
    }
  }

  const auto source = open_frames(frames, s.read);
  TrackOptions options = s.track;
  options.em.threads = threads;
  // A body whose widths are calibrated tracks with their EM options (outlier
  // component, parameter test) where the manifest leaves them off, as `kcgmm
  // track` does by default.
  WidthCalibrationOptions widths;
  if (s.calibrate) widths.segments = default_width_segments(base);
  options.em = with_width_defaults(options.em, widths, s.given_em);
  const fs::path poses = dir / "poses.jsonl";
  std::ofstream log(dir / "log.txt", std::ios::app);
  StartingPoint start;
  if (given) {
    start = *given;
    for (const ExchangedSides& e : given->exchanged) log << describe(e, s.init) << "\n";
  } else {
    AutoInitOptions automatic;
    automatic.em = options.em;
    automatic.scale_lengths = s.calibrate && !sized;
    if (automatic.scale_lengths) automatic.subject_height = s.subject_height;
    AutoInit found = auto_initialize(sized ? sized->model : base, *source, options.first_frame, automatic);
    log << describe(found.report) << "\n";
    start = StartingPoint{std::move(found.model), std::move(found.pose), std::nullopt, {}, {}, {}};
  }
  // Segment widths from the hull (calibrate_widths.hpp): measured from the
  // init on the sequence's first frames, the same for the sequence and all its
  // chunks; without an init, on the chunk's own first frames.
  if (s.calibrate) {
    WidthCalibrationReport report;
    if (sized && !given) {
      TrackOptions first = options;
      first.first_frame = first_of_sequence;
      start.model = calibrate_widths(sized->model, *source, sized->pose, first, widths, &report);
    } else {
      start.model = calibrate_widths(start.model, *source, start.pose, options, widths, &report);
      if (report.first_fit) start.pose = *report.first_fit;
    }
    if (report.frames > 0) log << describe(start.model, report) << "\n";
  }
  // The init's joint convention, the same for the sequence and all its chunks.
  if (const StartingPoint* init = given   ? &*given
                                  : sized ? &*sized
                                          : nullptr;
      init && s.init_convention && !init->joints.empty()) {
    TrackOptions first = options;
    first.first_frame = given ? options.first_frame : first_of_sequence;
    JointConventionOptions sides;
    sides.pool_sides = s.pool_convention_sides;
    options.joint_convention =
        joint_convention_from_init(start.model, *source, init->pose, first, init->joints, sides, init->later_joints);
    log << describe(init->model, options.joint_convention) << "\n";
  }
  // A cut-off run continues after its last complete frame when its records
  // check out against this run (resume.hpp, as `kcgmm track --resume`);
  // otherwise the sequence starts again from its first frame.
  std::vector<PoseRecord> done;  // the records a resumed run continues after
  bool append = false;
  std::size_t end = source->size();
  if (options.max_frames > 0) end = std::min(end, options.first_frame + options.max_frames);
  if (fs::exists(poses)) {
    try {
      std::vector<PoseRecord> records = cut_torn_tail(poses.string());
      if (!records.empty()) {
        const ResumePoint point = check_resume(start.model, *source, start.pose, options, records, poses.string());
        outcome.resumed_frames = point.done;
        done = std::move(records);
        options.max_frames = end > point.next_frame ? end - point.next_frame : 0;
        options.first_frame = point.next_frame;
        append = true;
        log << "resumed after " << point.done << " frames, at frame " << point.next_frame << "\n";
      }
    } catch (const Error& e) {
      log << "cannot resume, restarting: " << e.what() << "\n";
      outcome.resumed_frames = 0;
    }
  }
  if (!s.cameras.empty() && !masks.empty())
    options.image_agreement =
        silhouette_agreement_from_folder(start.model, read_camera_files(s.cameras), masks, *source);
  TrackSummary summary;
  if (!append || options.max_frames > 0)
    summary = track_to_file(
        start.model, *source, TrackStart(start.pose, done, poses.string()), options, poses.string(),
        [&](const FrameResult& r) {
          for (const auto& w : r.report.warnings) log << r.name << ": " << w << "\n";
        },
        {}, append);
  outcome.frames = outcome.resumed_frames + summary.frames;
  outcome.track_seconds = summary.seconds;
  evaluate_into(s, dir, outcome);
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Holds an exclusive flock on DIR/<name>/.lock while a sequence runs, so two
// batches given the same shard by mistake never write one sequence at once.
// The kernel drops the lock when the process dies, SIGKILL included.
class SequenceLock {
 public:
  explicit SequenceLock(const fs::path& file) : fd_(::open(file.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644)) {
    if (fd_ < 0) throw InputError(file.string(), "cannot open lock file: " + io::errno_text());
    held_ = ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
  }
  ~SequenceLock() { ::close(fd_); }
  SequenceLock(const SequenceLock&) = delete;
  SequenceLock& operator=(const SequenceLock&) = delete;
  bool held() const { return held_; }

 private:
  int fd_;
  bool held_ = false;
};

// Done before with the same manifest row (and the same chunking): the outcome
// to report, else nullopt.
std::optional<SequenceOutcome> finished_before(const BatchSequence& s, const fs::path& dir,
                                               const std::string& chunking) {
  const auto marker = batch::read_status((dir / batch::kStatusFile).string());
  if (!marker || marker->status != "done" || marker->fingerprint != s.fingerprint || marker->chunking != chunking ||
      !fs::exists(dir / "poses.jsonl"))
    return std::nullopt;
  SequenceOutcome outcome;
  outcome.name = s.name;
  outcome.line = s.line;
  outcome.status = SequenceStatus::skipped;
  outcome.frames = marker->frames;
  outcome.track_seconds = marker->track_seconds;
  outcome.seconds = marker->seconds;
  outcome.joint_mean = marker->joint_mean;
  outcome.lost_frames = marker->lost_frames;
  outcome.resumed_frames = marker->resumed_frames;
  outcome.chunks = marker->chunks;
  outcome.relabelled = marker->relabelled;
  return outcome;
}

// The completion marker, written last; a failure to write it fails a done sequence.
void write_marker(const BatchSequence& s, const fs::path& dir, int threads, const std::string& chunking,
                  SequenceOutcome& outcome) {
  batch::Status marker;
  marker.name = s.name;
  marker.line = s.line;
  marker.status = outcome.status == SequenceStatus::done ? "done" : "failed";
  marker.error = outcome.error;
  marker.frames = outcome.frames;
  marker.resumed_frames = outcome.resumed_frames;
  marker.track_seconds = outcome.track_seconds;
  marker.seconds = outcome.seconds;
  marker.joint_mean = outcome.joint_mean;
  marker.lost_frames = outcome.lost_frames;
  marker.threads = threads;
  marker.fingerprint = s.fingerprint;
  marker.chunking = chunking;
  marker.chunks = outcome.chunks;
  marker.relabelled = outcome.relabelled;
  try {
    batch::write_status((dir / batch::kStatusFile).string(), marker);
  } catch (const std::exception& e) {
    if (outcome.status == SequenceStatus::done) {
      outcome.status = SequenceStatus::failed;
      outcome.error = e.what();
    }
  }
}

// One unit of work: a whole sequence, or one chunk of a long one.
struct Unit {
  const BatchSequence* whole = nullptr;  // the manifest row
  BatchSequence seq;                     // what to track: the row, or the chunk (its range, folder, fingerprint)
  std::string size_from;                 // chunks after the first: the init whose lengths they keep
  std::size_t chunk = 0, chunks = 0;     // chunks == 0: tracked whole
  std::size_t first = 0, end = 0;        // the chunk's frames [first, end)
};

// "chunk=C overlap=O" for a sequence split into chunks, "" for one tracked whole.
std::string chunking_of(const Unit& u, const BatchOptions& o) {
  return u.chunks == 0 ? std::string() : "chunk=" + std::to_string(o.chunk) + " overlap=" + std::to_string(o.overlap);
}

// Every sequence's units, in manifest order (all shards').
std::vector<Unit> all_units(const Manifest& manifest, const BatchOptions& o) {
  std::vector<Unit> units;
  for (const BatchSequence& s : manifest.sequences) {
    std::size_t first = 0, end = 0;
    if (o.chunk > 0 && !s.frames.empty()) {
      end = open_frames(s.frames, s.read)->size();  // listed, not read
      first = std::min(s.track.first_frame, end);
      if (s.track.max_frames > 0) end = std::min(end, first + s.track.max_frames);
    }
    if (end - first <= o.chunk) {
      units.push_back(Unit{&s, s, "", 0, 0, 0, 0});
      continue;
    }
    // Chunk k starts at first + k·stride; the last one takes the remainder.
    const std::size_t stride = o.chunk - o.overlap;
    const std::size_t count = std::max<std::size_t>(1, (end - first - o.overlap) / stride);
    for (std::size_t k = 0; k < count; ++k) {
      Unit u{&s, s, k > 0 ? s.init : "", k, count, first + k * stride, 0};
      u.end = k + 1 == count ? end : u.first + o.chunk;
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, "/chunk-%03zu", k);
      u.seq.name = s.name + suffix;
      u.seq.track.first_frame = u.first;
      u.seq.track.max_frames = u.end - u.first;
      u.seq.truth.clear();  // evaluated once stitched
      if (k > 0) u.seq.init.clear();
      u.seq.fingerprint += "chunk=" + std::to_string(k) + " of " + std::to_string(count) + ": frames " +
                           std::to_string(u.first) + "-" + std::to_string(u.end - 1) + "\n";
      units.push_back(std::move(u));
    }
  }
  return units;
}

// `on_start` is called once the unit is known to need running.
SequenceOutcome run_unit(const Unit& u, const fs::path& out_dir, int threads, const BatchOptions& options,
                         const std::function<void()>& on_start) {
  const BatchSequence& s = u.seq;
  const fs::path dir = out_dir / s.name;
  if (!options.force) {
    if (u.chunks > 0)
      if (auto whole = finished_before(*u.whole, out_dir / u.whole->name, chunking_of(u, options))) {
        whole->name = s.name;  // the stitched sequence is done: so is each chunk
        whole->frames = u.end - u.first;
        whole->chunks = 0;
        return *whole;
      }
    if (auto done = finished_before(s, dir, "")) return *done;
  }
  SequenceOutcome outcome;
  outcome.name = s.name;
  outcome.line = s.line;
  std::optional<SequenceLock> lock;
  try {
    io::make_directory(dir.string());
    lock.emplace(dir / ".lock");
  } catch (const std::exception& e) {
    outcome.error = e.what();
    return outcome;
  }
  if (!lock->held()) {
    // Not recorded in status.json: that belongs to the run holding the lock.
    outcome.error = "being run by another kcgmm batch (it holds " + (dir / ".lock").string() + ")";
    return outcome;
  }
  if (!options.force)
    if (auto done = finished_before(s, dir, "")) return *done;  // finished while we waited for the lock
  on_start();
  // Anything else runs again: the marker goes first, so a run cut off from
  // here on leaves no marker. A failed or stale run (or any, with force)
  // starts from scratch; a cut-off one (no marker) keeps its carved frames and
  // poses to resume. A chunk run again makes its sequence's stitch stale.
  std::error_code ignored;
  if (u.chunks > 0)
    for (const char* stale : {batch::kStatusFile, "eval.json"}) fs::remove(out_dir / u.whole->name / stale, ignored);
  const bool had_marker = fs::exists(dir / batch::kStatusFile);
  fs::remove(dir / batch::kStatusFile, ignored);
  fs::remove(dir / "eval.json", ignored);
  if (had_marker || options.force) {
    for (const char* stale : {"poses.jsonl", "log.txt", "frames.done"}) fs::remove(dir / stale, ignored);
    for (const char* stale : {"frames", "silhouettes"}) fs::remove_all(dir / stale, ignored);
  }
  try {
    track_sequence(s, u.size_from, u.whole->track.first_frame, dir, threads, outcome);
    outcome.status = SequenceStatus::done;
  } catch (const std::exception& e) {
    outcome.status = SequenceStatus::failed;
    outcome.error = e.what();
  }
  write_marker(s, dir, threads, "", outcome);
  return outcome;
}

// When every chunk of `chunks` (one sequence's, in order) is done and the
// sequence is not stitched yet: stitches, evaluates and marks it. nullopt when
// there is nothing to do (a chunk not done, already stitched, or another
// process stitching it now).
std::optional<SequenceOutcome> stitch_if_complete(const std::vector<const Unit*>& chunks, const fs::path& out_dir,
                                                  int threads, const BatchOptions& options) {
  const BatchSequence& s = *chunks.front()->whole;
  const std::string chunking = chunking_of(*chunks.front(), options);
  const fs::path dir = out_dir / s.name;
  if (finished_before(s, dir, chunking)) return std::nullopt;
  std::vector<batch::ChunkFile> files;
  double track_seconds = 0, seconds = 0;
  for (const Unit* u : chunks) {
    const fs::path chunk_dir = out_dir / u->seq.name;
    const auto marker = batch::read_status((chunk_dir / batch::kStatusFile).string());
    if (!marker || marker->status != "done" || marker->fingerprint != u->seq.fingerprint) return std::nullopt;
    files.push_back({(chunk_dir / "poses.jsonl").string(), u->first, u->end});
    track_seconds += marker->track_seconds;
    seconds += marker->seconds;
  }
  SequenceLock lock(dir / ".lock");
  if (!lock.held() || finished_before(s, dir, chunking)) return std::nullopt;
  const auto t0 = std::chrono::steady_clock::now();
  SequenceOutcome outcome;
  outcome.name = s.name;
  outcome.line = s.line;
  outcome.chunks = chunks.size();
  std::error_code ignored;
  fs::remove(dir / batch::kStatusFile, ignored);
  fs::remove(dir / "eval.json", ignored);
  try {
    const batch::StitchReport report = batch::stitch_chunks(files, (dir / "poses.jsonl").string());
    std::ofstream((dir / "log.txt").string()) << "stitched from " << chunks.size() << " chunks (" << chunking << ")\n"
                                              << batch::describe(report);
    outcome.frames = report.frames;
    outcome.relabelled = report.relabelled;
    outcome.track_seconds = track_seconds;
    evaluate_into(s, dir, outcome);
    outcome.status = SequenceStatus::done;
  } catch (const std::exception& e) {
    outcome.status = SequenceStatus::failed;
    outcome.error = e.what();
  }
  // The chunks' own time (summed over their workers) and the stitch's.
  outcome.seconds = seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_marker(s, dir, threads, chunking, outcome);
  return outcome;
}

}  // namespace

std::vector<std::string> batch_units(const Manifest& manifest, const BatchOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("batch: " + why);
  const std::vector<Unit> units = all_units(manifest, options);
  std::vector<std::string> names;
  for (std::size_t i = options.shard_index; i < units.size(); i += options.shard_count)
    names.push_back(units[i].seq.name);
  return names;
}

BatchReport run_batch(const Manifest& manifest, const std::string& out_dir, const BatchOptions& options,
                      const BatchCallback& on_sequence) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("batch: " + why);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Unit> units = all_units(manifest, options);
  io::make_directory(out_dir);
  std::vector<const Unit*> mine;
  for (std::size_t i = options.shard_index; i < units.size(); i += options.shard_count) mine.push_back(&units[i]);
  // Each chunked sequence's chunks, all shards', in order.
  std::map<const BatchSequence*, std::vector<const Unit*>> chunks_of;
  for (const Unit& u : units)
    if (u.chunks > 0) chunks_of[u.whole].push_back(&u);

  BatchReport report;
  const int total = options.threads > 0 ? options.threads : omp_get_max_threads();
  const std::size_t jobs = std::max<std::size_t>(1, std::min(options.jobs, mine.size()));
  report.threads_per_job = std::max(1, total / static_cast<int>(jobs));
  report.sequences.resize(mine.size());
  std::vector<SequenceOutcome> stitched;

  std::atomic<std::size_t> next{0};
  std::mutex callback_mutex;
  auto worker = [&] {
    // Every OpenMP region this thread opens (E-step, carving, silhouettes) gets its share.
    omp_set_num_threads(report.threads_per_job);
    for (std::size_t k; (k = next++) < mine.size();) {
      const Unit& u = *mine[k];
      report.sequences[k] = run_unit(u, out_dir, report.threads_per_job, options, [&] {
        if (!on_sequence) return;
        std::lock_guard lock(callback_mutex);
        on_sequence(u.seq, nullptr);
      });
      if (on_sequence) {
        std::lock_guard lock(callback_mutex);
        on_sequence(u.seq, &report.sequences[k]);
      }
      // The worker that completes a sequence's last chunk (here or in another shard) stitches it.
      if (u.chunks == 0 || report.sequences[k].status == SequenceStatus::failed) continue;
      std::optional<SequenceOutcome> whole;
      try {
        whole = stitch_if_complete(chunks_of.at(u.whole), out_dir, report.threads_per_job, options);
      } catch (const std::exception& e) {  // its lock file cannot be opened
        whole = SequenceOutcome{};
        whole->name = u.whole->name;
        whole->line = u.whole->line;
        whole->error = e.what();
        whole->chunks = chunks_of.at(u.whole).size();
      }
      if (whole) {
        std::lock_guard lock(callback_mutex);
        stitched.push_back(*whole);
        if (on_sequence) on_sequence(*u.whole, &stitched.back());
      }
    }
  };
  if (jobs == 1) {
    const int before = omp_get_max_threads();
    worker();
    omp_set_num_threads(before);
  } else {
    std::vector<std::thread> workers;
    for (std::size_t j = 0; j < jobs; ++j) workers.emplace_back(worker);
    for (auto& w : workers) w.join();
  }
  report.sequences.insert(report.sequences.end(), stitched.begin(), stitched.end());
  for (const auto& o : report.sequences) {
    if (o.status == SequenceStatus::done) ++report.done;
    if (o.status == SequenceStatus::skipped) ++report.skipped;
    if (o.status == SequenceStatus::failed) ++report.failed;
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace kcgmm
