// A frame's warning without its numbers (track.hpp): what the command line and
// the Python module count instead of printing again.
#include <kcgmm/core/track.hpp>

#include <algorithm>
#include <regex>

namespace kcgmm {

std::string warning_kind(const std::string& warning) {
  static const std::regex number("[-+]?[0-9]*\\.?[0-9]+([eE][-+]?[0-9]+)?");
  std::string out;
  bool quoted = false;
  for (std::size_t from = 0; from <= warning.size();) {
    const std::size_t q = std::min(warning.find('\'', from), warning.size());
    const std::string part = warning.substr(from, q - from);
    out += quoted ? part : std::regex_replace(part, number, "#");
    if (q < warning.size()) out += '\'';
    quoted = !quoted;
    from = q + 1;
  }
  return out;
}

}  // namespace kcgmm
