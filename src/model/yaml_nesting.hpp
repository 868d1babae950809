// yaml-cpp parses nesting by recursion: thousands of '[' overflow its stack or
// end in an unhelpful message. The YAML files kcgmm reads (models,
// calibrations) are a few levels deep; deeper nesting is refused with its line
// before yaml-cpp sees the text. Private to the library (model files here,
// EasyMocap calibrations in src/carve).
#pragma once

#include <string>

namespace kcgmm {

// Throws InputError(file, ..., line) when `text` nests more than 64 levels of
// flow brackets ([ ], { }) or indents a line over 256 spaces; `kind` names
// what the file should be ("model file").
void check_yaml_nesting(const std::string& file, const std::string& text, const std::string& kind);

}  // namespace kcgmm
