// kcgmm: articulated pose from volumetric data with a kinematically constrained
// Gaussian mixture (Cheng & Trivedi). Units: metres and degrees throughout.
#include "commands.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/vdb/vdb.hpp>

#include <cstdio>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  kcgmm::register_vdb_frames();  // .vdb frames for every command
  CLI::App app{
      "kcgmm: articulated pose from voxels with a kinematically constrained Gaussian mixture.\n"
      "Units: metres and degrees throughout."};
  app.require_subcommand(1);
  // Help in one voice (docs/cli.md): every description starts in lower case;
  // the subcommands inherit this flag.
  app.set_help_flag("-h,--help", "print this help message and exit");
  app.set_version_flag("--version", "kcgmm 0.1.0", "display the program's version and exit");
  for (auto& [name, add] : kcgmm::cli::registry()) add(app);
  try {
    app.parse(argc, argv);
    // A command's output on stdout counts: a full disk or /dev/full is an error,
    // not a silent success.
    std::cout.flush();
    if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout))
      throw kcgmm::InputError("<stdout>", "write failed (disk full?)");
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const kcgmm::Error& e) {
    std::fprintf(stderr, "kcgmm: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kcgmm: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
