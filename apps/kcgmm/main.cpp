// kcgmm: articulated pose from volumetric data with a kinematically constrained
// Gaussian mixture (Cheng & Trivedi). Units: metres and degrees throughout.
#include "commands.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/vdb/vdb.hpp>

#include <malloc.h>

#include <cstdio>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  // Frames allocate and free MB-sized images and point sets many times a
  // second. glibc's defaults hand such blocks back to the kernel and fault them
  // in again frame after frame (the dynamic mmap threshold, and a 128 kB trim
  // threshold once a threshold is set); keeping up to 64 MB of freed heap
  // instead: the whole synthetic walk pipelined 55 -> 62.6 frames/s, peak RSS
  // 98 -> 103 MB (docs/measurements.md, Speed). Blocks over 32 MB are still mapped.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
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
