// The one flag vocabulary of the kcgmm commands (docs/cli.md): the options more
// than one command has, defined once, and the old spellings a rename left
// behind, which keep working as hidden aliases that say the new spelling on
// stderr.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>

namespace kcgmm::cli {

// "kcgmm synth hand" for the command `cmd`.
inline std::string command_path(const CLI::App* cmd) {
  std::string path;
  for (const CLI::App* a = cmd; a && a->get_parent(); a = a->get_parent()) path = " " + a->get_name() + path;
  return "kcgmm" + path;
}

inline void warn_deprecated(const CLI::App* cmd, const std::string& old_spelling, const std::string& new_spelling) {
  std::fprintf(stderr, "%s: warning: %s is deprecated, use %s (docs/cli.md)\n", command_path(cmd).c_str(),
               old_spelling.c_str(), new_spelling.c_str());
}

// `old_name VALUE` stands for `target VALUE`: hidden from --help, one line on
// stderr, then the value is given to `target`, whose checks and conversion apply
// as if it had been spelt the new way.
inline CLI::Option* deprecated_alias(CLI::App* cmd, const std::string& old_name, CLI::Option* target) {
  return cmd
      ->add_option_function<std::string>(old_name,
                                         [cmd, old_name, target](const std::string& value) {
                                           warn_deprecated(cmd, old_name, target->get_name());
                                           target->add_result(value);
                                         })
      ->group("")
      ->trigger_on_parse();
}

// The flag `old_name` stands for `target value` (e.g. --z-up for --up z).
inline CLI::Option* deprecated_flag(CLI::App* cmd, const std::string& old_name, CLI::Option* target,
                                    const std::string& value) {
  return cmd
      ->add_flag_callback(old_name,
                          [cmd, old_name, target, value] {
                            warn_deprecated(cmd, old_name, target->get_name() + " " + value);
                            target->add_result(value);
                          })
      ->group("")
      ->trigger_on_parse();
}

// --m-step, checked alike in every command that has it.
inline CLI::Option* add_m_step_option(CLI::App* cmd, std::string& m_step) {
  return cmd
      ->add_option("--m-step", m_step,
                   "M-step: 'default' (Levenberg-Marquardt on SO(3); also spelt 'gauss-newton') or 'paper' (eq. 16 "
                   "+ gradient ascent)")
      ->capture_default_str()
      ->check(CLI::IsMember({"default", "paper", "gauss-newton"}));
}

// --relative-to: the reference joint of the relative (HumanEva) error, 'auto'
// in every command that evaluates.
inline constexpr const char* kRelativeToHelp =
    "reference joint of the relative (HumanEva) joint error, subtracted per frame; 'auto': pelvis when every "
    "record has it; '' for none";

}  // namespace kcgmm::cli
