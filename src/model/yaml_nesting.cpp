#include "model/yaml_nesting.hpp"

#include <kcgmm/core/error.hpp>

#include <algorithm>

namespace kcgmm {

void check_yaml_nesting(const std::string& file, const std::string& text, const std::string& kind) {
  constexpr int kMaxDepth = 64;
  constexpr std::size_t kMaxIndent = 256;
  int depth = 0, line = 1;
  char quote = 0;
  bool comment = false, line_start = true;
  std::size_t indent = 0;
  for (const char c : text) {
    if (c == '\n') {
      ++line;
      comment = false;
      line_start = true;
      indent = 0;
      if (quote == '\'') quote = 0;
      continue;
    }
    if (line_start) {
      if (c == ' ') {
        if (++indent > kMaxIndent)
          throw InputError(file, "nested deeper than YAML " + kind + "s go (indented over 256 spaces)", line);
        continue;
      }
      line_start = false;
    }
    if (comment) continue;
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    else if (c == '#') comment = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth)
        throw InputError(
            file, "nested deeper than " + std::to_string(kMaxDepth) + " levels of [ ] or { }: not a " + kind, line);
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
    }
  }
}

}  // namespace kcgmm
