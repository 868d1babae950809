// Model files (YAML): the body model as data. The format is documented in
// docs/model-format.md; models/ ships hand.yaml and body.yaml.
#pragma once

#include <kcgmm/core/model.hpp>

#include <string>
#include <vector>

namespace kcgmm {

// Parses and validates a model file. Every error is an InputError naming the
// file, the line and what is wrong (unknown key, missing field, unknown segment,
// non-unit axis, cycle, ...).
Model load_model(const std::string& path);
// Same, from text (`name` is used in messages).
Model parse_model(const std::string& yaml_text, const std::string& name = "<model>");
// A built-in name ("hand", "body", ...) or a path to a model file. Built-in
// names are looked up in KCGMM_MODEL_DIR, the source tree's models/ and the
// installed share/kcgmm/models/.
Model resolve_model(const std::string& name_or_path);
std::vector<std::string> builtin_model_names();
// Path of a built-in model's file (empty when unknown).
std::string builtin_model_path(const std::string& name);

}  // namespace kcgmm
