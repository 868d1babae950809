// The batch runner (batch.hpp): this shard's sequences, `jobs` at a time, each
// tracked by track_to_file() like `kcgmm track`, its marker written last.
#include "batch/status.hpp"
#include "io/file_util.hpp"

#include <kcgmm/batch.hpp>
#include <kcgmm/camera.hpp>
#include <kcgmm/camera_files.hpp>
#include <kcgmm/error.hpp>
#include <kcgmm/eval.hpp>
#include <kcgmm/initialize.hpp>
#include <kcgmm/model_file.hpp>
#include <kcgmm/poses.hpp>
#include <kcgmm/resume.hpp>
#include <kcgmm/silhouette.hpp>

#include <fcntl.h>
#include <omp.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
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
  return "";
}

const char* to_string(SequenceStatus s) {
  switch (s) {
    case SequenceStatus::done: return "done";
    case SequenceStatus::skipped: return "skipped";
    case SequenceStatus::failed: return "failed";
  }
  return "?";
}

namespace {

std::string choose_relative_to(const std::string& option, const std::vector<PoseRecord>& truth,
                               const std::vector<PoseRecord>& estimate) {
  if (option != "auto") return option;
  auto all_have = [](const std::vector<PoseRecord>& records) {
    return std::all_of(records.begin(), records.end(), [](const PoseRecord& r) { return r.joints.count("pelvis") > 0; });
  };
  return all_have(truth) && all_have(estimate) ? "pelvis" : "";
}

// Runs one sequence into `dir`; throws on any failure (recorded by the caller).
void track_sequence(const BatchSequence& s, const fs::path& dir, int threads, SequenceOutcome& outcome) {
  const auto t0 = std::chrono::steady_clock::now();
  // Inputs first: a bad init or truth fails before anything is written.
  const StartingPoint start = starting_point(resolve_model(s.model), read_pose_file(s.init), s.init, s.calibrate);
  std::optional<std::vector<PoseRecord>> truth;
  if (!s.truth.empty()) truth = read_poses(s.truth);

  // Carving (and silhouettes) are redone unless an earlier run finished them:
  // frames.done is written after the last frame.
  std::string frames = s.frames;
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
  const fs::path poses = dir / "poses.jsonl";
  std::ofstream log(dir / "log.txt", std::ios::app);
  // A cut-off run continues after its last complete frame when its records
  // check out against this run (resume.hpp, as `kcgmm track --resume`);
  // otherwise the sequence starts again from its first frame.
  Pose from = start.pose;
  bool append = false;
  std::size_t end = source->size();
  if (options.max_frames > 0) end = std::min(end, options.first_frame + options.max_frames);
  if (fs::exists(poses)) {
    try {
      const std::vector<PoseRecord> records = cut_torn_tail(poses.string());
      if (!records.empty()) {
        const ResumePoint point = check_resume(start.model, *source, start.pose, options, records, poses.string());
        outcome.resumed_frames = point.done;
        from = point.start;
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
  TrackSummary summary;
  if (!append || options.max_frames > 0)
    summary = track_to_file(
        start.model, *source, from, options, poses.string(),
        [&](const FrameResult& r) {
          for (const auto& w : r.report.warnings) log << r.name << ": " << w << "\n";
        },
        {}, append);
  outcome.frames = outcome.resumed_frames + summary.frames;
  outcome.track_seconds = summary.seconds;

  if (truth) {
    const std::vector<PoseRecord> estimate = read_poses(poses.string());
    EvalOptions eval;
    eval.relative_to = choose_relative_to(s.relative_to, *truth, estimate);
    eval.truth_name = s.truth;
    eval.estimate_name = poses.string();
    const EvalReport report = evaluate(*truth, estimate, eval);
    io::write_atomically((dir / "eval.json").string(), [&](std::ostream& out) { out << to_json(report) << "\n"; });
    outcome.joint_mean = report.joint_error.mean;
    outcome.lost_frames = report.lost_frames.size();
  }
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

// Done before with the same manifest row: the outcome to report, else nullopt.
std::optional<SequenceOutcome> finished_before(const BatchSequence& s, const fs::path& dir) {
  const auto marker = batch::read_status((dir / batch::kStatusFile).string());
  if (!marker || marker->status != "done" || marker->fingerprint != s.fingerprint || !fs::exists(dir / "poses.jsonl"))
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
  return outcome;
}

// `on_start` is called once the sequence is known to need running.
SequenceOutcome run_sequence(const BatchSequence& s, const fs::path& out_dir, int threads,
                             const std::function<void()>& on_start) {
  const fs::path dir = out_dir / s.name;
  if (auto done = finished_before(s, dir)) return *done;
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
  if (auto done = finished_before(s, dir)) return *done;  // finished while we waited for the lock
  on_start();
  // Anything else runs again: the marker goes first, so a run cut off from
  // here on leaves no marker. A failed or stale run starts from scratch; a
  // cut-off one (no marker) keeps its carved frames and poses to resume.
  std::error_code ignored;
  const bool had_marker = fs::exists(dir / batch::kStatusFile);
  fs::remove(dir / batch::kStatusFile, ignored);
  fs::remove(dir / "eval.json", ignored);
  if (had_marker) {
    for (const char* stale : {"poses.jsonl", "log.txt", "frames.done"}) fs::remove(dir / stale, ignored);
    for (const char* stale : {"frames", "silhouettes"}) fs::remove_all(dir / stale, ignored);
  }
  try {
    track_sequence(s, dir, threads, outcome);
    outcome.status = SequenceStatus::done;
  } catch (const std::exception& e) {
    outcome.status = SequenceStatus::failed;
    outcome.error = e.what();
  }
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
  try {
    batch::write_status((dir / batch::kStatusFile).string(), marker);
  } catch (const std::exception& e) {
    if (outcome.status == SequenceStatus::done) {
      outcome.status = SequenceStatus::failed;
      outcome.error = e.what();
    }
  }
  return outcome;
}

}  // namespace

BatchReport run_batch(const Manifest& manifest, const std::string& out_dir, const BatchOptions& options,
                      const BatchCallback& on_sequence) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("batch: " + why);
  const auto t0 = std::chrono::steady_clock::now();
  io::make_directory(out_dir);
  std::vector<const BatchSequence*> mine;
  for (std::size_t i = options.shard_index; i < manifest.sequences.size(); i += options.shard_count)
    mine.push_back(&manifest.sequences[i]);

  BatchReport report;
  const int total = options.threads > 0 ? options.threads : omp_get_max_threads();
  const std::size_t jobs = std::max<std::size_t>(1, std::min(options.jobs, mine.size()));
  report.threads_per_job = std::max(1, total / static_cast<int>(jobs));
  report.sequences.resize(mine.size());

  std::atomic<std::size_t> next{0};
  std::mutex callback_mutex;
  auto worker = [&] {
    // Every OpenMP region this thread opens (E-step, carving, silhouettes) gets its share.
    omp_set_num_threads(report.threads_per_job);
    for (std::size_t k; (k = next++) < mine.size();) {
      const BatchSequence& s = *mine[k];
      report.sequences[k] = run_sequence(s, out_dir, report.threads_per_job, [&] {
        if (!on_sequence) return;
        std::lock_guard lock(callback_mutex);
        on_sequence(s, nullptr);
      });
      if (on_sequence) {
        std::lock_guard lock(callback_mutex);
        on_sequence(s, &report.sequences[k]);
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
  for (const auto& o : report.sequences) {
    if (o.status == SequenceStatus::done) ++report.done;
    if (o.status == SequenceStatus::skipped) ++report.skipped;
    if (o.status == SequenceStatus::failed) ++report.failed;
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace kcgmm
