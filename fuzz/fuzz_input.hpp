// Shared by the libFuzzer targets (fuzz/README.md): the input as a file for the
// readers that take a path, and the one rule every target checks — a reader
// returns or throws kcgmm::Error. Anything else (a crash, a sanitizer report, a
// std::bad_alloc or another exception escaping, a hang, memory over the
// -rss_limit_mb / -malloc_limit_mb of scripts/fuzz.sh) is a finding.
#pragma once

#include <kcgmm/core/error.hpp>

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace kcgmm::fuzz {

// The input written to one file per process and extension (the readers choose
// the format by extension), in $TMPDIR (scripts/fuzz.sh gives each target its
// own and removes it).
inline std::string as_file(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("kcgmm-fuzz-" + std::to_string(::getpid()) + extension)).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Runs `read`; kcgmm::Error is the expected outcome of a bad input.
template <class Read>
void expect_result_or_error(Read&& read) {
  try {
    read();
  } catch (const kcgmm::Error&) {
  }
}

}  // namespace kcgmm::fuzz
