// Small helpers shared by the readers and writers in io/ (private).
#pragma once

#include <kcgmm/core/voxel_grid.hpp>

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace kcgmm::io {

// strerror(errno) as a string, for messages.
std::string errno_text();

// The one way kcgmm writes a whole output file. A regular file (or a new path)
// is written through `fill` into `path`.tmp and renamed over `path`, so a failed
// or interrupted write never leaves a half file. Anything else is written in
// place, never replaced: a device (/dev/null, /dev/full: a failed write is an
// error), a named pipe, and a symlink's target (the link stays; a regular target
// is itself replaced atomically). Throws InputError(path, ...).
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill);
// write_atomically of bytes already in memory.
void write_atomically(const std::string& path, std::string_view bytes);

// True when `a` and `b` name the same existing file (same device and inode).
bool same_file(const std::string& a, const std::string& b);

// Creates `dir` and its parents; throws InputError(dir, ...) when that fails
// or `dir` exists and is not a directory.
void make_directory(const std::string& dir);

// The file's size in bytes; throws InputError(path, ...) when it cannot be read.
std::uint64_t file_size_or_throw(const std::string& path);

// Throws InputError(path, ...) when reading `what` needs more than the memory
// budget `limits.max_bytes`; the message says how to raise it.
void check_memory(const std::string& path, std::uint64_t bytes, const GridLimits& limits, const std::string& what);
// Bytes of a PointSet of `points` points (three floats each).
constexpr std::uint64_t point_bytes(std::uint64_t points) { return points * 3 * sizeof(float); }

// Lower-case extension including the dot (".binvox"), empty when none.
std::string lower_extension(const std::string& path);

// `token` in single quotes for a message, cut to its first 40 bytes (with the
// total length) when longer, so a 10 MB token is not echoed whole.
std::string quoted(std::string_view token);

// Whitespace-separated tokens.
std::vector<std::string_view> split_whitespace(std::string_view text);

// Strict number parsing: the whole token must be the number.
bool parse_int64(std::string_view token, std::int64_t& value);
bool parse_double(std::string_view token, double& value);

// Shortest text that reads back as the same double.
std::string format_double(double value);

// Natural order: runs of digits compare by value ("f9" < "f10"), the rest
// bytewise; ties broken bytewise so the order is total (how frame files sort).
bool natural_less(const std::string& a, const std::string& b);

}  // namespace kcgmm::io
