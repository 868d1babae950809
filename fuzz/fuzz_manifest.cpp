// Batch manifests (CSV): read_manifest checks every row (columns, names,
// models, option values, that each path exists). The manifest lies in a folder
// of its own holding seq/frames/000000.xyz, seq/init.json, seq/truth.jsonl,
// seq/cameras.json and seq/silhouettes/, so rows naming those get past the
// existence check to the option parsers.
#include "fuzz_input.hpp"

#include <kcgmm/batch/batch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace {

std::string make_folder() {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("kcgmm-fuzz-manifest-" + std::to_string(::getpid()));
  fs::create_directories(dir / "seq/frames");
  fs::create_directories(dir / "seq/silhouettes/cam0");
  std::ofstream(dir / "seq/frames/000000.xyz") << "0 0 0\n0.01 0 0\n";
  std::ofstream(dir / "seq/init.json") << "{}\n";
  std::ofstream(dir / "seq/truth.jsonl") << "";
  std::ofstream(dir / "seq/cameras.json") << "{}\n";
  return (dir / "manifest.csv").string();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = make_folder();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  kcgmm::fuzz::expect_result_or_error([&] { kcgmm::read_manifest(path); });
  return 0;
}
