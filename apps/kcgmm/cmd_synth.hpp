// The `kcgmm synth` command and its subcommands, one file each:
//   cmd_synth.cpp       registers `synth` and `synth hand` (the paper's hand experiment)
//   cmd_synth_<x>.cpp   may add another subcommand (e.g. `synth body`):
//
//     void add_synth_body(CLI::App& app) {
//       CLI::App* body = kcgmm::cli::synth_command(app).add_subcommand("body", "...");
//       ...
//     }
//     KCGMM_COMMAND(synth_body, add_synth_body);
//
// synth_command() creates `synth` on first use and returns it afterwards, so the
// order in which the files register does not matter.
#pragma once

#include <CLI/CLI.hpp>

namespace kcgmm::cli {

CLI::App& synth_command(CLI::App& app);

}  // namespace kcgmm::cli
