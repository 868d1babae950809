// The kcgmm command line: one file per subcommand (cmd_<name>.cpp). Each file
// registers itself with KCGMM_COMMAND; main() adds every registered command to
// the CLI11 app in name order. Commands only parse arguments and call the public
// library API.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <map>
#include <string>

namespace kcgmm::cli {

using Register = std::function<void(CLI::App&)>;

inline std::map<std::string, Register>& registry() {
  static std::map<std::string, Register> commands;
  return commands;
}

struct Registrar {
  Registrar(const std::string& name, Register add) { registry()[name] = std::move(add); }
};

}  // namespace kcgmm::cli

#define KCGMM_COMMAND(name, function) static ::kcgmm::cli::Registrar kcgmm_registrar_##name(#name, function)
