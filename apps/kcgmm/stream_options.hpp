// --stream udp://HOST:PORT of the commands that track (track, pipeline): each
// frame's pose record as one UDP datagram (stream.hpp). One definition of the
// option, of opening it before any output and of the closing summary.
#pragma once

#include <kcgmm/core/stream.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>

namespace kcgmm::cli {

inline void add_stream_option(CLI::App* cmd, std::string& url) {
  cmd->add_option("--stream", url,
                  "also send each frame's pose record (its poses.jsonl line) as one UDP datagram to udp://HOST:PORT as "
                  "soon as it is written (README, Streaming; scripts/receive-poses.py)");
}

// Opened before anything is written, so a bad URL leaves nothing behind.
inline std::unique_ptr<PoseStream> open_stream(const std::string& url) {
  return url.empty() ? nullptr : std::make_unique<PoseStream>(url);
}

inline void stream_summary(const PoseStream* stream, bool quiet) {
  if (!stream) return;
  if (stream->too_big())
    std::fprintf(stderr, "warning: --stream %s: %zu records over the %zu bytes of a UDP datagram were not sent\n",
                 stream->url().c_str(), stream->too_big(), PoseStream::kMaxDatagram);
  if (!quiet)
    std::fprintf(
        stderr, "stream: %zu records sent to %s%s\n", stream->sent(), stream->url().c_str(),
        stream->refused() ? (", " + std::to_string(stream->refused()) + " refused (no receiver?)").c_str() : "");
}

}  // namespace kcgmm::cli
