// Continuing a poses file (kcgmm track --resume): its torn last line is cut off
// the file itself, so that the records appended next start on a line of their own.
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/poses.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace kcgmm {

std::vector<PoseRecord> cut_torn_tail(const std::string& path) {
  const std::uint64_t size = io::file_size_or_throw(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open: " + io::errno_text());
  // The tail after the last newline: at most one record, read from the end.
  const std::uint64_t window = std::min<std::uint64_t>(size, std::uint64_t(1) << 24);
  std::string tail(window, '\0');
  in.seekg(std::streamoff(size - window));
  if (!in.read(tail.data(), std::streamsize(window))) throw InputError(path, "read error: " + io::errno_text());
  in.close();
  const std::size_t newline = tail.rfind('\n');
  const std::uint64_t keep = newline == std::string::npos ? size - window : size - window + newline + 1;
  const std::string last = tail.substr(newline == std::string::npos ? 0 : newline + 1);
  if (!std::all_of(last.begin(), last.end(), [](unsigned char c) { return std::isspace(c); })) {
    bool complete = true;
    try {
      parse_pose_json(last, path);
    } catch (const InputError&) {
      complete = false;
    }
    if (complete) {
      // A whole record whose newline was lost: give it the newline.
      std::ofstream out(path, std::ios::binary | std::ios::app);
      out << '\n';
      if (!out.flush()) throw InputError(path, "cannot append: " + io::errno_text());
    } else {
      std::error_code ec;
      std::filesystem::resize_file(path, keep, ec);
      if (ec) throw InputError(path, "cannot cut the torn last line: " + ec.message());
      std::fprintf(stderr, "kcgmm: warning: %s: torn last line (%llu bytes) cut off\n", path.c_str(),
                   static_cast<unsigned long long>(size - keep));
    }
  }
  return read_poses(path);
}

}  // namespace kcgmm
