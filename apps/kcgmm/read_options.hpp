// Options shared by the commands that read frames or write over files: the
// memory budget of a frame (--max-memory) and the check that an output is not
// one of the inputs.
#pragma once

#include <CLI/CLI.hpp>

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>

#include <cmath>
#include <filesystem>
#include <string>

namespace kcgmm::cli {

inline void add_max_memory_option(CLI::App* cmd, double& megabytes) {
  cmd->add_option("--max-memory", megabytes,
                  "memory budget (MiB) for reading one frame: grids, slabs and points are checked against it before "
                  "they are allocated (default " +
                      std::to_string(GridLimits{}.max_bytes >> 20) + ")")
      ->check(CLI::PositiveNumber);
}

inline void apply_max_memory(double megabytes, FrameReadOptions& read) {
  if (megabytes <= 0) return;
  if (!std::isfinite(megabytes) || megabytes > double(std::size_t(1) << 44))
    throw OptionError("--max-memory must be a number of MiB below 2^44");
  read.limits.max_bytes = std::size_t(megabytes * double(1 << 20));
}

inline bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  const bool same = std::filesystem::equivalent(a, b, ec);
  return !ec && same;
}

// An --out that names an input would destroy it: refused, naming both.
inline void refuse_output_over_input(const std::string& out, const std::string& input) {
  if (!input.empty() && same_file(out, input))
    throw InputError(out, "--out is the input file '" + input + "': it would be overwritten; choose another path");
}
inline void refuse_output_over_input(const std::string& out, const std::string& input, const FrameSource& frames) {
  refuse_output_over_input(out, input);
  std::error_code ec;
  if (!std::filesystem::exists(out, ec)) return;
  for (std::size_t n = 0; n < frames.size(); ++n)
    if (same_file(out, frames.name(n)))
      throw InputError(out, "--out is frame " + std::to_string(n) +
                                " of the input sequence: it would be overwritten; "
                                "choose another path");
}

}  // namespace kcgmm::cli
