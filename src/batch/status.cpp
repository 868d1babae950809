// The completion marker (status.hpp).
#include "batch/status.hpp"

#include "io/file_util.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <ctime>
#include <fstream>

namespace kcgmm::batch {

void write_status(const std::string& path, Status s) {
  if (s.host.empty()) {
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) == 0) s.host = host;
  }
  if (s.finished.empty()) {
    char when[32];
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
    s.finished = when;
  }
  nlohmann::ordered_json j;
  j["schema"] = "kcgmm.batch-status/1";
  j["name"] = s.name;
  j["line"] = s.line;
  j["status"] = s.status;
  j["error"] = s.error;
  j["frames"] = s.frames;
  j["resumed_frames"] = s.resumed_frames;
  if (!s.chunking.empty()) {
    j["chunking"] = s.chunking;
    j["chunks"] = s.chunks;
    j["relabelled_chunks"] = s.relabelled;
  }
  j["track_seconds"] = s.track_seconds;
  j["seconds"] = s.seconds;
  // Frames tracked by this run over its tracking time.
  j["fps"] = s.track_seconds > 0 ? (s.frames - s.resumed_frames) / s.track_seconds : 0.0;
  j["joint_mean"] = s.joint_mean ? nlohmann::ordered_json(*s.joint_mean) : nlohmann::ordered_json(nullptr);
  j["lost_frames"] = s.lost_frames;
  j["threads"] = s.threads;
  j["host"] = s.host;
  j["finished"] = s.finished;
  j["fingerprint"] = s.fingerprint;
  io::write_atomically(path, [&](std::ostream& out) { out << j.dump(1) << "\n"; });
}

std::optional<Status> read_status(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.value("schema", "") != "kcgmm.batch-status/1") return std::nullopt;
    Status s;
    s.name = j.at("name").get<std::string>();
    s.line = j.value("line", 0);
    s.status = j.at("status").get<std::string>();
    s.error = j.value("error", "");
    s.frames = j.value("frames", std::size_t(0));
    s.resumed_frames = j.value("resumed_frames", std::size_t(0));
    s.chunking = j.value("chunking", "");
    s.chunks = j.value("chunks", std::size_t(0));
    s.relabelled = j.value("relabelled_chunks", std::size_t(0));
    s.track_seconds = j.value("track_seconds", 0.0);
    s.seconds = j.value("seconds", 0.0);
    if (j.contains("joint_mean") && j["joint_mean"].is_number()) s.joint_mean = j["joint_mean"].get<double>();
    s.lost_frames = j.value("lost_frames", std::size_t(0));
    s.threads = j.value("threads", 0);
    s.host = j.value("host", "");
    s.finished = j.value("finished", "");
    s.fingerprint = j.value("fingerprint", "");
    return s;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

}  // namespace kcgmm::batch
