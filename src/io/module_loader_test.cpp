// The optional modules' loader (module_loader.hpp): where it looks, and the
// errors of a module that is missing or does not load.
#include "io/module_loader.hpp"

#include <kcgmm/core/error.hpp>

#include "io/test_scratch.hpp"

#include <gtest/gtest.h>

#include <stdlib.h>

#include <algorithm>

namespace kcgmm::io {
namespace {

TEST(ModuleLoader, SearchesTheEnvironmentsFolderFirstThenBesideTheProgram) {
  test::ScratchDir dir("kcgmm_module_dirs");
  ::setenv("KCGMM_MODULE_DIR", dir.path().c_str(), 1);
  const std::vector<std::string> dirs = module_search_dirs();
  ::unsetenv("KCGMM_MODULE_DIR");
  ASSERT_GE(dirs.size(), 2u);
  EXPECT_EQ(dirs.front(), dir.path().string());
  // This test program is build/bin/module_loader_test: the build tree's modules are in build/lib/kcgmm.
  const std::string build_modules = (std::filesystem::path(KCGMM_BINARY_DIR) / "lib" / "kcgmm").lexically_normal();
  EXPECT_NE(std::find(dirs.begin(), dirs.end(), build_modules), dirs.end()) << build_modules;
  const std::vector<std::string> without = module_search_dirs();
  EXPECT_EQ(std::find(without.begin(), without.end(), dir.path().string()), without.end());
}

TEST(ModuleLoader, AMissingModuleNamesTheFileWhatNeedsItAndWhereItLooked) {
  const std::string message =
      test::input_error([] { module_symbol("kcgmm_no_such_module", "entry", "clip.xyz", "reading a clip"); });
  EXPECT_NE(message.find("clip.xyz: reading a clip needs the module libkcgmm_no_such_module.so: not found in "),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("KCGMM_MODULE_DIR"), std::string::npos) << message;
  EXPECT_FALSE(module_loaded("kcgmm_no_such_module"));
}

TEST(ModuleLoader, AModuleThatDoesNotLoadIsReportedNotSkipped) {
  test::ScratchDir dir("kcgmm_module_broken");
  dir.write("libkcgmm_broken.so", "not an ELF file\n");
  ::setenv("KCGMM_MODULE_DIR", dir.path().c_str(), 1);
  const std::string message = test::input_error([] { module_symbol("kcgmm_broken", "entry", "a.vdb", "reading it"); });
  ::unsetenv("KCGMM_MODULE_DIR");
  EXPECT_NE(message.find("a.vdb: reading it needs the module libkcgmm_broken.so: " + dir.file("libkcgmm_broken.so") +
                         " does not load: "),
            std::string::npos)
      << message;
  EXPECT_FALSE(module_loaded("kcgmm_broken"));
}

TEST(ModuleLoader, AModuleWithoutTheSymbolIsNamedAsAnotherBuilds) {
  // libkcgmm_openvdb.so of this build has no FFmpeg entry.
  const std::string message =
      test::input_error([] { module_symbol("kcgmm_openvdb", "kcgmm_ffmpeg_entry", "v.mp4", "x"); });
  EXPECT_NE(message.find("v.mp4: x: the module libkcgmm_openvdb.so has no kcgmm_ffmpeg_entry"), std::string::npos)
      << message;
  EXPECT_TRUE(module_loaded("kcgmm_openvdb"));
}

}  // namespace
}  // namespace kcgmm::io
