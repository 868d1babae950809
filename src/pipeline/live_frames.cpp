// LiveFrames (pipeline.hpp): a reader thread, segment-and-carve workers and
// the made frames kept by index until released.
#include "pipeline/bounded_queue.hpp"
#include "pipeline/frame_maker.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/pipeline/pipeline.hpp>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

namespace kcgmm {

std::string LiveFramesOptions::validate() const {
  if (workers < 0) return "pipeline workers must be >= 0 (0: hardware threads - 1)";
  if (depth > 4096) return "pipeline depth must be at most 4096 frames";
  if (lookahead > 4096) return "pipeline lookahead must be at most 4096 frames";
  if (frames_dir.empty()) return "pipeline frames_dir (the frames' names) must be given";
  if (keep_frames && silhouettes_out.empty()) return "pipeline keep_frames needs silhouettes_out";
  return {};
}

namespace {

using Clock = std::chrono::steady_clock;

struct Job {
  std::size_t index = 0;
  std::vector<Image> images;
  FrameTiming timing;
};

struct Made {
  PointSet points;
  std::exception_ptr error;
  FrameTiming timing;
  std::vector<Image> masks;  // keep_masks
};

}  // namespace

struct LiveFrames::State {
  detail::FrameMaker maker;
  LiveFramesOptions options;
  Clock::time_point start = Clock::now();
  int workers = 0;
  std::size_t depth = 0;

  std::mutex mutex;
  std::condition_variable changed;    // a frame made, released or asked for; stop
  std::map<std::size_t, Made> made;   // made and not released
  std::size_t floor = 0;              // the oldest frame not released
  std::size_t wanted = 0;             // one past the furthest frame load() asked for
  std::size_t next = 0;               // serial: the next frame to make
  std::optional<std::size_t> failed;  // the first frame with an error
  bool stop = false;
  std::optional<Carver> serial_carver;  // serial: the carver kept across frames

  detail::BoundedQueue<Job> queue;
  std::thread reader;
  std::vector<std::thread> pool;

  State(const std::vector<Camera>& cameras, MaskInput input, const std::optional<Bounds>& bounds,
        const CarveOptions& carve, const SilhouetteOptions& silhouette, const LiveFramesOptions& o)
      : maker(cameras, std::move(input), bounds, carve, silhouette, o),
        options(o),
        workers(o.serial        ? 0
                : o.workers > 0 ? o.workers
                                : std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1)),
        depth(o.depth > 0 ? o.depth : static_cast<std::size_t>(workers) + 2 + o.lookahead),
        queue(static_cast<std::size_t>(std::max(1, workers))) {}  // one job waiting per worker

  double now() const { return std::chrono::duration<double>(Clock::now() - start).count(); }

  // Stops the reader and the workers and waits for them (every thread started).
  void shut_down() {
    {
      std::lock_guard lock(mutex);
      stop = true;
      changed.notify_all();
    }
    queue.close();
    if (reader.joinable()) reader.join();
    for (std::thread& t : pool) t.join();
  }

  // Under the lock: the frame (or its error) joins the made ones.
  void put(std::size_t index, Made m) {
    if (m.error) failed = std::min(failed.value_or(index), index);
    if (index >= floor) made[index] = std::move(m);
    changed.notify_all();
  }

  void read_frames() {
    for (std::size_t k = 0; k < maker.size(); ++k) {
      {
        std::unique_lock lock(mutex);
        // `depth` ahead of the furthest frame asked for: a look-ahead (the
        // recovery search, auto-init) that asks for frames early finds the
        // next ones already being made, instead of waiting for each in turn.
        changed.wait(lock, [&] { return stop || failed || k < std::max(floor, wanted) + depth; });
        if (stop || failed) break;
      }
      Job job;
      job.index = k;
      job.timing.read_start = now();
      try {
        job.images = maker.read(k);
      } catch (...) {
        std::lock_guard lock(mutex);
        put(k, Made{{}, std::current_exception(), job.timing, {}});
        break;
      }
      job.timing.decode = now() - job.timing.read_start;
      if (!queue.push(std::move(job))) break;
    }
    queue.close();
  }

  void make_frames() {
    std::optional<Carver> carver;
    while (std::optional<Job> job = queue.pop()) {
      Made m;
      m.timing = job->timing;
      try {
        if (!carver) carver.emplace(maker.carver());
        m.points =
            maker.make(job->index, std::move(job->images), *carver, m.timing, options.keep_masks ? &m.masks : nullptr);
      } catch (...) {
        m.error = std::current_exception();
      }
      m.timing.ready = now();
      std::lock_guard lock(mutex);
      if (stop) break;
      put(job->index, std::move(m));
    }
  }

