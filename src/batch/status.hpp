// A sequence's completion marker, OUT/<name>/status.json (private to batch/).
//
//   {"schema": "kcgmm.batch-status/1", "name": "walk", "line": 3, "status": "done",
//    "error": "", "frames": 273, "track_seconds": 2.9, "seconds": 4.1, "fps": 94.1,
//    "joint_mean": 0.0569, "lost_frames": 15, "threads": 2, "host": "node1",
//    "finished": "2026-12-17T10:41:07Z", "fingerprint": "name=walk\n..."}
//
// Written atomically and last: its presence with "done" means every other file
// of the sequence is complete.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace kcgmm::batch {

inline constexpr const char* kStatusFile = "status.json";

struct Status {
  std::string name;
  int line = 0;
  std::string status;  // "done" or "failed"
  std::string error;
  std::size_t frames = 0;
  std::size_t resumed_frames = 0;  // kept from a cut-off earlier run (not timed)
  double track_seconds = 0, seconds = 0;
  std::optional<double> joint_mean;  // m
  std::size_t lost_frames = 0;
  int threads = 0;
  std::string host, finished;              // filled by write_status when empty
  std::string fingerprint;                 // the manifest row it was run for
  std::string chunking;                    // "chunk=C overlap=O" when stitched from chunks, else ""
  std::size_t chunks = 0, relabelled = 0;  // stitched: chunks, of which relabelled left/right
};

// Throws InputError(path, ...) when it cannot be written.
void write_status(const std::string& path, Status status);
// nullopt when the file is missing or unreadable (the sequence then runs again).
std::optional<Status> read_status(const std::string& path);

}  // namespace kcgmm::batch
