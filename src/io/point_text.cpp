// Text point lists (.xyz, .csv): one point per line in metres.
//
// Fields are separated by whitespace and/or commas. '#' starts a comment (whole
// line or the rest of a line). The first non-comment line is a header when its
// first field is not a number; a header naming columns x, y and z (any case)
// selects them, otherwise the first three columns are x, y, z. Extra columns
// (intensity, colour, ...) are ignored.
#include "io/file_util.hpp"
#include "io/frame_readers.hpp"

#include <kcgmm/core/error.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>

namespace kcgmm::io {
namespace {

// Fields of a line, split on whitespace and commas; empty CSV fields ("1,,3")
// are kept as empty strings so they can be reported.
std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (i < line.size() && space(line[i])) ++i;
  if (i == line.size()) return out;
  while (true) {
    std::size_t j = i;
    while (j < line.size() && !space(line[j]) && line[j] != ',') ++j;
    out.push_back(line.substr(i, j - i));
    while (j < line.size() && space(line[j])) ++j;
    if (j == line.size()) break;
    if (line[j] == ',') {
      ++j;
      while (j < line.size() && space(line[j])) ++j;
      if (j == line.size()) {
        out.push_back({});  // trailing comma: an empty last field
        break;
      }
    }
    i = j;
  }
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return out;
}

}  // namespace

PointSet read_text_points(const std::string& path, const FrameReadOptions& options) {
  file_size_or_throw(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open: " + errno_text());
  PointSet points;
  points.source = path;
  points.voxel_size = options.voxel_size;
  std::size_t column[3] = {0, 1, 2};
  bool first = true;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::string_view view(line);
    if (const std::size_t hash = view.find('#'); hash != std::string_view::npos) view = view.substr(0, hash);
    const auto f = fields(view);
    if (f.empty()) continue;
    if (first) {
      first = false;
      double v;
      if (!parse_double(f[0], v)) {
        // Header line.
        for (int c = 0; c < 3; ++c) {
          const std::string want(1, char('x' + c));
          for (std::size_t k = 0; k < f.size(); ++k)
            if (lower(f[k]) == want) column[c] = k;
        }
        bool named = false;
        for (std::size_t k = 0; k < f.size(); ++k) named |= lower(f[k]) == "x";
        if (!named) column[0] = 0, column[1] = 1, column[2] = 2;
        if (column[0] == column[1] || column[1] == column[2] || column[0] == column[2])
          throw InputError(path, "header names x, y, z ambiguously", number);
        continue;
      }
    }
    const std::size_t needed = std::max({column[0], column[1], column[2]}) + 1;
    if (f.size() < needed)
      throw InputError(
          path, "expected at least " + std::to_string(needed) + " values (x y z), got " + std::to_string(f.size()),
          number);
    double xyz[3];
    for (int c = 0; c < 3; ++c) {
      const std::string_view token = f[column[c]];
      if (token.empty()) throw InputError(path, std::string("empty ") + char('x' + c) + " value", number);
      if (!parse_double(token, xyz[c]))
        throw InputError(path, std::string(1, char('x' + c)) + " value " + quoted(token) + " is not a number", number);
      if (!std::isfinite(xyz[c]))
        throw InputError(path, std::string(1, char('x' + c)) + " value " + quoted(token) + " is not finite", number);
    }
    if (points.size() >= options.limits.max_voxels)
      throw InputError(path, "more than " + std::to_string(options.limits.max_voxels) + " points", number);
    if (point_bytes(points.size() + 1) > options.limits.max_bytes)
      check_memory(path, point_bytes(points.size() + 1), options.limits,
                   "more than " + std::to_string(points.size()) + " points");
    points.push_back(float(xyz[0]), float(xyz[1]), float(xyz[2]));
  }
  if (in.bad()) throw InputError(path, "read error: " + errno_text());
  return points;
}

}  // namespace kcgmm::io
