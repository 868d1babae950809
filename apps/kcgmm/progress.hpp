// Progress on long runs: a bar with frames/s and ETA when stderr is a terminal,
// a plain line every few seconds when it is not, nothing when quiet.
#pragma once

#include <kcgmm/core/track.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace kcgmm::cli {

class Progress {
 public:
  Progress(std::string label, bool quiet)
      : label_(std::move(label)),
        quiet_(quiet),
        tty_(isatty(STDERR_FILENO) != 0),
        start_(std::chrono::steady_clock::now()),
        last_(start_) {}

  void update(std::size_t done, std::size_t total) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double since = std::chrono::duration<double>(now - last_).count();
    const bool last = done >= total;
    if (!last && since < (tty_ ? 0.1 : 5.0)) return;
    last_ = now;
    const double rate = elapsed > 0 ? done / elapsed : 0;
    const double eta = rate > 0 ? (total - done) / rate : 0;
    if (tty_) {
      const int width = 30;
      const int filled = total > 0 ? static_cast<int>(width * done / total) : width;
      std::fprintf(stderr, "\r%s [%s%s] %zu/%zu  %.1f frames/s  ETA %s ", label_.c_str(),
                   std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), done, total, rate,
                   format_seconds(eta).c_str());
      if (last) std::fputc('\n', stderr);
    } else {
      std::fprintf(stderr, "%s: %zu/%zu frames, %.1f frames/s, ETA %s\n", label_.c_str(), done, total, rate,
                   format_seconds(eta).c_str());
    }
    std::fflush(stderr);
  }

  // One closing line, printed even when the bar was not (unless quiet).
  void summary(const std::string& line) const {
    if (!quiet_) std::fprintf(stderr, "%s: %s\n", label_.c_str(), line.c_str());
  }

  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

  static std::string format_seconds(double s) {
    char buf[32];
    const long t = static_cast<long>(s + 0.5);
    if (t >= 3600) {
      std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    } else {
      std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
    }
    return buf;
  }

 private:
  std::string label_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

// A tracked frame's warnings on stderr, unless quiet: all of them for an empty
// frame, else all but "not converged" (common, and counted in the summary).
// A warning of a kind already printed (the same text but its numbers: a
// segment that explains almost no points, frame after frame of a thin real
// hull) is counted instead, and finish() prints one line per kind repeated:
// a run's stderr stays readable; every frame's record keeps all its warnings.
// What track and pipeline print per frame.
class FrameWarnings {
 public:
  explicit FrameWarnings(bool quiet) : quiet_(quiet) {}

  void print(const FrameResult& r) {
    if (quiet_) return;
    for (const std::string& w : r.report.warnings) {
      if (!r.empty && w.rfind("not converged", 0) == 0) continue;
      const std::string k = warning_kind(w);
      auto it = std::find_if(kinds_.begin(), kinds_.end(), [&](const Kind& c) { return c.text == k; });
      if (it == kinds_.end()) {
        kinds_.push_back({k, 0});
        std::fprintf(stderr, "\nwarning: %s: %s\n", r.name.c_str(), w.c_str());
      } else if (it->repeats++ == 0 && !noted_) {
        noted_ = true;
        std::fprintf(stderr, "\n(a warning seen before is counted, not printed again; the records list each)\n");
      }
    }
  }

  // The repeated kinds, with how often each came again.
  void finish() const {
    if (quiet_) return;
    for (const Kind& c : kinds_)
      if (c.repeats > 0) std::fprintf(stderr, "warning: repeated %zu times: %s\n", c.repeats, c.text.c_str());
  }

 private:
  struct Kind {
    std::string text;
    std::size_t repeats;
  };
  bool quiet_, noted_ = false;
  std::vector<Kind> kinds_;
};

}  // namespace kcgmm::cli