  // Under the lock: frame `index` made (or the failure before it), waited for.
  Made& wait_for(std::unique_lock<std::mutex>& lock, std::size_t index, const char* who) {
    if (index >= maker.size())
      throw OptionError(std::string(who) + ": frame " + std::to_string(index) + " of " + std::to_string(maker.size()));
    if (index < floor) throw std::logic_error(std::string(who) + ": frame " + std::to_string(index) + " was released");
    if (index + 1 > wanted) {
      wanted = index + 1;
      changed.notify_all();
    }
    if (options.serial) make_through(index);
    changed.wait(lock, [&] { return made.count(index) || (failed && *failed <= index); });
    // A frame after a failed one is that failure (no frame after it is made).
    const auto it = made.find(failed && *failed < index ? *failed : index);
    if (it == made.end()) throw std::logic_error(std::string(who) + ": frame " + std::to_string(index) + " lost");
    if (it->second.error) std::rethrow_exception(it->second.error);
    return it->second;
  }

  // Serial: frames up to `index` made here, in order.
  void make_through(std::size_t index) {
    std::optional<Carver>& carver = serial_carver;
    while (next <= index && !failed) {
      Made m;
      m.timing.read_start = now();
      try {
        std::vector<Image> images = maker.read(next);
        m.timing.decode = now() - m.timing.read_start;
        if (!carver) carver.emplace(maker.carver());
        m.points = maker.make(next, std::move(images), *carver, m.timing, options.keep_masks ? &m.masks : nullptr);
      } catch (...) {
        m.error = std::current_exception();
      }
      m.timing.ready = now();
      put(next++, std::move(m));
    }
  }
};

LiveFrames::LiveFrames(const std::vector<Camera>& cameras, MaskInput input, const std::optional<Bounds>& bounds,
                       const CarveOptions& carve, const SilhouetteOptions& silhouette, const LiveFramesOptions& options)
    : state_(std::make_unique<State>(cameras, std::move(input), bounds, carve, silhouette, options)) {
  State& s = *state_;
  if (options.serial) return;
  try {
    s.reader = std::thread([&s] { s.read_frames(); });
    for (int w = 0; w < s.workers; ++w) s.pool.emplace_back([&s] { s.make_frames(); });
  } catch (...) {
    s.shut_down();
    throw;
  }
}

LiveFrames::~LiveFrames() { state_->shut_down(); }

std::size_t LiveFrames::size() const { return state_->maker.size(); }
std::string LiveFrames::name(std::size_t index) const { return state_->maker.name(index); }

PointSet LiveFrames::load(std::size_t index) const {
  State& s = *state_;
  std::unique_lock lock(s.mutex);
  Made& m = s.wait_for(lock, index, "LiveFrames::load");
  m.timing.loaded = s.now();
  return s.options.max_points > 0 ? subsample_points(m.points, s.options.max_points) : m.points;
}

std::vector<Image> LiveFrames::masks(std::size_t index) const {
  State& s = *state_;
  if (!s.options.keep_masks) throw std::logic_error("LiveFrames::masks: keep_masks is off");
  std::unique_lock lock(s.mutex);
  return s.wait_for(lock, index, "LiveFrames::masks").masks;
}

const std::vector<Camera>& LiveFrames::cameras() const { return state_->maker.cameras(); }

void LiveFrames::release_through(std::size_t index) {
  State& s = *state_;
  std::lock_guard lock(s.mutex);
  if (index + 1 <= s.floor) return;
  s.floor = index + 1;
  // A failure is kept: later loads rethrow it.
  for (auto it = s.made.begin(); it != s.made.end() && it->first < s.floor;)
    it = (s.failed && it->first == *s.failed) ? std::next(it) : s.made.erase(it);
  s.changed.notify_all();
}

FrameTiming LiveFrames::timing(std::size_t index) const {
  State& s = *state_;
  std::lock_guard lock(s.mutex);
  const auto it = s.made.find(index);
  return it == s.made.end() ? FrameTiming{} : it->second.timing;
}

const std::vector<std::string>& LiveFrames::warnings() const { return state_->maker.warnings(); }
const Bounds& LiveFrames::bounds() const { return state_->maker.bounds(); }
bool LiveFrames::default_bounds() const { return state_->maker.default_bounds(); }
const VoxelGrid& LiveFrames::layout() const { return state_->maker.layout(); }
int LiveFrames::workers() const { return state_->workers; }
double LiveFrames::seconds() const { return state_->now(); }

}  // namespace kcgmm
