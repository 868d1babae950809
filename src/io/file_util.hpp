// Small helpers shared by the readers and writers in io/ (private).
#pragma once

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace kcgmm::io {

// strerror(errno) as a string, for messages.
std::string errno_text();

// Writes through `fill` into `path`.tmp, then renames it over `path`, so a failed
// or interrupted write never leaves a half file. Throws InputError(path, ...).
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill);

// Creates `dir` and its parents; throws InputError(dir, ...) when that fails
// or `dir` exists and is not a directory.
void make_directory(const std::string& dir);

// The file's size in bytes; throws InputError(path, ...) when it cannot be read.
std::uint64_t file_size_or_throw(const std::string& path);

// Lower-case extension including the dot (".binvox"), empty when none.
std::string lower_extension(const std::string& path);

// Whitespace-separated tokens.
std::vector<std::string_view> split_whitespace(std::string_view text);

// Strict number parsing: the whole token must be the number.
bool parse_int64(std::string_view token, std::int64_t& value);
bool parse_double(std::string_view token, double& value);

// Shortest text that reads back as the same double.
std::string format_double(double value);

}  // namespace kcgmm::io
