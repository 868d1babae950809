// A frame format through read_frame, the format chosen by the extension this
// program is built with (KCGMM_FUZZ_EXTENSION: fuzz_npy, fuzz_ply, fuzz_xyz,
// fuzz_csv, fuzz_vdb), the memory budget lowered to fit the fuzzer's limits.
//
// The VDB reader runs libopenvdb in a forked child (src/vdb/vdb.cpp), whose
// failure the parent reports as an InputError: a contained failure, not a
// finding. The child inherits libFuzzer's death callback, which would write a
// crash artifact and final statistics for it; a fork handler replaces that
// callback in the child, so the child dies as it would outside the fuzzer and
// only the parent's failures are findings. (libFuzzer's -malloc_limit_mb hook
// is inherited too and cannot be removed: an oom- artifact written by a child
// does not reproduce, and scripts/fuzz.sh sets such artifacts apart.)
#include "fuzz_input.hpp"

#include <kcgmm/core/frames.hpp>

#include <kcgmm/vdb/vdb.hpp>

#include "vdb/vdb_reader.hpp"  // the VDB reader's CPU-time limit

#include <pthread.h>

#include <csignal>

// The sanitizers' runtime defines it; weak, so fuzz_regression_test links
// without one.
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));

namespace {

void child_dies_quietly() {}
void after_fork_in_child() {
  if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(child_dies_quietly);
  // libFuzzer's own handlers (ASan's handle SIGSEGV, SIGBUS, SIGFPE).
  std::signal(SIGABRT, SIG_DFL);
  std::signal(SIGILL, SIG_DFL);
}
const int registered = pthread_atfork(nullptr, nullptr, after_fork_in_child);

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)registered;
  static const bool vdb = (kcgmm::register_vdb_frames(), true);  // once, not per input
  (void)vdb;
  kcgmm::io::vdb_cpu_seconds_override = 2;  // inside scripts/fuzz.sh's -timeout
  const std::string path = kcgmm::fuzz::as_file(data, size, KCGMM_FUZZ_EXTENSION);
  kcgmm::FrameReadOptions options;
  options.limits.max_bytes = std::size_t(256) << 20;
  options.voxel_size = 0.01;  // .npy grids need one (no sidecar)
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::read_frame(path, options); });
  return 0;
}
