// fuzz_regression_test: every input kept under fuzz/regressions/<target>/ (a
// finding of scripts/fuzz.sh, fixed) replayed through its fuzz target's
// LLVMFuzzerTestOneInput, built without libFuzzer (fuzz/CMakeLists.txt). The
// target's rule holds: the reader returns or throws kcgmm::Error; a crash, a
// sanitizer report (in the sanitizer build) or another exception fails.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

namespace kcgmm::fuzz {
struct Target {
  const char* name;
  int (*one)(const std::uint8_t* data, std::size_t size);
};
}  // namespace kcgmm::fuzz

#include "replay_targets.hpp"

namespace kcgmm::fuzz {
namespace {

namespace fs = std::filesystem;
const fs::path kRegressions = "fuzz/regressions";

std::vector<fs::path> inputs_of(const std::string& target) {
  std::vector<fs::path> files;
  if (fs::is_directory(kRegressions / target))
    for (const fs::directory_entry& e : fs::directory_iterator(kRegressions / target))
      if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(FuzzRegression, every_kept_input_is_handled_by_its_reader) {
  std::size_t replayed = 0;
  for (const Target& target : kTargets) {
    for (const fs::path& path : inputs_of(target.name)) {
      SCOPED_TRACE(path.string());
      std::ifstream in(path, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      ASSERT_TRUE(in.eof() || in.good());
      // A kcgmm::Error is caught inside; anything else escapes and fails here.
      EXPECT_NO_THROW(target.one(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
      ++replayed;
    }
  }
  EXPECT_GT(replayed, 0u) << "no input under " << kRegressions << " (run from the source root)";
  // The targets' scratch files (fuzz_input.hpp, fuzz_manifest.cpp): /tmp/kcgmm-fuzz-<pid>...
  const std::string mine = "kcgmm-fuzz-" + std::to_string(::getpid());
  const std::string manifest = "kcgmm-fuzz-manifest-" + std::to_string(::getpid());
  for (const fs::directory_entry& e : fs::directory_iterator(fs::temp_directory_path())) {
    const std::string name = e.path().filename().string();
    if (name.rfind(mine, 0) == 0 || name == manifest) fs::remove_all(e.path());
  }
}

TEST(FuzzRegression, every_regression_folder_names_a_target) {
  std::set<std::string> names;
  for (const Target& target : kTargets) names.insert(target.name);
  ASSERT_TRUE(fs::is_directory(kRegressions));
  for (const fs::directory_entry& e : fs::directory_iterator(kRegressions))
    EXPECT_TRUE(names.count(e.path().filename().string())) << e.path() << " is no fuzz target's folder";
}

}  // namespace
}  // namespace kcgmm::fuzz
